//! The batch figure: how many simulated runs one core does per second.

use std::time::Instant;

use tandem_core::sim::{Scenario, ScenarioKind, run_scenario};

use crate::bap;

/// 1000 runs of the 12 s arc on one core.
pub fn batch(out: &mut String) -> anyhow::Result<()> {
    let scenario = Scenario::new(ScenarioKind::Arc);
    let start = Instant::now();
    let mut held = 0;
    for k in 0..1000u32 {
        let s = Scenario {
            move_time_s: 1.0 + 0.005 * f64::from(k),
            ..scenario
        };
        let m = run_scenario(&s, bap(k % 2 == 0), |_, _| {})?;
        held += u32::from(!m.detached);
    }
    let secs = start.elapsed().as_secs_f64();
    out.push_str(&format!(
        "1000 arc runs of 12 s (6000 ticks each, BAP alternating, arc time 1–6 s): {secs:.2} s on one core, {:.1} M ticks/s; {held} held.\n",
        6.0 / secs
    ));
    Ok(())
}
