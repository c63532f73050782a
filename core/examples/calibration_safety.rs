//! The barrier's calibration trial on populations: does the trial itself
//! drop the object, how often is its fit refused, and is the predictive
//! BAP calibrated on it (its estimates moved to the safe side) ever worse
//! than no barrier? For the 135-person grid of docs/experiments.md
//! (`damped_end`, 10 Hz, lag 0.12 s) and a held-out random population
//! drawn from docs/data/stiff_cup_population.json with sensor noise.
//! Prints the Markdown of docs/experiments.md "A calibration that drops
//! nothing".
//!
//! `cargo run --release -p tandem-core --example calibration_safety`

use tandem_core::barrier::calibration::{BapFit, fit_at};
use tandem_core::barrier::calibration_log::{check_usable, safe_side};
use tandem_core::params::{BapMode, Params, ParamsPatch};
use tandem_core::sim::calibration_trial::{GuardedTrial, YawChirp, run_guarded_yaw_trial};
use tandem_core::sim::population::{PopulationSpec, expand};
use tandem_core::sim::{PersonModel, Scenario, ScenarioKind, run_scenario};

/// The tolerance of "worse than BAP off": dropping more than this earlier.
const EARLIER_S: f64 = 0.05;
/// The robot's lag and the τ̂ the lab measured (the lag drive's safe side
/// lies within a few ms of it, docs/hardware.md).
const LAG_S: f64 = 0.12;

/// A calibration trial design: the chirp and the guard on f_m.
#[derive(Clone, Copy)]
struct Design {
    name: &'static str,
    chirp: YawChirp,
    guard_f_m_n: f64,
}

fn designs() -> Vec<Design> {
    let mut d = vec![
        Design {
            name: "the former trial (±1°, 0.2–2 Hz, 20 s, unguarded)",
            chirp: YawChirp::default(),
            guard_f_m_n: f64::NEG_INFINITY,
        },
        Design {
            name: "the guided trial (±0.5°, 0.5–2 Hz, 40 s, guard f_m ≥ 20 N)",
            chirp: YawChirp::GUIDED,
            guard_f_m_n: YawChirp::GUIDED_GUARD_F_M_N,
        },
    ];
    if let Ok(extra) = std::env::var("DESIGNS") {
        for spec in extra.split(';') {
            let v: Vec<f64> = spec.split(',').filter_map(|x| x.parse().ok()).collect();
            if let [a, f0, f1, t, g] = v[..] {
                d.push(Design {
                    name: Box::leak(
                        format!("±{a}°, {f0}–{f1} Hz, {t} s, guard {g}").into_boxed_str(),
                    ),
                    chirp: YawChirp {
                        amplitude_rad: a.to_radians(),
                        start_hz: f0,
                        end_hz: f1,
                        duration_s: t,
                    },
                    guard_f_m_n: g,
                });
            }
        }
    }
    d
}

struct Outcome {
    trial: GuardedTrial,
    fit: Option<BapFit>,
}

fn calibrate(person: &Scenario, d: &Design) -> Outcome {
    let chirp = d.chirp;
    let trial = run_guarded_yaw_trial(
        person,
        chirp.duration_s,
        |t| chirp.omega_at(t),
        d.guard_f_m_n,
        |_, _| {},
    )
    .expect("valid");
    let fit = fit_at(&trial.ticks, LAG_S)
        .ok()
        .filter(|f| check_usable(f).is_ok());
    Outcome { trial, fit }
}

/// `None` held, `Some(t)` dropped t s into the run.
fn drop_of(s: &Scenario, p: Params) -> Option<f64> {
    let m = run_scenario(s, p, |_, _| {}).expect("valid");
    m.detached_at_s.map(|t| t - s.start_delay_s)
}

fn worse(off: Option<f64>, law: Option<f64>) -> bool {
    match (off, law) {
        (None, Some(_)) => true,
        (Some(a), Some(b)) => b < a - EARLIER_S,
        _ => false,
    }
}

#[derive(Default)]
struct Tally {
    n: usize,
    dropped: usize,
    stopped: usize,
    refused: usize,
    min_f_m: f64,
    held_off: usize,
    held_pred: usize,
    worse_pred: usize,
    worse_unbiased: usize,
    /// Worse than off with the estimates 1.5× off toward the safe side
    /// (ŝ, τ̂ ×1.5, b̂ ÷1.5), and toward the other (ŝ, τ̂ ÷1.5, b̂ ×1.5).
    worse_safe_far: usize,
    worse_other_far: usize,
}

