//! Tests of the MIGHTY estimation against values worked out by hand.

use super::*;
use proptest::prelude::*;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn chamber_forces_by_hand() {
    let cal = Calibration::default();
    let pv = 400.0;
    let bias: [f64; 4] = std::array::from_fn(|i| cal.a[i] * pv + cal.b[i]);
    // r = +100, −100, +3 (inside the dead-zone), −5 (on its edge).
    let p = Pressures {
        chambers: [
            bias[0] + 100.0,
            bias[1] - 100.0,
            bias[2] + 3.0,
            bias[3] - 5.0,
        ],
        vacuum: pv,
    };
    let f = cal.chamber_forces(&p);
    assert!(close(f[0], 41.72, 1e-12), "{}", f[0]);
    assert!(close(f[1], -41.72, 1e-12));
    assert!(close(f[2], 0.0, 0.0) && close(f[3], 0.0, 0.0));
    // P1 bias at p_v = 400: −0.1413·400 + 1154.1961 = 1097.6761.
    assert!(close(bias[0], 1097.6761, 1e-12));
    assert!(!cal.vacuum_lost(&p));
    assert!(cal.vacuum_lost(&Pressures { vacuum: 500.0, ..p }));
}

#[test]
fn gamma_by_hand() {
    let g = CupGeometry::default().body_from_sensor_wrench();
    // Sensor z (the cup's normal) is body +x: F_s = (0,0,1) ↦ f_b = (1,0,0).
    let fb = g * Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    // Torque part S(p_bs) R f_s = (0.33,0,0.11) × (1,0,0) = (0, 0.11, 0).
    let expect = [1.0, 0.0, 0.0, 0.0, 0.11, 0.0];
    for (a, b) in fb.iter().zip(expect) {
        assert!(close(*a, b, 1e-15), "{fb}");
    }
    // Sensor torque about x maps to body −z: R (1,0,0) = (0,0,−1).
    let fb = g * Vector6::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0);
    assert!(close(fb[5], -1.0, 1e-15));
}

#[test]
fn human_wrench_by_hand() {
    let geo = CupGeometry::default();
    // u_h = s [Σ f, 0, −Σ y_i f_i] = [−Σ f, 0, Σ y_i f_i], y_i = ±b/2.
    let u = geo.human_wrench(&[1.0, 0.0, 0.0, 0.0]);
    assert!(close(u[0], -1.0, 1e-15));
    assert!(close(u[1], 0.0, 1e-15));
    assert!(close(u[2], 0.014, 1e-13), "{u:?}");
    // Pulling the object away puts all chambers in tension: u_h,x > 0.
    let u = geo.human_wrench(&[-10.0; 4]);
    assert!(close(u[0], 40.0, 1e-14) && close(u[2], 0.0, 1e-14));
    // A yaw moment τ spread +τ/(2b) on P1, P4 and −τ/(2b) on P2, P3 (DESIGN §7)
    // reads back as u_h,τ = τ.
    let tau = 1.5;
    let d = tau / (2.0 * geo.b_m);
    let u = geo.human_wrench(&[d, -d, -d, d]);
    assert!(close(u[2], tau, 1e-13), "{u:?}");
    assert!(close(u[0], 0.0, 1e-13));
}

#[test]
fn sensor_wrench_sums_moments() {
    let geo = CupGeometry::default();
    let w = geo.sensor_wrench(&[1.0, 2.0, 3.0, 4.0]);
    assert!(close(w[2], 10.0, 1e-15));
    // τ_x = Σ y_i f_i = 0.014 (1 − 2 − 3 + 4) = 0; τ_y = −Σ x_i f_i = −0.0125 (1 + 2 − 3 − 4).
    assert!(close(w[3], 0.0, 1e-15));
    assert!(close(w[4], 0.05, 1e-14), "{w}");
    assert!(close(w[5], 0.0, 1e-15));
}

proptest! {
    #[test]
    fn wrench_map_equals_the_long_way(f in proptest::array::uniform4(-100f64..100.0)) {
        let geo = CupGeometry::default();
        let fast = WrenchMap::new(&geo).apply(&f);
        let slow = geo.human_wrench(&f);
        for j in 0..3 {
            prop_assert!(close(fast[j], slow[j], 1e-12));
        }
    }

    #[test]
    fn line_roundtrip(ch in proptest::array::uniform4(0f64..2000.0), pv in 0f64..1000.0) {
        let p = Pressures { chambers: ch.map(|x| (x * 100.0).round() / 100.0), vacuum: (pv * 100.0).round() / 100.0 };
        let back = parse_line(&format_line(&p)).expect("own format");
        for i in 0..4 {
            prop_assert!(close(back.chambers[i], p.chambers[i], 1e-12));
        }
        prop_assert!(close(back.vacuum, p.vacuum, 1e-12));
    }

    #[test]
    fn parse_line_never_panics(s in ".{0,80}") {
        let _ = parse_line(&s);
    }
}

#[test]
fn parse_line_order_and_endings() {
    for line in ["3,4,5,1,2", "3,4,5,1,2\n", "3,4,5,1,2\r\n", " 3, 4 ,5,1,2"] {
        let p = parse_line(line).expect(line);
        assert_eq!(
            p.chambers.map(f64::to_bits),
            [1.0, 2.0, 3.0, 4.0].map(f64::to_bits)
        );
        assert_eq!(p.vacuum.to_bits(), 5f64.to_bits());
    }
}

#[test]
fn parse_line_errors_name_the_problem() {
    assert_eq!(parse_line("1,2,3,4"), Err(LineError::FieldCount { got: 4 }));
    assert_eq!(
        parse_line("1,2,3,4,5,6"),
        Err(LineError::FieldCount { got: 6 })
    );
    assert_eq!(
        parse_line(""),
        Err(LineError::NotANumber {
            index: 0,
            name: "p3"
        })
    );
    assert_eq!(
        parse_line("1,2,x,4,5"),
        Err(LineError::NotANumber {
            index: 2,
            name: "p5"
        })
    );
    assert_eq!(
        parse_line("1,2,3,NaN,5"),
        Err(LineError::NotANumber {
            index: 3,
            name: "p1"
        })
    );
    assert_eq!(
        parse_line("1,2,3,4,inf"),
        Err(LineError::NotANumber {
            index: 4,
            name: "p2"
        })
    );
}
