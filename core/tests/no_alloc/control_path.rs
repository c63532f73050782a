//! `Supervisor::tick`, a `TelemetryRecord` and `LoopStats` every 2 ms: what
//! the server's control thread does each tick.

use tandem_core::control::{
    ControlRequest, EstopPress, EstopSource, Supervisor, SupervisorConfig, SupervisorInput,
    TickSchedule,
};
use tandem_core::loop_stats::LoopStats;
use tandem_core::params::Params;
use tandem_core::telemetry::{RecordContext, TelemetryRecord};

use crate::allocations;

#[test]
fn supervisor_record_and_statistics_do_not_allocate() {
    let mut sup = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    let mut stats = Box::new(LoopStats::new(2_000_000));
    let mut schedule = TickSchedule::new(0, 2_000_000, 50_000_000);
    let before = allocations();
    let mut now = 0;
    for k in 0..5000u64 {
        match k {
            100 => drop(sup.request(ControlRequest::Start)),
            2000 => drop(sup.request(ControlRequest::Stop)),
            3000 => drop(sup.observe_estop(EstopPress::next_word(0, EstopSource::Rest))),
            4000 => drop(sup.request(ControlRequest::Reset { estop: Some(1) })),
            _ => {}
        }
        now += 2_000_000 + (k % 7) * 1000;
        let plan = schedule.on_wake(now);
        let fx = if k % 500 < 250 { 20.0 } else { -5.0 };
        let out = sup.tick(&SupervisorInput {
            u_h: [fx, 0.0, 0.1],
            f: [-fx / 4.0; 4],
            dt_s: plan.dt_ns as f64 * 1e-9,
            ..SupervisorInput::default()
        });
        let record = TelemetryRecord::new(
            &out,
            sup.params(),
            &RecordContext {
                seq: plan.index,
                period_s: 0.002,
                ..RecordContext::default()
            },
        );
        std::hint::black_box(record);
        stats.record_tick(plan.lateness_ns, plan.period_ns, 3_000, plan.skipped);
        if k % 125 == 0 {
            std::hint::black_box(stats.snapshot());
        }
        if k == 1000 {
            sup.set_params(Params {
                bap: false,
                ..Params::default()
            })
            .expect("valid");
        }
    }
    assert_eq!(allocations() - before, 0, "the control path allocated");
}
