//! Status: the connection (and its reconnects), backend, control state,
//! link health, loop statistics and telemetry losses.

use egui::{Color32, RichText, Ui};

use crate::model::feed::FeedState;
use crate::state::Dashboard;

const WARN: Color32 = Color32::from_rgb(230, 160, 40);
const BAD: Color32 = Color32::from_rgb(230, 80, 60);
const GOOD: Color32 = Color32::from_rgb(80, 190, 90);

/// One line for the bottom bar.
pub fn status_line_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.horizontal_wrapped(|ui| {
        let colour = match s.feed.state {
            FeedState::Connected => GOOD,
            FeedState::Connecting { .. } => WARN,
            FeedState::Disconnected { .. } => BAD,
        };
        let link = s.feed.summary(s.now_s);
        ui.label(RichText::new(format!("telemetry {link}")).color(colour));
        s.probe.value("link", link);
        ui.separator();
        let backend = s
            .server
            .backend
            .clone()
            .or_else(|| s.feed.hello.as_ref().map(|h| h.backend.as_str().to_owned()))
            .unwrap_or_else(|| "?".into());
        ui.label(format!("backend {backend}"));
        ui.separator();
        let control = s
            .server
            .control
            .clone()
            .or_else(|| s.latest.as_ref().map(|r| r.control.as_str().to_owned()))
            .unwrap_or_else(|| "?".into());
        ui.label(format!("control {control}"));
        ui.separator();
        ui.label(format!("ticks {}", s.ticks_received));
        s.probe.value("ticks", s.ticks_received.to_string());
        ui.separator();
        let dropped = s.feed.dropped();
        let text = format!(
            "dropped {dropped} (server {}, here {})",
            s.feed.server_dropped, s.feed.local_dropped
        );
        ui.label(if dropped > 0 {
            RichText::new(text).color(WARN)
        } else {
            RichText::new(text)
        });
        if let Some(r) = &s.latest {
            if let Some(fault) = r.fault {
                // The wire name (snake_case), e.g. `sensor_stale`.
                let name = serde_json::to_value(fault)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default();
                ui.label(RichText::new(format!("fault: {name}")).color(BAD).strong());
            }
            if r.detached {
                ui.label(RichText::new("OBJECT DETACHED").color(BAD).strong());
            } else if r.barrier_violated {
                ui.label(RichText::new("barrier violated (f_m ≤ 0)").color(BAD));
            }
        }
        // A notice about a loss repeats the link state; show notices once
        // the link is back (e.g. "reconnected").
        if let Some(n) = s.feed.notice.as_ref().filter(|_| s.feed.is_connected()) {
            ui.separator();
            ui.label(RichText::new(n).italics());
        }
    });
}

/// The detailed status: link health and loop statistics from
/// `GET /api/state`, and the latest tick's link field.
pub fn status_details_ui(ui: &mut Ui, s: &Dashboard) {
    ui.heading("Status");
    egui::Grid::new("status_grid")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let rows = s
                .server
                .links
                .iter()
                .map(|(k, v)| (format!("link {k}"), v.clone()))
                .chain(
                    s.server
                        .loop_stats
                        .iter()
                        .map(|(k, v)| (format!("loop {k}"), v.clone())),
                );
            for (k, v) in rows {
                ui.label(k);
                ui.label(v);
                ui.end_row();
            }
            if let Some(r) = &s.latest {
                let sample = if r.sample_fresh { "fresh" } else { "held" };
                for (k, v) in [
                    ("tick robot link", r.robot_link.as_str()),
                    ("tick sensor link", r.sensor_link.as_str()),
                    ("tick sensor sample", sample),
                ] {
                    ui.label(k);
                    ui.label(v);
                    ui.end_row();
                }
            }
        });
}
