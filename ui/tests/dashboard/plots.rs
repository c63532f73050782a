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
    assert_eq!(s.live.ticks_received, 2500);
    assert_eq!(s.live.history.span().len(), 2500);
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
    assert_eq!(s.live.history.span().len(), 2000);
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

/// A value the dashboard published in its probe.
fn probe_value(rig: &crate::support::Rig, name: &str) -> String {
    let json: serde_json::Value =
        serde_json::from_str(&rig.harness.state().state.probe.to_json()).expect("probe JSON");
    json["values"][name].as_str().unwrap_or_default().to_owned()
}

/// The rect of a probed widget.
fn probe_rect(rig: &crate::support::Rig, name: &str) -> egui::Rect {
    let s = &rig.harness.state().state;
    s.probe
        .get(name)
        .unwrap_or_else(|| panic!("{name} not drawn"))
}

/// Hovers the middle of the forces plot and checks that the headers show
/// the history's sample nearest the time under the pointer, and publish it.
fn hover_shows_the_sample_there(rig: &mut crate::support::Rig) {
    let frame = probe_rect(rig, "plot_forces_frame");
    rig.harness.hover_at(frame.center());
    rig.harness.run();
    let t = rig
        .harness
        .state()
        .state
        .plots
        .cursor_t
        .expect("a cursor time");
    let (start, end) = rig.harness.state().state.plot_range();
    assert!(t > start && t < end, "{t} in {start}..{end}");
    let published: f64 = probe_value(rig, "readout_t").parse().expect("readout_t");
    assert!((published - t).abs() < 1e-3, "{published} vs {t}");
    let s = &rig.harness.state().state;
    let h = s.plot_history();
    let i = h.nearest(t).expect("a sample");
    assert!(
        (h.times().at(i) - t).abs() <= 0.001 + 1e-9,
        "the nearest sample"
    );
    for sig in [Signal::F1, Signal::Zeta, Signal::Omega] {
        let want = format!("{} {:.2}", sig.label(), h.series(sig.index()).at(i));
        rig.harness.get_by_label(&want);
    }
    rig.harness
        .get_by_label_contains(&format!("cursor t = {t:.3} s"));
}

#[test]
fn the_cursor_readout_shows_every_series_at_the_cursor_live_and_paused() {
    let mut rig = rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 5000), 0);
    rig.harness.run();
    hover_shows_the_sample_there(&mut rig);
    // Off the plots the headers go back to the newest values.
    rig.harness.hover_at(egui::pos2(2.0, 2.0));
    rig.harness.run();
    assert_eq!(rig.harness.state().state.plots.cursor_t, None);
    assert_eq!(probe_value(&rig, "readout_t"), "");
    let last = synthetic_ticks(9.998, 1).remove(0);
    rig.harness
        .get_by_label(&format!("f_1 {:.2}", last.f[0] as f32));
    // Paused, with newer data arriving, the readout still reads the plot.
    rig.harness.get_by_label("Pause").click();
    rig.harness.run();
    rig.feed.push_ticks(synthetic_ticks(10.0, 500), 0);
    rig.harness.run();
    hover_shows_the_sample_there(&mut rig);
}

#[test]
fn a_legend_click_hides_the_series_and_another_shows_it() {
    let mut rig = rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 2000), 0);
    rig.harness.run();
    assert!(
        !rig.harness
            .state()
            .state
            .reducer
            .points(Signal::F2.index())
            .is_empty()
    );
    rig.harness.get_by_label_contains("f_2 ").click();
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert!(s.plots.hidden.contains(&Signal::F2));
    assert!(s.reducer.points(Signal::F2.index()).is_empty(), "not drawn");
    assert!(
        !s.reducer.points(Signal::F1.index()).is_empty(),
        "the rest is"
    );
    rig.harness.get_by_label_contains("f_2 ").click();
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert!(s.plots.hidden.is_empty());
    assert!(
        !s.reducer.points(Signal::F2.index()).is_empty(),
        "drawn again"
    );
}

#[test]
fn left_edges_line_up_and_the_time_labels_clear_the_status_bar() {
    let mut rig = rig();
    // Values of very different widths: forces of hundreds, tiny ζ.
    let mut ticks = synthetic_ticks(0.0, 3000);
    for t in &mut ticks {
        t.f[0] *= 40.0;
        t.zeta = 1e-9 * t.t;
    }
    rig.feed.push_ticks(ticks, 0);
    rig.harness.run();
    // Two extra plots too, to fill the height.
    for extra in ["Potential W (J)", "Controller pose (m, rad)"] {
        rig.harness.get_by_label("Signals…").click();
        rig.harness.run();
        rig.harness.get_by_label(extra).click();
        rig.harness.run();
    }
    let s = &rig.harness.state().state;
    let shown: Vec<_> = s.plots.shown().collect();
    assert_eq!(shown.len(), 9);
    let area = probe_rect(&rig, "plots_area");
    for column in 0..2 {
        let lefts: Vec<f32> = (column..shown.len())
            .step_by(2)
            .map(|i| probe_rect(&rig, shown[i].frame_id()).min.x)
            .collect();
        let spread = lefts.iter().copied().fold(f32::MIN, f32::max)
            - lefts.iter().copied().fold(f32::MAX, f32::min);
        assert!(spread < 0.5, "column {column}: left edges {lefts:?}");
    }
    for id in &shown {
        let r = probe_rect(&rig, id.id());
        assert!(
            r.max.y <= area.max.y + 0.5,
            "{id:?} at {r:?} below {area:?}"
        );
    }
}

