//! Manual drive: one holder at a time (a second console is refused; the
//! first keeps control), each target checked against `[drive]`'s limits
//! and a `seq` that must increase before it renews the deadman lease, and
//! the lease given back when the holder lets go, falls silent or goes
//! away (the loop then ramps to idle).

use std::sync::Arc;
use std::sync::atomic::Ordering;

use tandem_core::control::DriveLimits;
use tandem_core::protocol::drive::{DriveReport, DriveTarget};

use super::{Operator, OperatorError};
use crate::control::drive::{DriveHandle, DriveLease};

/// A drive message refused: what was wrong, and the field where one was.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriveRefusal {
    /// What was wrong, in words.
    pub error: String,
    /// The field, where one was wrong.
    pub field: Option<&'static str>,
}

/// Checks `t` against `limits` and the holder's last `seq`: the velocity
/// to pass on, or why not.
///
/// # Errors
/// A component that is not finite or beyond its limit, or a `seq` that
/// does not increase.
pub fn check_target(
    t: &DriveTarget,
    limits: &DriveLimits,
    last_seq: Option<u64>,
) -> Result<[f64; 3], DriveRefusal> {
    let caps = [
        ("vx", t.vx, limits.v_max_xy, "m/s", "v_max_xy"),
        ("vy", t.vy, limits.v_max_xy, "m/s", "v_max_xy"),
        ("wz", t.wz, limits.omega_max, "rad/s", "omega_max"),
    ];
    for (field, x, cap, unit, key) in caps {
        if !(x.is_finite() && x.abs() <= cap) {
            return Err(DriveRefusal {
                error: format!(
                    "{field} must be a finite number within ±{cap} {unit} (drive.{key})"
                ),
                field: Some(field),
            });
        }
    }
    if last_seq.is_some_and(|last| t.seq <= last) {
        return Err(DriveRefusal {
            error: "seq must increase with every message".to_owned(),
            field: Some("seq"),
        });
    }
    Ok([t.vx, t.vy, t.wz])
}

/// The drive, held by one console until dropped (which releases it).
#[derive(Debug)]
pub struct DriveHolder {
    lease: DriveLease,
    handle: Arc<DriveHandle>,
    limits: DriveLimits,
    last_seq: Option<u64>,
}

impl DriveHolder {
    /// The limits every target is checked against.
    #[must_use]
    pub fn limits(&self) -> DriveLimits {
        self.limits
    }

    /// Passes on a valid target, renewing the lease.
    ///
    /// # Errors
    /// The target breaks a limit or its `seq` does not increase: dropped,
    /// counted, the lease not renewed.
    pub fn target(&mut self, t: &DriveTarget) -> Result<(), DriveRefusal> {
        let v = check_target(t, &self.limits, self.last_seq).map_err(|e| self.refuse(e))?;
        self.last_seq = Some(t.seq);
        self.lease.send(v);
        Ok(())
    }

    /// The console released the deadman: the loop ramps to idle.
    pub fn release(&self) {
        self.lease.release();
    }

    /// Counts a message the door could not read as a drive message.
    #[must_use]
    pub fn refuse(&self, why: DriveRefusal) -> DriveRefusal {
        self.handle.refused.fetch_add(1, Ordering::Relaxed);
        why
    }

    /// The holder sent nothing valid for `drive.slot_idle_ms`: the lease
    /// stopped the robot long before; this frees the drive for another
    /// console.
    pub fn idle_out(self) {
        self.handle.slot_timeouts.fetch_add(1, Ordering::Relaxed);
    }
}

impl Operator {
    /// Takes the drive for one console.
    ///
    /// # Errors
    /// Another console holds it (and keeps control).
    pub fn take_drive(&self) -> Result<DriveHolder, OperatorError> {
        let handle = &self.parts.drive;
        let Some(lease) = handle.take() else {
            handle.refused_connections.fetch_add(1, Ordering::Relaxed);
            return Err(OperatorError::conflict(
                "another console holds the drive; it keeps control",
                "one console drives at a time",
            ));
        };
        Ok(DriveHolder {
            lease,
            handle: handle.clone(),
            limits: self.parts.drive_limits,
            last_seq: None,
        })
    }

    /// The drive's books (`GET /api/state`'s `drive`).
    #[must_use]
    pub fn drive_report(&self) -> DriveReport {
        let (d, limits) = (&self.parts.drive, self.parts.drive_limits);
        DriveReport {
            held: d.is_held(),
            accepted: d.accepted.load(Ordering::Relaxed),
            refused: d.refused.load(Ordering::Relaxed),
            refused_connections: d.refused_connections.load(Ordering::Relaxed),
            slot_timeouts: d.slot_timeouts.load(Ordering::Relaxed),
            v_max_xy: limits.v_max_xy,
            omega_max: limits.omega_max,
            lease_ms: limits.lease_ms,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target(vx: f64, vy: f64, wz: f64, seq: u64) -> DriveTarget {
        DriveTarget { vx, vy, wz, seq }
    }

    #[test]
    fn targets_within_the_limits_pass_and_everything_else_is_named() {
        let d = DriveLimits::default();
        assert_eq!(
            check_target(&target(0.2, 0.0, -0.5, 1), &d, None),
            Ok([0.2, 0.0, -0.5])
        );
        let field_of =
            |t: DriveTarget, last| check_target(&t, &d, last).err().and_then(|e| e.field);
        assert_eq!(field_of(target(1e9, 0.0, 0.0, 1), None), Some("vx"));
        assert_eq!(field_of(target(0.0, 0.31, 0.0, 1), None), Some("vy"));
        assert_eq!(field_of(target(0.0, 0.0, 0.7, 1), None), Some("wz"));
        assert_eq!(field_of(target(f64::NAN, 0.0, 0.0, 1), None), Some("vx"));
        assert_eq!(
            field_of(target(0.0, 0.0, f64::INFINITY, 1), None),
            Some("wz")
        );
        assert_eq!(field_of(target(0.0, 0.0, 0.0, 5), Some(5)), Some("seq"));
        assert_eq!(field_of(target(0.0, 0.0, 0.0, 4), Some(5)), Some("seq"));
        assert_eq!(field_of(target(0.0, 0.0, 0.0, 6), Some(5)), None);
    }
}
