//! Who may do what (DESIGN §8): a person at a console (the operator's
//! token: the dashboard, the native console, Foxglove control) or a script
//! (the automation token: REST batches, the Python package, the examples).
//!
//! Both may press the e-stop. An e-stop a person pressed is reset only by
//! the operator, so a careless `if estopped: reset(); start()` loop cannot
//! undo it; one a script pressed may be reset by either. On the real robot
//! a script starts the controller only while the operator has armed
//! automation, and every e-stop disarms it: arming is tied to the e-stop
//! press it was given after ([`AutomationArm`]), so a later press ends it
//! with no further step. Manual drive is a person's deadman: a script never
//! holds it.

use serde::{Deserialize, Serialize};

use super::{EstopPress, EstopSource};

/// The role a request's token gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A person at a console: the operator's token.
    Operator,
    /// A script: the automation token.
    Automation,
}

/// Why a role may not do a thing; [`AuthorityRefusal::rule`] says it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AuthorityRefusal {
    /// The automation token named an e-stop a person pressed.
    PersonsEstop,
    /// The automation token tried to start the robot unarmed.
    NotArmed,
    /// The automation token tried to drive by hand, or to arm itself.
    OperatorOnly,
}

impl AuthorityRefusal {
    /// The rule, for the error body (its field is `token`).
    #[must_use]
    pub fn rule(self) -> &'static str {
        match self {
            Self::PersonsEstop => {
                "an e-stop a person pressed is reset with the operator's token only, \
                 never the automation token"
            }
            Self::NotArmed => {
                "on the robot the automation token starts the controller only while \
                 the operator has armed automation from a console (every e-stop disarms it)"
            }
            Self::OperatorOnly => {
                "manual drive and arming automation take the operator's token: a person's, \
                 not a script's"
            }
        }
    }
}

impl EstopSource {
    /// Whether a person pressed it (anything but a script; a signal or a
    /// panic counts as a person's: the operator looks before it clears).
    #[must_use]
    pub fn pressed_by_a_person(self) -> bool {
        self != Self::Script
    }
}

/// Whether `role` may reset the e-stop `press` (the latest; a reset must
/// name it). Nothing pressed: nothing to guard.
///
/// # Errors
/// [`AuthorityRefusal::PersonsEstop`].
pub fn may_reset(role: Role, press: Option<EstopPress>) -> Result<(), AuthorityRefusal> {
    match (role, press) {
        (Role::Automation, Some(p)) if p.source.pressed_by_a_person() => {
            Err(AuthorityRefusal::PersonsEstop)
        }
        _ => Ok(()),
    }
}

/// Whether `role` may start the controller: always on the simulator; on
/// a robot, a script only while armed.
///
/// # Errors
/// [`AuthorityRefusal::NotArmed`].
pub fn may_start(role: Role, on_robot: bool, armed: bool) -> Result<(), AuthorityRefusal> {
    if role == Role::Automation && on_robot && !armed {
        Err(AuthorityRefusal::NotArmed)
    } else {
        Ok(())
    }
}

/// Whether `role` may do what only a person does (manual drive, arming).
///
/// # Errors
/// [`AuthorityRefusal::OperatorOnly`].
pub fn operator_only(role: Role) -> Result<(), AuthorityRefusal> {
    match role {
        Role::Operator => Ok(()),
        Role::Automation => Err(AuthorityRefusal::OperatorOnly),
    }
}

/// Automation's arming, as the number of the latest e-stop press when the
/// operator armed it (0: none yet). Armed while that is still the latest
/// press: any press after the arming disarms it, by construction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct AutomationArm {
    /// The latest press's number at arming; `None` while disarmed.
    pub armed_at_press: Option<u64>,
}

impl AutomationArm {
    /// Armed now, after the press `latest_seq` (0: no press yet).
    #[must_use]
    pub fn armed_after(latest_seq: u64) -> Self {
        Self {
            armed_at_press: Some(latest_seq),
        }
    }

    /// Whether it is armed, the latest press being `latest_seq`.
    #[must_use]
    pub fn is_armed(self, latest_seq: u64) -> bool {
        self.armed_at_press == Some(latest_seq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(seq: u64, source: EstopSource) -> Option<EstopPress> {
        Some(EstopPress { seq, source })
    }

    #[test]
    fn a_script_resets_only_a_scripts_estop() {
        for source in EstopSource::ALL {
            let p = press(3, source);
            assert!(may_reset(Role::Operator, p).is_ok(), "{source:?}");
            assert_eq!(
                may_reset(Role::Automation, p).is_ok(),
                source == EstopSource::Script,
                "{source:?}"
            );
        }
        assert!(may_reset(Role::Automation, None).is_ok());
    }

    #[test]
    fn a_script_starts_the_robot_only_armed() {
        assert!(
            may_start(Role::Automation, false, false).is_ok(),
            "the simulator"
        );
        assert_eq!(
            may_start(Role::Automation, true, false),
            Err(AuthorityRefusal::NotArmed)
        );
        assert!(may_start(Role::Automation, true, true).is_ok());
        assert!(may_start(Role::Operator, true, false).is_ok());
        assert!(operator_only(Role::Operator).is_ok());
        assert!(operator_only(Role::Automation).is_err());
    }

    #[test]
    fn every_press_after_the_arming_disarms() {
        assert!(!AutomationArm::default().is_armed(0), "never armed");
        let arm = AutomationArm::armed_after(4);
        assert!(arm.is_armed(4));
        assert!(!arm.is_armed(5), "a later press disarms");
        assert!(
            AutomationArm::armed_after(0).is_armed(0),
            "armed before any press"
        );
    }

    #[test]
    fn roles_have_wire_names() {
        assert_eq!(
            serde_json::to_value(Role::Automation).expect("ser"),
            serde_json::json!("automation")
        );
    }
}
