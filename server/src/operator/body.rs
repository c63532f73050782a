//! The JSON bodies every door carries (a REST request's body, a Foxglove
//! service call's payload), read into the typed requests of this layer.
//! One reader, so a malformed body gets the same words from each door:
//! the field by its path and the rule it broke.

use serde::de::DeserializeOwned;
use tandem_core::protocol::trial::TrialLabels;

use super::OperatorError;

/// What a serde_json error says, without its position ("invalid type:
/// string \"NaN\", expected f64", not "… at line 1 column 11"): the rule
/// a field broke, for messages that name the field themselves.
#[must_use]
pub fn serde_rule(e: &serde_json::Error) -> String {
    let what = e.to_string();
    what.split(" at line ").next().unwrap_or(&what).to_owned()
}

/// A serde_json error as a refusal, naming an unknown field if there is one.
#[must_use]
pub fn bad_json(e: &serde_json::Error) -> OperatorError {
    let message = format!("malformed request body: {e}");
    let field = message
        .split_once("unknown field `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(name, _)| name.to_owned());
    OperatorError::Malformed { message, field }
}

/// Reads a JSON body as `T`: malformed JSON refused, and a value of the
/// wrong type refused naming the field by its path (`k1` or
/// `runs[2].params.k1`) and what it must be.
///
/// # Errors
/// The body is not a `T`.
pub fn parse<T: DeserializeOwned>(body: &[u8]) -> Result<T, OperatorError> {
    let de = &mut serde_json::Deserializer::from_slice(body);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if inner.is_syntax()
            || inner.is_eof()
            || path == "."
            || inner.to_string().contains("unknown field")
        {
            return bad_json(&inner);
        }
        let rule = serde_rule(&inner);
        OperatorError::Malformed {
            message: format!("malformed request body: `{path}`: {rule}"),
            field: Some(path),
        }
    })
}

fn blank(body: &[u8]) -> bool {
    body.iter().all(u8::is_ascii_whitespace)
}

/// An optional JSON body: empty means the default.
///
/// # Errors
/// A body that is there and is not a `T`.
pub fn optional<T: Default + DeserializeOwned>(body: &[u8]) -> Result<T, OperatorError> {
    if blank(body) {
        return Ok(T::default());
    }
    serde_json::from_slice(body).map_err(|e| bad_json(&e))
}

/// The labels a start carries: none for an empty body or `{}` (the
/// labels in force are kept), else a whole [`TrialLabels`] (an unknown
/// key or a wrong type refused; the rules are checked by the start).
///
/// # Errors
/// A body that is neither empty, `{}`, nor a labels object.
pub fn start_labels(body: &[u8]) -> Result<Option<TrialLabels>, OperatorError> {
    if blank(body) {
        return Ok(None);
    }
    let object: serde_json::Map<String, serde_json::Value> =
        serde_json::from_slice(body).map_err(|e| bad_json(&e))?;
    if object.is_empty() {
        return Ok(None);
    }
    serde_json::from_value(serde_json::Value::Object(object))
        .map(Some)
        .map_err(|e| bad_json(&e))
}

/// Shadow mode asked for: a whole `{"shadow": true|false}` (no other
/// key; a missing one or one that is not a boolean refused by name).
///
/// # Errors
/// A body that is not a [`tandem_core::protocol::shadow::ShadowBody`].
pub fn shadow(body: &[u8]) -> Result<bool, OperatorError> {
    parse::<tandem_core::protocol::shadow::ShadowBody>(body).map(|b| b.shadow)
}
