//! Calibration fits of the MIGHTY map (paper Remark 2, DESIGN §4): the bias
//! lines h_i(p_v) = a_i p_v + b_i by least squares on unloaded samples, then
//! the scale c from a known weight shared equally by the four chambers.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::mighty::{Calibration, Pressures};

/// Standard gravity (m/s²) for turning a mass into a weight.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// Why a fit could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CalibrationError {
    /// Fewer samples than the fit needs.
    #[error("need at least {need} samples, got {got}")]
    TooFewSamples {
        /// Minimum sample count.
        need: usize,
        /// Samples given.
        got: usize,
    },
    /// A sample held a non-finite pressure.
    #[error("sample {index} holds a non-finite pressure")]
    NonFinite {
        /// Zero-based sample index.
        index: usize,
    },
    /// p_v did not vary, so the slope a_i is undetermined.
    #[error("the vacuum pressure p_v does not vary across the samples: a_i cannot be fitted")]
    ConstantVacuum,
    /// The loaded readings equal the bias: the weight is not seen.
    #[error("the loaded readings do not differ from the bias: c cannot be fitted")]
    NoLoadSeen,
    /// The mass was not finite and > 0.
    #[error("mass must be finite and > 0 kg")]
    BadMass,
}

/// Result of the bias fit, one line per chamber.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BiasFit {
    /// Slopes a_i.
    pub a: [f64; 4],
    /// Offsets b_i.
    pub b: [f64; 4],
    /// Coefficient of determination R² per chamber (1 for a perfect line;
    /// 0 where the chamber did not vary at all).
    pub r_squared: [f64; 4],
    /// RMS residual per chamber (pressure units).
    pub rms_residual: [f64; 4],
    /// Samples used.
    pub samples: usize,
}

fn check(samples: &[Pressures], need: usize) -> Result<(), CalibrationError> {
    if samples.len() < need {
        return Err(CalibrationError::TooFewSamples {
            need,
            got: samples.len(),
        });
    }
    for (index, s) in samples.iter().enumerate() {
        if !(s.vacuum.is_finite() && s.chambers.iter().all(|p| p.is_finite())) {
            return Err(CalibrationError::NonFinite { index });
        }
    }
    Ok(())
}

/// Least-squares lines p_i ≈ a_i p_v + b_i over unloaded samples.
///
/// # Errors
/// Fewer than 3 samples, a non-finite value, or a constant p_v.
pub fn fit_bias(samples: &[Pressures]) -> Result<BiasFit, CalibrationError> {
    check(samples, 3)?;
    let n = samples.len() as f64;
    let mean_v = samples.iter().map(|s| s.vacuum).sum::<f64>() / n;
    let sxx: f64 = samples.iter().map(|s| (s.vacuum - mean_v).powi(2)).sum();
    if sxx <= f64::EPSILON * mean_v.abs().max(1.0) * n {
        return Err(CalibrationError::ConstantVacuum);
    }
    let mut fit = BiasFit {
        a: [0.0; 4],
        b: [0.0; 4],
        r_squared: [0.0; 4],
        rms_residual: [0.0; 4],
        samples: samples.len(),
    };
    for i in 0..4 {
        let mean_p = samples.iter().map(|s| s.chambers[i]).sum::<f64>() / n;
        let sxy: f64 = samples
            .iter()
            .map(|s| (s.vacuum - mean_v) * (s.chambers[i] - mean_p))
            .sum();
        let a = sxy / sxx;
        let b = mean_p - a * mean_v;
        let ss_res: f64 = samples
            .iter()
            .map(|s| (s.chambers[i] - (a * s.vacuum + b)).powi(2))
            .sum();
        let ss_tot: f64 = samples
            .iter()
            .map(|s| (s.chambers[i] - mean_p).powi(2))
            .sum();
        fit.a[i] = a;
        fit.b[i] = b;
        fit.r_squared[i] = if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            0.0
        };
        fit.rms_residual[i] = (ss_res / n).sqrt();
    }
    Ok(fit)
}

