//! The recordings browser: the trials the server recorded,
//! newest first, each with its date, labels, metrics and whether it is
//! complete, and "Open" (review it) or "Compare as B" (overlay it on the
//! trial under review). Closed by default; opening it reads the listing
//! once, "Refresh" again.

use egui::{Color32, RichText, Ui};
use tandem_core::protocol::recordings::RecordingInfo;

use crate::model::recordings::Slot;
use crate::state::Dashboard;

const ERROR: Color32 = Color32::from_rgb(230, 80, 60);

/// Draws the section.
pub fn recordings_ui(ui: &mut Ui, s: &mut Dashboard) {
    let header = egui::CollapsingHeader::new("Recordings")
        .id_salt("recordings")
        .default_open(false)
        .show(ui, |ui| browser_ui(ui, s));
    s.probe.rect("recordings", header.header_response.rect);
}

fn browser_ui(ui: &mut Ui, s: &mut Dashboard) {
    if s.recordings.list.is_none() && !s.recordings.listing && s.recordings.error.is_none() {
        s.refresh_recordings();
    }
    ui.horizontal(|ui| {
        if ui
            .add_enabled(!s.recordings.listing, egui::Button::new("Refresh"))
            .clicked()
        {
            s.refresh_recordings();
            ui.ctx().request_repaint();
        }
        if s.recordings.listing || s.recordings.loading().next().is_some() {
            ui.spinner();
        }
    });
    if let Some(e) = &s.recordings.error {
        ui.label(RichText::new(e).color(ERROR));
    }
    let Some(list) = &s.recordings.list else {
        return;
    };
    if list.dir.is_none() {
        ui.weak("recording is off on the server");
    } else if list.recordings.is_empty() {
        ui.weak("no trials recorded yet");
    }
    let reviewing = s.review.is_some();
    let mut open = None;
    for info in list.recordings.iter().rev() {
        ui.separator();
        if let Some(slot) = entry_ui(ui, info, reviewing) {
            open = Some((info.name.clone(), slot));
        }
    }
    if let Some((name, slot)) = open {
        s.fetch_trial(&name, slot);
        // Draw again when the trial has come (the spinner keeps it going).
        ui.ctx().request_repaint();
    }
}

/// One trial; the slot it is to be opened in, if a button was clicked.
fn entry_ui(ui: &mut Ui, info: &RecordingInfo, reviewing: bool) -> Option<Slot> {
    ui.label(RichText::new(&info.name).strong());
    let mut facts = vec![date_of(&info.name).unwrap_or_default()];
    if let Some(l) = &info.labels {
        facts.extend(
            [&l.subject, &l.condition]
                .into_iter()
                .filter(|v| !v.is_empty())
                .cloned(),
        );
    }
    if !info.complete {
        facts.push("incomplete".into());
    }
    facts.retain(|f| !f.is_empty());
    ui.weak(facts.join(" · "));
    if let Some(m) = &info.metrics {
        let mut line = format!(
            "E {:.2} J · peak {:.1} N · {:.1} N·m",
            m.energy_j, m.peak_force_n, m.peak_moment_nm
        );
        if m.detached {
            line.push_str(" · detached");
        }
        ui.label(line);
    }
    let mut slot = None;
    ui.horizontal(|ui| {
        if ui.button("Open").on_hover_text(&info.name).clicked() {
            slot = Some(Slot::A);
        }
        let compare = ui
            .add_enabled(reviewing, egui::Button::new("Compare as B"))
            .on_disabled_hover_text("open a trial first");
        if compare.clicked() {
            slot = Some(Slot::B);
        }
    });
    slot
}

/// The start date of a trial from its name (`trial-YYYYMMDD-HHMMSS-NNN`):
/// `2026-12-16 23:10:27`.
#[must_use]
pub fn date_of(name: &str) -> Option<String> {
    let mut parts = name.strip_prefix("trial-")?.split('-');
    let (d, t) = (parts.next()?, parts.next()?);
    let digits = |s: &str, n| s.len() == n && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(d, 8) || !digits(t, 6) {
        return None;
    }
    Some(format!(
        "{}-{}-{} {}:{}:{}",
        &d[..4],
        &d[4..6],
        &d[6..],
        &t[..2],
        &t[2..4],
        &t[4..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_come_from_the_name() {
        assert_eq!(
            date_of("trial-20261216-231027-001").as_deref(),
            Some("2026-12-16 23:10:27")
        );
        assert_eq!(date_of("mine"), None);
        assert_eq!(date_of("trial-2026-x"), None);
    }
}
