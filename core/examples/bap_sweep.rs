//! The predictive BAP's sweep: BAP off, the paper's law and the predictive BAP on
//! the arc, for both person models (`arm`, `damped_end`), at 10, 50 and
//! 500 Hz and robot lags 0, 0.05, 0.1, 0.2 s; the acceptance criterion
//! checked case by case; ŝ, b̂, τ̂ mis-set ×0.5 and ×2; sensor noise and
//! an unknown 30 ms latency; the 135-person grid population; each with
//! ŝ, b̂ from the calibration trial, from the person models' equations
//! and from one arc. Prints the Markdown of docs/experiments.md "The
//! predictive BAP".
//!
//! `cargo run --release -p tandem-core --example bap_sweep`

use tandem_core::barrier::calibration::{BapTick, fit_at};
use tandem_core::params::{BapMode, Params};
use tandem_core::sim::calibration_trial::{YawChirp, run_calibration_trial};
use tandem_core::sim::cup::CHAMBER_SPACING_M;
use tandem_core::sim::{Metrics, PersonModel, Scenario, ScenarioKind, run_scenario};

const RATES: [f64; 3] = [10.0, 50.0, 500.0];
const LAGS: [f64; 4] = [0.0, 0.05, 0.1, 0.2];
const ARC_TIMES: [f64; 12] = [1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0];
/// The tolerance: predictive may drop at most this much earlier.
const EARLIER_S: f64 = 0.05;

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    Off,
    Paper,
    Predictive,
    Adaptive,
}

const MODES: [Mode; 4] = [Mode::Off, Mode::Paper, Mode::Predictive, Mode::Adaptive];

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Self::Off => "BAP off",
            Self::Paper => "paper",
            Self::Predictive => "predictive",
            Self::Adaptive => "adaptive",
        }
    }
}

/// Where the predictor's ŝ, b̂ come from.
#[derive(Clone, Copy, PartialEq)]
enum Constants {
    /// The person model's own: [`model_constants`].
    Model,
    /// Fitted to one BAP-off arc of that person ([`calibrate`]).
    Fitted,
    /// Fitted to the calibration trial of that person, robot and sensor
    /// ([`calibration_trial`]): what a lab would set.
    Trial,
}

/// ŝ, b̂ of the person model of `s`, from its equations: a moment τ on
/// the cup moves the heading component δ by τ/(2b) (2b = twice the
/// chamber spacing, `sim::cup`). In `arm` the robot's turn about its
/// centre moves the object's end by R = lever + cup offset per radian, so
/// the arm's spring and damper put lever·R·(K, D) on the cup: ŝ, b̂ =
/// K·L·R/(2b), D·L·R/(2b) (what its calibration trial recovers). In
/// `damped_end` (the predictive BAP's reading) ŝ is the cup's own s_c (its bar
/// follows the robot through the stiff cup) and b̂ = D·L²/(2b).
fn model_constants(s: &Scenario) -> (f64, f64) {
    let two_b = 2.0 * CHAMBER_SPACING_M;
    let l = s.lever_m;
    match s.person_model {
        PersonModel::DampedEnd => (
            s.cup_yaw_stiffness_n_per_rad,
            s.person_damping_ns_per_m * l * l / two_b,
        ),
        PersonModel::Arm => {
            let lr = l * s.end_radius_m() / two_b;
            (
                s.person_stiffness_n_per_m * lr,
                s.person_damping_ns_per_m * lr,
            )
        }
    }
}

/// ŝ, b̂ and the fit's R² (NaN for the model's own constants) for the
/// person, robot and sensor of `base`.
fn constants(base: &Scenario, which: Constants) -> (f64, f64, f64) {
    match which {
        Constants::Fitted => calibrate(base),
        Constants::Trial => calibration_trial(base, base.robot_lag_s),
        Constants::Model => {
            let (s, b) = model_constants(base);
            (s, b, f64::NAN)
        }
    }
}

