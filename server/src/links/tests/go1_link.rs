//! `Go1Link` against the stand-in robot over loopback UDP.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use tandem_core::go1::{CrcForm, HIGH_LEVEL_FLAG, HighCmd, HighState, Mode};

use tandem_standins::fake_go1::{Corruption, FakeGo1Config, FakeGo1Peer};

use super::super::go1_udp::{Go1Link, Go1LinkConfig};
use super::wait_until;

fn peer(crc_form: CrcForm) -> FakeGo1Peer {
    FakeGo1Peer::spawn(
        FakeGo1Config {
            crc_form,
            ..FakeGo1Config::default()
        },
        None,
    )
    .expect("fake robot")
}

fn link_to(robot_addr: SocketAddr) -> Go1Link {
    Go1Link::bind(&Go1LinkConfig {
        robot_addr,
        bind_ip: [127, 0, 0, 1].into(),
        local_port: 0,
        level_flag: HIGH_LEVEL_FLAG,
        ..Go1LinkConfig::default()
    })
    .expect("bind")
}

/// Sends `cmd` every 2 ms for `duration`, draining after each send.
fn drive(link: &mut Go1Link, cmd: &HighCmd, duration: Duration) {
    let end = Instant::now() + duration;
    while Instant::now() < end {
        link.send(cmd);
        std::thread::sleep(Duration::from_millis(2));
        link.drain(Instant::now());
    }
}

/// Drains until `n` good states in total have arrived (or 1 s passes).
fn drain_until_good(link: &mut Go1Link, n: u64) {
    wait_until(Duration::from_secs(1), || {
        link.drain(Instant::now());
        link.health(Instant::now()).good >= n
    });
}

#[test]
fn commands_arrive_exactly_and_states_come_back() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    let cmd = HighCmd::walk(0.3, -0.1, 0.5, HIGH_LEVEL_FLAG);
    // At least 300 ms, longer on a loaded machine, until 50 have arrived.
    drive(&mut link, &cmd, Duration::from_millis(300));
    let deadline = Instant::now() + Duration::from_secs(3);
    while robot.commands().len() <= 50 && Instant::now() < deadline {
        drive(&mut link, &cmd, Duration::from_millis(20));
    }
    drain_until_good(&mut link, 51);
    // The peer records a datagram after the link counts it sent: wait for
    // the last one to land (loopback loses none), or the counts race.
    let sent = link.health(Instant::now()).sent;
    wait_until(Duration::from_secs(1), || {
        robot.commands().len() as u64 >= sent
    });
    let got = robot.commands();
    assert!(got.len() > 50, "{} commands", got.len());
    for r in &got {
        assert_eq!(r.cmd, cmd, "the robot decodes what was sent");
        assert_eq!(r.from, link.local_addr().expect("addr"));
    }
    let health = link.health(Instant::now());
    assert_eq!(health.sent, got.len() as u64);
    assert_eq!(health.send_errors, 0);
    assert_eq!(health.crc_errors + health.bad_length + health.bad_head, 0);
    assert!(health.good > 50);
    assert!(health.last_good_age_s.expect("a state arrived") < 0.1);
    // After ~3 time constants the robot is near the commanded velocity.
    let state = link.latest().expect("state");
    assert_eq!(state.mode, Mode::WALK);
    assert_eq!(state.crc_form, CrcForm::Plain);
    assert!((state.velocity_m_per_s[0] - 0.3).abs() < 0.05, "{state:?}");
    assert!((state.yaw_speed_rad_per_s - 0.5).abs() < 0.08, "{state:?}");
    assert!(state.position_m[0] > 0.0);
}

