//! The parameter editor's state, without any drawing: one text buffer per
//! numeric parameter of DESIGN §6, validated as it is typed with
//! tandem-core's own `Params::patched` + `validate` (the rules the server
//! applies), and the server's refusal kept next to the field it names. The
//! flags and modes come from the same table (`CHOICE_PARAMS`): the top bar
//! draws its three, the editor every other.

use tandem_core::params::{
    CHOICE_PARAMS, ChoiceParam, NUMERIC_PARAMS, NumericParam, Params, ParamsPatch,
};

/// The flags and modes the top bar draws with controls of its own (the BAP
/// box, the barrier's and the damping's selectors, each with its pending
/// spinner and its probes); the editor draws every other `choice` row of
/// tandem-core's table, so a new one appears without a new widget.
pub const TOP_BAR_PARAMS: [&str; 3] = ["bap", "bap_mode", "damping_mode"];

/// The non-numeric parameters the editor draws, in table order.
pub fn editor_choices() -> impl Iterator<Item = &'static ChoiceParam> {
    CHOICE_PARAMS
        .iter()
        .filter(|c| !TOP_BAR_PARAMS.contains(&c.name))
}

/// Whether `patch` sets a flag or a mode: its refusal is the bar's to
/// show, not a numeric field's.
#[must_use]
pub fn sets_a_choice(patch: &ParamsPatch) -> bool {
    CHOICE_PARAMS.iter().any(|c| c.in_patch(patch).is_some())
}

/// The editor state of one field.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FieldState {
    /// What is in the text box.
    pub text: String,
    /// The user has typed since the last value from the server.
    pub dirty: bool,
    /// Why the text cannot be applied (parse error or a broken rule).
    pub local_error: Option<String>,
    /// What the server said when it refused the last change.
    pub server_error: Option<String>,
    /// A change is on its way to the server.
    pub pending: bool,
}

/// The whole editor.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsForm {
    fields: Vec<FieldState>,
}

impl Default for ParamsForm {
    fn default() -> Self {
        let mut form = Self {
            fields: vec![FieldState::default(); NUMERIC_PARAMS.len()],
        };
        form.sync(&Params::default());
        form
    }
}

impl ParamsForm {
    /// The state of field `i` of [`NUMERIC_PARAMS`].
    #[must_use]
    pub fn field(&self, i: usize) -> &FieldState {
        &self.fields[i]
    }

    /// The text buffer of field `i`, to hand to a text box.
    pub fn text_mut(&mut self, i: usize) -> &mut String {
        &mut self.fields[i].text
    }

    /// Shows the server's values in every field the user is not editing.
    pub fn sync(&mut self, server: &Params) {
        for (f, state) in NUMERIC_PARAMS.iter().zip(&mut self.fields) {
            if !state.dirty && !state.pending {
                state.text = format!("{}", f.get(server));
                state.local_error = None;
            }
        }
    }

    /// The text of field `i` changed: re-validate it against `server`.
    pub fn edited(&mut self, i: usize, server: &Params) {
        let state = &mut self.fields[i];
        state.dirty = true;
        state.server_error = None;
        state.local_error = check(NUMERIC_PARAMS[i], &state.text, server).err();
    }

    /// The user committed field `i` (Enter or leaving the box): the patch to
    /// send, if the text is valid and differs from the server's value.
    pub fn commit(&mut self, i: usize, server: &Params) -> Option<ParamsPatch> {
        let field = NUMERIC_PARAMS[i];
        let state = &mut self.fields[i];
        // Nothing typed, or the server already refused this very text: a
        // refusal is answered by editing, not by sending it again.
        if !state.dirty || state.pending || state.server_error.is_some() {
            return None;
        }
        match check(field, &state.text, server) {
            Ok(v) if v.to_bits() == field.get(server).to_bits() => {
                state.dirty = false;
                None
            }
            Ok(v) => {
                state.pending = true;
                Some(field.patch(v))
            }
            Err(e) => {
                state.local_error = Some(e);
                None
            }
        }
    }

    /// The server accepted a patch of field `name`.
    pub fn accepted(&mut self, name: &str, server: &Params) {
        if let Some(i) = index_of(name) {
            let state = &mut self.fields[i];
            *state = FieldState::default();
            state.text = format!("{}", NUMERIC_PARAMS[i].get(server));
        }
    }

    /// The server refused a patch of field `name` with `message`; the text
    /// stays as typed so the user sees what was refused.
    pub fn refused(&mut self, name: &str, message: &str) {
        if let Some(i) = index_of(name) {
            let state = &mut self.fields[i];
            state.pending = false;
            state.dirty = true;
            state.server_error = Some(message.to_owned());
        }
    }
}

/// Index in [`NUMERIC_PARAMS`] of the parameter `name`.
#[must_use]
pub fn index_of(name: &str) -> Option<usize> {
    NUMERIC_PARAMS.iter().position(|f| f.name == name)
}

