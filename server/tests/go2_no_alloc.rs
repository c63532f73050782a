//! The Go2 backend on the control thread allocates nothing in its steady
//! state (the brief's rule for the 2 ms thread): DDS lives on the
//! `go2-dds` thread, and `read` / `command` only pop and push lock-free
//! rings, read the MIGHTY seqlock and store atomics. A global allocator
//! counts this thread's allocations while the backend runs against the
//! stand-in Go2 (RustDDS) and the stand-in cup (a pty).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

use tandem_core::control::{DriveMode, LinkStatus, RobotCommand};
use tandem_server::backend::go2::Go2Backend;
use tandem_server::backend::{Backend, TickTime};
use tandem_server::config::Go2Settings;
use tandem_standins::fake_go2::{FakeGo2Config, FakeGo2Peer};
use tandem_standins::fake_mighty::{FakeMighty, FakeMightyConfig};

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

fn tick(backend: &mut Go2Backend, t0: Instant, walk: bool) -> bool {
    let time = TickTime {
        t_s: t0.elapsed().as_secs_f64(),
        dt_s: 0.002,
        now_ns: 0,
    };
    let r = backend.read(&time);
    let command = RobotCommand {
        velocity_body: [0.2, 0.0, 0.1],
        drive: if walk {
            DriveMode::Walk
        } else {
            DriveMode::Stand
        },
    };
    backend.command(&command);
    r.robot_link == LinkStatus::Ok && r.sensor_link == LinkStatus::Ok
}

#[test]
fn the_go2_backend_allocates_nothing_per_tick() {
    let _robot = FakeGo2Peer::spawn(
        &FakeGo2Config {
            domain: 111,
            ..FakeGo2Config::default()
        },
        None,
    )
    .expect("fake go2");
    let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
    let (mut backend, _handle) = Go2Backend::open(&Go2Settings {
        domain: 111,
        sensor: Some(cup.slave_path().to_owned()),
        ..Go2Settings::default()
    })
    .expect("backend");
    let t0 = Instant::now();
    let up = Instant::now() + Duration::from_secs(10);
    while !tick(&mut backend, t0, false) {
        assert!(Instant::now() < up, "links up within 10 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    // Warm: the first walk and stop ticks may touch lazily made things.
    for i in 0..200 {
        let _ = tick(&mut backend, t0, i % 100 < 50);
        std::thread::sleep(Duration::from_millis(2));
    }
    let before = allocations();
    for i in 0..1000 {
        let _ = tick(&mut backend, t0, i % 200 < 100);
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations on the control thread"
    );
}