/// A person model's arc and its predictor constants.
#[derive(Clone, Copy)]
struct Model {
    name: &'static str,
    base: Scenario,
    which: Constants,
    s_hat: f64,
    b_hat: f64,
    /// The fit's R² (`tandem calibrate bap` refuses below 0.5).
    r_squared: f64,
}

impl Model {
    /// The constants for the robot and sensor of `s` (this person) and
    /// the τ̂ the lab sets: the calibration trial is run again on them and
    /// fitted at that τ̂; the other constants do not depend on them.
    fn at(&self, s: &Scenario, tau_hat: f64) -> Self {
        if self.which != Constants::Trial {
            return *self;
        }
        let (s_hat, b_hat, r_squared) = calibration_trial(s, tau_hat);
        Self {
            s_hat,
            b_hat,
            r_squared,
            ..*self
        }
    }
}

/// ŝ, b̂ fitted to the calibration trial (`sim::calibration_trial`: the
/// person holds still, the robot turns ±1° in a 0.2–2 Hz chirp for 20 s)
/// of the person, robot lag, sensor rate, noise and latency of `s`, at
/// `tau_hat` (`tandem calibrate bap --tau-hat`: a lab reads the lag off
/// the robot's own response; the chambers cannot tell it from the
/// person's dynamics, see docs/experiments.md).
fn calibration_trial(s: &Scenario, tau_hat: f64) -> (f64, f64, f64) {
    let ticks = run_calibration_trial(s, &YawChirp::default(), |_, _| {}).expect("valid");
    let fit = fit_at(&ticks, tau_hat).expect("the trial turns the robot");
    (fit.s_hat.max(1.0), fit.b_hat.max(0.01), fit.r_squared)
}

fn arc(base: &Scenario, move_time_s: f64, sensor_hz: f64, lag: f64) -> Scenario {
    Scenario {
        move_time_s,
        sensor_hz,
        robot_lag_s: lag,
        duration_s: base.start_delay_s + move_time_s + 3.0,
        ..*base
    }
}

/// The law `mode` with `m`'s constants scaled by `scale_s`, `scale_b`, and
/// τ̂ = `tau_hat`.
fn params(mode: Mode, m: &Model, tau_hat: f64, scale_s: f64, scale_b: f64) -> Params {
    Params {
        bap: mode != Mode::Off,
        bap_mode: match mode {
            Mode::Predictive => BapMode::Predictive,
            Mode::Adaptive => BapMode::Adaptive,
            Mode::Off | Mode::Paper => BapMode::Paper,
        },
        s_hat: m.s_hat * scale_s,
        b_hat: m.b_hat * scale_b,
        tau_hat,
        ..Params::default()
    }
}

fn run(s: &Scenario, p: Params) -> Metrics {
    run_scenario(s, p, |_, _| {}).expect("valid scenario and parameters")
}

/// ŝ, b̂ fitted (the calibration's regression, at the true lag) to a BAP-off run
/// of a 4 s arc at 50 Hz with 0.1 s lag: what `tandem calibrate bap`
/// would give from a recorded trial of this person.
fn calibrate(base: &Scenario) -> (f64, f64, f64) {
    let s = arc(base, 4.0, 50.0, 0.1);
    let mut ticks = Vec::new();
    let p = Params {
        bap: false,
        ..Params::default()
    };
    run_scenario(&s, p, |row, _| {
        ticks.push(BapTick {
            dt_s: row.tick.dt_s,
            omega_cmd: row.tick.v[2],
            f: row.tick.f,
            gap: false,
        });
    })
    .expect("valid");
    let fit = fit_at(&ticks, 0.1).expect("the arc turns the robot");
    (fit.s_hat.max(1.0), fit.b_hat.max(0.01), fit.r_squared)
}

