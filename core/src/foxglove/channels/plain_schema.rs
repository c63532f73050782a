//! JSON Schemas in the subset every MCAP tool reads: schemars'
//! output with its `$ref`s inlined and its string enums typed.

/// A generated schema made plain for MCAP tools. Lichtblick and
/// Foxglove read a `jsonschema` channel property by property from its
/// literal `type`: they follow no `$ref` and take a `oneOf` only of number
/// constants, and drop the whole channel otherwise. So every `$ref` is
/// inlined (the `$defs` go), and an enum of strings (a `oneOf` of string
/// constants, or a bare `enum`/`const`) becomes `{"type": "string",
/// "enum": [...]}`.
#[must_use]
pub fn for_mcap(mut schema: serde_json::Value) -> serde_json::Value {
    let mut defs = serde_json::Map::new();
    if let Some(root) = schema.as_object_mut() {
        for key in ["$defs", "definitions"] {
            if let Some(serde_json::Value::Object(d)) = root.remove(key) {
                defs.extend(d);
            }
        }
    }
    plain_node(schema, &serde_json::Value::Object(defs), 0)
}

/// Deeper than any message type nests: a recursive type stops here.
const MAX_DEPTH: usize = 32;

fn plain_node(
    node: serde_json::Value,
    defs: &serde_json::Value,
    depth: usize,
) -> serde_json::Value {
    use serde_json::Value;
    let Value::Object(mut map) = node else {
        return node;
    };
    if depth > MAX_DEPTH {
        return Value::Object(map);
    }
    // `$ref`: the target, with this node's own keys (a description) over it.
    for _ in 0..MAX_DEPTH {
        let Some(Value::String(r)) = map.get("$ref") else {
            break;
        };
        let name = r
            .strip_prefix("#/$defs/")
            .or_else(|| r.strip_prefix("#/definitions/"));
        let Some(Value::Object(target)) = name.and_then(|n| defs.get(n)) else {
            break;
        };
        let mut merged = target.clone();
        map.remove("$ref");
        merged.extend(map);
        map = merged;
    }
    for (key, v) in &mut map {
        match key.as_str() {
            // Values, not schemas.
            "enum" | "const" | "default" | "examples" | "required" => {}
            // Maps of names to schemas.
            "properties" | "patternProperties" => {
                if let Value::Object(named) = v {
                    for s in named.values_mut() {
                        *s = plain_node(std::mem::take(s), defs, depth + 1);
                    }
                }
            }
            // A schema (`items`, `additionalProperties`, `not`, ...) or a
            // list of them (`oneOf`, `anyOf`, `allOf`, `prefixItems`).
            _ => match v {
                Value::Object(_) => *v = plain_node(std::mem::take(v), defs, depth + 1),
                Value::Array(list) => {
                    for s in list.iter_mut() {
                        *s = plain_node(std::mem::take(s), defs, depth + 1);
                    }
                }
                _ => {}
            },
        }
    }
    for key in ["oneOf", "anyOf"] {
        let alternatives = map
            .get(key)
            .and_then(Value::as_array)
            .filter(|alts| !alts.is_empty());
        let strings: Option<Vec<Value>> = alternatives.and_then(|alts| {
            alts.iter()
                .map(|a| match (a.get("const"), a.get("enum")) {
                    (Some(c @ Value::String(_)), _) => Some(vec![c.clone()]),
                    (None, Some(Value::Array(e))) if e.iter().all(Value::is_string) => {
                        Some(e.clone())
                    }
                    _ => None,
                })
                .collect::<Option<Vec<_>>>()
                .map(|v| v.into_iter().flatten().collect())
        });
        if let Some(values) = strings {
            map.remove(key);
            map.insert("type".into(), Value::String("string".into()));
            map.insert("enum".into(), Value::Array(values));
        }
    }
    if !map.contains_key("type") {
        let all_strings = match (map.get("enum"), map.get("const")) {
            (Some(Value::Array(e)), _) => !e.is_empty() && e.iter().all(Value::is_string),
            (None, Some(c)) => c.is_string(),
            _ => false,
        };
        if all_strings {
            map.insert("type".into(), Value::String("string".into()));
        }
    }
    Value::Object(map)
}
