//! The bar that is always on screen: E-STOP first (also the Space key),
//! start / stop / reset, the BAP toggle, the damping mode, and the plot
//! window (live or paused).

use egui::{Color32, RichText, Ui};
use tandem_core::params::{BapMode, DampingMode, ParamsPatch};

use crate::api::{ControlAction, Request};
use crate::model::telemetry::DEFAULT_DT_S;
use crate::state::Dashboard;

/// Draws the top bar. Start, Stop and Reset are off (with the reason as
/// tooltip) where the transition table refuses them or the state is not
/// fresh; E-STOP is never off.
pub fn top_bar_ui(ui: &mut Ui, s: &mut Dashboard) {
    let live = s.is_live();
    ui.horizontal(|ui| {
        estop_ui(ui, s);
        ui.separator();
        for (label, action) in [
            ("Start", ControlAction::Start),
            ("Stop", ControlAction::Stop),
            ("Reset", ControlAction::Reset { estop: None }),
        ] {
            let allowed = s.availability(action);
            let hover = match (&allowed, action) {
                (Err(why), _) => format!("{label} is off: {why}"),
                (Ok(()), ControlAction::Reset { .. }) => {
                    "Clear a stop, a detachment or an e-stop (asks first); never restarts".into()
                }
                (Ok(()), ControlAction::Start) => "Follow the person (admittance law)".into(),
                (Ok(()), _) => "Ramp the command to zero, then idle".into(),
            };
            let r = ui
                .add_enabled(allowed.is_ok(), egui::Button::new(label))
                .on_hover_text(&hover)
                .on_disabled_hover_text(&hover);
            s.probe.rect(action.as_str(), r.rect);
            s.probe.value(
                match action {
                    ControlAction::Start => "start_enabled",
                    ControlAction::Stop => "stop_enabled",
                    _ => "reset_enabled",
                },
                allowed.is_ok().to_string(),
            );
            if r.clicked() {
                match action {
                    ControlAction::Reset { .. } => s.reset_pressed(),
                    _ => s.control(action),
                }
            }
        }
        ui.separator();
        ui.add_enabled_ui(live, |ui| {
            bap_ui(ui, s);
            bap_mode_ui(ui, s);
            ui.separator();
            damping_ui(ui, s);
        });
        ui.separator();
        window_ui(ui, s);
    });
    confirm_reset_ui(ui.ctx(), s);
    s.probe
        .value("error", s.last_error.text.clone().unwrap_or_default());
}

