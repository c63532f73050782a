//! The DDS backends (the Go2, a ROS 2 base) on the control thread
//! allocate nothing in their steady state (the brief's rule for the 2 ms
//! thread): DDS lives on the links' own threads, and `read` / `command`
//! only pop and push lock-free rings, read the MIGHTY seqlock and store
//! atomics. A global allocator counts this thread's allocations while a
//! backend runs against its stand-in robot (RustDDS) and the stand-in cup
//! (a pty).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::time::{Duration, Instant};

use rustdds::policy::Reliability;
use rustdds::{DomainParticipantBuilder, QosPolicyBuilder, TopicKind};
use tandem_core::control::{DriveMode, LinkStatus, RobotCommand};
use tandem_core::ros2::msgs::{Header, RosMessage, Time};
use tandem_core::ros2::nav::Odometry;
use tandem_server::backend::go2::Go2Backend;
use tandem_server::backend::ros2_base::Ros2BaseBackend;
use tandem_server::backend::{Backend, TickTime};
use tandem_server::config::{Go2Settings, Ros2BaseSettings};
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

fn tick(backend: &mut impl Backend, t0: Instant, walk: bool) -> bool {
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
    assert_steady_state_allocates_nothing(&mut backend);
}

/// Links up, a warm-up, then 1000 ticks walking and standing: no
/// allocation on this thread.
fn assert_steady_state_allocates_nothing(backend: &mut impl Backend) {
    let t0 = Instant::now();
    let up = Instant::now() + Duration::from_secs(10);
    while !tick(backend, t0, false) {
        assert!(Instant::now() < up, "links up within 10 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    // Warm: the first walk and stop ticks may touch lazily made things.
    for i in 0..200 {
        let _ = tick(backend, t0, i % 100 < 50);
        std::thread::sleep(Duration::from_millis(2));
    }
    let before = allocations();
    for i in 0..1000 {
        let _ = tick(backend, t0, i % 200 < 100);
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(
        allocations() - before,
        0,
        "allocations on the control thread"
    );
}

#[test]
fn the_ros2_base_backend_allocates_nothing_per_tick() {
    let domain = 112;
    // A base's driver: odometry at 100 Hz, its stamp moving.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop_odom = std::sync::Arc::clone(&stop);
    let odom = std::thread::Builder::new()
        .name("odom".into())
        .spawn(move || {
            let dp = DomainParticipantBuilder::new(domain)
                .build()
                .expect("participant");
            let qos = QosPolicyBuilder::new()
                .reliability(Reliability::BestEffort)
                .build();
            let topic = dp
                .create_topic(
                    "rt/odom".into(),
                    Odometry::TYPE_NAME.into(),
                    &qos,
                    TopicKind::NoKey,
                )
                .expect("topic");
            let w = dp
                .create_publisher(&qos)
                .expect("publisher")
                .create_datawriter_no_key_cdr::<Odometry>(&topic, None)
                .expect("writer");
            let mut n: u64 = 0;
            while !stop_odom.load(std::sync::atomic::Ordering::Relaxed) {
                n += 1;
                let o = Odometry {
                    header: Header {
                        stamp: Time::from_unix_ns(n * 10_000_000),
                        frame_id: "odom".into(),
                    },
                    ..Odometry::default()
                };
                let _ = w.write(o, None);
                std::thread::sleep(Duration::from_millis(10));
            }
        })
        .expect("odom thread");
    let cup = FakeMighty::start(FakeMightyConfig::default()).expect("fake cup");
    let (mut backend, _handle) = Ros2BaseBackend::open(
        &Ros2BaseSettings {
            sensor: Some(cup.slave_path().to_owned()),
            ..Ros2BaseSettings::default()
        },
        domain,
    )
    .expect("backend");
    assert_steady_state_allocates_nothing(&mut backend);
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = odom.join();
}
