//! The server's control thread runs `Supervisor::tick`, builds a
//! `TelemetryRecord` and counts `LoopStats` every 2 ms, and must not
//! allocate: counted here with a global allocator that tallies this
//! thread's allocations (like `sim_no_alloc.rs`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use tandem_core::control::{
    ControlRequest, Supervisor, SupervisorConfig, SupervisorInput, TickSchedule,
};
use tandem_core::loop_stats::LoopStats;
use tandem_core::params::Params;
use tandem_core::telemetry::{RecordContext, TelemetryRecord};

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; the
// only addition is a thread-local counter, which does not allocate.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        // SAFETY: the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn supervisor_record_and_statistics_do_not_allocate() {
    let probe = allocations();
    drop(std::hint::black_box(Vec::<u8>::with_capacity(8)));
    assert!(allocations() > probe, "the counter counts");
    let mut sup = Supervisor::new(Params::default(), SupervisorConfig::default()).expect("valid");
    let mut stats = Box::new(LoopStats::new(2_000_000));
    let mut schedule = TickSchedule::new(0, 2_000_000, 50_000_000);
    let before = allocations();
    let mut now = 0;
    for k in 0..5000u64 {
        match k {
            100 => drop(sup.request(ControlRequest::Start)),
            2000 => drop(sup.request(ControlRequest::Stop)),
            3000 => drop(sup.request(ControlRequest::Estop)),
            4000 => drop(sup.request(ControlRequest::Reset)),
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
