//! The state banner under the control bar: the state in one large,
//! colour-coded word with what it means and what clears it, the simulated
//! person's line, and a reserved line for the last message, so that a
//! refusal never moves a button; in shadow mode a SHADOW badge.

use egui::{Color32, RichText, Ui};

use crate::model::banner::{BannerKind, automation_line, person_line};
use crate::state::Dashboard;

/// Height of the banner (points): fixed, whatever it says.
const HEIGHT: f32 = 46.0;
/// Width of the state word's box (points), the widest word's.
const WORD_W: f32 = 190.0;
/// Width of the SHADOW badge (points).
const SHADOW_W: f32 = 130.0;

/// The banner's colours: background and text.
#[must_use]
pub fn colours(kind: BannerKind) -> (Color32, Color32) {
    match kind {
        BannerKind::Running => (Color32::from_rgb(30, 140, 60), Color32::WHITE),
        BannerKind::Manual => (Color32::from_rgb(40, 90, 180), Color32::WHITE),
        BannerKind::Idle => (Color32::from_rgb(60, 70, 90), Color32::WHITE),
        BannerKind::Stopping => (Color32::from_rgb(220, 150, 20), Color32::BLACK),
        BannerKind::Estopped => (Color32::from_rgb(200, 20, 20), Color32::WHITE),
        BannerKind::Detached => (Color32::from_rgb(230, 90, 20), Color32::BLACK),
        BannerKind::Stale => (Color32::from_rgb(120, 110, 40), Color32::WHITE),
        BannerKind::Disconnected | BannerKind::NoToken => (
            Color32::from_rgb(90, 90, 90),
            Color32::from_rgb(255, 220, 220),
        ),
    }
}

/// Draws the banner.
pub fn banner_ui(ui: &mut Ui, s: &mut Dashboard) {
    let banner = s.banner();
    s.probe.value("banner", banner.kind.word());
    s.probe.value("live", banner.kind.is_live().to_string());
    let (fill, text) = colours(banner.kind);
    let width = ui.available_width();
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, HEIGHT), egui::Sense::hover());
    s.probe.rect("banner", rect);
    ui.painter().rect_filled(rect, 4.0, fill);
    let word_rect = egui::Rect::from_min_size(rect.min, egui::vec2(WORD_W, HEIGHT));
    ui.painter().text(
        word_rect.center(),
        egui::Align2::CENTER_CENTER,
        banner.kind.word(),
        egui::FontId::proportional(26.0),
        text,
    );
    // In shadow a badge at the right end, whatever the state: the robot
    // is sent only the stand command, so no motion on screen is real.
    let shadow = s.in_shadow() == Some(true);
    s.probe.value("banner_shadow", shadow.to_string());
    let badge_w = if shadow { SHADOW_W } else { 0.0 };
    if shadow {
        let badge =
            egui::Rect::from_min_max(egui::pos2(rect.max.x - SHADOW_W, rect.min.y), rect.max);
        ui.painter()
            .rect_filled(badge, 4.0, Color32::from_rgb(240, 190, 40));
        ui.painter().text(
            badge.center(),
            egui::Align2::CENTER_CENTER,
            "SHADOW",
            egui::FontId::proportional(22.0),
            Color32::BLACK,
        );
    }
    let rest = egui::Rect::from_min_max(
        egui::pos2(rect.min.x + WORD_W + 8.0, rect.min.y + 2.0),
        egui::pos2(rect.max.x - 6.0 - badge_w, rect.max.y - 2.0),
    );
    let mut child = ui.new_child(egui::UiBuilder::new().max_rect(rest));
    child.spacing_mut().item_spacing.y = 1.0;
    one_line(
        &mut child,
        RichText::new(&banner.detail).color(text).strong(),
    );
    let person = person_line(
        s.server.reply.as_ref().and_then(|r| r.sim.as_ref()),
        s.server.reply.as_ref().map(|r| r.control),
    );
    let automation = automation_line(s.server.reply.as_ref().map(|r| &r.automation));
    let recording = s
        .server
        .reply
        .as_ref()
        .and_then(|r| r.recording_failed.as_ref());
    s.probe.value(
        "recording",
        recording.map_or(String::new(), |why| format!("recording failed: {why}")),
    );
    let second = match (&s.last_error.text, automation, person) {
        // The last message, in the banner's own line: it moves nothing.
        (Some(e), _, _) if s.last_error.is_fresh(s.now_s) => RichText::new(format!("⚠ {e}"))
            .color(Color32::from_rgb(255, 235, 120))
            .strong(),
        // A recorder that cannot write: the trial stopped, starts refused.
        _ if recording.is_some() => RichText::new(format!(
            "recording failed: {}; starts are refused until it writes again",
            recording.map_or("", String::as_str)
        ))
        .color(Color32::from_rgb(255, 235, 120))
        .strong(),
        (_, Some(a), _) => RichText::new(a).color(text).strong(),
        (_, None, Some(p)) => RichText::new(p).color(text),
        _ => RichText::new(""),
    };
    one_line(&mut child, second);
    s.probe.value(
        "automation",
        automation_line(s.server.reply.as_ref().map(|r| &r.automation)).unwrap_or_default(),
    );
    s.probe.value(
        "person",
        person_line(
            s.server.reply.as_ref().and_then(|r| r.sim.as_ref()),
            s.server.reply.as_ref().map(|r| r.control),
        )
        .unwrap_or_default(),
    );
}

/// A label cut to one line (the whole text as its tooltip).
fn one_line(ui: &mut Ui, text: RichText) {
    let full = text.text().to_owned();
    let r = ui.add(egui::Label::new(text).truncate());
    if !full.is_empty() {
        r.on_hover_text(full);
    }
}
