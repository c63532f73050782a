//! The Drive panel: how to drive, the deadman and the drive's
//! state, the target against the commanded and the measured velocity, the
//! connection and its lease, and the speed. The keys themselves are read
//! by the app every frame (`App::drive`), folded or not.

use egui::{Color32, RichText, Ui};
use tandem_core::control::ControlMode;

use crate::api::DriveSocket;
use crate::model::drive::{CONSOLE_CHIRP, SPEED_RANGE, Session};
use crate::state::Dashboard;

/// Draws the panel.
pub fn drive_ui(ui: &mut Ui, s: &mut Dashboard) {
    egui::CollapsingHeader::new(RichText::new("Drive (manual)").heading())
        .id_salt("drive")
        .default_open(true)
        .show(ui, |ui| body(ui, s));
}

fn body(ui: &mut Ui, s: &mut Dashboard) {
    ui.label("Hold Shift (the deadman) and W/S forward/back, A/D left/right, Q/E turn. Release Shift and the robot stops. Space: E-STOP.");
    let pad = s.drive.gamepad.as_deref().map_or_else(
        || "gamepad: none".to_owned(),
        |name| {
            format!("gamepad: {name}: hold LB/RB or LT/RT, left stick drives, right stick turns")
        },
    );
    ui.small(pad);
    let (word, colour) = match &s.drive.session {
        Session::Off => ("deadman released".to_owned(), Color32::GRAY),
        Session::Entering { .. } => ("entering manual drive…".to_owned(), Color32::LIGHT_BLUE),
        Session::Driving => (
            "DRIVING: deadman held".to_owned(),
            Color32::from_rgb(90, 160, 255),
        ),
        Session::Stopped(why) => (
            format!("held, not driving: {why}"),
            Color32::from_rgb(255, 190, 90),
        ),
    };
    ui.label(RichText::new(word).color(colour).strong());
    calibration_ui(ui, s);
    ui.horizontal(|ui| {
        ui.label("speed");
        ui.add(
            egui::Slider::new(&mut s.drive.speed, SPEED_RANGE.0..=SPEED_RANGE.1)
                .fixed_decimals(1)
                .custom_formatter(|x, _| format!("{:.0}%", x * 100.0)),
        )
        .on_hover_text("of the drive's limits, at full key or stick");
    });
    let commanded = s
        .live
        .latest
        .filter(|r| r.control == ControlMode::Manual)
        .map(|r| r.v);
    egui::Grid::new("drive_velocities")
        .num_columns(4)
        .striped(true)
        .show(ui, |ui| {
            ui.label("");
            for h in ["v_x m/s", "v_y m/s", "ω rad/s"] {
                ui.small(h);
            }
            ui.end_row();
            for (name, v) in [
                ("target", s.drive.target),
                ("commanded", commanded),
                ("measured", s.drive.measured),
            ] {
                ui.label(name);
                for k in 0..3 {
                    ui.monospace(v.map_or("—".to_owned(), |v| format!("{:+.3}", v[k])));
                }
                ui.end_row();
            }
        });
    let link = &s.drive_link;
    let socket = match link.socket {
        DriveSocket::Closed => "closed",
        DriveSocket::Connecting => "connecting",
        DriveSocket::Open => "open",
    };
    let lease = link
        .hello
        .map_or(String::new(), |h| format!(", lease {} ms", h.lease_ms));
    ui.small(format!("link: {socket}{lease}, {} targets sent", link.sent));
    if let Some(lease) = s.server.reply.as_ref().map(|r| r.drive) {
        ui.small(format!(
            "server: {}, {} accepted, {} refused",
            if lease.held {
                "a console holds the drive"
            } else {
                "no console holds the drive"
            },
            lease.accepted,
            lease.refused
        ));
    }
    for line in [&link.refusal, &link.closed].into_iter().flatten() {
        ui.small(RichText::new(line).color(Color32::from_rgb(255, 190, 90)));
    }
}

/// The predictive BAP's calibration trial: armed, the held
/// deadman turns the robot on the spot in [`CONSOLE_CHIRP`] instead of
/// following the keys; the person holds the object still meanwhile.
fn calibration_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.checkbox(&mut s.drive.calibration, "calibration trial (predictive BAP)")
        .on_hover_text(format!(
            "while Shift is held the robot turns ±1° on the spot, {}–{} Hz over {:.0} s, and the keys do nothing; \
             the person holds the object still. Then fit the trial: tandem calibrate bap or POST /api/calibration/bap",
            CONSOLE_CHIRP.start_hz, CONSOLE_CHIRP.end_hz, CONSOLE_CHIRP.duration_s
        ));
    if let Some(t) = s.drive.calibration_s(s.now_s) {
        let line = if t < CONSOLE_CHIRP.duration_s {
            format!(
                "calibration trial: {t:.1} of {:.0} s, keep holding",
                CONSOLE_CHIRP.duration_s
            )
        } else {
            "calibration trial done: release Shift, then fit it (tandem calibrate bap)".to_owned()
        };
        ui.small(RichText::new(line).color(Color32::from_rgb(90, 160, 255)));
    }
}
