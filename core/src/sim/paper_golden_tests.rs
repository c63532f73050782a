//! `bap_mode = "paper"` is today's law bit for bit: runs of both
//! scripted experiments at three sensor rates and three lags, BAP on and
//! off, fingerprinted over the first 24 log columns (every column the log
//! had before the predictive barrier) and compared with the fingerprint the same runs gave
//! on main before the predictive BAP was added (computed there with this
//! very function, commit 1b4ec02).

use super::{Scenario, ScenarioKind, run_scenario_rows};
use crate::params::{BapMode, Params};

/// [`fingerprint`] of the paper's defaults on main at 1b4ec02, before
/// before the predictive barrier (`print_fingerprint` there).
const MAIN_FINGERPRINT: u64 = 0xd570_22ba_8d7d_40dd;

/// FNV-1a over the bits of the first 24 values of every row of every run.
fn fingerprint(params_of: impl Fn(bool) -> Params) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for kind in [ScenarioKind::Arc, ScenarioKind::Translate] {
        for sensor_hz in [10.0, 50.0, 500.0] {
            for robot_lag_s in [0.0, 0.1, 0.2] {
                for bap in [true, false] {
                    let scenario = Scenario {
                        sensor_hz,
                        robot_lag_s,
                        move_time_s: 1.5,
                        duration_s: 8.0,
                        ..Scenario::new(kind)
                    };
                    let (rows, _) = run_scenario_rows(&scenario, params_of(bap)).expect("valid");
                    for row in &rows {
                        for v in &row.values()[..24] {
                            for b in v.to_bits().to_le_bytes() {
                                h ^= u64::from(b);
                                h = h.wrapping_mul(0x0000_0100_0000_01b3);
                            }
                        }
                    }
                }
            }
        }
    }
    h
}

#[test]
#[ignore = "prints the fingerprint (run on the baseline to refresh MAIN_FINGERPRINT)"]
fn print_fingerprint() {
    println!(
        "FINGERPRINT {:#018x}",
        fingerprint(|bap| Params {
            bap,
            ..Params::default()
        })
    );
}

#[test]
fn paper_mode_is_todays_law_bit_for_bit() {
    assert_eq!(
        fingerprint(|bap| Params {
            bap,
            bap_mode: BapMode::Paper,
            ..Params::default()
        }),
        MAIN_FINGERPRINT
    );
}

/// The predictor runs in `paper` mode too (for the log), but its constants
/// reach nothing the paper's law computes.
#[test]
fn paper_mode_ignores_the_predictors_constants() {
    let odd = fingerprint(|bap| Params {
        bap,
        s_hat: 7.0,
        b_hat: 0.5,
        tau_hat: 1.3,
        ..Params::default()
    });
    assert_eq!(odd, MAIN_FINGERPRINT);
    // And the fingerprint does see the barrier: `predictive` changes it.
    let predictive = fingerprint(|bap| Params {
        bap,
        bap_mode: BapMode::Predictive,
        ..Params::default()
    });
    assert_ne!(predictive, MAIN_FINGERPRINT);
}
