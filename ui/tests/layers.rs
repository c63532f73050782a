//! The dashboard's layers, as `src/lib.rs` states them, read off the
//! sources: every top-level module of `src` (a file `x.rs` or a folder
//! `x/`) names with `crate::` only the modules below it, so no import runs
//! in a circle, and the transport takes nothing of the model but its plain
//! types.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Every top-level module, lowest first, with the modules it may name.
const LAYERS: &[(&str, &[&str])] = &[
    ("model", &[]),
    ("pace", &[]),
    ("probe", &["model"]),
    ("api", &["model"]),
    ("gamepad", &["model"]),
    ("state", &["model", "api", "probe"]),
    ("panels", &["model", "api", "state"]),
    ("probe_file", &["probe", "state"]),
    (
        "app",
        &["model", "api", "gamepad", "state", "panels", "probe_file"],
    ),
    ("web_paint", &["app", "pace"]),
    ("native", &["model", "api", "gamepad", "app"]),
    (
        "web",
        &["api", "gamepad", "probe", "state", "app", "web_paint"],
    ),
];

/// What of the model the transport may name: data it carries or reports
/// (telemetry messages, feed events, control actions) and the timers that
/// pace its sends.
const MODEL_FOR_API: &[&str] = &["telemetry", "feed", "control", "hold"];

/// The text of every `.rs` file under `path` (or of `path` itself).
fn sources(path: &Path, out: &mut Vec<(String, String)>) {
    if path.is_dir() {
        let mut entries: Vec<_> = std::fs::read_dir(path)
            .expect("a readable folder")
            .map(|e| e.expect("an entry").path())
            .collect();
        entries.sort();
        for p in entries {
            sources(&p, out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        let text = std::fs::read_to_string(path).expect("a readable file");
        out.push((path.display().to_string(), text));
    }
}

/// The paths `text` names with `crate::`, as their segments: `crate::a::b`
/// and each path of a group `crate::{a::b, c}`.
fn crate_paths(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices("crate::") {
        let preceded = text[..i]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_');
        if preceded {
            continue; // `tandem_crate::`, not this crate
        }
        let rest = &text[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            for item in inner.split(',') {
                out.push(segments(item));
            }
        } else {
            out.push(segments(rest));
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// The leading `a::b::c` of `s`.
fn segments(s: &str) -> Vec<String> {
    let s = s.trim_start();
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
        .unwrap_or(s.len());
    s[..end]
        .split("::")
        .take_while(|seg| !seg.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Each top-level module of `src` and every `crate::` path its files name.
fn modules() -> BTreeMap<String, Vec<(String, Vec<String>)>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out: BTreeMap<String, Vec<(String, Vec<String>)>> = BTreeMap::new();
    for entry in std::fs::read_dir(src).expect("src") {
        let path = entry.expect("an entry").path();
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("a name")
            .to_owned();
        if !path.is_dir() && path.extension().is_none_or(|e| e != "rs") {
            continue;
        }
        if name == "lib" || name == "main" {
            continue; // the crate root declares and re-exports every layer
        }
        let mut files = Vec::new();
        sources(&path, &mut files);
        let named = files
            .iter()
            .flat_map(|(file, text)| crate_paths(text).into_iter().map(|p| (file.clone(), p)));
        out.entry(name).or_default().extend(named);
    }
    out
}

#[test]
fn the_layers_are_listed_lowest_first() {
    let mut below = BTreeSet::new();
    for (module, allowed) in LAYERS {
        for a in *allowed {
            assert!(below.contains(a), "{module} may name {a}, listed above it");
        }
        below.insert(*module);
    }
}

#[test]
fn each_module_names_only_the_layers_below_it() {
    let modules = modules();
    let layers: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    let mut wrong = Vec::new();
    for (module, named) in &modules {
        let Some(allowed) = layers.get(module.as_str()) else {
            wrong.push(format!("{module}: not in LAYERS; give it its place"));
            continue;
        };
        for (file, path) in named {
            // `crate::App` is the app's, re-exported at the root.
            let target = match path[0].as_str() {
                "App" => "app",
                other => other,
            };
            if target == module || !layers.contains_key(target) {
                continue;
            }
            if !allowed.contains(&target) {
                wrong.push(format!("{file}: crate::{}", path.join("::")));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "names above its layer:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_transport_takes_only_plain_types_of_the_model() {
    let modules = modules();
    let wrong: Vec<String> = modules["api"]
        .iter()
        .filter(|(_, p)| p[0] == "model")
        .filter(|(_, p)| {
            p.get(1)
                .is_none_or(|m| !MODEL_FOR_API.contains(&m.as_str()))
        })
        .map(|(file, p)| format!("{file}: crate::{}", p.join("::")))
        .collect();
    assert!(
        wrong.is_empty(),
        "api names the model's state:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn paths_are_read_as_named() {
    let text = "use crate::{api::Request, model::live::Live};\n\
                /// [`x`](crate::state::Dashboard)\n\
                let a = tandem_crate::x; crate::App::new()";
    let paths = crate_paths(text);
    let heads: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        heads,
        [
            "api::Request",
            "model::live::Live",
            "state::Dashboard",
            "App::new"
        ]
    );
}
