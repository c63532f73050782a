//! What `GET /api/state` says, read leniently: the status panel shows the
//! backend, the control state, link health and loop statistics as the
//! server names them, so a field the server adds shows up without a
//! dashboard change.

use serde_json::Value;
use tandem_core::params::Params;

/// The parts of the server's state the dashboard shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServerState {
    /// Backend name ("sim", "robot", …).
    pub backend: Option<String>,
    /// Control state ("idle", "running", "estopped", …).
    pub control: Option<String>,
    /// The parameters in force, if the state carries them.
    pub params: Option<Params>,
    /// Link health, one `(name, status)` per line.
    pub links: Vec<(String, String)>,
    /// Loop statistics, one `(name, value)` per line.
    pub loop_stats: Vec<(String, String)>,
}

impl ServerState {
    /// Reads a state document; fields it cannot find stay empty.
    #[must_use]
    pub fn from_json(text: &str) -> Option<Self> {
        let v: Value = serde_json::from_str(text).ok()?;
        let name_of = |v: &Value| -> Option<String> {
            match v {
                Value::String(s) => Some(s.clone()),
                Value::Object(o) => ["state", "name", "kind", "mode"]
                    .iter()
                    .find_map(|k| o.get(*k).and_then(Value::as_str))
                    .map(str::to_owned),
                _ => None,
            }
        };
        let first = |keys: &[&str]| keys.iter().find_map(|k| v.get(*k));
        Some(Self {
            backend: first(&["backend"]).and_then(name_of),
            control: first(&["control", "control_state", "state"]).and_then(name_of),
            params: v
                .get("params")
                .and_then(|p| serde_json::from_value(p.clone()).ok()),
            links: first(&["links", "link"]).map(flatten).unwrap_or_default(),
            loop_stats: first(&["loop", "loop_stats", "stats"])
                .map(flatten)
                .unwrap_or_default(),
        })
    }
}

/// Turns a JSON value into `(dotted.key, short text)` lines.
#[must_use]
pub fn flatten(v: &Value) -> Vec<(String, String)> {
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(o) => {
            for (k, child) in o {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                walk(&key, child, out);
            }
        }
        Value::String(s) => out.push((prefix.to_owned(), s.clone())),
        Value::Number(n) => out.push((prefix.to_owned(), short_number(n))),
        Value::Bool(b) => out.push((prefix.to_owned(), b.to_string())),
        Value::Null => out.push((prefix.to_owned(), "—".into())),
        Value::Array(a) => out.push((prefix.to_owned(), format!("[{} items]", a.len()))),
    }
}

fn short_number(n: &serde_json::Number) -> String {
    match (n.as_i64(), n.as_f64()) {
        (Some(i), _) => i.to_string(),
        (None, Some(f)) if f.abs() >= 1e4 || (f != 0.0 && f.abs() < 1e-3) => format!("{f:.3e}"),
        (None, Some(f)) => format!("{f:.3}"),
        _ => n.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_usual_fields_in_either_shape() {
        let s = ServerState::from_json(
            r#"{"backend":{"kind":"sim"},"control":"running",
                "params":{"k1":12.0,"bap":false},
                "links":{"robot":{"status":"ok","rx":10},"sensor":"stale"},
                "loop":{"missed":2,"late_p99_us":3.25}}"#,
        )
        .expect("state");
        assert_eq!(s.backend.as_deref(), Some("sim"));
        assert_eq!(s.control.as_deref(), Some("running"));
        let p = s.params.expect("params");
        assert!(!p.bap && (p.k1 - 12.0).abs() < 1e-12);
        assert!(s.links.contains(&("robot.status".into(), "ok".into())));
        assert!(s.links.contains(&("sensor".into(), "stale".into())));
        assert!(
            s.loop_stats
                .contains(&("late_p99_us".into(), "3.250".into()))
        );
        assert_eq!(ServerState::from_json("[]").map(|s| s.backend), Some(None));
        assert_eq!(ServerState::from_json("nope"), None);
    }
}
