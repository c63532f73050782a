//! `tandem-dev bench ui --profile`: the heaviest functions of the page's CPU
//! profile and the heaviest events of a trace of every Chromium process,
//! as text (the files themselves open in Chromium's DevTools).

use std::collections::HashMap;

use serde_json::Value;

/// The `top` functions of a `.cpuprofile` by self time, with their share
/// of all samples (wasm functions are named where the module keeps its
/// name section: build with `TANDEM_WEB_NAMES=1`).
#[must_use]
pub fn profile_summary(profile: &Value, top: usize) -> String {
    let mut by_name: HashMap<String, u64> = HashMap::new();
    let mut total = 0;
    for node in profile["nodes"].as_array().into_iter().flatten() {
        let hits = node["hitCount"].as_u64().unwrap_or(0);
        let frame = &node["callFrame"];
        let name = frame["functionName"].as_str().unwrap_or("");
        let url = frame["url"].as_str().unwrap_or("");
        let file = url.rsplit('/').next().unwrap_or(url);
        let key = if name.is_empty() {
            format!("(anonymous) {file}")
        } else {
            format!("{name} {file}")
        };
        *by_name.entry(key).or_default() += hits;
        total += hits;
    }
    let mut rows: Vec<(String, u64)> = by_name.into_iter().collect();
    rows.sort_by_key(|r| std::cmp::Reverse(r.1));
    let mut out = format!("self time of {total} samples:\n");
    for (name, hits) in rows.into_iter().take(top) {
        out += &format!(
            "  {:5.1}%  {name}\n",
            hits as f64 * 100.0 / total.max(1) as f64
        );
    }
    out
}

/// The `top` (thread, event) pairs of a trace by total duration, in ms
/// per second of trace (nested events each count: a frame's parts sum to
/// more than the frame).
#[must_use]
pub fn trace_summary(events: &[Value], seconds: f64, top: usize) -> String {
    let key = |e: &Value| {
        (
            e["pid"].as_u64().unwrap_or(0),
            e["tid"].as_u64().unwrap_or(0),
        )
    };
    let threads: HashMap<(u64, u64), String> = events
        .iter()
        .filter(|e| e["ph"] == "M" && e["name"] == "thread_name")
        .map(|e| (key(e), e["args"]["name"].as_str().unwrap_or("?").to_owned()))
        .collect();
    let mut by_name: HashMap<(String, String), (f64, u64)> = HashMap::new();
    for e in events.iter().filter(|e| e["ph"] == "X") {
        let thread = threads.get(&key(e)).cloned().unwrap_or_else(|| "?".into());
        let name = e["name"].as_str().unwrap_or("?").to_owned();
        let slot = by_name.entry((thread, name)).or_default();
        slot.0 += e["dur"].as_f64().unwrap_or(0.0) / 1e3;
        slot.1 += 1;
    }
    let mut rows: Vec<_> = by_name.into_iter().collect();
    rows.sort_by(|a, b| b.1.0.total_cmp(&a.1.0));
    let mut out = format!("trace, ms per second (count) over {seconds:.0} s:\n");
    for ((thread, name), (ms, n)) in rows.into_iter().take(top) {
        out += &format!(
            "  {:7.1}  ({n:5})  {thread}: {name}\n",
            ms / seconds.max(1e-9)
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_rank_by_time() {
        let profile = serde_json::json!({"nodes": [
            {"hitCount": 3, "callFrame": {"functionName": "paint", "url": "http://x/a.wasm"}},
            {"hitCount": 1, "callFrame": {"functionName": "", "url": "http://x/b.js"}},
        ]});
        let text = profile_summary(&profile, 5);
        assert!(text.starts_with("self time of 4 samples"), "{text}");
        assert!(
            text.find("paint a.wasm") < text.find("(anonymous) b.js"),
            "{text}"
        );
        let events = [
            serde_json::json!({"ph": "M", "name": "thread_name", "pid": 1, "tid": 2,
                "args": {"name": "CrGpuMain"}}),
            serde_json::json!({"ph": "X", "name": "Flush", "pid": 1, "tid": 2, "dur": 4000.0}),
            serde_json::json!({"ph": "X", "name": "Flush", "pid": 1, "tid": 2, "dur": 6000.0}),
        ];
        let text = trace_summary(&events, 2.0, 5);
        assert!(text.contains("5.0  (    2)  CrGpuMain: Flush"), "{text}");
    }
}
