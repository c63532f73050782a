//! Fed telemetry reaches the history, the decimated plot series and the
//! headers; drops and reconnects are counted and told.

use egui_kittest::kittest::Queryable;
use tandem_ui::api::FeedEvent;
use tandem_ui::api::fake::synthetic_ticks;
use tandem_ui::model::Signal;
use tandem_ui::model::telemetry::TickRecord;

use crate::support::rig;

#[test]
fn plots_contain_the_fed_data() {
    let mut rig = rig();
    let mut ticks = synthetic_ticks(0.0, 2500);
    // A single-tick spike that decimation must keep.
    ticks[1200].f[2] = -44.0;
    rig.feed.push_ticks(ticks, 0);
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert_eq!(s.ticks_received, 2500);
    assert_eq!(s.history.span().len(), 2500);
    let f3 = s.reducer.points(Signal::F3.index());
    assert!(!f3.is_empty());
    let lowest = f3.iter().map(|p| p.y).fold(f64::MAX, f64::min);
    assert!((lowest + 44.0).abs() < 1e-3, "the spike is drawn: {lowest}");
    let (start, end) = s.plot_range();
    assert!((end - 4.998).abs() < 1e-9 && (end - start - 10.0).abs() < 1e-9);
    for p in [Signal::F1, Signal::FM, Signal::Energy, Signal::Omega] {
        let pts = s.reducer.points(p.index());
        assert!(pts.iter().all(|q| q.x >= start - 0.01 && q.x <= end + 0.01));
    }
    // The headers show the newest values (t = 4.998 s).
    let last = synthetic_ticks(4.998, 1).remove(0);
    rig.harness
        .get_by_label(&format!("E {:.2}", last.energy as f32));
}

#[test]
fn pause_freezes_the_window_while_recording_goes_on() {
    let mut rig = rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 1000), 0);
    rig.harness.run();
    rig.harness.get_by_label("Pause").click();
    rig.harness.run();
    let frozen = rig.harness.state().state.plot_range();
    rig.feed.push_ticks(synthetic_ticks(2.0, 1000), 0);
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert_eq!(s.plot_range(), frozen);
    assert_eq!(s.history.span().len(), 2000);
    rig.harness.get_by_label("Live").click();
    rig.harness.run();
    let (_, end) = rig.harness.state().state.plot_range();
    assert!((end - 3.998).abs() < 1e-9);
}

#[test]
fn drops_and_reconnects_are_counted_and_told() {
    let mut rig = rig();
    rig.feed.push_ticks(vec![TickRecord::default()], 7);
    rig.feed.push(FeedEvent::LocalDrop(2));
    rig.feed.push(FeedEvent::Closed {
        reason: "connection lost".into(),
        retry_in_s: 0.5,
    });
    rig.harness.run();
    rig.harness.get_by_label("dropped 9 (server 7, here 2)");
    rig.harness
        .get_by_label_contains("telemetry disconnected (connection lost)");
    rig.feed.push(FeedEvent::Connecting { attempt: 2 });
    rig.feed.push(FeedEvent::Opened);
    rig.harness.run();
    rig.harness.get_by_label("telemetry connected");
    rig.harness.get_by_label("reconnected to the server");
}

/// The server dies but the telemetry socket never says so (half-open TCP,
/// or a browser still delivering queued data): two unanswered state polls
/// make the app drop the socket and reconnect, and it says why.
#[test]
fn a_server_that_stops_answering_is_reconnected_though_the_socket_looks_open() {
    let mut rig = rig();
    rig.harness.run_steps(8);
    rig.harness.get_by_label("telemetry connected");
    assert!(rig.feed.reconnects().is_empty(), "a live server is trusted");

    rig.server.set_reachable(false);
    // One unanswered poll is not enough (a poll a second, 0.25 s a step).
    rig.harness.run_steps(5);
    assert!(
        rig.feed.reconnects().is_empty(),
        "{:?}",
        rig.feed.reconnects()
    );
    rig.harness.run_steps(4);
    let reasons = rig.feed.reconnects();
    assert_eq!(reasons.len(), 1, "{reasons:?}");
    assert!(reasons[0].contains("stopped answering"), "{reasons:?}");
    rig.harness
        .get_by_label_contains("telemetry disconnected (the server stopped answering");

    // It is back: the feed reconnects on its own and polls are answered.
    rig.server.set_reachable(true);
    rig.feed.push(FeedEvent::Connecting { attempt: 1 });
    rig.feed.push(FeedEvent::Opened);
    rig.harness.run_steps(12);
    rig.harness.get_by_label("telemetry connected");
    assert_eq!(
        rig.feed.reconnects().len(),
        1,
        "no reconnect while answered"
    );
}
