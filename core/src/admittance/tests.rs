//! Tests of the admittance tick: values worked out by hand, the analytic
//! solution, limits, finiteness and the passivity of each step.

use super::*;
use crate::params::DampingMode;
use proptest::prelude::*;

const DT: f64 = 0.002;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

/// Chamber forces far from the barrier: f_m = 48 − ln 4 > f0, so W = 0.
const RELAXED: [f64; 4] = [0.0; 4];

fn input(u_h: [f64; 3]) -> ControllerInput {
    ControllerInput {
        u_h,
        f: RELAXED,
        dt_s: DT,
    }
}

#[test]
fn first_two_ticks_by_hand() {
    let mut c = Controller::new(Params::default()).expect("valid");
    let out = c.step(&input([10.0, 0.0, 0.0]));
    // Tick 0: v_0 = 0 so P = 0 and ζ = ζ_high = 1; c = ζ D = 20, M = 13.
    assert!(close(out.power_w, 0.0, 0.0));
    assert!(close(out.zeta, 1.0, 1e-15));
    let a = (-20.0 * DT / 13.0f64).exp();
    let v1 = (1.0 - a) * 10.0 / 20.0;
    assert!(close(out.v[0], v1, 1e-15), "{} vs {v1}", out.v[0]);
    assert!(close(out.v[1], 0.0, 0.0) && close(out.v[2], 0.0, 0.0));
    assert!(close(out.energy_j, 0.0, 0.0));
    assert!(close(out.pose[0], v1 * DT, 1e-15));
    assert!(close(out.w, 0.0, 0.0) && close(out.f_v, 0.0, 0.0));
    // Tick 1: P = v1 · 10, ζ = 0.1 + 0.9 e^{−3P}.
    let out = c.step(&input([10.0, 0.0, 0.0]));
    let p1 = v1 * 10.0;
    let z = 0.1 + 0.9 * (-3.0 * p1).exp();
    assert!(close(out.power_w, p1, 1e-15));
    assert!(close(out.zeta, z, 1e-15));
    let a = (-z * 20.0 * DT / 13.0f64).exp();
    let v2 = a * v1 + (1.0 - a) * 10.0 / (z * 20.0);
    assert!(close(out.v[0], v2, 1e-14));
    assert!(close(out.energy_j, p1 * DT, 1e-15));
    assert!(close(out.pose[0], v1 * DT + v2 * DT, 1e-14));
}

#[test]
fn pose_rotates_by_the_old_heading() {
    let mut c = Controller::new(Params::default()).expect("valid");
    c.set_state(ControllerState {
        v: [0.5, 0.0, 0.2],
        energy_j: 0.0,
        pose: [1.0, 2.0, std::f64::consts::FRAC_PI_2],
    });
    let out = c.step(&input([0.0; 3]));
    // Heading π/2: body x is world y.
    assert!(close(out.pose[0], 1.0 - out.v[1] * DT, 1e-12));
    assert!(close(out.pose[1], 2.0 + out.v[0] * DT, 1e-12));
    assert!(close(
        out.pose[2],
        std::f64::consts::FRAC_PI_2 + out.v[2] * DT,
        1e-12
    ));
}

#[test]
fn bap_torque_enters_the_yaw_axis() {
    let mut c = Controller::new(Params::default()).expect("valid");
    let f = [0.0, -40.0, -40.0, 0.0];
    let out = c.step(&ControllerInput {
        u_h: [0.0; 3],
        f,
        dt_s: DT,
    });
    let bar = crate::barrier::evaluate(&f, c.params());
    assert!(close(out.f_v, bar.torque_nm, 0.0) && out.f_v > 0.0);
    assert!(close(out.u[2], bar.torque_nm, 0.0));
    let a = (-5.0 * DT / 1.5f64).exp();
    assert!(close(out.v[2], (1.0 - a) * bar.torque_nm / 5.0, 1e-14));
}

#[test]
fn zoh_matches_the_analytic_solution_for_a_constant_input() {
    // M v̇ + ζ D v = u with fixed ζ: v(t) = v∞ + (v0 − v∞) e^{−ζ D t / M}.
    let p = Params {
        damping_mode: DampingMode::Low,
        ..Params::default()
    };
    let mut c = Controller::new(p).expect("valid");
    let u = [3.0, -2.0, 0.7];
    let mut v = [0.0; 3];
    for _ in 0..1000 {
        v = c.step(&input(u)).v;
    }
    let t = 1000.0 * DT;
    for j in 0..3 {
        let cj = p.zeta_low * p.damping()[j];
        let v_inf = u[j] / cj;
        let exact = v_inf * (1.0 - (-cj * t / p.inertia()[j]).exp());
        assert!(close(v[j], exact, 1e-12), "axis {j}: {} vs {exact}", v[j]);
    }
}

#[test]
fn zoh_port_work_matches_quadrature() {
    let (v0, u, c, m, dt) = (0.3, 4.0, 7.0, 13.0, 0.05);
    let n = 100_000;
    let h = dt / f64::from(n);
    let v_inf = u / c;
    let sum: f64 = (0..n)
        .map(|i| {
            let t = (f64::from(i) + 0.5) * h;
            (v_inf + (v0 - v_inf) * (-c * t / m).exp()) * u * h
        })
        .sum();
    assert!(close(zoh_port_work(v0, u, c, m, dt), sum, 1e-9));
}

