//! Holds a JSON value to a generated schema, strictly: an object may carry
//! only the properties its schema declares (`additionalProperties: false`
//! whether or not the schema says so), every required one must be there,
//! and every value must have its declared type. This is the contract test
//! of the contract: a field one side writes and the type does not declare — or
//! a declared field one side leaves out — fails it, naming the path.
//!
//! It covers the subset of JSON Schema 2020-12 that schemars generates for
//! serde types: `$ref` (into `$defs` or `#/components/schemas/`), `type`
//! (one or a list), `enum`, `const`, `properties`, `required`,
//! `additionalProperties`, `items`, `prefixItems`, `minItems`/`maxItems`,
//! `oneOf`, `anyOf`, `allOf`, `minimum`/`maximum`. Anything else (`format`,
//! descriptions) is not a constraint here.

use std::collections::BTreeSet;

use serde_json::{Map, Value};

/// Where a value breaks its schema and how.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct Mismatch {
    /// JSON path of the offending value (`$.loop.ticks`).
    pub path: String,
    /// What is wrong.
    pub problem: String,
}

/// Checks `value` against `schema` (a root schema with its `$defs`, or a
/// schema whose `$ref`s point into `root`).
///
/// # Errors
/// The first mismatch found.
pub fn check(schema: &Value, value: &Value) -> Result<(), Mismatch> {
    check_in(schema, schema, value)
}

/// Like [`check`], with `$ref`s resolved against `root` (e.g. an OpenAPI
/// document) rather than `schema` itself.
///
/// # Errors
/// The first mismatch found.
pub fn check_in(root: &Value, schema: &Value, value: &Value) -> Result<(), Mismatch> {
    Checker { root }.at("$", schema, value, &BTreeSet::new())
}

struct Checker<'a> {
    root: &'a Value,
}

fn fail<T>(path: &str, problem: impl Into<String>) -> Result<T, Mismatch> {
    Err(Mismatch {
        path: path.to_owned(),
        problem: problem.into(),
    })
}

fn type_matches(name: &str, value: &Value) -> bool {
    match name {
        "null" => value.is_null(),
        "boolean" => value.is_boolean(),
        "object" => value.is_object(),
        "array" => value.is_array(),
        "string" => value.is_string(),
        "number" => value.is_number(),
        "integer" => value.is_i64() || value.is_u64(),
        _ => false,
    }
}

