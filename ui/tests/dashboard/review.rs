//! Review and compare: a recorded trial opened from the
//! server's listing or from a file shows over its whole length with its
//! event markers, plays at the chosen speed, scrubs, overlays a trial B
//! aligned at a chosen event, and "Back to live" restores the live view.
//!
//! The trials are made of core's simulator ticks (the translate scenario,
//! closed loop), with a parameter change and an e-stop stamped into the
//! records as the live loop records them, written with core's own trial
//! CSV writer, with a `NAME.trial.json` listing the same events.

// Exact on purpose: grid times and written values read back bit for bit.
#![allow(clippy::float_cmp)]

use egui_kittest::kittest::Queryable;
use tandem_core::control::{ControlMode, SupervisorConfig, SupervisorSnapshot};
use tandem_core::effort::EffortMetrics;
use tandem_core::params::Params;
use tandem_core::protocol::trial::TrialLabels;
use tandem_core::sim::{Scenario, ScenarioKind, run_scenario};
use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::log::TrialLogWriter;
use tandem_core::trial::record::{
    Software, TRIAL_FORMAT, TRIAL_VERSION, TrialLoopStats, TrialRecord,
};
use tandem_core::trial::recording::TrialEvent;
use tandem_ui::api::fake::synthetic_ticks;
use tandem_ui::model::review::MarkerKind;

use crate::support::{Rig, rig};

const PERIOD_NS: u64 = 2_000_000;

/// A recorded trial: `duration_s` of the simulated translate, `k1` changed
/// at `param_at_s`, e-stopped at `estop_at_s` (zero velocity after).
fn recorded(
    name: &str,
    duration_s: f64,
    param_at_s: f64,
    estop_at_s: f64,
) -> (String, TrialRecord) {
    let mut scenario = Scenario::new(ScenarioKind::Translate);
    scenario.duration_s = duration_s;
    let first_seq = 5000;
    let mut records = Vec::new();
    let mut energy_end = 0.0;
    run_scenario(&scenario, Params::default(), |row, _| {
        let k = records.len() as u64;
        let t = row.time_s;
        let estopped = t >= estop_at_s;
        let tick = &row.tick;
        records.push(TelemetryRecord {
            seq: first_seq + k,
            t: 100.0 + t,
            dt: tick.dt_s,
            v: if estopped { [0.0; 3] } else { tick.v },
            u_h: tick.u_h,
            f: tick.f,
            f_m: tick.f_m,
            w: tick.w,
            dw_dfm: tick.dw_dfm,
            f_v: tick.f_v,
            zeta: tick.zeta,
            power: tick.power_w,
            energy: tick.energy_j,
            pose: tick.pose,
            robot_pose: tick.pose,
            control: if estopped {
                ControlMode::Estopped
            } else {
                ControlMode::Running
            },
            params_seq: u64::from(t >= param_at_s),
            sample_fresh: true,
            ..TelemetryRecord::default()
        });
        energy_end = tick.energy_j;
    })
    .expect("the scenario runs");
    let mut csv = Vec::new();
    let mut w = TrialLogWriter::new(&mut csv, first_seq, PERIOD_NS).expect("header");
    for r in &records {
        w.write(r).expect("row");
    }
    drop(w);
    let event = |t: f64, kind: &str, field: &str, from: &str, to: &str| TrialEvent {
        field: field.into(),
        from: from.into(),
        to: to.into(),
        ..TrialEvent::new(first_seq + (t * 500.0).round() as u64, t, kind)
    };
    let record = TrialRecord {
        format: TRIAL_FORMAT.into(),
        version: TRIAL_VERSION,
        name: name.into(),
        kind: tandem_core::trial::record::TrialKind::Admittance,
        shadow: false,
        labels: TrialLabels {
            subject: "S07".into(),
            condition: "bap on".into(),
            notes: String::new(),
        },
        backend: "sim".into(),
        software: Software::default(),
        started_utc: "2026-12-16T23:10:27Z".into(),
        period_ns: PERIOD_NS,
        first_seq,
        params: Params::default(),
        params_seq: 0,
        supervisor: SupervisorConfig::default(),
        initial: SupervisorSnapshot::default(),
        commands: Vec::new(),
        events: vec![
            event(0.0, "start", "", "", ""),
            event(param_at_s, "param", "k1", "0.5", "0.8"),
            event(estop_at_s, "estop", "dashboard", "", "1"),
            event(estop_at_s, "mode", "", "running", "estopped"),
        ],
        scenario: None,
        sim_start: None,
        calibration: None,
        loop_stats: TrialLoopStats::default(),
        metrics: Some(EffortMetrics {
            energy_j: energy_end,
            peak_force_n: 12.5,
            ..EffortMetrics::default()
        }),
        complete: true,
        recording_failed: None,
    };
    (String::from_utf8(csv).expect("utf8"), record)
}

