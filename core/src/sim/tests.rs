//! The properties the simulator must show (DESIGN §7), on runs kept as
//! short as the property allows (the suite runs in debug builds).

use super::passivity::PassivityAudit;
use super::robot::RobotState;
use super::*;
use crate::admittance::{Controller, ControllerInput};
use crate::params::{DampingMode, Params};

const DT: f64 = 0.002;

fn bap(on: bool) -> Params {
    Params {
        bap: on,
        ..Params::default()
    }
}

/// The arc walked in `move_time_s` after 0.5 s, with 1.5 s to settle.
fn quick_arc(sensor_hz: f64, move_time_s: f64) -> Scenario {
    Scenario {
        sensor_hz,
        move_time_s,
        start_delay_s: 0.5,
        duration_s: 0.5 + move_time_s + 1.5,
        ..Scenario::new(ScenarioKind::Arc)
    }
}

/// The paper's translation experiment: ζ ∈ [0.4, 1.5] (paper §V).
fn translation_params(mode: DampingMode) -> Params {
    Params {
        zeta_low: 0.4,
        zeta_high: 1.5,
        damping_mode: mode,
        ..Params::default()
    }
}

#[test]
fn fast_sensing_bap_holds_the_object_where_bap_off_drops_it() {
    let arc = quick_arc(500.0, 2.0);
    let off = run_scenario(&arc, bap(false), |_, _| {}).expect("valid");
    assert!(off.detached, "the person is quick enough: {off:?}");
    let on = run_scenario(&arc, bap(true), |_, _| {}).expect("valid");
    assert!(!on.detached, "{on:?}");
    assert!(on.min_chamber_force_n > arc.detach_force_n);
    assert!(on.min_f_m_n > 0.0, "the barrier was never crossed");
    // The object was carried the whole way round.
    assert!((on.final_pose[2].to_degrees() - 90.0).abs() < 5.0, "{on:?}");
}

#[test]
fn default_arc_at_the_papers_10_hz_detaches_without_bap_and_holds_with_it() {
    let arc = Scenario::new(ScenarioKind::Arc);
    assert!((arc.sensor_hz - 10.0).abs() < f64::EPSILON);
    let off = run_scenario(&arc, bap(false), |_, _| {}).expect("valid");
    let t = off.detached_at_s.expect("drops without the barrier");
    assert!((4.0..6.0).contains(&t), "detached at {t} s");
    let on = run_scenario(&arc, bap(true), |_, _| {}).expect("valid");
    assert!(!on.detached, "{on:?}");
    assert!(on.settle_time_s.is_some(), "{on:?}");
}

#[test]
fn translation_high_damping_costs_twice_the_energy_and_low_damping_settles_worse() {
    let scenario = Scenario::new(ScenarioKind::Translate);
    let run = |mode| run_scenario(&scenario, translation_params(mode), |_, _| {}).expect("valid");
    let variable = run(DampingMode::Variable);
    let low = run(DampingMode::Low);
    let high = run(DampingMode::High);
    for m in [&variable, &low, &high] {
        assert!(!m.detached && m.energy_j > 0.0, "{m:?}");
    }
    assert!(
        high.energy_j >= 2.0 * variable.energy_j,
        "high {} J vs variable {} J",
        high.energy_j,
        variable.energy_j
    );
    let settles_later = match (low.settle_time_s, variable.settle_time_s) {
        (None, Some(_)) => true,
        (Some(l), Some(v)) => l > v,
        _ => false,
    };
    assert!(
        settles_later || low.overshoot_m > variable.overshoot_m,
        "low {low:?} vs variable {variable:?}"
    );
    assert!(variable.settle_time_s.is_some(), "{variable:?}");
}

