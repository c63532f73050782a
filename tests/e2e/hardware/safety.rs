//! The stop rules a person next to a walking robot needs: a stalled sensor
//! zeroes the command within 3 ticks of the 300 ms limit, a silent robot
//! within 3 ticks of 100 ms (with an alarm), a lost vacuum latches
//! `detached`, and SIGTERM and e-stop leave zero-velocity HighCmds as the
//! last packets sent.

use std::time::Duration;

use serde_json::Value;
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;
use tandem_standins::simulated_cup::CupInput;

use super::rig::{DT, Rig, f, moving, records_until, start_running, v_of};

fn pulling_rig() -> Rig {
    Rig::start(
        FakeGo1Config::default(),
        FakeMightyConfig {
            initial: CupInput {
                pull_n: 10.0,
                ..CupInput::default()
            },
            ..FakeMightyConfig::default()
        },
    )
}

fn walking(r: &Value) -> bool {
    r["control"] == "running" && f(&r["v"][0]) > 0.2
}

fn zero(r: &Value) -> bool {
    v_of(r) == [0.0; 3]
}

/// Grid ticks skipped by overruns between two records (they carry `seq`).
fn skipped_between(records: &[Value], from_seq: f64, to_seq: f64) -> f64 {
    let seqs: Vec<f64> = records
        .iter()
        .map(|r| f(&r["seq"]))
        .filter(|s| *s >= from_seq && *s <= to_seq)
        .collect();
    let present = seqs.len() as f64;
    (to_seq - from_seq + 1.0 - present).max(0.0)
}

/// HighCmds the server has sent, by its own count (`hardware.robot.sent`).
/// A stop is judged against this, not against the robot peer's count: on a
/// busy machine the peer lags, and packets still in its socket would look as
/// if they came after the stop. Packets arrive in order (loopback), and a
/// lost one only moves later ones to lower indices, so "no moving command at
/// or after index `sent`" holds whatever the peer missed.
pub(crate) async fn robot_sent(rig: &Rig) -> usize {
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    let sent = state["hardware"]["robot"]["sent"].as_u64().expect("sent");
    usize::try_from(sent).expect("fits")
}