const A: &str = "trial-20261216-231027-001";
const B: &str = "trial-20261216-232000-002";

/// A dashboard whose server recorded A (3 s: k1 at 1 s, e-stop at 2 s) and
/// B (4 s: k1 at 0.6 s, e-stop at 3.2 s), the browser open and listed.
fn rig_with_trials() -> Rig {
    let rig = rig();
    let (csv, record) = recorded(A, 3.0, 1.0, 2.0);
    rig.server.add_recording(A, csv, Some(record));
    let (csv, record) = recorded(B, 4.0, 0.6, 3.2);
    rig.server.add_recording(B, csv, Some(record));
    let mut rig = rig;
    rig.harness.get_by_label("Recordings").click();
    rig.harness.run();
    rig
}

/// The "Open" (or "Compare as B") button of trial `name`: the browser
/// lists the newest first, B then A.
fn click_nth(rig: &mut Rig, label: &str, name: &str) {
    let index = usize::from(name == A);
    // The browser is at the bottom of the left panel's scroll area.
    for scroll in [true, false] {
        let node = rig
            .harness
            .get_all_by_label(label)
            .nth(index)
            .expect("the button");
        if scroll {
            node.scroll_to_me();
        } else {
            node.click();
        }
        rig.harness.run();
    }
    rig.harness.run();
}

