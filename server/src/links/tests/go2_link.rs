//! `Go2Link` against the stand-in Go2 sport service over DDS on this
//! machine (RustDDS on both sides; each test on a domain of its own so
//! that tests running at once do not meet). The stop duty is the link's:
//! the loop falling silent, a forced stop and the link's close each end
//! in StopMove.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use tandem_core::go2::sport::{ApiId, parse_move};
use tandem_standins::fake_go2::{FakeGo2Config, FakeGo2Peer, TakenRequest};

use super::super::go2::{Go2Command, Go2Link, Go2LinkConfig};
use super::wait_until;

type Taken = Arc<Mutex<Vec<(Instant, i64, String)>>>;

fn peer(domain: u16) -> (FakeGo2Peer, Taken) {
    let taken: Taken = Arc::default();
    let sink = Arc::clone(&taken);
    let peer = FakeGo2Peer::spawn(
        &FakeGo2Config {
            domain,
            ..FakeGo2Config::default()
        },
        Some(Box::new(move |r: &TakenRequest| {
            let h = r.request.header.identity;
            sink.lock().expect("sink").push((
                Instant::now(),
                h.api_id,
                r.request.parameter.clone(),
            ));
        })),
    )
    .expect("fake go2");
    (peer, taken)
}

fn link(domain: u16) -> Go2Link {
    Go2Link::open(&Go2LinkConfig {
        domain,
        interface: None,
    })
    .expect("link")
}

fn moving(r: &(Instant, i64, String)) -> bool {
    r.1 == ApiId::MOVE.0 && parse_move(&r.2).is_ok_and(|v| v.iter().any(|x| *x != 0.0))
}

/// Sends `command` every 2 ms for `duration`, draining as the loop does.
fn drive(link: &mut Go2Link, command: Go2Command, duration: Duration) {
    let end = Instant::now() + duration;
    while Instant::now() < end {
        link.drain();
        link.send(command);
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn linked(domain: u16) -> (Go2Link, FakeGo2Peer, Taken) {
    let (peer, taken) = peer(domain);
    let mut link = link(domain);
    wait_until(Duration::from_secs(10), || {
        link.drain();
        link.latest().is_some() && link.health().report().api_version_ok
    });
    (link, peer, taken)
}

#[test]
fn states_arrive_moves_walk_it_and_silence_ends_in_stop_move() {
    let (mut link, _peer, taken) = linked(101);
    drive(
        &mut link,
        Go2Command::Move([0.3, 0.0, 0.1]),
        Duration::from_millis(600),
    );
    let s = link.latest().expect("state");
    assert!(s.velocity_m_per_s[0] > 0.25, "tracks the Moves: {s:?}");
    assert!(link.last_good_age(Instant::now()) < Some(Duration::from_millis(20)));
    let mut latencies = Vec::new();
    link.take_latencies(&mut latencies);
    assert!(
        latencies.len() > 100,
        "{} state → Move latencies",
        latencies.len()
    );
    assert!(
        latencies.iter().all(|d| *d < Duration::from_millis(100)),
        "{latencies:?}"
    );
    // The loop falls silent: the link stops the robot itself.
    let silent_at = Instant::now();
    wait_until(Duration::from_secs(2), || {
        link.health().report().watchdog_stops == 1
    });
    std::thread::sleep(Duration::from_millis(50));
    let t = taken.lock().expect("taken");
    let after: Vec<_> = t.iter().filter(|r| r.0 > silent_at).collect();
    let stop = after
        .iter()
        .position(|r| r.1 == ApiId::STOP_MOVE.0)
        .expect("a StopMove");
    assert!(
        after[stop].0 - silent_at < Duration::from_millis(100),
        "within the watchdog's 20 ms and delivery"
    );
    assert!(!after[stop..].iter().any(|r| moving(r)), "no Move after it");
}

#[test]
fn a_forced_stop_wins_over_the_loop() {
    let (mut link, _peer, taken) = linked(102);
    drive(
        &mut link,
        Go2Command::Move([0.3, 0.0, 0.0]),
        Duration::from_millis(200),
    );
    let force = link.force_stop();
    force.force();
    let forced_at = Instant::now();
    // The loop still asks to walk; the link sends only stops.
    drive(
        &mut link,
        Go2Command::Move([0.3, 0.0, 0.0]),
        Duration::from_millis(300),
    );
    let t = taken.lock().expect("taken");
    let late: Vec<_> = t
        .iter()
        .filter(|r| r.0 > forced_at + Duration::from_millis(20))
        .collect();
    assert!(
        !late.iter().any(|r| moving(r)),
        "a Move after the forced stop"
    );
    assert!(
        t.iter()
            .any(|r| r.0 > forced_at && r.1 == ApiId::STOP_MOVE.0),
        "the forced stop sent StopMove"
    );
}

#[test]
fn closing_the_link_sends_stop_move() {
    let (mut link, _peer, taken) = linked(103);
    drive(
        &mut link,
        Go2Command::Move([0.2, 0.0, 0.0]),
        Duration::from_millis(200),
    );
    let closed_at = Instant::now();
    drop(link);
    std::thread::sleep(Duration::from_millis(200));
    let t = taken.lock().expect("taken");
    // StopMove and a zero Move; their order on the wire may change when
    // DDS repairs a lost sample.
    let at_close: Vec<_> = t.iter().filter(|r| r.0 >= closed_at).collect();
    assert!(
        at_close.iter().any(|r| r.1 == ApiId::STOP_MOVE.0),
        "StopMove at close: {at_close:?}"
    );
    let last_stop = at_close.iter().rposition(|r| r.1 == ApiId::STOP_MOVE.0);
    let after = &at_close[last_stop.unwrap_or(0)..];
    assert!(
        !after.iter().any(|r| moving(r)),
        "no walk after it: {after:?}"
    );
}

#[test]
fn a_second_writer_of_the_state_is_foreign_and_contests_the_link() {
    let (mut link, _peer, _taken) = linked(104);
    assert!(!link.health_ref().contested(Instant::now()), "one writer");
    let other = peer(104).0;
    wait_until(Duration::from_secs(10), || {
        link.health().report().foreign > 10
    });
    assert!(
        link.health_ref().contested(Instant::now()),
        "two writers: which robot?"
    );
    link.drain();
    let before = link.health().report().states;
    std::thread::sleep(Duration::from_millis(100));
    assert!(
        link.health().report().states > before,
        "the first robot is still heard"
    );
    // The second one gone: the link is its own again after the hold.
    drop(other);
    wait_until(Duration::from_secs(5), || {
        !link.health_ref().contested(Instant::now())
    });
}