fn models(which: Constants) -> [Model; 2] {
    let arm = Scenario::new(ScenarioKind::Arc);
    let damped = Scenario {
        person_model: PersonModel::DampedEnd,
        person_stiffness_n_per_m: 150.0,
        person_damping_ns_per_m: 30.0,
        ..arm
    };
    let (sa, ba, ra) = constants(&arm, which);
    let (sd, bd, rd) = constants(&damped, which);
    [
        Model {
            name: "arm",
            base: arm,
            which,
            s_hat: sa,
            b_hat: ba,
            r_squared: ra,
        },
        Model {
            name: "damped_end",
            base: damped,
            which,
            s_hat: sd,
            b_hat: bd,
            r_squared: rd,
        },
    ]
}

/// Outcome of one case: `None` held, `Some(t)` dropped t s into the walk.
type Drop = Option<f64>;

/// The predictive BAP's criterion broken by a law with outcome `law`: it drops where
/// BAP off holds, more than 50 ms before BAP off, or where the paper's law
/// holds.
fn breaks_criterion(off: Drop, paper: Drop, law: Drop) -> bool {
    let worse_than_off = match (off, law) {
        (None, Some(_)) => true,
        (Some(a), Some(b)) => b < a - EARLIER_S,
        _ => false,
    };
    worse_than_off || (paper.is_none() && law.is_some())
}

fn drop_of(s: &Scenario, m: &Metrics) -> Drop {
    m.detached_at_s.map(|t| t - s.start_delay_s)
}

fn cell(d: Drop) -> String {
    d.map_or_else(|| "held".to_owned(), |t| format!("**{t:.2}**"))
}

fn main() {
    let mut out = String::new();
    for (which, title) in [
        (
            Constants::Trial,
            "ŝ, b̂ fitted to each case's calibration trial (what a lab sets)",
        ),
        (
            Constants::Model,
            "ŝ, b̂ the person models' own (`model_constants`)",
        ),
        (
            Constants::Fitted,
            "ŝ, b̂ fitted to one BAP-off 4 s arc (50 Hz, lag 0.1 s)",
        ),
    ] {
        out.push_str(&format!("\n### {title}\n\n"));
        out.push_str(&report(which));
    }
    println!("{out}");
}