impl Checker<'_> {
    fn resolve(&self, path: &str, reference: &str) -> Result<&Value, Mismatch> {
        reference
            .strip_prefix('#')
            .and_then(|pointer| self.root.pointer(pointer))
            .map_or_else(|| fail(path, format!("unresolved $ref {reference}")), Ok)
    }

    /// The properties `schema` declares itself, through its `$ref` and its
    /// `allOf` members: a tagged enum's variant is `{"$ref": variant,
    /// "properties": {"type": …}}`, and both halves declare the object.
    fn declared(&self, schema: &Value, out: &mut BTreeSet<String>, depth: usize) {
        let Some(s) = schema.as_object() else {
            return;
        };
        if depth > 32 {
            return;
        }
        if let Some(p) = s.get("properties").and_then(Value::as_object) {
            out.extend(p.keys().cloned());
        }
        if let Some(target) = s
            .get("$ref")
            .and_then(Value::as_str)
            .and_then(|r| r.strip_prefix('#'))
            .and_then(|pointer| self.root.pointer(pointer))
        {
            self.declared(target, out, depth + 1);
        }
        for sub in s
            .get("allOf")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            self.declared(sub, out, depth + 1);
        }
    }

    fn at(
        &self,
        path: &str,
        schema: &Value,
        value: &Value,
        inherited: &BTreeSet<String>,
    ) -> Result<(), Mismatch> {
        let s = match schema {
            Value::Bool(true) => return Ok(()),
            Value::Bool(false) => return fail(path, "no value is allowed here"),
            Value::Object(s) => s,
            _ => return fail(path, "the schema is neither an object nor a boolean"),
        };
        let mut allowed = inherited.clone();
        self.declared(schema, &mut allowed, 0);
        if let Some(Value::String(reference)) = s.get("$ref") {
            let target = self.resolve(path, reference)?;
            self.at(path, target, value, &allowed)?;
        }
        match s.get("type") {
            Some(Value::String(t)) if !type_matches(t, value) => {
                return fail(path, format!("expected {t}, got {value}"));
            }
            Some(Value::Array(ts))
                if !ts
                    .iter()
                    .any(|t| t.as_str().is_some_and(|t| type_matches(t, value))) =>
            {
                return fail(path, format!("expected one of {ts:?}, got {value}"));
            }
            _ => {}
        }
        if let Some(Value::Array(options)) = s.get("enum")
            && !options.contains(value)
        {
            return fail(path, format!("{value} is not one of {options:?}"));
        }
        if let Some(c) = s.get("const")
            && c != value
        {
            return fail(path, format!("expected {c}, got {value}"));
        }
        self.numbers(path, s, value)?;
        if let Value::Object(o) = value {
            self.object(path, s, o, &allowed)?;
        }
        if let Value::Array(a) = value {
            self.array(path, s, a)?;
        }
        if let Some(Value::Array(all)) = s.get("allOf") {
            for sub in all {
                self.at(path, sub, value, &allowed)?;
            }
        }
        for (key, exactly_one) in [("anyOf", false), ("oneOf", true)] {
            if let Some(Value::Array(subs)) = s.get(key) {
                let mut errors = Vec::new();
                let matched = subs
                    .iter()
                    .filter(|sub| match self.at(path, sub, value, inherited) {
                        Ok(()) => true,
                        Err(e) => {
                            errors.push(e.to_string());
                            false
                        }
                    })
                    .count();
                if matched == 0 {
                    return fail(
                        path,
                        format!("matches none of {key}: {}", errors.join("; ")),
                    );
                }
                if exactly_one && matched > 1 {
                    return fail(path, format!("matches {matched} of oneOf"));
                }
            }
        }
        Ok(())
    }

    fn numbers(&self, path: &str, s: &Map<String, Value>, value: &Value) -> Result<(), Mismatch> {
        let Some(x) = value.as_f64() else {
            return Ok(());
        };
        if let Some(min) = s.get("minimum").and_then(Value::as_f64)
            && x < min
        {
            return fail(path, format!("{x} is below the minimum {min}"));
        }
        if let Some(max) = s.get("maximum").and_then(Value::as_f64)
            && x > max
        {
            return fail(path, format!("{x} is above the maximum {max}"));
        }
        Ok(())
    }

    fn object(
        &self,
        path: &str,
        s: &Map<String, Value>,
        o: &Map<String, Value>,
        allowed: &BTreeSet<String>,
    ) -> Result<(), Mismatch> {
        let properties = s.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(required)) = s.get("required") {
            for name in required.iter().filter_map(Value::as_str) {
                if !o.contains_key(name) {
                    return fail(path, format!("required field `{name}` is missing"));
                }
            }
        }
        let additional = s.get("additionalProperties");
        for (key, v) in o {
            let child = format!("{path}.{key}");
            let none = BTreeSet::new();
            match (properties.and_then(|p| p.get(key)), additional) {
                (Some(sub), _) => self.at(&child, sub, v, &none)?,
                // Declared by the other half of a `$ref` + `properties`.
                (None, _) if allowed.contains(key) => {}
                // A map (`BTreeMap<String, T>`): any key, values checked.
                (None, Some(sub @ Value::Object(_))) => self.at(&child, sub, v, &none)?,
                (None, Some(Value::Bool(true))) => {}
                // Strict: undeclared means not allowed, said or not — only
                // where the schema declares its properties (or says no).
                (None, Some(Value::Bool(false))) => {
                    return fail(&child, "a field the type does not declare");
                }
                (None, _) if properties.is_some() || !allowed.is_empty() => {
                    return fail(&child, "a field the type does not declare");
                }
                (None, _) => {}
            }
        }
        Ok(())
    }

    fn array(&self, path: &str, s: &Map<String, Value>, a: &[Value]) -> Result<(), Mismatch> {
        let len = a.len() as u64;
        if let Some(min) = s.get("minItems").and_then(Value::as_u64)
            && len < min
        {
            return fail(path, format!("{len} items, at least {min} wanted"));
        }
        if let Some(max) = s.get("maxItems").and_then(Value::as_u64)
            && len > max
        {
            return fail(path, format!("{len} items, at most {max} wanted"));
        }
        let prefix = s
            .get("prefixItems")
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice);
        for (k, v) in a.iter().enumerate() {
            let child = format!("{path}[{k}]");
            let none = BTreeSet::new();
            if let Some(sub) = prefix.get(k) {
                self.at(&child, sub, v, &none)?;
            } else if let Some(sub) = s.get("items") {
                self.at(&child, sub, v, &none)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[derive(serde::Serialize, schemars::JsonSchema)]
    struct Inner {
        a: u64,
        b: Option<f64>,
    }

    #[derive(serde::Serialize, schemars::JsonSchema)]
    struct Outer {
        inner: Inner,
        list: [f64; 2],
        #[serde(skip_serializing_if = "Option::is_none")]
        note: Option<String>,
    }

    #[test]
    fn a_field_on_one_side_only_fails_naming_its_path() {
        let schema = crate::protocol::reply_schema_for::<Outer>();
        let good = json!({"inner": {"a": 1, "b": null}, "list": [1.0, 2.0]});
        check(&schema, &good).expect("the type's own shape");
        let extra = json!({"inner": {"a": 1, "b": 2.0, "c": 3}, "list": [1.0, 2.0]});
        let e = check(&schema, &extra).expect_err("an undeclared field");
        assert_eq!(e.path, "$.inner.c");
        let missing = json!({"inner": {"b": 2.0}, "list": [1.0, 2.0]});
        let e = check(&schema, &missing).expect_err("a missing field");
        assert!(e.problem.contains("`a`"), "{e}");
        let typed = json!({"inner": {"a": -1, "b": 2.0}, "list": [1.0, 2.0]});
        check(&schema, &typed).expect_err("a negative u64");
        let short = json!({"inner": {"a": 1, "b": 2.0}, "list": [1.0]});
        check(&schema, &short).expect_err("a short array");
        let wrong = json!({"inner": {"a": 1, "b": "x"}, "list": [1.0, 2.0], "note": "n"});
        let e = check(&schema, &wrong).expect_err("a string for a number");
        assert_eq!(e.path, "$.inner.b");
    }
}