/// Parses `text` and validates the parameters with it laid over `server`.
///
/// # Errors
/// The message to show: not a number, or tandem-core's rule.
pub fn check(field: NumericParam, text: &str, server: &Params) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{}`: not a number", field.name))?;
    server
        .patched(&field.patch(v))
        .validate()
        .map(|()| v)
        .map_err(|e| e.to_string())
}

/// The field's envelope as the editor shows it: "1 … 200 kg", both bounds
/// inclusive (tandem-core's table, DESIGN §8).
#[must_use]
pub fn envelope_text(field: &NumericParam) -> String {
    let range = format!("{} … {}", field.min, field.max);
    if field.unit.is_empty() {
        range
    } else {
        format!("{range} {}", field.unit)
    }
}

/// The hover text of a field: its DESIGN §6 name and its envelope.
#[must_use]
pub fn hover_text(field: &NumericParam) -> String {
    format!("{}: {}", field.name, envelope_text(field))
}

/// The one numeric field a patch sets, if it sets exactly one.
#[must_use]
pub fn patched_field(patch: &ParamsPatch) -> Option<&'static str> {
    let value = serde_json::to_value(patch).ok()?;
    let object = value.as_object()?;
    let mut keys = object.keys();
    let (Some(key), None) = (keys.next(), keys.next()) else {
        return None;
    };
    index_of(key).map(|i| NUMERIC_PARAMS[i].name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typing_validates_with_core_rules_and_commit_gives_a_one_field_patch() {
        let server = Params::default();
        let mut form = ParamsForm::default();
        let k1 = index_of("k1").expect("k1");
        assert_eq!(form.field(k1).text, "10");
        *form.text_mut(k1) = "-3".into();
        form.edited(k1, &server);
        assert_eq!(
            form.field(k1).local_error.as_deref(),
            Some("invalid parameter `k1`: must be finite and > 0")
        );
        assert_eq!(form.commit(k1, &server), None, "invalid: nothing to send");
        *form.text_mut(k1) = "12.5".into();
        form.edited(k1, &server);
        assert_eq!(form.field(k1).local_error, None);
        let patch = form.commit(k1, &server).expect("valid change");
        assert_eq!(patch.k1, Some(12.5));
        assert_eq!(patched_field(&patch), Some("k1"));
        form.refused("k1", "k1 too high for this robot");
        assert_eq!(
            form.field(k1).server_error.as_deref(),
            Some("k1 too high for this robot")
        );
        assert_eq!(form.field(k1).text, "12.5", "the refused text stays");
        assert_eq!(form.commit(k1, &server), None, "not sent again unedited");
        form.edited(k1, &server);
        assert!(form.commit(k1, &server).is_some(), "an edit may try again");
    }

    #[test]
    fn cross_field_rules_and_unchanged_values() {
        let server = Params::default();
        let mut form = ParamsForm::default();
        let hi = index_of("zeta_high").expect("zeta_high");
        *form.text_mut(hi) = "0.05".into();
        form.edited(hi, &server);
        assert!(
            form.field(hi)
                .local_error
                .as_deref()
                .is_some_and(|e| e.contains("zeta_low"))
        );
        *form.text_mut(hi) = "1".into();
        form.edited(hi, &server);
        assert_eq!(form.commit(hi, &server), None, "same as the server's");
        assert!(!form.field(hi).dirty);
        *form.text_mut(hi) = "abc".into();
        form.edited(hi, &server);
        assert_eq!(
            form.field(hi).local_error.as_deref(),
            Some("`zeta_high`: not a number")
        );
        assert_eq!(
            NUMERIC_PARAMS.len(),
            19,
            "every numeric parameter has a row"
        );
    }

    #[test]
    fn out_of_envelope_text_shows_cores_bound_and_sends_nothing() {
        let server = Params::default();
        let mut form = ParamsForm::default();
        let v = index_of("v_max_xy").expect("v_max_xy");
        *form.text_mut(v) = "2".into();
        form.edited(v, &server);
        assert_eq!(
            form.field(v).local_error.as_deref(),
            Some(
                "invalid parameter `v_max_xy`: must be at most 1.0 m/s (the Go1's lateral trot limit, DESIGN §5)"
            )
        );
        assert_eq!(form.commit(v, &server), None);
        *form.text_mut(v) = "1".into();
        form.edited(v, &server);
        assert_eq!(form.commit(v, &server), None, "1 m/s is the default");
        *form.text_mut(v) = "0.8".into();
        form.edited(v, &server);
        assert_eq!(form.commit(v, &server).and_then(|p| p.v_max_xy), Some(0.8));
    }

    /// Every parameter of tandem-core's table has exactly one control: a
    /// numeric field of the editor, a top-bar control, or a choice row of
    /// the editor.
    #[test]
    fn every_parameter_is_drawn_once() {
        use tandem_core::params::PARAM_NAMES;
        for name in PARAM_NAMES {
            let places = usize::from(index_of(name).is_some())
                + usize::from(TOP_BAR_PARAMS.contains(&name))
                + editor_choices().filter(|c| c.name == name).count();
            assert_eq!(places, 1, "{name}");
        }
        for name in TOP_BAR_PARAMS {
            assert!(CHOICE_PARAMS.iter().any(|c| c.name == name), "{name}");
        }
        let bap = CHOICE_PARAMS.iter().find(|c| c.name == "bap").expect("bap");
        assert!(sets_a_choice(&bap.patch(1)));
        assert!(!sets_a_choice(&NUMERIC_PARAMS[0].patch(2.0)));
        assert!(!sets_a_choice(&ParamsPatch::default()));
    }

    #[test]
    fn hover_text_gives_the_envelope_with_its_unit() {
        let at = |name| NUMERIC_PARAMS[index_of(name).expect("in the table")];
        assert_eq!(hover_text(&at("v_max_xy")), "v_max_xy: 0.01 … 1 m/s");
        assert_eq!(hover_text(&at("f_min")), "f_min: -450 … -5 N");
        assert_eq!(envelope_text(&at("zeta_low")), "0.01 … 10");
    }
}
