//! The published envelopes say what the table holds: docs/controller.md's
//! table is the generated one, and both schemas carry every bound.

use super::*;
use crate::params::{Params, ParamsPatch};
use crate::protocol::{reply_schema_for, schema_for};

/// The comments docs/controller.md holds the generated table between.
const BEGIN: &str = "<!-- generated envelope table: begin -->";
const END: &str = "<!-- generated envelope table: end -->";

/// How to bring the docs' table up to date, as the failing test says it.
const BLESS: &str = "TANDEM_BLESS=1 cargo test -p tandem-core --lib envelope_table";

/// docs/controller.md's envelope table is `envelope_markdown()`, byte for
/// byte; with `TANDEM_BLESS=1` the test rewrites it instead of failing.
#[test]
fn the_docs_envelope_table_is_the_generated_one() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/controller.md");
    let doc = std::fs::read_to_string(&path).expect("docs/controller.md");
    let (Some(begin), Some(end)) = (doc.find(BEGIN), doc.find(END)) else {
        panic!("docs/controller.md lacks the `{BEGIN}` … `{END}` comments");
    };
    let start = begin + BEGIN.len();
    assert!(start <= end, "`{END}` before `{BEGIN}`");
    let want = format!("\n\n{}\n", envelope_markdown());
    if doc[start..end] == want {
        return;
    }
    if std::env::var("TANDEM_BLESS").is_ok_and(|v| v == "1") {
        let fresh = format!("{}{want}{}", &doc[..start], &doc[end..]);
        std::fs::write(&path, fresh).expect("rewrite docs/controller.md");
        return;
    }
    let stale: Vec<&str> = doc[start..end]
        .lines()
        .filter(|l| !l.is_empty() && !want.lines().any(|w| w == *l))
        .collect();
    panic!(
        "docs/controller.md's envelope table is not the one the parameter table gives \
         (core/src/params/mod.rs); regenerate it with `{BLESS}`. Rows that differ:\n{}",
        stale.join("\n")
    );
}

#[test]
fn the_generated_table_has_a_row_per_numeric_parameter_and_no_stray_bar() {
    let table = envelope_markdown();
    let rows: Vec<&str> = table.lines().skip(2).collect();
    assert_eq!(rows.len(), NUMERIC_PARAMS.len());
    for (row, f) in rows.iter().zip(NUMERIC_PARAMS) {
        // A `|` inside a reason would split its cell.
        assert_eq!(row.matches('|').count(), 8, "{row}");
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        assert_eq!(cells[1], format!("`{}`", f.name));
        assert_eq!(cells[3].parse::<f64>().ok(), Some(f.min), "{row}");
        assert_eq!(cells[4].parse::<f64>().ok(), Some(f.max), "{row}");
        assert_eq!((cells[6], cells[7]), (f.min_why, f.max_why), "{row}");
    }
    let lambda = rows.iter().find(|r| r.starts_with("| `lambda` |"));
    assert_eq!(
        lambda.copied(),
        Some(
            "| `lambda` | λ | 0.01 | 100 | 1/W | smaller, ζ falls by 1/e only at 100 W of leading \
             power: use damping_mode \"high\" | larger, ζ falls by 1/e at 0.01 W, within sensor \
             noise: use damping_mode \"low\" |"
        )
    );
}

/// Every numeric parameter's bounds are in both directions' schemas of
/// both types, and nothing else gets one.
#[test]
fn both_schemas_carry_every_envelope() {
    for schema in [
        schema_for::<Params>(),
        reply_schema_for::<Params>(),
        schema_for::<ParamsPatch>(),
        reply_schema_for::<ParamsPatch>(),
    ] {
        let properties = schema["properties"].as_object().expect("properties");
        for f in NUMERIC_PARAMS {
            let p = &properties[f.name];
            assert_eq!(p["minimum"].as_f64(), Some(f.min), "{}", f.name);
            assert_eq!(p["maximum"].as_f64(), Some(f.max), "{}", f.name);
        }
        let bounded = properties
            .values()
            .filter(|p| p.get("minimum").is_some() || p.get("maximum").is_some())
            .count();
        assert_eq!(bounded, NUMERIC_PARAMS.len());
    }
}
