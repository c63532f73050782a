//! The envelopes of [`NUMERIC_PARAMS`] published where people and programs
//! read them: as `minimum`/`maximum` in the JSON schema of [`super::Params`]
//! and [`super::ParamsPatch`] (hence the server's OpenAPI document), and as
//! the markdown table of docs/controller.md, "Validation rules", which a
//! test holds to [`envelope_markdown`].

use serde_json::Value;

use super::NUMERIC_PARAMS;

/// Adds each numeric parameter's bounds (both inclusive, DESIGN §8) to its
/// property of a schema of `Params` or `ParamsPatch` (a schemars
/// `transform`). A `null` in a patch has no bound to break: validation
/// refuses it ([`super::FINITE_RULE`]).
pub(super) fn publish_in_schema(schema: &mut schemars::Schema) {
    let Some(properties) = schema.get_mut("properties").and_then(Value::as_object_mut) else {
        return;
    };
    for f in NUMERIC_PARAMS {
        if let Some(property) = properties.get_mut(f.name).and_then(Value::as_object_mut) {
            property.insert("minimum".into(), f.min.into());
            property.insert("maximum".into(), f.max.into());
        }
    }
}

/// The envelope of every numeric parameter as a markdown table, one row per
/// parameter in table order: name, symbol, bounds, unit (— for a pure
/// number) and the reason for each bound. docs/controller.md holds it
/// between its two "generated envelope table" comments.
#[must_use]
pub fn envelope_markdown() -> String {
    let mut out = String::from(
        "| name | symbol | min | max | unit | why not lower | why not higher |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for f in NUMERIC_PARAMS {
        let unit = if f.unit.is_empty() { "—" } else { f.unit };
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {unit} | {} | {} |\n",
            f.name, f.symbol, f.min, f.max, f.min_why, f.max_why
        ));
    }
    out
}

#[cfg(test)]
mod tests;
