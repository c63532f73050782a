//! The live server drives `SimWorld::step` and `Controller::step` from its
//! 2 ms real-time thread, which must not allocate: counted here with a
//! global allocator that tallies this thread's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::params::Params;
use tandem_core::sim::{HandInput, PersonMode, Scenario, ScenarioKind, SimWorld};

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
fn world_and_controller_steps_do_not_allocate() {
    let probe = allocations();
    drop(std::hint::black_box(Vec::<u8>::with_capacity(8)));
    assert!(allocations() > probe, "the counter counts");
    for (kind, person) in [
        (ScenarioKind::Arc, PersonMode::Scripted),
        (ScenarioKind::Translate, PersonMode::Scripted),
        (ScenarioKind::Translate, PersonMode::External),
    ] {
        let mut world = SimWorld::new(Scenario::new(kind), person).expect("valid");
        world.set_hand_input(Some(HandInput {
            fx_n: 10.0,
            fy_n: 1.0,
            tau_nm: 0.0,
        }));
        let mut controller = Controller::new(Params::default()).expect("valid");
        let before = allocations();
        let mut sample = world.observe();
        for _ in 0..6000 {
            let out = controller.step(&ControllerInput {
                u_h: sample.u_h,
                f: sample.f_n,
                dt_s: 0.002,
            });
            sample = world.step(out.v, 0.002);
        }
        world.reset();
        assert_eq!(allocations(), before, "{kind:?} {person:?}");
    }
}
