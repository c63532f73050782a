//! The sign check's verdict: the rest baseline, the chambers, then each
//! step's wrench and would-be velocity against DESIGN §3's signs, each a
//! pre-flight row with its likely cause. The chambers come before the
//! steps: a swapped or dead chamber also spoils a step's wrench, and the
//! table's first failure should name the cause, not its echo.

use super::{SignCheckConfig, StepSums};
use crate::mighty::WrenchMap;
use crate::preflight::{pass, verdict};
use crate::protocol::preflight::{PreflightCheck, PreflightReport};

/// The checks' names, in order.
pub const SIGN_CHECK_NAMES: [&str; 5] = [
    "sign_rest",
    "sign_chambers",
    "sign_push_forward",
    "sign_pull_left",
    "sign_twist_clockwise",
];

/// Judges the rest baseline and the three steps' means (push, left, twist).
pub(super) fn judge(
    c: &SignCheckConfig,
    map: &WrenchMap,
    rest: &StepSums,
    steps: &[StepSums; 3],
) -> PreflightReport {
    let deltas = steps.map(|s| std::array::from_fn::<f64, 4, _>(|i| s.f[i] - rest.f[i]));
    PreflightReport::of(vec![
        rest_check(c, rest),
        chambers(c, map, steps, &deltas),
        push_forward(c, &steps[0]),
        pull_left(c, map, &steps[1]),
        twist_clockwise(c, &steps[2]),
    ])
}

fn rest_check(c: &SignCheckConfig, rest: &StepSums) -> PreflightCheck {
    let [fx, fy, tau] = rest.u_h;
    let ok = fx.hypot(fy) <= c.rest_force_n && tau.abs() <= c.rest_moment_nm;
    verdict(
        "sign_rest",
        ok,
        format!("f_x {fx:+.1} N, f_y {fy:+.1} N, τ_z {tau:+.2} N·m at rest"),
        format!(
            "|(f_x, f_y)| ≤ {} N, |τ_z| ≤ {} N·m",
            c.rest_force_n, c.rest_moment_nm
        ),
        "the object is loaded at rest: let go and keep still during the first step; if nobody touched it, the chambers' bias is off (recalibrate a_i, b_i with no load: tandem calibrate)".to_owned(),
    )
}

fn name(i: usize) -> String {
    format!("P{}", i + 1)
}

fn names(set: &[usize]) -> String {
    set.iter()
        .map(|&i| name(i))
        .collect::<Vec<_>>()
        .join(" and ")
}

/// Every chamber responds, and in the steps that twist the cup (the pull
/// to the left reaches it as a counter-clockwise moment, the twist as a
/// clockwise one) each moves the way its side of the cup should. A swap
/// across the cup's left and right turns the twist's pattern round for
/// the two chambers swapped; a swap within one side looks like correct
/// wiring to any yaw moment (the pre-flight's bias check sees P1 ↔ P4 at
/// rest, docs/hardware.md).
fn chambers(
    c: &SignCheckConfig,
    map: &WrenchMap,
    steps: &[StepSums; 3],
    deltas: &[[f64; 4]; 3],
) -> PreflightCheck {
    let limit = format!(
        "every chamber moves ≥ {} N in some step, each the way its side of the cup should",
        c.responds_n
    );
    let answered: Vec<usize> = (0..3).filter(|&k| steps[k].n > 0).collect();
    if answered.is_empty() {
        return verdict(
            "sign_chambers",
            false,
            "no step was answered".to_owned(),
            limit,
            format!(
                "follow the prompts: each step needs its force held for {} s",
                c.hold_s
            ),
        );
    }
    let dead: Vec<usize> = (0..4)
        .filter(|&i| answered.iter().all(|&k| deltas[k][i].abs() < c.responds_n))
        .collect();
    if !dead.is_empty() {
        let list = names(&dead);
        return verdict(
            "sign_chambers",
            false,
            format!("{list} did not respond in any step"),
            limit,
            format!(
                "{list} reads no force: a blocked or kinked tube, a leak at its port, or its column missing from the serial line (p3,p4,p5,p1,p2): check the tubing and the Teensy's wiring"
            ),
        );
    }
    let tau_row = map.row(2);
    let mut against: Option<Vec<usize>> = None;
    // The left pull (counter-clockwise, +1) and the twist (clockwise, −1).
    for (k, turn) in [(1, 1.0), (2, -1.0)] {
        if steps[k].n == 0 {
            continue;
        }
        let d = deltas[k];
        let common = d.iter().sum::<f64>() / 4.0;
        let wrong: Vec<usize> = (0..4)
            .filter(|&i| {
                let centred = d[i] - common;
                centred.abs() >= c.responds_n / 2.0
                    && centred.signum() != (tau_row[i] * turn).signum()
            })
            .collect();
        // All four against: the moment as a whole is mirrored (or the
        // person turned the other way): the step's own check says so.
        let wrong = if wrong.len() == 4 { Vec::new() } else { wrong };
        match &against {
            Some(seen) if *seen != wrong => {
                return verdict(
                    "sign_chambers",
                    false,
                    "the chambers' pattern differs between the pull to the left and the twist".to_owned(),
                    limit,
                    "turn the object about the vertical axis without tilting it, and run the sign check again".to_owned(),
                );
            }
            _ => against = Some(wrong),
        }
    }
    let wrong = against.unwrap_or_default();
    match wrong.len() {
        0 => pass(
            "sign_chambers",
            "every chamber responds, each on its side".to_owned(),
            limit,
        ),
        2 => {
            let list = names(&wrong);
            verdict(
                "sign_chambers",
                false,
                format!("{list} respond as each other: swapped"),
                limit,
                format!(
                    "{list} are swapped: on the Teensy's serial line (order p3,p4,p5,p1,p2) or at the cup's tubing; if you tilted the object instead of twisting it, run again"
                ),
            )
        }
        _ => {
            let list = names(&wrong);
            verdict(
                "sign_chambers",
                false,
                format!("{list} move against the others when the cup is twisted"),
                limit,
                format!(
                    "{list}: its tube is on the wrong port or its calibration's sign is wrong; check the tubing and the calibration file"
                ),
            )
        }
    }
}

