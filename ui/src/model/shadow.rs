//! Shadow mode as the dashboard shows and asks for it: whether it is in
//! force (the newest record says, else the last state read), the toggle's
//! request on its way and the server's refusal of it, and the "would
//! command" readout — in shadow the record's `v` is what the controller
//! computed and the robot was not sent.

use tandem_core::protocol::shadow::ShadowReply;

use crate::model::server_state::ServerState;
use crate::model::telemetry::TickRecord;

/// The toggle's state.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ShadowToggle {
    /// The mode asked for and not yet answered.
    pub asked: Option<bool>,
    /// Why the server refused the last change (e.g. leaving shadow while
    /// the robot does not stand still): shown beside the toggle until the
    /// next change is asked for or taken.
    pub refused: Option<String>,
}

impl ShadowToggle {
    /// The toggle pressed while shadow is `now`: the mode to ask for
    /// (the other), unless a request is on its way.
    pub fn toggle(&mut self, now: bool) -> Option<bool> {
        if self.asked.is_some() {
            return None;
        }
        self.asked = Some(!now);
        self.refused = None;
        Some(!now)
    }

    /// The server took it.
    pub fn confirmed(&mut self, _reply: &ShadowReply) {
        self.asked = None;
        self.refused = None;
    }

    /// The server refused it, saying why.
    pub fn refused(&mut self, why: String) {
        self.asked = None;
        self.refused = Some(why);
    }
}

/// Whether shadow mode is in force: the newest record's word, else the
/// last state read's; `None` before either.
#[must_use]
pub fn in_force(latest: Option<&TickRecord>, server: &ServerState) -> Option<bool> {
    latest
        .map(|r| r.shadow)
        .or_else(|| server.reply.as_ref().map(|s| s.shadow))
}

/// The force and the command beside it, one line: in shadow the command
/// is what the controller *would* send (the robot is sent the stand).
#[must_use]
pub fn command_line(r: &TickRecord) -> String {
    let [fx, fy, tau] = r.u_h;
    let [vx, vy, w] = r.v;
    let word = if r.shadow { "would command" } else { "command" };
    format!(
        "force f_x {fx:+.1} N, f_y {fy:+.1} N, τ_z {tau:+.2} N·m → {word} v_x {vx:+.3} m/s, v_y {vy:+.3} m/s, ω {w:+.3} rad/s"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_toggle_asks_once_and_shows_a_refusal_until_the_next_ask() {
        let mut t = ShadowToggle::default();
        assert_eq!(t.toggle(true), Some(false));
        assert_eq!(t.toggle(true), None, "one on its way");
        t.refused("the robot does not report standing still".into());
        assert_eq!(t.asked, None);
        assert!(t.refused.as_deref().is_some_and(|w| w.contains("standing")));
        assert_eq!(t.toggle(true), Some(false));
        assert_eq!(t.refused, None, "a new ask clears the old refusal");
        t.confirmed(&ShadowReply {
            shadow: false,
            control: tandem_core::control::ControlMode::Idle,
            t: 1.0,
        });
        assert_eq!(t, ShadowToggle::default());
    }

    #[test]
    fn in_shadow_the_command_is_what_it_would_command() {
        let r = TickRecord {
            u_h: [10.0, -2.5, 0.25],
            v: [0.125, 0.0, -0.5],
            shadow: true,
            ..TickRecord::default()
        };
        let line = command_line(&r);
        assert!(line.contains("would command v_x +0.125 m/s"), "{line}");
        assert!(
            line.contains("f_x +10.0 N") && line.contains("ω -0.500 rad/s"),
            "{line}"
        );
        let live = command_line(&TickRecord { shadow: false, ..r });
        assert!(
            !live.contains("would") && live.contains("→ command"),
            "{live}"
        );
        // The newest record wins over the state read.
        let server = ServerState::default();
        assert_eq!(in_force(None, &server), None);
        assert_eq!(in_force(Some(&r), &server), Some(true));
    }
}