/// The question before an e-stop is cleared: its number and source, and
/// that the robot stays idle until Start (ISO 13850: a reset does not
/// restart).
fn confirm_reset_ui(ctx: &egui::Context, s: &mut Dashboard) {
    let Some(press) = s.confirm_reset else {
        return;
    };
    let mut answer = None;
    egui::Window::new("Clear the e-stop?")
        .collapsible(false)
        .resizable(false)
        .anchor(egui::Align2::CENTER_CENTER, egui::vec2(0.0, 0.0))
        .show(ctx, |ui| {
            ui.label(format!(
                "E-stop #{} (pressed by {}) is latched. Clearing it leaves the robot idle; \
                 press Start to run again.",
                press.seq,
                press.source.as_str()
            ));
            ui.horizontal(|ui| {
                if ui.button(format!("Clear e-stop #{}", press.seq)).clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
    match answer {
        Some(true) => s.reset_confirmed(press),
        Some(false) => s.confirm_reset = None,
        None => {}
    }
}

/// The E-STOP button: large, red, first in the bar, always on. Latched,
/// it says so and looks pressed (dark, with a yellow ring), so a glance
/// tells a latched stop from a ready button.
pub fn estop_ui(ui: &mut Ui, s: &mut Dashboard) {
    let latched = s
        .live
        .latest
        .as_ref()
        .is_some_and(|r| r.control == tandem_core::control::ControlMode::Estopped);
    let (label, fill, ring) = if latched {
        (
            "E-STOPPED",
            Color32::from_rgb(110, 0, 0),
            egui::Stroke::new(3.0, Color32::from_rgb(255, 210, 0)),
        )
    } else {
        ("E-STOP", Color32::from_rgb(200, 30, 30), egui::Stroke::NONE)
    };
    let text = RichText::new(label)
        .strong()
        .size(18.0)
        .color(Color32::WHITE);
    let button = egui::Button::new(text)
        .fill(fill)
        .stroke(ring)
        .min_size(egui::vec2(130.0, 34.0));
    let hover = if latched {
        "Latched: zero velocity until a confirmed Reset. Press again (Space) for a new e-stop"
    } else {
        "Emergency stop (Space): zero velocity, latched until a confirmed Reset"
    };
    let r = ui.add(button).on_hover_text(hover);
    s.probe.rect("estop", r.rect);
    s.probe.value("estop_latched", latched.to_string());
    if r.clicked() {
        s.control(ControlAction::Estop);
    }
}

fn bap_ui(ui: &mut Ui, s: &mut Dashboard) {
    let mut on = s.pending.bap.unwrap_or(s.params.bap);
    let r = ui
        .checkbox(&mut on, "BAP")
        .on_hover_text("Barrier artificial potential: turn the robot before the object tears off");
    s.probe.rect("bap", r.rect);
    s.probe.value("bap", s.params.bap.to_string());
    // Sent and not yet answered: a test must not click again while it is.
    s.probe.value(
        "bap_pending",
        s.pending.bap.map(|b| b.to_string()).unwrap_or_default(),
    );
    if r.changed() {
        s.pending.bap = Some(on);
        s.outbox.push(Request::PatchParams(ParamsPatch {
            bap: Some(on),
            ..ParamsPatch::default()
        }));
    }
    // The spinner's room is kept whether or not it spins, so the
    // damping buttons never move under the pointer.
    let (rect, _) = ui.allocate_exact_size(egui::vec2(16.0, 16.0), egui::Sense::hover());
    if s.pending.bap.is_some() {
        egui::Spinner::new().size(14.0).paint_at(ui, rect);
    }
}

/// Which forces the barrier reads: the held sample (the
/// paper's law) or the predicted ones, with ŝ, b̂ set or learnt online.
/// Shown dimmed while BAP is off, when neither acts; it can still be
/// chosen for the next BAP on.
fn bap_mode_ui(ui: &mut Ui, s: &mut Dashboard) {
    let current = s.pending.bap_mode.unwrap_or(s.params.bap_mode);
    let on = s.pending.bap.unwrap_or(s.params.bap);
    let options = bap_mode_options();
    if let Some(mode) = choose(ui, s, current, &options, BapMode::as_str, !on) {
        s.pending.bap_mode = Some(mode);
        s.outbox.push(Request::PatchParams(ParamsPatch {
            bap_mode: Some(mode),
            ..ParamsPatch::default()
        }));
    }
    s.probe
        .value("bap_mode", s.params.bap_mode.as_str().to_owned());
}

/// The barrier's modes as the bar offers them, in tandem-core's order
/// (`BapMode::ALL`), each with its probe name and hover.
fn bap_mode_options() -> [Choice<BapMode>; 3] {
    [
        Choice {
            value: BapMode::Paper,
            probe: "bap_mode_paper",
            hover: Some("The paper's barrier, on the held sensor sample"),
        },
        Choice {
            value: BapMode::Predictive,
            probe: "bap_mode_predictive",
            hover: Some(
                "The predictive barrier: on chamber forces predicted \
                 through the robot's lag, for slow sensing and a lagging robot",
            ),
        },
        Choice {
            value: BapMode::Adaptive,
            probe: "bap_mode_adaptive",
            hover: Some(
                "The predictive barrier with ŝ, b̂ learnt online (safe side); \
                 the paper's law until the estimate has converged",
            ),
        },
    ]
}

fn damping_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.label("Damping:");
    let current = s.pending.damping.unwrap_or(s.params.damping_mode);
    let options = damping_options();
    if let Some(mode) = choose(ui, s, current, &options, DampingMode::as_str, false) {
        s.pending.damping = Some(mode);
        s.outbox.push(Request::PatchParams(ParamsPatch {
            damping_mode: Some(mode),
            ..ParamsPatch::default()
        }));
    }
}

/// The damping modes as the bar offers them, in tandem-core's order
/// (`DampingMode::ALL`), each with its probe name.
fn damping_options() -> [Choice<DampingMode>; 3] {
    let choice = |value, probe| Choice {
        value,
        probe,
        hover: None,
    };
    [
        choice(DampingMode::Variable, "damping_variable"),
        choice(DampingMode::Low, "damping_low"),
        choice(DampingMode::High, "damping_high"),
    ]
}

/// One option of a mode selector: its value, its probe name, its hover.
struct Choice<T> {
    value: T,
    probe: &'static str,
    hover: Option<&'static str>,
}

/// A row of selectable labels, `current` selected, each named by `name`
/// (dimmed if `dim`); returns the option clicked when it is not the mode
/// already in force (clicking that one sends nothing).
fn choose<T: Copy + PartialEq>(
    ui: &mut Ui,
    s: &mut Dashboard,
    current: T,
    options: &[Choice<T>],
    name: fn(T) -> &'static str,
    dim: bool,
) -> Option<T> {
    let mut chosen = None;
    for o in options {
        let text = RichText::new(name(o.value));
        let text = if dim { text.weak() } else { text };
        let mut r = ui.selectable_label(current == o.value, text);
        if let Some(hover) = o.hover {
            r = r.on_hover_text(hover);
        }
        s.probe.rect(o.probe, r.rect);
        if r.clicked() && current != o.value {
            chosen = Some(o.value);
        }
    }
    chosen
}

fn window_ui(ui: &mut Ui, s: &mut Dashboard) {
    let live = s.window.live;
    let label = if live { "Pause" } else { "Live" };
    let r = ui.button(label).on_hover_text(
        "Pause freezes the plots for pan and zoom (drag, scroll); recording goes on",
    );
    s.probe.rect("pause", r.rect);
    if r.clicked() {
        if live {
            s.window.frozen = s.plot_range();
        }
        s.window.live = !live;
    }
    let max_s = s.live.history.capacity_secs(DEFAULT_DT_S);
    ui.add(
        egui::DragValue::new(&mut s.window.live_span_s)
            .range(0.5..=max_s)
            .speed(0.2)
            .suffix(" s"),
    )
    .on_hover_text("Width of the live window");
}

#[cfg(test)]
mod tests {
    use super::{bap_mode_options, damping_options};
    use tandem_core::params::{BapMode, ChoiceValue, DampingMode};

    /// The selectors offer every value tandem-core's table knows, in its
    /// order: a new mode fails here until the bar shows it.
    #[test]
    fn the_selectors_offer_every_mode_in_cores_order() {
        let bap: Vec<BapMode> = bap_mode_options().iter().map(|o| o.value).collect();
        assert_eq!(bap, BapMode::ALL);
        let damping: Vec<DampingMode> = damping_options().iter().map(|o| o.value).collect();
        assert_eq!(damping, DampingMode::ALL);
    }
}
