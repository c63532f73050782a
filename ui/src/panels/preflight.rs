//! The pre-flight panel (a robot backend): the Run button (the server
//! measures for about 3 s), the table of the server's checks — each with
//! its value, limit, pass / fail / skipped and hint — an override with a
//! reason for each check that did not pass (the sign check's too), why
//! Start is held while the pre-flight or the sign check holds it, and the
//! sign check itself ([`super::sign_check`]).

use egui::{Color32, RichText, Ui};
use tandem_core::protocol::preflight::CheckStatus;

use crate::model::preflight::Row;
use crate::state::Dashboard;

const PASS: Color32 = Color32::from_rgb(80, 190, 90);
const FAIL: Color32 = Color32::from_rgb(230, 80, 60);
const SKIP: Color32 = Color32::from_rgb(230, 160, 40);

/// Draws the panel; nothing on the simulator, which has no pre-flight.
pub fn preflight_ui(ui: &mut Ui, s: &mut Dashboard) {
    if !s.is_robot() {
        return;
    }
    egui::CollapsingHeader::new(RichText::new("Pre-flight").strong())
        .default_open(true)
        .show(ui, |ui| body(ui, s));
    ui.separator();
}

fn body(ui: &mut Ui, s: &mut Dashboard) {
    ui.horizontal(|ui| {
        let label = if s.preflight.running {
            "Measuring (about 3 s)…"
        } else {
            "Run pre-flight"
        };
        let r = ui
            .add_enabled(
                s.is_live() && !s.preflight.running,
                egui::Button::new(label),
            )
            .on_hover_text(
                "The server measures the robot link, the sensor, the calibration and the \
                 loop while the robot is sent only the stand command",
            );
        s.probe.rect("preflight_run", r.rect);
        if r.clicked() {
            s.run_preflight();
        }
        if let Some(report) = s.preflight.reply.as_ref().and_then(|r| r.report.as_ref()) {
            let (text, colour) = if report.ok {
                ("all passed".to_owned(), PASS)
            } else {
                let first = report.first_failed.as_deref().unwrap_or("?");
                (format!("first not passed: {first}"), FAIL)
            };
            ui.label(RichText::new(text).color(colour));
        }
    });
    if let Some(e) = &s.preflight.error {
        ui.label(RichText::new(e).color(FAIL));
    }
    let shadow = s.in_shadow().unwrap_or(false);
    let hold = s.preflight.start_hold(shadow);
    s.probe
        .value("preflight_hold", hold.clone().unwrap_or_default());
    if let Some(why) = &hold {
        ui.label(RichText::new(why).color(SKIP).strong());
    }
    let rows = s.preflight.rows();
    s.probe.value(
        "preflight",
        rows.iter()
            .map(|r| format!("{}={}", r.check.name, word(r)))
            .collect::<Vec<_>>()
            .join(" "),
    );
    if s.preflight.reply.is_none() {
        ui.label("Not run yet in this dashboard: the server holds Start until a run passes.");
    }
    for row in &rows {
        row_ui(ui, s, row);
    }
    ui.separator();
    super::sign_check::sign_check_ui(ui, s);
}

/// The row's status word: what the server said, or that it is overridden.
fn word(r: &Row) -> &'static str {
    match (r.overridden.is_some(), r.check.status) {
        (true, _) => "overridden",
        (false, CheckStatus::Pass) => "pass",
        (false, CheckStatus::Fail) => "fail",
        (false, CheckStatus::Skipped) => "skipped",
    }
}

fn row_ui(ui: &mut Ui, s: &mut Dashboard, row: &Row) {
    let c = &row.check;
    let colour = match (row.overridden.is_some(), c.status) {
        (true, _) => SKIP,
        (false, CheckStatus::Pass) => PASS,
        (false, CheckStatus::Fail) => FAIL,
        (false, CheckStatus::Skipped) => SKIP,
    };
    ui.horizontal(|ui| {
        ui.label(
            RichText::new(word(row).to_uppercase())
                .color(colour)
                .strong(),
        );
        ui.label(RichText::new(&c.name).strong().monospace());
    });
    ui.indent(("preflight_row", &c.name), |ui| {
        ui.label(format!("value: {}", c.value));
        ui.label(RichText::new(format!("limit: {}", c.limit)).weak());
        if !c.hint.is_empty() {
            ui.label(RichText::new(&c.hint).italics());
        }
        if let Some(reason) = &row.overridden {
            ui.label(RichText::new(format!("overridden: {reason}")).color(SKIP));
        }
        if row.may_override {
            ui.horizontal(|ui| {
                let reason = s.preflight.reasons.entry(c.name.clone()).or_default();
                let edit = egui::TextEdit::singleline(reason)
                    .hint_text("why it is safe to go on")
                    .desired_width(150.0);
                let r = ui.add(edit);
                // The browser test's handles: the last overridable row's.
                s.probe.rect("preflight_reason", r.rect);
                let b = ui
                    .add_enabled(s.is_live(), egui::Button::new("Override"))
                    .on_hover_text(
                        "Go on without this check; the reason is recorded in every later trial",
                    );
                s.probe.rect("preflight_override", b.rect);
                if b.clicked() {
                    s.override_check(&c.name);
                }
            });
        }
    });
}
