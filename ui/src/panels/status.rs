//! Status: the connection (and its reconnects), backend, control state,
//! link health, the held sample's and the robot state's ages, the
//! robot's measured lag against τ̂ (its warning in the bottom line too),
//! loop statistics and telemetry losses.

use egui::{Color32, RichText, Ui};

use crate::model::feed::FeedState;
use crate::model::server_state::{age_text, lag_line};
use crate::state::Dashboard;

const WARN: Color32 = Color32::from_rgb(230, 160, 40);
const BAD: Color32 = Color32::from_rgb(230, 80, 60);
const GOOD: Color32 = Color32::from_rgb(80, 190, 90);

/// One line for the bottom bar (one line always: the notice is cut to
/// fit, so the plots above never move).
pub fn status_line_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.horizontal(|ui| {
        let colour = match s.live.feed.state {
            FeedState::Connected => GOOD,
            FeedState::Connecting { .. } => WARN,
            FeedState::Disconnected { .. } => BAD,
        };
        let link = s.live.feed.summary(s.now_s);
        ui.label(RichText::new(format!("telemetry {link}")).color(colour));
        s.probe.value("link", link);
        ui.separator();
        let backend = s
            .server
            .backend
            .clone()
            .or_else(|| {
                s.live
                    .feed
                    .hello
                    .as_ref()
                    .map(|h| h.backend.as_str().to_owned())
            })
            .unwrap_or_else(|| "?".into());
        ui.label(format!("backend {backend}"));
        ui.separator();
        // The newest record first: the poll is up to a second old.
        let control = s
            .live
            .latest
            .as_ref()
            .map(|r| r.control.as_str().to_owned())
            .or_else(|| s.server.control.clone())
            .unwrap_or_else(|| "?".into());
        ui.label(format!("control {control}"));
        ui.separator();
        ui.label(format!("ticks {}", s.live.ticks_received));
        s.probe.value("ticks", s.live.ticks_received.to_string());
        ui.separator();
        let dropped = s.live.feed.dropped();
        let text = format!(
            "dropped {dropped} (server {}, here {})",
            s.live.feed.server_dropped, s.live.feed.local_dropped
        );
        ui.label(if dropped > 0 {
            RichText::new(text).color(WARN)
        } else {
            RichText::new(text)
        });
        if let Some(r) = &s.live.latest {
            if let Some(fault) = r.fault {
                // The wire name (snake_case), e.g. `sensor_stale`.
                let name = serde_json::to_value(fault)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default();
                ui.label(RichText::new(format!("fault: {name}")).color(BAD).strong());
            }
            if let Some(lag) = s.server.reply.as_ref().map(|x| &x.lag)
                && lag.warning.is_some()
            {
                let (text, _) = lag_line(lag);
                s.probe.value("lag_warning", text.clone());
                ui.label(RichText::new(format!("lag: {text}")).color(WARN).strong());
            }
            if r.detached {
                ui.label(RichText::new("OBJECT DETACHED").color(BAD).strong());
            } else if r.barrier_violated {
                ui.label(RichText::new("barrier violated (f_m ≤ 0)").color(BAD));
            }
        }
        // A notice about a loss repeats the link state; show notices once
        // the link is back (e.g. "reconnected").
        if let Some(n) = s
            .live
            .feed
            .notice
            .as_ref()
            .filter(|_| s.live.feed.is_connected())
        {
            ui.separator();
            ui.add(egui::Label::new(RichText::new(n).italics()).truncate());
        }
    });
}

