//! The barrier's calibration panel: the guided steps
//! ([`crate::model::calibration`]), each fit with its R² and spread, the
//! lag fit's fitted-versus-measured yaw rate, and the one Apply action.
//! The drives themselves are the Drive panel's (the deadman held): this
//! panel names the recorded trials and sends the fits.

use egui_plot::{Legend, Line, Plot, PlotPoints};

use crate::api::Request;
use crate::model::calibration::Step;
use crate::state::Dashboard;

/// The panel, closed by default.
pub fn calibration_ui(ui: &mut egui::Ui, s: &mut Dashboard) {
    egui::CollapsingHeader::new("Barrier calibration")
        .default_open(false)
        .show(ui, |ui| steps(ui, s));
}

fn steps(ui: &mut egui::Ui, s: &mut Dashboard) {
    let step = s.calibration.step();
    ui.label(
        "1. Lag: no object, the cup on a light plate (its vacuum held), a cleared space. \
         Hold Shift and turn with Q / E back and forth (about 1 s each way, \
         at least 4 reversals), then name the trial.",
    );
    ui.horizontal(|ui| {
        ui.label("lag trial");
        ui.text_edit_singleline(&mut s.calibration.lag_trial);
        if let Some(req) = s.calibration.fit_lag()
            && ui.button("Fit τ̂").clicked()
        {
            s.outbox.push(Request::CalibrateLag(req));
        }
    });
    if let Some(lag) = &s.calibration.lag {
        ui.label(format!(
            "τ̂ = {:.3} s ± {:.3} (spread over {} half-cycles), R² = {:.3}, gain {:.2}; applied: {:.3} s",
            lag.tau_hat_s,
            lag.spread_s,
            lag.segments.len(),
            lag.r_squared,
            lag.gain,
            lag.patch.tau_hat
        ));
        let (measured, fitted) = s.calibration.lag_curves();
        Plot::new("calibration_lag")
            .height(120.0)
            .legend(Legend::default())
            .show(ui, |p| {
                p.line(Line::new(
                    "measured ω (rad/s)",
                    PlotPoints::Owned(
                        measured
                            .into_iter()
                            .map(|[x, y]| egui_plot::PlotPoint::new(x, y))
                            .collect(),
                    ),
                ));
                p.line(Line::new(
                    "fitted ω (rad/s)",
                    PlotPoints::Owned(
                        fitted
                            .into_iter()
                            .map(|[x, y]| egui_plot::PlotPoint::new(x, y))
                            .collect(),
                    ),
                ));
            });
    }
    if step != Step::LagDrive {
        ui.separator();
        ui.label(
            "2. Cup: the object on, the person holds still. Tick the Drive panel's calibration \
             trial and hold Shift (±0.5°, 40 s; it stops itself near the cup's limit), then name it.",
        );
        ui.horizontal(|ui| {
            ui.label("cup trial");
            ui.text_edit_singleline(&mut s.calibration.cup_trial);
            if let Some(req) = s.calibration.fit_cup(false)
                && ui.button("Fit ŝ, b̂").clicked()
            {
                s.outbox.push(Request::CalibrateBap(req));
            }
        });
    }
    if let Some(cup) = &s.calibration.cup {
        ui.label(format!(
            "ŝ = {:.0} ± {:.0} N/rad, b̂ = {:.1} ± {:.1} N·s/rad, R² = {:.3}; applied on the safe side: ŝ {:.0}, b̂ {:.1}, τ̂ {:.3} s",
            cup.estimate[0],
            cup.standard_errors[0],
            cup.estimate[1],
            cup.standard_errors[1],
            cup.r_squared,
            cup.patch.s_hat,
            cup.patch.b_hat,
            cup.patch.tau_hat
        ));
    }
    if let Some(req) = s.calibration.apply() {
        let label = if step == Step::Done {
            "Apply again"
        } else {
            "Apply"
        };
        if ui
            .button(label)
            .on_hover_text("fits the cup trial again at this τ̂ and applies ŝ, b̂, τ̂ through the parameters' envelopes; a refused fit applies nothing")
            .clicked()
        {
            s.outbox.push(Request::CalibrateBap(req));
        }
    }
    if step == Step::Done {
        let text = if s.calibration.applied_as_shown() {
            "applied: the loop's ŝ, b̂, τ̂ are the fit's. Set bap_mode to predictive to use them."
        } else {
            "applied, but the loop's values differ from those shown: fit again"
        };
        ui.label(text);
    }
    if let Some(why) = &s.calibration.refusal {
        ui.colored_label(egui::Color32::from_rgb(255, 160, 120), why);
    }
}