#[test]
fn non_finite_input_stops_and_changes_nothing_else() {
    let mut c = Controller::new(Params::default()).expect("valid");
    for _ in 0..50 {
        c.step(&input([20.0, 0.0, 1.0]));
    }
    let before = *c.state();
    assert!(before.v[0] > 0.0);
    for bad in [
        ControllerInput {
            u_h: [f64::NAN, 0.0, 0.0],
            f: RELAXED,
            dt_s: DT,
        },
        ControllerInput {
            u_h: [0.0; 3],
            f: [0.0, f64::INFINITY, 0.0, 0.0],
            dt_s: DT,
        },
        ControllerInput {
            u_h: [1.0; 3],
            f: RELAXED,
            dt_s: 0.0,
        },
        ControllerInput {
            u_h: [1.0; 3],
            f: RELAXED,
            dt_s: f64::NAN,
        },
    ] {
        let out = c.step(&bad);
        assert!(out.input_rejected);
        assert_eq!(out.v, [0.0; 3], "a refused tick commands a stop");
        assert!(out.u_h.iter().chain(out.f.iter()).all(|x| x.is_finite()));
        assert_eq!(c.state().pose, before.pose);
        assert!(close(c.state().energy_j, before.energy_j, 0.0));
    }
}

#[test]
fn set_params_keeps_state_and_refuses_invalid() {
    let mut c = Controller::new(Params::default()).expect("valid");
    c.step(&input([10.0, 0.0, 0.0]));
    let s = *c.state();
    let next = Params {
        bap: false,
        ..Params::default()
    };
    c.set_params(next).expect("valid");
    assert_eq!(*c.state(), s);
    let bad = Params {
        mass_xy: -1.0,
        ..Params::default()
    };
    assert_eq!(c.set_params(bad).map_err(|e| e.field), Err("mass_xy"));
    assert_eq!(*c.params(), next);
}

fn kinetic(v: &[f64; 3], p: &Params) -> f64 {
    let m = p.inertia();
    0.5 * (0..3).map(|j| m[j] * v[j] * v[j]).sum::<f64>()
}

fn wrench() -> impl Strategy<Value = [f64; 3]> {
    proptest::array::uniform3(-200.0f64..200.0)
}

fn chambers() -> impl Strategy<Value = [f64; 4]> {
    proptest::array::uniform4(-80.0f64..40.0)
}

fn mode() -> impl Strategy<Value = DampingMode> {
    prop_oneof![
        Just(DampingMode::Variable),
        Just(DampingMode::Low),
        Just(DampingMode::High)
    ]
}

proptest! {
    #[test]
    fn velocity_never_exceeds_limits_and_nothing_is_non_finite(
        steps in proptest::collection::vec((wrench(), chambers(), 1e-4f64..0.05), 1..200),
        mode in mode(),
        bap in any::<bool>(),
    ) {
        let p = Params { damping_mode: mode, bap, ..Params::default() };
        let lim = p.velocity_limits();
        let mut c = Controller::new(p).expect("valid");
        for (u_h, f, dt_s) in steps {
            let out = c.step(&ControllerInput { u_h, f, dt_s });
            for j in 0..3 {
                prop_assert!(out.v[j].abs() <= lim[j]);
            }
            let scalars = [out.power_w, out.zeta, out.f_m, out.w, out.dw_dfm, out.f_v, out.energy_j];
            let all = out.v.iter().chain(&out.u).chain(&out.pose).chain(&scalars);
            for x in all {
                prop_assert!(x.is_finite());
            }
        }
    }

    #[test]
    fn huge_finite_inputs_stay_finite(u_h in proptest::array::uniform3(-1e6f64..1e6),
                                       f in proptest::array::uniform4(-1e6f64..1e6)) {
        let mut c = Controller::new(Params::default()).expect("valid");
        for _ in 0..5 {
            let out = c.step(&ControllerInput { u_h, f, dt_s: DT });
            prop_assert!(out.v.iter().chain(&out.pose).all(|x| x.is_finite()));
            prop_assert!(out.energy_j.is_finite() && out.f_m.is_finite());
        }
    }

    /// Over one step the kinetic part of L = ½ vᵀ M v + W gains no more than
    /// the port supplies, ∫ v·u dt (the paper's passivity argument, per step).
    #[test]
    fn kinetic_energy_gain_bounded_by_port_supply(
        v0 in proptest::array::uniform3(-0.9f64..0.9),
        u_h in wrench(),
        f in chambers(),
        mode in mode(),
    ) {
        let p = Params { damping_mode: mode, ..Params::default() };
        let mut c = Controller::new(p).expect("valid");
        c.set_state(ControllerState { v: v0, ..ControllerState::default() });
        let out = c.step(&ControllerInput { u_h, f, dt_s: DT });
        let (m, d) = (p.inertia(), p.damping());
        let supply: f64 = (0..3)
            .map(|j| zoh_port_work(v0[j], out.u[j], out.zeta * d[j], m[j], DT))
            .sum();
        let gain = kinetic(&out.v, &p) - kinetic(&v0, &p);
        prop_assert!(gain <= supply + 1e-12, "gain {} supply {}", gain, supply);
    }
}