#[test]
fn the_default_layout_is_the_seven_paper_plots() {
    let mut rig = rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 500), 0);
    rig.harness.run();
    let s = &rig.harness.state().state;
    assert_eq!(s.plots.shown().count(), 7);
    assert!(s.probe.get("plot_w").is_none());
    assert!(
        s.reducer.points(Signal::W.index()).is_empty(),
        "not reduced"
    );
}

/// A dashboard reviewing trial A (two markers, the playhead at 2 s) with
/// trial B overlaid 0.5 s later, B's f_1 100 N above A's.
fn review_rig() -> crate::support::Rig {
    use tandem_ui::model::review::{LoadedTrial, Marker, MarkerKind, Review};
    let mut rig = rig();
    let a = LoadedTrial::new(
        "a",
        synthetic_ticks(0.0, 3000),
        vec![
            Marker {
                t: 1.0,
                kind: MarkerKind::Param,
                label: "k1: 0.5 → 0.8".into(),
            },
            Marker {
                t: 4.0,
                kind: MarkerKind::Estop,
                label: "e-stop".into(),
            },
        ],
    );
    let mut b_ticks = synthetic_ticks(0.0, 3000);
    for t in &mut b_ticks {
        t.f[0] += 100.0;
    }
    let b = LoadedTrial::new("b", b_ticks, Vec::new());
    {
        let s = &mut rig.harness.state_mut().state;
        let mut review = Review::new(a);
        review.b = Some(b);
        review.b_offset_s = 0.5;
        review.playhead_s = 2.0;
        s.review = Some(review);
        s.window.live = false;
        s.window.frozen = (0.0, 6.0);
    }
    rig.harness.run();
    rig
}

#[test]
fn review_draws_the_overlay_markers_and_b_in_the_readout() {
    let mut rig = review_rig();
    let s = &rig.harness.state().state;
    let b_points = s.plots.overlay_reducer.points(Signal::F1.index());
    assert!(!b_points.is_empty(), "B is reduced");
    assert!(b_points.iter().all(|p| p.y > 50.0), "B's own data");
    assert_eq!(probe_value(&rig, "plot_markers"), "2");
    // The readout gives A's and B's values at the cursor (B shifted).
    let frame = probe_rect(&rig, "plot_forces_frame");
    rig.harness.hover_at(frame.center());
    rig.harness.run();
    let s = &rig.harness.state().state;
    let t = s.plots.cursor_t.expect("a cursor time");
    let (bh, offset) = s.plot_overlay().expect("an overlay");
    let j = bh.nearest(t - offset).expect("a B sample");
    let b_value = bh.series(Signal::F1.index()).at(j);
    let i = s.plot_history().nearest(t).expect("an A sample");
    let a_value = s.plot_history().series(Signal::F1.index()).at(i);
    rig.harness
        .get_by_label(&format!("f_1 {a_value:.2} (B {b_value:.2})"));
}

/// The review as drawn: B dashed and faded, the markers, the playhead, the
/// cursor readout. `UPDATE_SNAPSHOTS=1` rewrites it.
#[test]
fn review_overlay_snapshot() {
    let mut rig = review_rig();
    let frame = probe_rect(&rig, "plot_bap_frame");
    rig.harness.hover_at(frame.center());
    rig.harness.run();
    rig.harness.snapshot("plots_review_overlay");
}

#[test]
fn a_plot_can_keep_a_fixed_y_range() {
    use tandem_ui::model::plot_prefs::PlotId;
    let mut rig = rig();
    rig.feed.push_ticks(synthetic_ticks(0.0, 500), 0);
    rig.harness.run();
    assert_eq!(
        rig.harness.state().state.plots.fixed_range(PlotId::Zeta),
        None
    );
    // One plot's "y" menu.
    let menus: Vec<_> = rig.harness.get_all_by_label("y").collect();
    assert_eq!(menus.len(), 7, "one per plot");
    menus[3].click();
    rig.harness.run();
    rig.harness.get_by_label("Fixed y range").click();
    rig.harness.run();
    let s = &rig.harness.state().state;
    let fixed: Vec<PlotId> = PlotId::ALL
        .into_iter()
        .filter(|p| s.plots.fixed_range(*p).is_some())
        .collect();
    assert_eq!(fixed.len(), 1, "that plot alone: {:?}", s.plots.fixed);
    assert_eq!(s.plots.fixed_range(fixed[0]), Some((-1.0, 1.0)));
    rig.harness.get_by_label("y fixed");
}