/// Passivity of the admittance along whole runs (DESIGN §3): every exact
/// step gains no more kinetic energy than the port supplies, and no more
/// than the completed square bound — BAP on or off, any damping mode, any
/// sensor rate, detached or not.
#[test]
fn passivity_of_each_step_holds_along_simulated_runs() {
    let runs = [
        (quick_arc(10.0, 2.0), bap(true)),
        (quick_arc(10.0, 2.0), bap(false)),
        (quick_arc(500.0, 2.0), bap(true)),
        (
            Scenario {
                duration_s: 6.0,
                ..Scenario::new(ScenarioKind::Translate)
            },
            translation_params(DampingMode::Variable),
        ),
        (
            Scenario {
                duration_s: 6.0,
                ..Scenario::new(ScenarioKind::Translate)
            },
            Params {
                damping_mode: DampingMode::Low,
                ..Params::default()
            },
        ),
    ];
    for (scenario, params) in runs {
        let mut audit = PassivityAudit::new(params);
        run_scenario(&scenario, params, |row, _| {
            audit.push(row.time_s, &row.tick);
        })
        .expect("valid");
        assert!(audit.min_step_supply_margin_j >= -1e-9, "{audit:?}");
        assert!(audit.min_step_bound_margin_j >= -1e-9, "{audit:?}");
        assert!(audit.human_work_j.is_finite() && audit.storage_j >= 0.0);
    }
}