/// Every table of one choice of constants.
fn report(which: Constants) -> String {
    let models = models(which);
    let mut out = String::new();
    out.push_str("| person model | ŝ (N/rad) | b̂ (N·s/rad) | fit R² |\n|---|---|---|---|\n");
    for m in &models {
        let r2 = if m.r_squared.is_nan() {
            "—".to_owned()
        } else {
            format!("{:.2}", m.r_squared)
        };
        out.push_str(&format!(
            "| {} | {:.0} | {:.1} | {r2} |\n",
            m.name, m.s_hat, m.b_hat
        ));
    }
    let mut violations = Vec::new();
    let mut adaptive_violations = 0;
    let total_cases = ARC_TIMES.len();
    for m in &models {
        out.push_str(&format!(
            "\n#### {} — arcs held of {total_cases} (1–8 s), by lag\n\n",
            m.name
        ));
        out.push_str("| sensor | law | lag 0 s | lag 0.05 s | lag 0.1 s | lag 0.2 s |\n");
        out.push_str("|---|---|---|---|---|---|\n");
        let mut detail = String::new();
        for hz in RATES {
            let mut rows = [[0usize; 4]; 4];
            // li == 2: lag 0.1 s, the case-by-case table.
            for (li, lag) in LAGS.into_iter().enumerate() {
                for mt in ARC_TIMES {
                    let s = arc(&m.base, mt, hz, lag);
                    let tau = lag.max(0.002);
                    let mc = m.at(&s, tau);
                    let d: Vec<Drop> = MODES
                        .iter()
                        .map(|mode| drop_of(&s, &run(&s, params(*mode, &mc, tau, 1.0, 1.0))))
                        .collect();
                    for (mi, di) in d.iter().enumerate() {
                        rows[mi][li] += usize::from(di.is_none());
                    }
                    let (off, paper, pred, adapt) = (d[0], d[1], d[2], d[3]);
                    if breaks_criterion(off, paper, pred) {
                        violations.push(format!(
                            "| {} | {hz} Hz | {lag} s | {mt} s | {} | {} | {} | {} |",
                            m.name,
                            cell(off),
                            cell(paper),
                            cell(pred),
                            cell(adapt)
                        ));
                    }
                    if breaks_criterion(off, paper, adapt) {
                        adaptive_violations += 1;
                    }
                    if li == 2 {
                        detail.push_str(&format!(
                            "| {hz} Hz | {mt} s | {} | {} | {} | {} |\n",
                            cell(off),
                            cell(paper),
                            cell(pred),
                            cell(adapt)
                        ));
                    }
                }
            }
            for (mi, mode) in MODES.iter().enumerate() {
                let r = rows[mi];
                out.push_str(&format!(
                    "| {hz} Hz | {} | {} | {} | {} | {} |\n",
                    mode.name(),
                    r[0],
                    r[1],
                    r[2],
                    r[3]
                ));
            }
        }
        out.push_str(&format!(
            "\n{} at lag 0.1 s, case by case (drop time into the walk, s, in bold):\n\n",
            m.name
        ));
        out.push_str(
            "| sensor | arc time | BAP off | paper | predictive | adaptive |\n|---|---|---|---|---|---|\n",
        );
        out.push_str(&detail);
    }
    out.push_str(&format!(
        "\n#### The criterion, case by case\n\n{} of {} cases break it (predictive drops where BAP off holds, drops more than 50 ms earlier than BAP off, or drops where the paper's law holds):\n\n",
        violations.len(),
        models.len() * RATES.len() * LAGS.len() * ARC_TIMES.len()
    ));
    if !violations.is_empty() {
        out.push_str(
            "| model | sensor | lag | arc time | BAP off | paper | predictive | adaptive |\n",
        );
        out.push_str("|---|---|---|---|---|---|---|---|\n");
        for v in &violations {
            out.push_str(v);
            out.push('\n');
        }
    }
    out.push_str(&format!(
        "\n`adaptive` (ŝ, b̂ learnt online) breaks it in {adaptive_violations} of the same 288 cases (the paper's law wherever its estimate has not converged).\n"
    ));
    out.push_str(&robustness(&models));
    out.push_str(&population(which));
    out
}