#[test]
fn corrupted_states_are_counted_and_ignored() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    link.send(&HighCmd::walk(0.2, 0.0, 0.0, HIGH_LEVEL_FLAG));
    drain_until_good(&mut link, 1);
    let good_state = *link.latest().expect("first state");
    for (k, kind) in [
        Corruption::BadCrc,
        Corruption::Truncated,
        Corruption::BadHead,
    ]
    .into_iter()
    .enumerate()
    {
        robot.inject(kind);
        link.send(&HighCmd::walk(0.2, 0.0, 0.0, HIGH_LEVEL_FLAG));
        wait_until(Duration::from_secs(1), || {
            link.drain(Instant::now());
            link.health(Instant::now()).received >= 2 + k as u64
        });
        // The corrupted packet changed nothing.
        assert_eq!(link.latest(), Some(&good_state), "after {kind:?}");
    }
    let health = link.health(Instant::now());
    assert_eq!(robot.stats().corrupted_sent, 3);
    assert_eq!(
        (health.crc_errors, health.bad_length, health.bad_head),
        (1, 1, 1)
    );
    assert_eq!(health.good, 1);
    link.send(&HighCmd::walk(0.2, 0.0, 0.0, HIGH_LEVEL_FLAG));
    drain_until_good(&mut link, 2);
    assert_ne!(
        link.latest(),
        Some(&good_state),
        "a good state is taken again"
    );
}

#[test]
fn encrypted_crc_states_are_accepted() {
    let robot = peer(CrcForm::Encrypted);
    let mut link = link_to(robot.local_addr());
    link.send(&HighCmd::stand(HIGH_LEVEL_FLAG));
    drain_until_good(&mut link, 1);
    assert_eq!(link.latest().expect("state").crc_form, CrcForm::Encrypted);
    assert_eq!(link.health(Instant::now()).crc_errors, 0);
}

#[test]
fn packets_from_another_address_are_ignored() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    let stranger = UdpSocket::bind("127.0.0.2:0").expect("bind 127.0.0.2");
    let packet = HighState::default().encode(CrcForm::Plain);
    stranger
        .send_to(&packet, link.local_addr().expect("addr"))
        .expect("send");
    wait_until(Duration::from_secs(1), || {
        link.drain(Instant::now());
        link.health(Instant::now()).foreign == 1
    });
    assert_eq!(link.latest(), None);
    assert_eq!(link.health(Instant::now()).received, 0);
}

#[test]
fn packets_from_the_robots_address_but_another_port_are_ignored() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    // Same IP as the robot (127.0.0.1), another port: not the robot.
    let impostor = UdpSocket::bind("127.0.0.1:0").expect("bind");
    let packet = HighState::default().encode(CrcForm::Plain);
    impostor
        .send_to(&packet, link.local_addr().expect("addr"))
        .expect("send");
    wait_until(Duration::from_secs(1), || {
        link.drain(Instant::now());
        link.health(Instant::now()).foreign == 1
    });
    assert_eq!(link.latest(), None);
    let health = link.health(Instant::now());
    assert_eq!((health.received, health.good), (0, 0));
}

#[test]
fn a_repeated_state_from_the_robot_does_not_count_as_live() {
    // A socket standing in for the robot's address and port, sending what
    // a replay (or a frozen robot) sends: the same bytes again.
    let robot = UdpSocket::bind("127.0.0.1:0").expect("bind");
    let mut link = link_to(robot.local_addr().expect("addr"));
    let to = link.local_addr().expect("addr");
    let first = HighState::default().encode(CrcForm::Plain);
    let second = HighState {
        mode: Mode::WALK,
        ..HighState::default()
    }
    .encode(CrcForm::Plain);
    let resealed = HighState::default().encode(CrcForm::Encrypted);
    for packet in [&first, &first, &second, &resealed, &first] {
        robot.send_to(packet, to).expect("send");
    }
    wait_until(Duration::from_secs(1), || {
        link.drain(Instant::now());
        link.health(Instant::now()).received == 5
    });
    let health = link.health(Instant::now());
    assert_eq!((health.good, health.repeated), (2, 3), "{health:?}");
    assert_eq!(link.latest().expect("state").mode, Mode::WALK);
    // Repeats keep coming; the last good state still ages.
    let since = Instant::now();
    while since.elapsed() < Duration::from_millis(120) {
        robot.send_to(&second, to).expect("send");
        std::thread::sleep(Duration::from_millis(2));
        link.drain(Instant::now());
    }
    let age = link.last_good_age(Instant::now()).expect("had a state");
    assert!(age >= Duration::from_millis(100), "{age:?}");
    assert_eq!(link.health(Instant::now()).good, 2);
}

