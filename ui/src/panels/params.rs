//! The parameter editor: every numeric parameter of DESIGN §6, validated as
//! it is typed (tandem-core's rules) and applied live on Enter or when the
//! box loses focus. The server's refusal is shown under the field; each
//! field's envelope (tandem-core's bounds) is its hover text. Below them,
//! every flag or mode of tandem-core's table that the top bar does not
//! draw, as a row of its values.

use egui::{Color32, RichText, Ui};

use crate::api::Request;
use crate::model::params_form::{editor_choices, hover_text};
use crate::state::Dashboard;
use tandem_core::params::NUMERIC_PARAMS;

const ERROR: Color32 = Color32::from_rgb(230, 80, 60);

/// A symbol as egui can draw it: its text layout does not combine marks,
/// so b̂ and τ̂ (b, τ + U+0302, with no precomposed letter) read as b and τ,
/// τ beside τ_v,max; they are shown as `b_hat`, `τ_hat` (ŝ is one letter
/// and stays).
fn shown(symbol: &str) -> std::borrow::Cow<'_, str> {
    const HAT: char = '\u{302}';
    if symbol.contains(HAT) {
        format!("{}_hat", symbol.replace(HAT, "")).into()
    } else {
        symbol.into()
    }
}

/// Draws the editor.
pub fn params_ui(ui: &mut Ui, s: &mut Dashboard) {
    ui.heading("Parameters");
    if !s.params_known {
        ui.weak("(server values not read yet: showing defaults)");
    }
    for (i, field) in NUMERIC_PARAMS.iter().enumerate() {
        // The name and the envelope ("v_max_xy: 0.01 … 1 m/s", DESIGN §8).
        let hover = hover_text(field);
        ui.horizontal(|ui| {
            let label = ui
                .add_sized([64.0, 18.0], egui::Label::new(shown(field.symbol)))
                .on_hover_text(&hover);
            let state = s.form.field(i);
            let invalid = state.local_error.is_some() || state.server_error.is_some();
            let mut edit = egui::TextEdit::singleline(s.form.text_mut(i))
                .desired_width(84.0)
                .id_salt(field.name);
            if invalid {
                edit = edit.text_color(ERROR);
            }
            let r = ui.add(edit).labelled_by(label.id).on_hover_text(&hover);
            s.probe.rect(field.name, r.rect);
            if r.changed() {
                s.form.edited(i, &s.params);
            }
            // Enter also ends the edit: a single-line box gives up focus.
            if r.lost_focus()
                && let Some(patch) = s.form.commit(i, &s.params)
            {
                s.outbox.push(Request::PatchParams(patch));
            }
            if s.form.field(i).pending {
                ui.spinner();
            } else {
                ui.label(RichText::new(field.unit).weak());
            }
        });
        let state = s.form.field(i);
        if let Some(msg) = state.server_error.as_ref().or(state.local_error.as_ref()) {
            ui.label(RichText::new(msg).color(ERROR).small());
        }
    }
    choices_ui(ui, s);
}

/// The flags and modes of tandem-core's table that the top bar does not
/// draw: the name, then each value, the server's selected; a click on
/// another sends the one-field patch (a refusal shows in the top bar).
fn choices_ui(ui: &mut Ui, s: &mut Dashboard) {
    for choice in editor_choices() {
        let row = ui.horizontal(|ui| {
            ui.add_sized([64.0, 18.0], egui::Label::new(choice.name));
            let current = choice.index(&s.params);
            for (i, label) in choice.labels.iter().enumerate() {
                if ui.selectable_label(i == current, *label).clicked() && i != current {
                    s.outbox.push(Request::PatchParams(choice.patch(i)));
                }
            }
        });
        s.probe.rect(choice.name, row.response.rect);
    }
}

#[cfg(test)]
mod tests {
    use super::shown;

    #[test]
    fn a_combining_hat_is_spelt_out_and_other_symbols_stay() {
        assert_eq!(shown("b\u{302}"), "b_hat");
        assert_eq!(shown("τ\u{302}"), "τ_hat");
        assert_eq!(shown("ŝ"), "ŝ");
        assert_eq!(shown("τ_v,max"), "τ_v,max");
    }
}