/// The full storage L = ½ vᵀ M v + W along a run where the proof's
/// assumption holds (W changes only as the robot moves: the hand is still):
/// the robot starts turned 0.2 rad right of the hand, near the barrier, and
/// BAP turns it back. L(t) − L(0) ≤ ∫ v·u_h dt and L(t) ≤ L(0) +
/// ∫ ¼ u_hᵀ D_d⁻¹ u_h dt at every tick (Theorem 1, eq. storage_function_int_1)
/// with a fresh sample every tick. With a held sample (50 Hz, 10 Hz) W lags
/// the motion by up to a sample period and the inequality is broken by the
/// barrier's work over that period (measured in docs/experiments.md).
#[test]
fn paper_storage_function_inequality_holds_when_only_the_robot_moves() {
    {
        let sensor_hz = 500.0;
        let scenario = Scenario {
            sensor_hz,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let mut world = SimWorld::new(scenario, PersonMode::Scripted).expect("valid");
        world.set_robot(RobotState {
            pose_world: [0.0, 0.0, -0.2],
            velocity_body: [0.0; 3],
        });
        let params = Params::default();
        let mut controller = Controller::new(params).expect("valid");
        let mut audit = PassivityAudit::new(params);
        let mut sample = world.observe();
        let mut w_start = None;
        let mut w_end = 0.0;
        // 3 s, all before the hand starts to move at 4 s.
        for k in 0..1500u32 {
            let out = controller.step(&ControllerInput {
                u_h: sample.u_h,
                f: sample.f_n,
                dt_s: DT,
            });
            w_start.get_or_insert(out.w);
            w_end = out.w;
            audit.push(f64::from(k) * DT, &out);
            sample = world.step(out.v, DT);
            assert!(!sample.detached);
        }
        let w_start = w_start.expect("ran");
        assert!(w_start > 10.0, "starts inside the barrier: W = {w_start}");
        assert!(w_end < 1e-9, "and leaves it: W = {w_end}");
        assert!(
            audit.min_storage_margin_j >= -1e-9,
            "{sensor_hz} Hz: {audit:?}"
        );
        assert!(audit.min_storage_bound_margin_j >= -1e-9, "{audit:?}");
        assert!(audit.barrier_work_j > 0.0, "the barrier did work");
    }
}

#[test]
fn runs_are_bit_for_bit_reproducible() {
    let arc = quick_arc(10.0, 2.0);
    let (a, ma) = run_scenario_rows(&arc, bap(true)).expect("valid");
    let (b, mb) = run_scenario_rows(&arc, bap(true)).expect("valid");
    assert_eq!(ma, mb);
    assert_eq!(a.len(), b.len());
    for (ra, rb) in a.iter().zip(&b) {
        let (va, vb) = (ra.values(), rb.values());
        assert!(va.iter().zip(&vb).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
    assert_eq!(u64::try_from(a.len()).expect("fits"), tick_count(&arc));
}

#[test]
fn the_log_rows_carry_the_world() {
    let arc = quick_arc(10.0, 1.5);
    let mut rows = 0u32;
    let mut detached_rows = 0;
    let m = run_scenario(&arc, bap(false), |row, sample| {
        assert!((row.time_s - f64::from(rows) * DT).abs() < 1e-12);
        assert_eq!(row.detached, sample.detached);
        assert_eq!(row.tick.f, sample.f_n, "the controller saw the held sample");
        detached_rows += u32::from(row.detached);
        rows += 1;
    })
    .expect("valid");
    assert!(m.detached && detached_rows > 0);
    let bad = Params {
        mass_xy: 0.0,
        ..Params::default()
    };
    assert!(matches!(
        run_scenario(&arc, bad, |_, _| {}),
        Err(SimError::Params(_))
    ));
    let bad = Scenario {
        lever_m: -1.0,
        ..arc
    };
    assert!(matches!(
        run_scenario(&bad, Params::default(), |_, _| {}),
        Err(SimError::Scenario(_))
    ));
}

/// `k · 2 ms` as a decimal, shortest (0, 0.002, …, 4.116, 10).
fn grid_text(k: usize) -> String {
    let ms = 2 * k;
    match (ms / 1000, ms % 1000) {
        (s, 0) => s.to_string(),
        (s, r) => format!("{s}.{r:03}").trim_end_matches('0').to_owned(),
    }
}

#[test]
fn a_10_s_runs_csv_times_are_exact_grid_times() {
    let arc = Scenario {
        duration_s: 10.0,
        ..Scenario::new(ScenarioKind::Arc)
    };
    let mut writer = crate::logs::format::LogWriter::new(Vec::new()).expect("header");
    let m = run_scenario(&arc, bap(false), |row, _| {
        writer.write_row(row).expect("in memory");
    })
    .expect("valid");
    let text = String::from_utf8(writer.into_inner().expect("flush")).expect("utf8");
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().expect("a cell"))
        .collect();
    assert_eq!(times.len(), 5000);
    assert_eq!(times[2058], "4.116");
    for (k, t) in times.iter().enumerate() {
        assert_eq!(*t, grid_text(k), "row {k}");
    }
    // The metrics' times are grid times too: the world drops the object at
    // the end of a step, and the row of the next tick (at that very time)
    // is the first to carry it.
    let t = m.detached_at_s.expect("drops without the barrier");
    let ms = (t * 1000.0).round();
    assert_eq!(t.to_string(), grid_text((ms / 2.0) as usize), "{t}");
    assert_eq!(m.effort.detached_at_s, Some(t));
    assert!(m.effort.detached && m.effort.time_in_barrier_s > 0.0);
    let barrier_ms = (m.effort.time_in_barrier_s * 1000.0).round();
    assert_eq!(
        m.effort.time_in_barrier_s.to_string(),
        grid_text((barrier_ms / 2.0) as usize)
    );
}

#[test]
fn effort_rides_along_without_changing_the_design_7_metrics() {
    let arc = quick_arc(10.0, 2.0);
    let (rows, m) = run_scenario_rows(&arc, bap(true)).expect("valid");
    let alone = crate::effort::effort_metrics(&rows, Params::default().f0);
    assert_eq!(m.effort, alone, "the same function as a live trial's");
    assert_eq!(m.effort.energy_j, m.energy_j);
    assert_eq!(m.effort.min_f_m_n, m.min_f_m_n);
    assert!(m.effort.peak_force_n > 0.0 && m.effort.power_sign_changes > 0);
    assert!(m.effort.rms_jerk_xy.is_finite() && m.effort.rms_jerk_z > 0.0);
}
