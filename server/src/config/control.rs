//! `[control]`: the control thread's period, spin, real-time set-up, dt
//! cap, the stop ramp and the start guard (DESIGN §5, §8), validated into
//! [`ControlConfig`], which the control thread takes whole.

use serde::Deserialize;
use tandem_core::control::{StartGuard, StopRamp, SupervisorConfig};

use super::{ConfigError, invalid};

/// `[control]` as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlSection {
    /// Control period (µs).
    pub period_us: u64,
    /// Spin before each deadline (µs).
    pub spin_us: u64,
    /// SCHED_FIFO priority 1–99; 0 disables.
    pub realtime_priority: u8,
    /// Lock the process's memory.
    pub lock_memory: bool,
    /// Cap on a late tick's dt (ms).
    pub max_dt_ms: f64,
    /// Stop ramp deceleration on x, y (m/s²).
    pub stop_decel_xy_m_per_s2: f64,
    /// Stop ramp deceleration in yaw (rad/s²).
    pub stop_decel_yaw_rad_per_s2: f64,
    /// A start is refused while |(f_x, f_y)| of the measured wrench
    /// exceeds this (N).
    pub start_max_force_n: f64,
    /// ... or |τ_z| exceeds this (N·m).
    pub start_max_torque_nm: f64,
}

impl Default for ControlSection {
    fn default() -> Self {
        let ramp = StopRamp::default();
        let guard = StartGuard::default();
        Self {
            period_us: 2000,
            spin_us: 200,
            realtime_priority: 80,
            lock_memory: true,
            max_dt_ms: 50.0,
            stop_decel_xy_m_per_s2: ramp.decel_xy_m_per_s2,
            stop_decel_yaw_rad_per_s2: ramp.decel_yaw_rad_per_s2,
            start_max_force_n: guard.max_force_n,
            start_max_torque_nm: guard.max_torque_nm,
        }
    }
}

/// Validated settings of the control loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlConfig {
    /// Period (ns).
    pub period_ns: u64,
    /// Spin (ns).
    pub spin_ns: u64,
    /// dt cap (ns).
    pub max_dt_ns: u64,
    /// SCHED_FIFO priority (0: off).
    pub realtime_priority: u8,
    /// mlockall.
    pub lock_memory: bool,
    /// Supervisor settings.
    pub supervisor: SupervisorConfig,
}

impl ControlSection {
    /// Checks every rule of `[control]`.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the `control.` key.
    pub fn validate(&self) -> Result<ControlConfig, ConfigError> {
        if !(500..=100_000).contains(&self.period_us) {
            return Err(invalid("control.period_us", "must be within 500..=100000"));
        }
        if self.spin_us >= self.period_us {
            return Err(invalid("control.spin_us", "must be < control.period_us"));
        }
        if self.realtime_priority > 99 {
            return Err(invalid(
                "control.realtime_priority",
                "must be within 0..=99",
            ));
        }
        let period_ms = self.period_us as f64 / 1000.0;
        if !(self.max_dt_ms.is_finite() && self.max_dt_ms >= period_ms && self.max_dt_ms <= 1000.0)
        {
            return Err(invalid(
                "control.max_dt_ms",
                "must be finite, ≥ the period and ≤ 1000",
            ));
        }
        for (field, v) in [
            (
                "control.stop_decel_xy_m_per_s2",
                self.stop_decel_xy_m_per_s2,
            ),
            (
                "control.stop_decel_yaw_rad_per_s2",
                self.stop_decel_yaw_rad_per_s2,
            ),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(field, "must be finite and > 0"));
            }
        }
        let start_guard = StartGuard {
            max_force_n: self.start_max_force_n,
            max_torque_nm: self.start_max_torque_nm,
        };
        start_guard
            .validate()
            .map_err(|e| invalid(e.field, e.rule))?;
        Ok(ControlConfig {
            period_ns: self.period_us * 1000,
            spin_ns: self.spin_us * 1000,
            max_dt_ns: (self.max_dt_ms * 1e6) as u64,
            realtime_priority: self.realtime_priority,
            lock_memory: self.lock_memory,
            supervisor: SupervisorConfig {
                stop_ramp: StopRamp {
                    decel_xy_m_per_s2: self.stop_decel_xy_m_per_s2,
                    decel_yaw_rad_per_s2: self.stop_decel_yaw_rad_per_s2,
                },
                // `[drive]`, laid over by `ConfigFile::validate`.
                drive: tandem_core::control::DriveLimits::default(),
                start_guard: Some(start_guard),
            },
        })
    }
}
