//! MIGHTY suction-cup estimation (paper §III, DESIGN §4): pressures → chamber
//! forces f_i = c (p_i − (a_i p_v + b_i)) with a dead-zone, the sensor wrench
//! F_s, the sensor-to-body map Γ_bs (eq. gamma), the planar selection Λ and
//! the sign s, giving the human wrench u_h = s Λ Γ_bs F_s in {B}.

pub mod calibration;
pub mod plausibility;
pub mod pressure_csv;

use nalgebra::{Matrix3, Matrix3x4, Matrix6, Vector3, Vector4, Vector6};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One raw sample: chamber pressures p_1..p_4 and the vacuum pressure p_v
/// (the sensor's own units).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pressures {
    /// p_1..p_4 in chamber order P1 (+,+), P2 (+,−), P3 (−,−), P4 (−,+).
    pub chambers: [f64; 4],
    /// p_v, the central cavity (p5 on the wire).
    pub vacuum: f64,
}

/// Calibration of the pressure-to-force map (DESIGN §4), as stored in the
/// calibration JSON file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Calibration {
    /// Scale c (N per pressure unit).
    pub c: f64,
    /// Bias slopes a_i on p_v.
    pub a: [f64; 4],
    /// Bias offsets b_i.
    pub b: [f64; 4],
    /// Dead-zone half-width (pressure units) applied before scaling.
    pub dead_zone: f64,
    /// p_v at or above this means the vacuum is lost: the object is off.
    pub vacuum_lost_threshold: f64,
}

impl Default for Calibration {
    /// The authors' constants (DESIGN §4).
    fn default() -> Self {
        Self {
            c: 0.4172,
            a: [-0.1413, -0.1516, -0.1508, -0.1581],
            b: [1154.1961, 1160.9208, 1161.5481, 1167.7184],
            dead_zone: 5.0,
            vacuum_lost_threshold: 500.0,
        }
    }
}

impl Calibration {
    /// Bias-free chamber readings r_i = p_i − (a_i p_v + b_i), before the
    /// dead-zone and the scale.
    #[must_use]
    pub fn residuals(&self, p: &Pressures) -> [f64; 4] {
        std::array::from_fn(|i| p.chambers[i] - (self.a[i] * p.vacuum + self.b[i]))
    }

    /// Chamber forces f_i (N, compression positive). A reading within
    /// ±dead_zone of the bias is zero; outside it passes unchanged (the
    /// authors' dead-zone: it hides sensor noise at rest, no offset).
    #[must_use]
    pub fn chamber_forces(&self, p: &Pressures) -> [f64; 4] {
        self.residuals(p).map(|r| {
            if r.abs() <= self.dead_zone {
                0.0
            } else {
                self.c * r
            }
        })
    }

    /// True when p_v says the object is no longer held.
    #[must_use]
    pub fn vacuum_lost(&self, p: &Pressures) -> bool {
        p.vacuum >= self.vacuum_lost_threshold
    }
}

/// Cup and mounting geometry (DESIGN §4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CupGeometry {
    /// Chamber spacing a (m) along x of {S}.
    pub a_m: f64,
    /// Chamber spacing b (m) along y of {S}.
    pub b_m: f64,
    /// Chamber height h (m) along z of {S}.
    pub h_m: f64,
    /// Sensor origin in {B}, p_bs (m).
    pub body_from_sensor_m: Vector3<f64>,
    /// Sensor orientation in {B}, R_bs.
    pub body_from_sensor_rot: Matrix3<f64>,
}

impl Default for CupGeometry {
    fn default() -> Self {
        Self {
            a_m: 0.025,
            b_m: 0.028,
            h_m: -0.015,
            body_from_sensor_m: Vector3::new(0.33, 0.0, 0.11),
            body_from_sensor_rot: Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0),
        }
    }
}

/// s = −1: chamber forces are compression-positive, so the person's pull is
/// the negative of the measured wrench (DESIGN §3).
pub const HUMAN_WRENCH_SIGN: f64 = -1.0;

/// The skew-symmetric matrix S(p) with S(p) x = p × x.
#[must_use]
pub fn skew(p: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -p.z, p.y, p.z, 0.0, -p.x, -p.y, p.x, 0.0)
}

impl CupGeometry {
    /// Chamber positions p_i in {S}: P1 (+,+), P2 (+,−), P3 (−,−), P4 (−,+).
    #[must_use]
    pub fn chamber_positions(&self) -> [Vector3<f64>; 4] {
        let (x, y) = (self.a_m / 2.0, self.b_m / 2.0);
        [(x, y), (x, -y), (-x, -y), (-x, y)].map(|(px, py)| Vector3::new(px, py, self.h_m))
    }