/// Held counts over the arc times at lag 0.1 s: ŝ, b̂ mis-set, noise and
/// latency, per model and sensor rate.
fn robustness(models: &[Model; 2]) -> String {
    let mut out = String::from(
        "\n#### Mis-set constants, noise and latency (lag 0.1 s, arcs held of 12)\n\n",
    );
    out.push_str("| model | sensor | variant | BAP off | paper | predictive | adaptive |\n");
    out.push_str("|---|---|---|---|---|---|---|\n");
    // (name, ŝ ×, b̂ ×, noise σ, latency, τ̂ ×): a mis-set τ̂ is the lab's
    // own, so the calibration trial is fitted at it too.
    let variants: [(&str, f64, f64, f64, f64, f64); 12] = [
        ("as set", 1.0, 1.0, 0.0, 0.0, 1.0),
        ("ŝ ×0.5", 0.5, 1.0, 0.0, 0.0, 1.0),
        ("ŝ ×2", 2.0, 1.0, 0.0, 0.0, 1.0),
        ("b̂ ×0.5", 1.0, 0.5, 0.0, 0.0, 1.0),
        ("b̂ ×2", 1.0, 2.0, 0.0, 0.0, 1.0),
        ("τ̂ ×0.5", 1.0, 1.0, 0.0, 0.0, 0.5),
        ("τ̂ ×2", 1.0, 1.0, 0.0, 0.0, 2.0),
        ("noise σ 1 N", 1.0, 1.0, 1.0, 0.0, 1.0),
        ("noise σ 2 N", 1.0, 1.0, 2.0, 0.0, 1.0),
        ("latency 30 ms", 1.0, 1.0, 0.0, 0.03, 1.0),
        ("noise 2 N + latency 30 ms", 1.0, 1.0, 2.0, 0.03, 1.0),
        // The latency known after all, and folded into τ̂ (0.13 s).
        ("latency 30 ms, τ̂ = lag + 30 ms", 1.0, 1.0, 0.0, 0.03, 1.3),
    ];
    for m in models {
        for hz in [10.0, 50.0] {
            for (name, ks, kb, noise, latency, kt) in variants {
                let mut held = [0usize; 4];
                for mt in ARC_TIMES {
                    let s = Scenario {
                        sensor_noise_n: noise,
                        sensor_latency_s: latency,
                        ..arc(&m.base, mt, hz, 0.1)
                    };
                    let mc = m.at(&s, 0.1 * kt);
                    for (mi, mode) in MODES.iter().enumerate() {
                        let p = params(*mode, &mc, 0.1 * kt, ks, kb);
                        held[mi] += usize::from(!run(&s, p).detached);
                    }
                }
                out.push_str(&format!(
                    "| {} | {hz} Hz | {name} | {} | {} | {} | {} |\n",
                    m.name, held[0], held[1], held[2], held[3]
                ));
            }
        }
    }
    out
}

/// The grid population in the `damped_end` model: arm stiffness 100–250
/// N/m, damping 15–60 N·s/m, lever 0.4–0.8 m, arc times 3–8 s (3×3×3×5 =
/// 135 persons on a grid), lag 0.12 s, 10 Hz. ŝ, b̂ per person (fitted, or
/// the model's own).
fn population(which: Constants) -> String {
    let (mut held, mut earlier) = ([0usize; 4], [0usize; 4]);
    let mut n = 0;
    for k in [100.0, 175.0, 250.0] {
        for d in [15.0, 37.5, 60.0] {
            for lever in [0.4, 0.6, 0.8] {
                let base = Scenario {
                    person_model: PersonModel::DampedEnd,
                    person_stiffness_n_per_m: k,
                    person_damping_ns_per_m: d,
                    lever_m: lever,
                    ..Scenario::new(ScenarioKind::Arc)
                };
                let (s_hat, b_hat, r_squared) = constants(&base, which);
                let m = Model {
                    name: "damped_end",
                    base,
                    which,
                    s_hat,
                    b_hat,
                    r_squared,
                };
                for mt in [3.0, 4.25, 5.5, 6.75, 8.0] {
                    n += 1;
                    let s = arc(&base, mt, 10.0, 0.12);
                    let mc = m.at(&s, 0.12);
                    let d: Vec<Drop> = MODES
                        .iter()
                        .map(|mode| drop_of(&s, &run(&s, params(*mode, &mc, 0.12, 1.0, 1.0))))
                        .collect();
                    for mi in 0..4 {
                        held[mi] += usize::from(d[mi].is_none());
                        let worse = match (d[0], d[mi]) {
                            (None, Some(_)) => true,
                            (Some(a), Some(b)) => b < a - EARLIER_S,
                            _ => false,
                        };
                        earlier[mi] += usize::from(worse);
                    }
                }
            }
        }
    }
    format!(
        "\n#### The stiff-cup population (`damped_end`, 10 Hz, lag 0.12 s)\n\n\
         | law | held of {n} | dropped where BAP off held, or > 50 ms earlier |\n|---|---|---|\n\
         | BAP off | {} | — |\n| paper | {} | {} |\n| predictive | {} | {} |\n| adaptive | {} | {} |\n",
        held[0], held[1], earlier[1], held[2], earlier[2], held[3], earlier[3]
    )
}
