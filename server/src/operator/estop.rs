//! The e-stop: pressed at once, never queued and never refused (a word
//! the loop reads every tick, so a full inbox cannot delay it), then
//! confirmed by a record that shows the loop e-stopped by this press or a
//! later one.

use std::time::Duration;

use tandem_core::control::{ControlMode, EstopPress, EstopSource, Role};
use tandem_core::protocol::control::ControlReply;

use super::{ACK_TIMEOUT, Operator, OperatorError};
use crate::control::estop_signal;

/// Who pressed, as the e-stop records it: a script's token always
/// presses as a script (whatever source it names), so the reset rule
/// follows who pressed; a door may name its own source but never the
/// process's (`signal`) nor a script's.
#[must_use]
pub fn source_of(role: Role, claimed: Option<EstopSource>) -> EstopSource {
    if role == Role::Automation {
        return EstopSource::Script;
    }
    claimed
        .filter(|s| !matches!(s, EstopSource::Signal | EstopSource::Script))
        .unwrap_or_default()
}

impl Operator {
    /// Presses the e-stop for `source` now, without waiting: never
    /// refused, whatever else is pending.
    #[must_use]
    pub fn press_estop(&self, source: EstopSource) -> EstopPress {
        estop_signal::press(&self.parts.estop, source)
    }

    /// Presses the e-stop and waits for the loop to show it applied.
    ///
    /// # Errors
    /// The loop did not confirm in time (the press stays latched).
    pub async fn estop(&self, source: EstopSource) -> Result<ControlReply, OperatorError> {
        let press = self.press_estop(source);
        self.confirm_estop(press).await
    }

    /// Waits for a record that shows the loop e-stopped by `press` (or a
    /// later one).
    ///
    /// # Errors
    /// The loop did not confirm in time (the press stays latched).
    pub async fn confirm_estop(&self, press: EstopPress) -> Result<ControlReply, OperatorError> {
        let board = self.board();
        let wait = async {
            loop {
                if let Some(r) = board.latest().filter(|r| {
                    r.control == ControlMode::Estopped
                        && r.estop.is_some_and(|p| p.seq >= press.seq)
                }) {
                    return Some(r);
                }
                if board.loop_ended() {
                    return None;
                }
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
        };
        let record = tokio::time::timeout(ACK_TIMEOUT, wait)
            .await
            .ok()
            .flatten()
            .ok_or(OperatorError::Unavailable {
                message: "the control loop did not confirm the e-stop in time (it stays pressed)",
            })?;
        Ok(ControlReply {
            control: record.control,
            t: record.t,
            estop: Some(press),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_script_presses_as_a_script_and_nobody_as_the_process() {
        for claimed in [
            None,
            Some(EstopSource::Dashboard),
            Some(EstopSource::Signal),
        ] {
            assert_eq!(source_of(Role::Automation, claimed), EstopSource::Script);
        }
        assert_eq!(
            source_of(Role::Operator, Some(EstopSource::Dashboard)),
            EstopSource::Dashboard
        );
        assert_eq!(
            source_of(Role::Operator, Some(EstopSource::Foxglove)),
            EstopSource::Foxglove
        );
        for forged in [EstopSource::Signal, EstopSource::Script] {
            assert_eq!(source_of(Role::Operator, Some(forged)), EstopSource::Rest);
        }
        assert_eq!(source_of(Role::Operator, None), EstopSource::Rest);
    }
}
