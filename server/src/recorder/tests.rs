//! The recorder end to end inside the process: records in, files out.

use std::time::Duration;

use tandem_core::control::ControlMode;
use tandem_core::logs::format::read_columns;

use tandem_core::params::Params;

use super::*;

fn rec(k: u64, control: ControlMode, vx: f64) -> TelemetryRecord {
    let t = k as f64 * 0.002;
    TelemetryRecord {
        seq: k,
        t,
        dt: 0.002,
        control,
        v: [vx, 0.0, 0.0],
        ..TelemetryRecord::default()
    }
}

fn setup(dir: &Path) -> RecorderSetup {
    RecorderSetup {
        dir: dir.to_path_buf(),
        backend: "sim",
        params: Params::default(),
        period_ns: 2_000_000,
        supervisor: tandem_core::control::SupervisorConfig::default(),
        labels: Arc::default(),
        calibration: None,
        health: Arc::new(super::RecorderHealth::new(super::OnFailure::Stop)),
        max_commands: super::DEFAULT_MAX_TRIAL_COMMANDS,
        preflight: Arc::default(),
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tandem-rec-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn a_trial_is_written_as_csv_mcap_and_events() {
    let dir = scratch("trial");
    let recorder = Recorder::spawn(setup(&dir), None).expect("spawn");
    let h = recorder.handle();
    let idle: Vec<_> = (0..5).map(|k| rec(k, ControlMode::Idle, 0.0)).collect();
    h.records(&idle);
    let running: Vec<_> = (5..505)
        .map(|k| rec(k, ControlMode::Running, 0.1))
        .collect();
    h.records(&running[..250]);
    std::thread::sleep(Duration::from_millis(50));
    // Applied before tick 255, the first of the next batch.
    h.command(tandem_core::trial::record::TimedCommand {
        seq: 255,
        cmd_seq: 1,
        command: tandem_core::trial::record::AppliedCommand::Params {
            params: Params {
                k2: 4.0,
                ..Params::default()
            },
        },
    });
    std::thread::sleep(Duration::from_millis(50));
    h.records(&running[250..]);
    h.records(&[
        rec(505, ControlMode::Idle, 0.05),
        rec(506, ControlMode::Idle, 0.0),
        rec(507, ControlMode::Idle, 0.0),
    ]);
    recorder.close();

    let list = list_recordings(&dir).expect("list");
    assert_eq!(list.len(), 1, "{list:?}");
    let name = &list[0].name;
    assert!(
        name.starts_with("trial-") && name.ends_with("-001"),
        "{name}"
    );
    assert_eq!(list[0].files.len(), 4);

    let csv = std::fs::read(dir.join(format!("{name}.csv"))).expect("csv");
    let table = read_columns(csv.as_slice(), &["time(sec)", "v_x(m/s)"]).expect("readable");
    // 500 running records and the two of the ramp down to zero.
    assert_eq!(table.rows.len(), 502);
    assert!(
        table.rows[0][0].abs() < f64::EPSILON,
        "time from the trial's start"
    );
    assert_eq!(table.rows[250][0].to_string(), "0.5", "exact grid times");

    let mcap = std::fs::read(dir.join(format!("{name}.mcap"))).expect("mcap");
    let summary = mcap::Summary::read(&mcap)
        .expect("summary")
        .expect("finished file has one");
    assert_eq!(
        summary.channels.len(),
        tandem_core::foxglove::channels::COUNT
    );
    let messages: Vec<_> = mcap::MessageStream::new(&mcap)
        .expect("stream")
        .collect::<Result<_, _>>()
        .expect("all");
    let on = |topics: &[&str]| {
        messages
            .iter()
            .filter(|m| topics.contains(&m.channel.topic.as_str()))
            .count()
    };
    assert_eq!(
        on(&tandem_core::foxglove::channels::signals::RECORD_TOPICS),
        502 * 5,
        "five channels per record"
    );
    assert_eq!(on(&["/events"]), 3, "three events");
    assert_eq!(on(&["/log"]), 3, "each event a log line too");
    let transforms = on(&["/tf"]);
    assert!(
        (100..=102).contains(&transforms),
        "two transforms every 10th tick: {transforms}"
    );
    assert!(
        (10..=11).contains(&on(&["/scene"])),
        "a scene every 50th tick"
    );
    let event = messages
        .iter()
        .filter(|m| m.channel.topic == "/events")
        .nth(1)
        .expect("event");
    let e: serde_json::Value = serde_json::from_slice(&event.data).expect("json");
    assert_eq!(
        (
            e["field"].as_str(),
            e["to"].as_str().and_then(|v| v.parse::<f64>().ok())
        ),
        (Some("k2"), Some(4.0))
    );

    let events = std::fs::read_to_string(dir.join(format!("{name}.events.jsonl"))).expect("events");
    let kinds: Vec<String> = events
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).expect("json")["kind"].to_string())
        .collect();
    assert_eq!(kinds, [r#""mode""#, r#""param""#, r#""mode""#]);
    let trial = read_trial_json(&dir.join(format!("{name}.trial.json"))).expect("trial.json");
    assert!(trial.complete);
    assert_eq!((trial.first_seq, trial.loop_stats.ticks), (5, 502));
    assert_eq!(trial.commands.len(), 1);
    assert_eq!(trial.commands[0].seq, 255);
    assert_eq!(trial.events.len(), 3);
    assert_eq!(trial.loop_stats.records_lost, 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_flushed_unfinished_trial_is_readable() {
    let dir = scratch("unfinished");
    std::fs::create_dir_all(&dir).expect("dir");
    let meta = TrialMeta {
        name: "t".into(),
        backend: "sim",
        kind: "admittance",
        shadow: false,
        params: Params::default(),
        start_unix_ns: 0,
        first_seq: 0,
        period_ns: 2_000_000,
    };
    let (mut trial, _) = Trial::create(&dir, &meta).expect("create");
    for k in 0..100 {
        trial
            .write(&rec(k, ControlMode::Running, 0.1))
            .expect("write");
    }
    trial.flush().expect("flush");
    // Dropped without finish(): as if the process were killed here.
    std::mem::forget(trial);
    let mcap = std::fs::read(dir.join("t.mcap")).expect("mcap");
    let got = mcap::MessageStream::new(&mcap)
        .expect("stream")
        .take_while(Result::is_ok)
        .count();
    // Five record channels a tick, two transforms every 10th, a scene
    // every 50th (the first tick, 0, is on both grids).
    assert_eq!(got, 500 + 10 * 2 + 2, "every flushed message recovers");
    let csv = std::fs::read(dir.join("t.csv")).expect("csv");
    assert_eq!(
        read_columns(csv.as_slice(), &["time(sec)"])
            .expect("csv")
            .rows
            .len(),
        100
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_recorders_on_one_directory_in_one_second_keep_both_trials() {
    // Two servers on one recordings directory (or a crash and restart within
    // a second) both name their first trial `trial-<second>-001`: the
    // second must take the next number, never truncate the first.
    let dir = scratch("two");
    let recorders = [
        Recorder::spawn(setup(&dir), None).expect("spawn a"),
        Recorder::spawn(setup(&dir), None).expect("spawn b"),
    ];
    let running: Vec<_> = (0..300)
        .map(|k| rec(k, ControlMode::Running, 0.1))
        .collect();
    let stop: Vec<_> = (300..303).map(|k| rec(k, ControlMode::Idle, 0.0)).collect();
    // Both trials open before either writes much, as two live servers do.
    for r in &recorders {
        r.handle().records(&running[..10]);
    }
    std::thread::sleep(Duration::from_millis(50));
    for r in &recorders {
        r.handle().records(&running[10..]);
        r.handle().records(&stop);
    }
    for r in recorders {
        r.close();
    }
    let list = list_recordings(&dir).expect("list");
    assert_eq!(list.len(), 2, "{list:?}");
    for info in &list {
        let csv = std::fs::read(dir.join(format!("{}.csv", info.name))).expect("csv");
        let table = read_columns(csv.as_slice(), &["time(sec)"]).expect("readable");
        assert_eq!(table.rows.len(), 301, "{}: every row, once", info.name);
        let mcap = std::fs::read(dir.join(format!("{}.mcap", info.name))).expect("mcap");
        assert!(
            mcap::Summary::read(&mcap).expect("mcap").is_some(),
            "{}: a finished MCAP",
            info.name
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