/// The detailed status: link health first and coloured, the loop as a
/// short summary (lateness p99/max, overruns), then every figure of
/// `GET /api/state` folded. When the state is not fresh every row is
/// greyed and says how old it is.
pub fn status_details_ui(ui: &mut Ui, s: &Dashboard) {
    ui.heading("Status");
    let live = s.is_live();
    if !live {
        let age = s.telemetry_age_s().map_or("never heard".to_owned(), |a| {
            format!("last heard {a:.0} s ago")
        });
        ui.label(RichText::new(format!("STALE: {age}")).color(WARN).strong());
    }
    let paint = |text: String, colour: Color32| {
        RichText::new(text).color(if live { colour } else { Color32::GRAY })
    };
    egui::Grid::new("status_links")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let r = s.live.latest.as_ref();
            let robot = r
                .map(|r| r.robot_link)
                .or(s.server.reply.as_ref().map(|x| x.links.robot));
            let sensor =
                r.map(|r| r.sensor_link)
                    .or(s.server.reply.as_ref().map(|x| x.links.sensor));
            for (name, status) in [("robot link", robot), ("sensor link", sensor)] {
                ui.label(RichText::new(name).strong());
                let text = status.map_or("?", |l| l.as_str()).to_owned();
                ui.label(paint(text, link_colour(status)));
                ui.end_row();
            }
            if let Some(r) = r {
                ui.label(RichText::new("sensor sample").strong());
                let (text, colour) = if r.sample_fresh {
                    ("fresh", GOOD)
                } else {
                    ("held", Color32::LIGHT_GRAY)
                };
                ui.label(paint(text.to_owned(), colour));
                ui.end_row();
                // How old what the tick acted on was (docs/hardware.md).
                for (name, age) in [("sample age", r.sample_age), ("state age", r.state_age)] {
                    ui.label(RichText::new(name).strong());
                    ui.label(paint(age_text(age), Color32::LIGHT_GRAY));
                    ui.end_row();
                }
            }
        });
    if let Some(reply) = &s.server.reply {
        let (text, warn) = lag_line(&reply.lag);
        ui.label(paint(text, if warn { WARN } else { Color32::LIGHT_GRAY }));
        let st = &reply.loop_stats.stats;
        let over = if st.overruns > 0 { WARN } else { GOOD };
        ui.label(paint(
            format!(
                "loop: lateness p99 {:.0} µs, max {:.0} µs; overruns {}",
                st.lateness.p99_us, st.lateness.max_us, st.overruns
            ),
            over,
        ));
    }
    egui::CollapsingHeader::new("All loop figures")
        .default_open(false)
        .show(ui, |ui| {
            egui::Grid::new("status_grid")
                .num_columns(2)
                .striped(true)
                .show(ui, |ui| {
                    for (k, v) in &s.server.loop_stats {
                        ui.label(k);
                        ui.label(paint(v.clone(), Color32::LIGHT_GRAY));
                        ui.end_row();
                    }
                });
        });
}

/// Automation's arming, where the backend needs it (the robot): a script
/// (the automation token) starts the controller only while the operator
/// has armed it here, and every e-stop disarms it.
pub fn automation_ui(ui: &mut Ui, s: &mut Dashboard) {
    let Some(a) = s.server.reply.as_ref().map(|r| r.automation) else {
        return;
    };
    if !a.required {
        return;
    }
    ui.horizontal(|ui| {
        let (word, colour) = if a.armed {
            ("automation: armed", WARN)
        } else {
            ("automation: disarmed", Color32::LIGHT_GRAY)
        };
        ui.label(RichText::new(word).color(colour).strong());
        let label = if a.armed { "Disarm" } else { "Arm" };
        let tip = if a.armed {
            "scripts may start the robot until the next e-stop: disarm to stop that"
        } else {
            "let scripts (the automation token) start the controller until the next e-stop"
        };
        let r = ui
            .add_enabled(s.is_live(), egui::Button::new(label))
            .on_hover_text(tip);
        s.probe.rect("automation", r.rect);
        if r.clicked() {
            s.outbox.push(crate::api::Request::Automation(!a.armed));
        }
    });
    ui.separator();
}

fn link_colour(status: Option<tandem_core::control::LinkStatus>) -> Color32 {
    use tandem_core::control::LinkStatus;
    match status {
        Some(LinkStatus::Ok) => GOOD,
        Some(LinkStatus::Stale) => WARN,
        Some(LinkStatus::Down) | None => BAD,
    }
}