/// No packet the robot peer got at or after index `sent` (see
/// [`robot_sent`]) moves it, and more than `zeros` zero packets followed
/// the last moving one.
pub(crate) fn assert_only_zero_from(rig: &Rig, sent: usize, what: &str, zeros: usize) {
    let cmds = rig.robot.commands();
    let last_moving = cmds.iter().rposition(moving).expect("it walked");
    assert!(
        last_moving < sent,
        "a moving command (packet {last_moving}) after {what} ({sent} sent by then)"
    );
    assert!(
        cmds.len() - last_moving > zeros,
        "zero commands keep coming"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stalled_sensor_zeroes_the_command_within_3_ticks_of_300_ms() {
    let rig = pulling_rig();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let mut records = records_until(&mut ws, Duration::from_secs(5), walking).await;
    rig.cup.apply(&CupCommand::Stall(true));
    records.extend(
        records_until(&mut ws, Duration::from_secs(3), |r| {
            r["sensor_link"] == "stale"
        })
        .await,
    );
    let stop = records.last().expect("record").clone();
    let last_fresh = records
        .iter()
        .rev()
        .find(|r| r["sample_fresh"] == true)
        .expect("a fresh sample before the stall");
    // The stale tick is the stop tick: zero velocity, idle, alarm.
    assert!(zero(&stop), "{stop}");
    assert_eq!(stop["control"], "idle");
    assert_eq!(stop["fault"], "sensor_stale");
    let (t_fresh, t_stop) = (f(&last_fresh["t"]), f(&stop["t"]));
    let skipped = skipped_between(&records, f(&last_fresh["seq"]), f(&stop["seq"]));
    let late = t_stop - t_fresh - 0.300;
    assert!(
        late <= 3.0 * DT + skipped * DT + 1e-9,
        "zero {:.1} ms after the 300 ms limit ({skipped} ticks skipped)",
        late * 1e3
    );
    assert!(late > -DT, "stopped before the limit: {late}");
    // On the wire: nothing but zero from then on.
    let sent = robot_sent(&rig).await;
    std::thread::sleep(Duration::from_millis(200));
    assert_only_zero_from(&rig, sent, "the stop", 20);
    // Not latched: samples come back, start works again.
    rig.cup.apply(&CupCommand::Stall(false));
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_robot_stops_with_an_alarm() {
    let rig = pulling_rig();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
    rig.robot.set_muted(true);
    let records = records_until(&mut ws, Duration::from_secs(3), |r| {
        r["robot_link"] == "stale"
    })
    .await;
    let stop = records.last().expect("record");
    assert!(zero(stop), "{stop}");
    assert_eq!(stop["fault"], "robot_link_down");
    assert_eq!(stop["control"], "idle");
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(state["links"]["robot"], "stale");
    assert!(f(&state["hardware"]["robot"]["last_good_age_s"]) > 0.1);
    // The link comes back by itself; the controller waits for a start.
    rig.robot.set_muted(false);
    let records = records_until(&mut ws, Duration::from_secs(3), |r| r["robot_link"] == "ok").await;
    assert_eq!(records.last().expect("record")["control"], "idle");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn vacuum_loss_latches_detached_until_reset() {
    let rig = pulling_rig();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
    rig.cup.apply(&CupCommand::VacuumLost(true));
    let records = records_until(&mut ws, Duration::from_secs(3), |r| r["detached"] == true).await;
    let off = records.last().expect("record");
    assert!(zero(off), "{off}");
    assert_eq!(off["control"], "detached");
    assert_eq!(off["fault"], "detached");
    // The vacuum comes back: still detached (latched), still zero.
    rig.cup.apply(&CupCommand::VacuumLost(false));
    std::thread::sleep(Duration::from_millis(400));
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "detached", "{state}");
    assert_eq!(state["hardware"]["sensor"]["vacuum_lost"], false);
    let (status, _) = rig
        .served
        .api_text("POST", "/api/control/start", None)
        .await;
    assert_eq!(status, 409, "start refused while detached");
    let cmds = rig.robot.commands();
    assert!(cmds[cmds.len() - 100..].iter().all(|c| !moving(c)));
    // Reset clears it; start works again.
    let (status, body) = rig
        .served
        .api_text("POST", "/api/control/reset", None)
        .await;
    assert_eq!(status, 200, "{body}");
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_leaves_zero_velocity_high_cmds_as_the_last_packets() {
    let mut rig = pulling_rig();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
    rig.served.sigterm();
    let status = rig.served.wait_exit(Duration::from_secs(5)).expect("exits");
    assert!(status.success(), "{status:?}");
    std::thread::sleep(Duration::from_millis(50));
    let cmds = rig.robot.commands();
    let last_moving = cmds.iter().rposition(moving).expect("it walked");
    let after = cmds.len() - last_moving - 1;
    assert!(after >= 10, "only {after} zero commands at the end");
    assert!(
        cmds[last_moving + 1..]
            .iter()
            .all(|c| c.cmd.velocity_m_per_s == [0.0; 2])
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn estop_leaves_zero_velocity_high_cmds_as_the_last_packets() {
    let rig = pulling_rig();
    let mut ws = rig.telemetry().await;
    start_running(&rig.served).await;
    let _ = records_until(&mut ws, Duration::from_secs(5), walking).await;
    let (status, body) = rig
        .served
        .api_text("POST", "/api/control/estop", None)
        .await;
    assert_eq!(status, 200, "{body}");
    let sent = robot_sent(&rig).await;
    std::thread::sleep(Duration::from_millis(200));
    assert_only_zero_from(&rig, sent, "the e-stop reply", 50);
    let (_, state) = rig.served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "estopped");
}
