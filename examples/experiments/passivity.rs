//! The passivity audit (DESIGN §3) along the figures' runs and with a
//! still hand.

use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::params::DampingMode;
use tandem_core::sim::passivity::PassivityAudit;
use tandem_core::sim::robot::RobotState;
use tandem_core::sim::{PersonMode, Scenario, ScenarioKind, SimWorld, run_scenario};

use crate::*;

/// "holds" for a margin ≥ 0 up to rounding, else the margin.
fn verdict(margin_j: f64) -> String {
    if margin_j >= -1e-9 {
        "holds".to_owned()
    } else {
        format!("broken by {:.1e} J", -margin_j)
    }
}

/// One row of the table: the run, the per-step verdict, the storage
/// margin, when it was worst, and the largest barrier potential.
fn row(name: &str, audit: &PassivityAudit, w_max: f64) -> String {
    format!(
        "| {name} | {} | {:.3} | {:.2} | {:.1} |\n",
        verdict(
            audit
                .min_step_supply_margin_j
                .min(audit.min_step_bound_margin_j)
        ),
        audit.min_storage_margin_j,
        audit.worst_storage_time_s,
        w_max
    )
}

/// The passivity audit along the figures' runs, and the still-hand case
/// at three sensor rates.
pub fn passivity(out: &mut String) -> anyhow::Result<()> {
    out.push_str("| run | ΔK ≤ ∫v·u dt and ≤ ¼uᵀ(ζD)⁻¹u dt, every step | L(t) − L(0) ≤ ∫v·u_h dt: worst margin (J) | at t (s) | max W (J) |\n");
    out.push_str("|---|---|---|---|---|\n");
    let runs = [
        (
            "translate, ζ variable",
            Scenario::new(ScenarioKind::Translate),
            translation_params(DampingMode::Variable),
        ),
        (
            "arc 10 Hz, BAP on",
            Scenario::new(ScenarioKind::Arc),
            bap(true),
        ),
        (
            "arc 10 Hz, BAP off",
            Scenario::new(ScenarioKind::Arc),
            bap(false),
        ),
        (
            "arc 500 Hz, BAP on",
            Scenario {
                sensor_hz: 500.0,
                ..Scenario::new(ScenarioKind::Arc)
            },
            bap(true),
        ),
    ];
    for (name, scenario, params) in runs {
        let mut audit = PassivityAudit::new(params);
        let mut w_max: f64 = 0.0;
        run_scenario(&scenario, params, |row, _| {
            audit.push(row.time_s, &row.tick);
            w_max = w_max.max(row.tick.w);
        })?;
        out.push_str(&row(name, &audit, w_max));
    }
    for hz in [500.0, 50.0, 10.0] {
        let scenario = Scenario {
            sensor_hz: hz,
            ..Scenario::new(ScenarioKind::Arc)
        };
        let mut world = SimWorld::new(scenario, PersonMode::Scripted)?;
        world.set_robot(RobotState {
            pose_world: [0.0, 0.0, -0.2],
            velocity_body: [0.0; 3],
        });
        let params = bap(true);
        let mut controller = Controller::new(params)?;
        let mut audit = PassivityAudit::new(params);
        let mut sample = world.observe();
        let mut w_max: f64 = 0.0;
        for k in 0..1500u32 {
            let tick = controller.step(&ControllerInput {
                u_h: sample.u_h,
                f: sample.f_n,
                dt_s: DT,
            });
            audit.push(f64::from(k) * DT, &tick);
            w_max = w_max.max(tick.w);
            sample = world.step(tick.v, DT);
        }
        out.push_str(&row(
            &format!("still hand, robot 0.2 rad off, {hz} Hz, BAP on"),
            &audit,
            w_max,
        ));
    }
    Ok(())
}
