//! The parameters that are not numbers — the `bap` flag and the modes — as
//! one table, [`super::CHOICE_PARAMS`], built from the `choice` rows of the
//! parameter table: each lists its values and reaches its field, so the
//! dashboard can offer them and the tests can set each one, without naming
//! any.

use super::{Params, ParamsPatch};

/// A value type of a `choice` row: a closed set of values (DESIGN §6), each
/// with its wire name, and the rule a `null` breaks in a patch. There is no
/// invalid value for validation to refuse, so `null` is refused by serde,
/// naming the field (`params/patch_de.rs`).
pub trait ChoiceValue: Copy + PartialEq + 'static {
    /// Every value, in the order a selector lists them.
    const ALL: &'static [Self];
    /// The JSON of each value of [`Self::ALL`], as text (`"true"`,
    /// `"variable"`, …: a string's without its quotes).
    const LABELS: &'static [&'static str];
    /// What a patch's `null` is told, after "`name`: ".
    const NULL_RULE: &'static str;
}

impl ChoiceValue for bool {
    const ALL: &'static [Self] = &[true, false];
    const LABELS: &'static [&'static str] = &["true", "false"];
    const NULL_RULE: &'static str =
        "null is not a boolean (send true or false, or leave the key out)";
}

/// Where `value` sits in [`ChoiceValue::ALL`].
pub(super) fn index_of<T: ChoiceValue>(value: T) -> usize {
    T::ALL
        .iter()
        .position(|v| *v == value)
        .expect("ChoiceValue::ALL lists every value")
}

/// One non-numeric parameter and how to reach it in [`Params`] and
/// [`ParamsPatch`].
#[derive(Debug, Clone, Copy)]
pub struct ChoiceParam {
    /// DESIGN §6 name: the JSON key.
    pub name: &'static str,
    /// Its values as text, in order ([`ChoiceValue::LABELS`]).
    pub labels: &'static [&'static str],
    pub(super) get: fn(&Params) -> usize,
    pub(super) in_patch: fn(&ParamsPatch) -> Option<usize>,
    pub(super) put: fn(&mut ParamsPatch, usize),
}

impl ChoiceParam {
    /// The index in [`Self::labels`] of the parameter's value in `p`.
    #[must_use]
    pub fn index(&self, p: &Params) -> usize {
        (self.get)(p)
    }

    /// The parameter's value in `p`, as text.
    #[must_use]
    pub fn label(&self, p: &Params) -> &'static str {
        self.labels[self.index(p)]
    }

    /// The index in [`Self::labels`] of the value `patch` gives this
    /// parameter, if any.
    #[must_use]
    pub fn in_patch(&self, patch: &ParamsPatch) -> Option<usize> {
        (self.in_patch)(patch)
    }

    /// A patch that sets only this parameter, to its value number `index`
    /// of [`Self::labels`]; the empty patch past the end.
    #[must_use]
    pub fn patch(&self, index: usize) -> ParamsPatch {
        let mut patch = ParamsPatch::default();
        (self.put)(&mut patch, index);
        patch
    }
}

/// The row of [`super::CHOICE_PARAMS`] named `name` (a DESIGN §6 name).
#[must_use]
pub fn choice_param(name: &str) -> Option<&'static ChoiceParam> {
    super::CHOICE_PARAMS.iter().find(|p| p.name == name)
}
