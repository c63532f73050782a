//! `docs/foxglove-layout.json` against the channels it names.

use super::channels;

/// Every message path of `value` (`/topic.field`, `/topic.field[i]`) and
/// every bare topic under the keys that name one.
fn layout_paths(value: &serde_json::Value, out: &mut Vec<String>) {
    match value {
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                if let serde_json::Value::String(s) = v
                    && s.starts_with('/')
                    && matches!(k.as_str(), "value" | "topicPath" | "topicToRender" | "path")
                {
                    out.push(s.clone());
                }
                if k == "topics"
                    && let serde_json::Value::Object(topics) = v
                {
                    out.extend(topics.keys().cloned());
                }
                layout_paths(v, out);
            }
        }
        serde_json::Value::Array(list) => list.iter().for_each(|v| layout_paths(v, out)),
        _ => {}
    }
}

#[test]
fn the_foxglove_layout_names_only_channels_and_fields_that_exist() {
    let layout: serde_json::Value =
        serde_json::from_str(include_str!("../../../../docs/foxglove-layout.json"))
            .expect("the layout is JSON");
    for key in ["configById", "layout"] {
        assert!(layout.get(key).is_some(), "a layout file has {key}");
    }
    let mut paths = Vec::new();
    layout_paths(&layout["configById"], &mut paths);
    assert!(paths.len() > 15, "{paths:?}");
    let all = channels();
    for path in &paths {
        let c = all
            .iter()
            .filter(|c| path.starts_with(c.topic))
            .max_by_key(|c| c.topic.len())
            .unwrap_or_else(|| panic!("{path}: no such channel"));
        let rest = &path[c.topic.len()..];
        if rest.is_empty() {
            continue;
        }
        let field = rest.strip_prefix('.').unwrap_or_else(|| panic!("{path}"));
        let (name, index) = field
            .split_once('[')
            .map_or((field, None), |(n, i)| (n, Some(i)));
        let schema: serde_json::Value = serde_json::from_str(c.schema).expect("schema");
        let property = &schema["properties"][name];
        assert!(
            property.is_object(),
            "{path}: {} has no field {name}",
            c.topic
        );
        if let Some(i) = index {
            let i: u64 = i.trim_end_matches(']').parse().expect("index");
            assert_eq!(property["type"], "array", "{path}");
            assert!(
                property["maxItems"].as_u64().is_none_or(|n| i < n),
                "{path}: index past the array"
            );
        }
    }
    // The paper's Fig. 7 signals are all there.
    for needed in [
        "/sensor/chambers.f[0]",
        "/barrier.f_min",
        "/barrier.f_m",
        "/barrier.F_v",
        "/control/command.zeta",
        "/control/command.energy",
        "/control/command.v[2]",
        "/scene",
    ] {
        assert!(paths.iter().any(|p| p == needed), "{needed} in the layout");
    }
}