#[test]
fn a_recorded_trial_opens_over_its_whole_length_with_its_markers() {
    let mut rig = rig_with_trials();
    rig.harness
        .get_by_label("2026-12-16 23:10:27 · S07 · bap on");
    click_nth(&mut rig, "Open", A);
    let s = &rig.harness.state().state;
    let review = s.review.as_ref().expect("under review");
    assert_eq!(review.a.name, A);
    assert_eq!(review.a.records.len(), 1500);
    // The plots draw the trial, over all of it, on its own time axis.
    let (first, last) = s.plot_history().time_range().expect("rows");
    assert_eq!((first, last), (0.0, 2.998));
    assert_eq!(s.plot_range(), (0.0, 2.998));
    assert!(!s.window.live);
    // "Live" in review fits the whole trial again, not the live stream.
    rig.harness.get_by_label("Live").click();
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert!(s.window.live);
    assert_eq!(s.plot_range(), (0.0, 2.998));
    let marks: Vec<(f64, MarkerKind, &str)> = s
        .plot_markers()
        .iter()
        .map(|m| (m.t, m.kind, m.label.as_str()))
        .collect();
    assert_eq!(
        marks,
        [
            (0.0, MarkerKind::Other, "start"),
            (1.0, MarkerKind::Param, "k1: 0.5 -> 0.8"),
            (2.0, MarkerKind::Estop, "e-stop #1 (dashboard)"),
            (2.0, MarkerKind::Mode, "mode: running -> estopped"),
        ]
    );
    assert_eq!(s.playhead_s(), Some(0.0));
    assert_eq!(s.shown_record().map(|r| r.t), Some(0.0));
    assert!(s.shown_path().len() > 10, "the robot's path over the trial");
    let probe = s.probe.to_json();
    assert!(probe.contains(r#""view":"review""#), "{probe}");
    assert!(probe.contains(&format!(r#""trial":"{A}""#)), "{probe}");
    rig.harness.get_by_label(&format!("Reviewing {A}"));
    // Live telemetry goes on into the live history underneath.
    rig.feed.push_ticks(synthetic_ticks(0.0, 500), 0);
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert_eq!(s.live.history.span().len(), 500);
    assert_eq!(s.plot_history().time_range(), Some((0.0, 2.998)));
    // Space is still the E-STOP key.
    rig.server.clear_sent();
    rig.harness.key_press(egui::Key::Space);
    rig.harness.run();
    assert_eq!(rig.server.control(), "estop");
}

#[test]
fn play_advances_at_the_chosen_speed_and_a_scrub_moves_the_shown_record() {
    let mut rig = rig_with_trials();
    click_nth(&mut rig, "Open", A);
    rig.harness.get_by_label("2×").click();
    rig.harness.get_by_label("Play").click();
    // Playing keeps repainting: step, not run.
    rig.harness.run_steps(2);
    let (p0, t0) = {
        let r = rig.harness.state().state.review.as_ref().expect("review");
        assert!(r.playing && (r.speed - 2.0).abs() < 1e-12);
        (
            r.playhead_s,
            r.last_advance_s.expect("playing notes the time"),
        )
    };
    rig.harness.input_mut().time = Some(t0 + 0.5);
    rig.harness.step();
    let s = &rig.harness.state().state;
    let p1 = s.playhead_s().expect("review");
    assert!(
        (p1 - p0 - 1.0).abs() < 1e-9,
        "0.5 s at 2× is 1 s: {p0} → {p1}"
    );
    rig.harness.get_by_label("Pause").click();
    rig.harness.step();
    rig.harness.run();
    let paused = rig.harness.state().state.playhead_s();
    rig.harness.run();
    assert_eq!(rig.harness.state().state.playhead_s(), paused, "paused");
    // A scrub (the slider) moves the record the top-down view shows.
    rig.harness
        .get_by_role_and_label(egui::accesskit::Role::Slider, "t (s)")
        .set_value_accesskit(2.5);
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert_eq!(s.playhead_s(), Some(2.5));
    let shown = s.shown_record().expect("a record");
    assert_eq!(shown.t, 2.5);
    assert_eq!(shown.control, ControlMode::Estopped);
    assert_eq!(shown.v, [0.0; 3]);
}

#[test]
fn b_overlays_a_aligned_at_a_chosen_event_and_back_to_live_restores_live() {
    let mut rig = rig_with_trials();
    click_nth(&mut rig, "Open", A);
    click_nth(&mut rig, "Compare as B", B);
    {
        let s = &rig.harness.state().state;
        let (b, offset) = s.plot_overlay().expect("B overlaid");
        assert_eq!(offset, 0.0, "aligned at the start");
        assert_eq!(b.time_range(), Some((0.0, 3.998)));
        assert_eq!(s.plot_history().time_range(), Some((0.0, 2.998)), "A stays");
    }
    rig.harness.get_by_label(&format!("B: {B}"));
    // Align at A's e-stop (2.0 s): B's e-stop (3.2 s) moves onto it.
    rig.harness.get_by_label("aligned at").click();
    rig.harness.run();
    rig.harness
        .get_by_label("2.000 s e-stop: e-stop #1 (dashboard)")
        .click();
    rig.harness.run();
    let offset = rig.harness.state().state.plot_overlay().expect("B").1;
    assert!((offset - (2.0 - 3.2)).abs() < 1e-9, "{offset}");
    // At A's parameter change (1.0 s) and B's (0.6 s).
    rig.harness.get_by_label("aligned at").click();
    rig.harness.run();
    rig.harness
        .get_by_label("1.000 s parameter: k1: 0.5 -> 0.8")
        .click();
    rig.harness.run();
    let offset = rig.harness.state().state.plot_overlay().expect("B").1;
    assert!((offset - 0.4).abs() < 1e-9, "{offset}");
    // The review bar, B aligned, the markers (`UPDATE_SNAPSHOTS=1`
    // rewrites it; the plots draw B and the markers as the plots file has
    // it).
    rig.harness.snapshot("review_with_b");
    rig.harness.get_by_label("Clear B").click();
    rig.harness.run();
    assert!(rig.harness.state().state.plot_overlay().is_none());
    // Back to live: the live history and window again.
    rig.feed.push_ticks(synthetic_ticks(0.0, 1000), 0);
    rig.harness.get_by_label("Back to live").click();
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert!(s.review.is_none() && s.window.live);
    assert_eq!(s.plot_history().time_range(), Some((0.0, 1.998)));
    assert!(s.plot_markers().is_empty() && s.playhead_s().is_none());
    assert!(s.probe.to_json().contains(r#""view":"live""#));
}

#[test]
fn a_trial_file_opens_without_a_server() {
    let dir = std::env::temp_dir().join(format!("tandem-review-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let (csv, record) = recorded(A, 2.0, 0.5, 1.5);
    std::fs::write(dir.join(format!("{A}.csv")), csv).expect("csv");
    std::fs::write(
        dir.join(format!("{A}.trial.json")),
        serde_json::to_string(&record).expect("json"),
    )
    .expect("trial json");
    let loaded =
        tandem_ui::model::trial_file::load_file(&dir.join(format!("{A}.csv"))).expect("opens");
    std::fs::remove_dir_all(&dir).ok();
    // No server: every request fails, the feed never opens.
    let server = tandem_ui::api::fake::FakeServer::new();
    server.set_reachable(false);
    let feed = tandem_ui::api::fake::FakeFeed::default();
    let mut app = tandem_ui::App::new(Box::new(server.api()), Box::new(feed), 60.0);
    app.open_loaded(loaded);
    let mut harness = egui_kittest::Harness::builder()
        .with_size(crate::support::SIZE)
        .build_ui_state(
            |ui, app: &mut tandem_ui::App| {
                app.logic(ui.ctx());
                app.ui(ui);
            },
            app,
        );
    harness.run();
    let s = &harness.state().state;
    assert!(!s.live.feed.is_connected());
    assert_eq!(s.plot_history().time_range(), Some((0.0, 1.998)));
    let kinds: Vec<MarkerKind> = s.plot_markers().iter().map(|m| m.kind).collect();
    assert!(kinds.contains(&MarkerKind::Param) && kinds.contains(&MarkerKind::Estop));
    harness.get_by_label(&format!("Reviewing {A}"));
}