fn velocity_hint(axis: &str, force: &str) -> String {
    format!(
        "the controller's would-be {axis} does not follow {force}: the sign check needs the loop running a shadow trial with the parameters it will run; check them (tandem doctor, GET /api/params)"
    )
}

fn push_forward(c: &SignCheckConfig, s: &StepSums) -> PreflightCheck {
    let limit = format!(
        "f_x ≥ +{} N and would-be v_x ≥ +{} m/s",
        c.min_force_n, c.min_velocity
    );
    if s.n == 0 {
        return unanswered("sign_push_forward", c, limit, "push");
    }
    let (fx, vx) = (s.u_h[0], s.v[0]);
    let value = format!("f_x {fx:+.1} N, would v_x {vx:+.3} m/s");
    let hint = if fx <= -c.min_force_n {
        "f_x reads mirrored: a forward push reads as a pull. Check the chambers' force sign (the calibration's c must be positive: pressure rises under compression) and the cup's mounting (it faces forward along the body's x axis, R_bs of DESIGN §4); if the object was pushed toward the robot, run again".to_owned()
    } else if fx < c.min_force_n {
        format!("f_x is only {fx:+.1} N: push harder (about 10 N), or see sign_chambers")
    } else {
        velocity_hint("v_x", "f_x")
    };
    verdict(
        "sign_push_forward",
        fx >= c.min_force_n && vx >= c.min_velocity,
        value,
        limit,
        hint,
    )
}

fn pull_left(c: &SignCheckConfig, map: &WrenchMap, s: &StepSums) -> PreflightCheck {
    // A cup that feels only normal forces (the MIGHTY: K's f_y row is
    // zero) sees the pull as the moment it makes about the cup.
    let lateral = map.row(1).iter().any(|k| k.abs() > 1e-9);
    let limit = if lateral {
        format!(
            "f_y ≥ +{} N or τ_z ≥ +{} N·m, and would-be v_y or ω > 0",
            c.min_force_n, c.min_moment_nm
        )
    } else {
        format!(
            "τ_z ≥ +{} N·m (the cup feels no lateral force: the pull reaches it as a counter-clockwise moment) and would-be ω ≥ +{} rad/s",
            c.min_moment_nm, c.min_velocity
        )
    };
    if s.n == 0 {
        return unanswered("sign_pull_left", c, limit, "pull to the left");
    }
    let ([_, fy, tau], [_, vy, w]) = (s.u_h, s.v);
    let value =
        format!("f_y {fy:+.1} N, τ_z {tau:+.2} N·m, would v_y {vy:+.3} m/s, ω {w:+.3} rad/s");
    let mirrored = tau <= -c.min_moment_nm || (lateral && fy <= -c.min_force_n);
    let seen = tau >= c.min_moment_nm || (lateral && fy >= c.min_force_n);
    let follows = w >= c.min_velocity || (lateral && vy >= c.min_velocity);
    let hint = if mirrored {
        "the pull to the left reads to the right (τ_z clockwise): the cup's left and right chambers are mirrored (P1 and P4 are on the left), or the cup is mounted upside down; check the mounting angle and the chamber order".to_owned()
    } else if !seen {
        "the pull barely reached the cup: pull harder, from the object's far end, or see sign_chambers".to_owned()
    } else {
        velocity_hint("ω", "τ_z")
    };
    verdict(
        "sign_pull_left",
        seen && !mirrored && follows,
        value,
        limit,
        hint,
    )
}

fn twist_clockwise(c: &SignCheckConfig, s: &StepSums) -> PreflightCheck {
    let limit = format!(
        "τ_z ≤ −{} N·m and would-be ω ≤ −{} rad/s",
        c.min_moment_nm, c.min_velocity
    );
    if s.n == 0 {
        return unanswered("sign_twist_clockwise", c, limit, "twist clockwise");
    }
    let (tau, w) = (s.u_h[2], s.v[2]);
    let value = format!("τ_z {tau:+.2} N·m, would ω {w:+.3} rad/s");
    let hint = if tau >= c.min_moment_nm {
        "τ_z reads mirrored: a clockwise twist reads counter-clockwise. The cup's left and right chambers are mirrored (P1 and P4 are on the left) or it is mounted upside down; check the mounting angle; if the object was twisted the other way, run again".to_owned()
    } else if tau > -c.min_moment_nm {
        format!("τ_z is only {tau:+.2} N·m: twist harder, or see sign_chambers")
    } else {
        velocity_hint("ω", "τ_z")
    };
    verdict(
        "sign_twist_clockwise",
        tau <= -c.min_moment_nm && w <= -c.min_velocity,
        value,
        limit,
        hint,
    )
}

fn unanswered(name: &str, c: &SignCheckConfig, limit: String, what: &str) -> PreflightCheck {
    verdict(
        name,
        false,
        format!("no {what} seen within {} s", c.step_timeout_s),
        limit,
        format!(
            "{what} and hold it for {} s when asked; if you did, the chambers did not feel it: check the vacuum and the tubing",
            c.hold_s
        ),
    )
}