fn run_person(arc: &Scenario, d: &Design, t: &mut Tally) {
    let o = calibrate(arc, d);
    t.n += 1;
    t.dropped += usize::from(o.trial.detached);
    t.stopped += usize::from(o.trial.stopped_at_s.is_some());
    t.min_f_m = t.min_f_m.min(o.trial.min_f_m_n);
    let off = drop_of(
        arc,
        Params {
            bap: false,
            ..Params::default()
        },
    );
    t.held_off += usize::from(off.is_none());
    // A refused fit is never applied: the barrier stays at its paper law.
    let at = |s_hat: f64, b_hat: f64, tau_hat: f64| Params {
        bap_mode: BapMode::Predictive,
        s_hat: s_hat.max(1.0),
        b_hat: b_hat.max(0.01),
        tau_hat,
        ..Params::default()
    };
    let [law, unbiased, safe_far, other_far] = match o.fit {
        None => {
            t.refused += 1;
            [Params::default(); 4]
        }
        Some(fit) => {
            let (s_hat, b_hat) = safe_side(&fit);
            let (s, b) = (fit.s_hat, fit.b_hat);
            [
                at(s_hat, b_hat, LAG_S),
                at(s, b, LAG_S),
                at(s * 1.5, b / 1.5, LAG_S * 1.5),
                at(s / 1.5, b * 1.5, LAG_S / 1.5),
            ]
        }
    };
    t.worse_safe_far += usize::from(worse(off, drop_of(arc, safe_far)));
    t.worse_other_far += usize::from(worse(off, drop_of(arc, other_far)));
    let pred = drop_of(arc, law);
    t.held_pred += usize::from(pred.is_none());
    t.worse_pred += usize::from(worse(off, pred));
    t.worse_unbiased += usize::from(worse(off, drop_of(arc, unbiased)));
}

fn grid(d: &Design) -> Tally {
    let mut t = Tally {
        min_f_m: f64::INFINITY,
        ..Tally::default()
    };
    for k in [100.0, 175.0, 250.0] {
        for damping in [15.0, 37.5, 60.0] {
            for lever in [0.4, 0.6, 0.8] {
                let base = Scenario {
                    person_model: PersonModel::DampedEnd,
                    person_stiffness_n_per_m: k,
                    person_damping_ns_per_m: damping,
                    lever_m: lever,
                    sensor_hz: 10.0,
                    robot_lag_s: LAG_S,
                    ..Scenario::new(ScenarioKind::Arc)
                };
                for mt in [3.0, 4.25, 5.5, 6.75, 8.0] {
                    let arc = Scenario {
                        move_time_s: mt,
                        duration_s: base.start_delay_s + mt + 3.0,
                        ..base
                    };
                    run_person(&arc, d, &mut t);
                }
            }
        }
    }
    t
}

fn held_out(d: &Design, n: usize, noise_n: f64) -> Tally {
    let spec: PopulationSpec =
        serde_json::from_str(include_str!("../../docs/data/stiff_cup_population.json"))
            .expect("the spec");
    let people = expand(&spec, n, &ParamsPatch::default(), None).expect("valid");
    let mut t = Tally {
        min_f_m: f64::INFINITY,
        ..Tally::default()
    };
    for p in people {
        let (s, _) = p.spec.resolve().expect("valid");
        let arc = Scenario {
            sensor_noise_n: noise_n,
            ..s
        };
        run_person(&arc, d, &mut t);
    }
    t
}

fn row(name: &str, population: &str, t: &Tally) -> String {
    format!(
        "| {name} | {population} | {} of {} | {} | {} | {:.1} | {} | {} | {} | {} | {} | {} |\n",
        t.dropped,
        t.n,
        t.stopped,
        t.refused,
        t.min_f_m,
        t.held_off,
        t.held_pred,
        t.worse_pred,
        t.worse_unbiased,
        t.worse_safe_far,
        t.worse_other_far
    )
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(324);
    let mut out = String::from(
        "| trial | population | trial dropped the object | guard stopped it | fit refused | least f_m in the trial (N) | held, BAP off | held, predictive (safe side) | worse than off, safe side | worse than off, unbiased | worse, 1.5× to the safe side | worse, 1.5× to the other |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for d in designs() {
        out.push_str(&row(d.name, "grid", &grid(&d)));
        out.push_str(&row(
            d.name,
            &format!("held-out {n}, noise σ 1 N"),
            &held_out(&d, n, 1.0),
        ));
    }
    print!("{out}");
}