#[test]
fn a_mute_robot_shows_as_a_growing_state_age() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    link.send(&HighCmd::stand(HIGH_LEVEL_FLAG));
    drain_until_good(&mut link, 1);
    robot.set_muted(true);
    drive(
        &mut link,
        &HighCmd::stand(HIGH_LEVEL_FLAG),
        Duration::from_millis(150),
    );
    let age = link.last_good_age(Instant::now()).expect("had a state");
    assert!(age >= Duration::from_millis(100), "{age:?}");
    assert!(link.health(Instant::now()).sent > 20);
}

#[test]
fn the_robot_serves_one_client_and_stands_after_silence() {
    let robot = FakeGo1Peer::spawn(
        FakeGo1Config {
            silence_timeout_s: 0.2,
            time_constant_s: 0.0,
            ..FakeGo1Config::default()
        },
        None,
    )
    .expect("fake robot");
    let mut first = link_to(robot.local_addr());
    let mut second = link_to(robot.local_addr());
    first.send(&HighCmd::walk(0.5, 0.0, 0.0, HIGH_LEVEL_FLAG));
    wait_until(Duration::from_secs(1), || robot.stats().commands == 1);
    second.send(&HighCmd::walk(-0.5, 0.0, 0.0, HIGH_LEVEL_FLAG));
    wait_until(Duration::from_secs(1), || robot.stats().other_client == 1);
    let walking = robot.robot().expect("model");
    assert_eq!(walking.mode(), Mode::WALK);
    // Silence: the robot stands by itself, then takes the other client.
    wait_until(Duration::from_secs(2), || {
        robot.robot().is_some_and(|r| r.mode() == Mode::IDLE)
    });
    second.send(&HighCmd::walk(-0.5, 0.0, 0.0, HIGH_LEVEL_FLAG));
    wait_until(Duration::from_secs(1), || robot.stats().commands == 2);
    second.drain(Instant::now());
    assert_eq!(first.drain(Instant::now()).good, 1, "only the first reply");
}

#[test]
fn round_trip_to_the_stand_in_is_well_under_a_tick() {
    let robot = peer(CrcForm::Plain);
    let mut link = link_to(robot.local_addr());
    let mut rtts = Vec::new();
    for _ in 0..200 {
        let sent = Instant::now();
        link.send(&HighCmd::stand(HIGH_LEVEL_FLAG));
        let before = link.health(sent).good;
        wait_until(Duration::from_millis(100), || {
            link.drain(Instant::now());
            link.health(Instant::now()).good > before
        });
        rtts.push(sent.elapsed());
    }
    rtts.sort();
    let median = rtts[rtts.len() / 2];
    // Loopback: tens of µs idle; the bound leaves room for a loaded machine.
    assert!(median < Duration::from_millis(10), "median RTT {median:?}");
}

#[test]
fn the_zero_sender_reaches_the_robot_from_another_thread() {
    use super::super::go1_udp::StandCommand;
    let robot = peer(CrcForm::Plain);
    let mut link = Go1Link::bind(&Go1LinkConfig {
        robot_addr: robot.local_addr(),
        bind_ip: [127, 0, 0, 1].into(),
        local_port: 0,
        stand: StandCommand::ZeroWalk,
        ..Go1LinkConfig::default()
    })
    .expect("bind");
    link.send(&HighCmd::walk(0.4, 0.0, 0.0, HIGH_LEVEL_FLAG));
    let zero = link.zero_sender().expect("clone");
    std::thread::Builder::new()
        .name("zero-sender".into())
        .spawn(move || assert!(zero.send_zero()))
        .expect("spawn")
        .join()
        .expect("join");
    wait_until(Duration::from_secs(1), || robot.commands().len() == 2);
    let last = robot.commands()[1];
    assert_eq!(
        last.from,
        link.local_addr().expect("addr"),
        "same client port"
    );
    assert_eq!(last.cmd, link.stand_cmd());
    assert_eq!(last.cmd.mode, Mode::WALK);
    assert_eq!(last.cmd.velocity_m_per_s, [0.0; 2]);
    assert_eq!(StandCommand::Idle.high_cmd(0).mode, Mode::IDLE);
}