/// The scale c from samples taken with a known mass on the cup, shared
/// equally by the four chambers (paper Remark 2): each chamber carries
/// m g / 4, so c is the least-squares ratio of that force to the bias-free
/// readings r, c = (m g / 4) |Σ r| / Σ r². Only the weight's magnitude is
/// known, so c comes out positive whichever way the rig loads the cup.
///
/// # Errors
/// Too few samples, a non-finite value, a bad mass, or no load seen.
pub fn fit_scale(
    samples: &[Pressures],
    bias: &Calibration,
    mass_kg: f64,
) -> Result<f64, CalibrationError> {
    check(samples, 1)?;
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(CalibrationError::BadMass);
    }
    let per_chamber_n = mass_kg * STANDARD_GRAVITY / 4.0;
    let (mut sum, mut sum_sq) = (0.0, 0.0);
    for s in samples {
        for r in bias.residuals(s) {
            sum += r;
            sum_sq += r * r;
        }
    }
    if sum.abs() <= 1e-9 * sum_sq.sqrt().max(1.0) || sum_sq == 0.0 {
        return Err(CalibrationError::NoLoadSeen);
    }
    Ok(per_chamber_n * sum.abs() / sum_sq)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic noise source (xorshift) so the tests need no RNG crate.
    struct Noise(u64);
    impl Noise {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            let u = (self.0 >> 11) as f64 / (1u64 << 53) as f64;
            u - 0.5
        }
    }

    fn synthetic(cal: &Calibration, load_residual: f64, noise: f64, n: usize) -> Vec<Pressures> {
        let mut rng = Noise(0x9E37_79B9_7F4A_7C15);
        (0..n)
            .map(|k| {
                let pv = 300.0 + 200.0 * (k as f64 / n as f64);
                let chambers = std::array::from_fn(|i| {
                    cal.a[i] * pv + cal.b[i] + load_residual + noise * rng.next()
                });
                Pressures {
                    chambers,
                    vacuum: pv,
                }
            })
            .collect()
    }

    #[test]
    fn bias_fit_recovers_known_lines_within_one_percent() {
        let truth = Calibration::default();
        let samples = synthetic(&truth, 0.0, 2.0, 2000);
        let fit = fit_bias(&samples).expect("fit");
        for i in 0..4 {
            assert!(
                (fit.a[i] - truth.a[i]).abs() <= 0.01 * truth.a[i].abs(),
                "a{i} {}",
                fit.a[i]
            );
            assert!(
                (fit.b[i] - truth.b[i]).abs() <= 0.01 * truth.b[i].abs(),
                "b{i}"
            );
            assert!(fit.r_squared[i] > 0.9 && fit.r_squared[i] <= 1.0);
            assert!(fit.rms_residual[i] < 1.0);
        }
    }

    #[test]
    fn scale_fit_recovers_c_within_one_percent() {
        let truth = Calibration::default();
        let mass_kg = 2.0;
        // Each chamber carries m g / 4 = c r  ⇒  r = m g / (4 c), here in tension.
        let r = -(mass_kg * STANDARD_GRAVITY / 4.0) / truth.c;
        let samples = synthetic(&truth, r, 2.0, 200);
        let c = fit_scale(&samples, &truth, mass_kg).expect("fit");
        assert!((c - truth.c).abs() <= 0.01 * truth.c, "c = {c}");
    }

    #[test]
    fn errors_name_the_problem() {
        let cal = Calibration::default();
        assert_eq!(
            fit_bias(&[Pressures::default(); 2]),
            Err(CalibrationError::TooFewSamples { need: 3, got: 2 })
        );
        let flat = vec![
            Pressures {
                chambers: [1.0; 4],
                vacuum: 400.0
            };
            10
        ];
        assert_eq!(fit_bias(&flat), Err(CalibrationError::ConstantVacuum));
        let mut bad = synthetic(&cal, 0.0, 0.0, 10);
        bad[4].chambers[2] = f64::NAN;
        assert_eq!(
            fit_bias(&bad),
            Err(CalibrationError::NonFinite { index: 4 })
        );
        let unloaded = synthetic(&cal, 0.0, 0.0, 10);
        assert_eq!(
            fit_scale(&unloaded, &cal, 1.0),
            Err(CalibrationError::NoLoadSeen)
        );
        assert_eq!(
            fit_scale(&unloaded, &cal, 0.0),
            Err(CalibrationError::BadMass)
        );
        assert_eq!(
            fit_scale(&[], &cal, 1.0),
            Err(CalibrationError::TooFewSamples { need: 1, got: 0 })
        );
    }
}