    /// F_s = Σ [I₃; S(p_i)] [0, 0, f_i] (paper §III).
    #[must_use]
    pub fn sensor_wrench(&self, f: &[f64; 4]) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for (pi, fi) in self.chamber_positions().iter().zip(f) {
            let force = Vector3::new(0.0, 0.0, *fi);
            let torque = skew(pi) * force;
            let mut top = w.fixed_rows_mut::<3>(0);
            top += force;
            let mut bottom = w.fixed_rows_mut::<3>(3);
            bottom += torque;
        }
        w
    }

    /// Γ_bs = [[R, 0], [S(p_bs) R, R]] (eq. gamma).
    #[must_use]
    pub fn body_from_sensor_wrench(&self) -> Matrix6<f64> {
        let r = self.body_from_sensor_rot;
        let mut g = Matrix6::zeros();
        g.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        g.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(skew(&self.body_from_sensor_m) * r));
        g.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
        g
    }

    /// u_h = s Λ Γ_bs F_s for chamber forces `f`, the long way round.
    #[must_use]
    pub fn human_wrench(&self, f: &[f64; 4]) -> [f64; 3] {
        let fb = self.body_from_sensor_wrench() * self.sensor_wrench(f);
        // Λ selects f_x, f_y and τ_z of the body wrench.
        [fb[0], fb[1], fb[5]].map(|x| HUMAN_WRENCH_SIGN * x)
    }
}

/// The linear map f → u_h = K f (3×4), precomputed once so the hot path is
/// a 3×4 product.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchMap {
    k: Matrix3x4<f64>,
}

impl WrenchMap {
    /// Columns are u_h of a unit force in each chamber.
    #[must_use]
    pub fn new(geometry: &CupGeometry) -> Self {
        let mut k = Matrix3x4::zeros();
        for i in 0..4 {
            let mut unit = [0.0; 4];
            unit[i] = 1.0;
            k.set_column(i, &Vector3::from(geometry.human_wrench(&unit)));
        }
        Self { k }
    }

    /// Row `axis` of K (0: f_x, 1: f_y, 2: τ_z): how much a unit force in
    /// each chamber adds to that axis of u_h. The sign check reads which
    /// chambers a push or a twist should load, and whether the cup can see
    /// an axis at all (the MIGHTY's f_y row is zero: its chambers feel only
    /// normal forces).
    #[must_use]
    pub fn row(&self, axis: usize) -> [f64; 4] {
        std::array::from_fn(|i| self.k[(axis, i)])
    }

    /// u_h for chamber forces `f`.
    #[must_use]
    pub fn apply(&self, f: &[f64; 4]) -> [f64; 3] {
        (self.k * Vector4::from(*f)).into()
    }
}

impl Default for WrenchMap {
    fn default() -> Self {
        Self::new(&CupGeometry::default())
    }
}

/// Why a serial line was dropped.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum LineError {
    /// Not exactly five comma-separated fields.
    #[error("expected 5 comma-separated fields `p3,p4,p5,p1,p2`, got {got}")]
    FieldCount {
        /// Fields found.
        got: usize,
    },
    /// A field that is not a finite number.
    #[error("field {index} (`{name}`) is not a finite number")]
    NotANumber {
        /// Zero-based field index.
        index: usize,
        /// The field's wire name.
        name: &'static str,
    },
}

const WIRE_NAMES: [&str; 5] = ["p3", "p4", "p5", "p1", "p2"];

/// Parses one Teensy line `p3,p4,p5,p1,p2` (DESIGN §4; note the order),
/// with or without its CR/LF. A line is used whole or not at all.
///
/// # Errors
/// [`LineError`] naming the count or the field.
pub fn parse_line(line: &str) -> Result<Pressures, LineError> {
    let line = line.trim_end_matches(['\r', '\n']);
    let mut v = [0.0; 5];
    let mut n = 0;
    for (i, field) in line.split(',').enumerate() {
        if i >= 5 {
            return Err(LineError::FieldCount {
                got: line.split(',').count(),
            });
        }
        let x: f64 = field.trim().parse().map_err(|_| LineError::NotANumber {
            index: i,
            name: WIRE_NAMES[i],
        })?;
        if !x.is_finite() {
            return Err(LineError::NotANumber {
                index: i,
                name: WIRE_NAMES[i],
            });
        }
        v[i] = x;
        n = i + 1;
    }
    if n != 5 {
        return Err(LineError::FieldCount { got: n });
    }
    Ok(Pressures {
        chambers: [v[3], v[4], v[0], v[1]],
        vacuum: v[2],
    })
}

/// Formats a sample as a wire line (the inverse of [`parse_line`]), for the
/// simulated cup and tests.
#[must_use]
pub fn format_line(p: &Pressures) -> String {
    let [p1, p2, p3, p4] = p.chambers;
    format!("{p3:.2},{p4:.2},{:.2},{p1:.2},{p2:.2}\r\n", p.vacuum)
}

#[cfg(test)]
mod tests;
