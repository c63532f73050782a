//! Where the key widgets are on screen, by name. egui draws into one canvas,
//! so a browser test cannot find a button in the DOM; the web build
//! publishes these rectangles (and a few values) on the canvas element as
//! `data-probe` JSON for the test to read.

use std::collections::{BTreeMap, VecDeque};

use crate::model::live::Live;

/// Named rectangles and values of the last frame.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Probe {
    rects: BTreeMap<&'static str, egui::Rect>,
    values: BTreeMap<&'static str, String>,
}

impl Probe {
    /// Records where widget `name` is.
    pub fn rect(&mut self, name: &'static str, rect: egui::Rect) {
        self.rects.insert(name, rect);
    }

    /// Records a value worth reading from outside.
    pub fn value(&mut self, name: &'static str, value: impl Into<String>) {
        self.values.insert(name, value.into());
    }

    /// The value `name`, if one was recorded.
    #[must_use]
    pub fn value_of(&self, name: &str) -> Option<&str> {
        self.values.get(name).map(String::as_str)
    }

    /// The rectangle of widget `name`, if it was drawn.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<egui::Rect> {
        self.rects.get(name).copied()
    }

    /// As JSON: `{"rects": {name: [x, y, w, h]}, "values": {name: text}}`
    /// in CSS pixels (egui points).
    #[must_use]
    pub fn to_json(&self) -> String {
        let rects: serde_json::Map<String, serde_json::Value> = self
            .rects
            .iter()
            .map(|(k, r)| {
                let v = serde_json::json!([r.min.x, r.min.y, r.width(), r.height()]);
                ((*k).to_owned(), v)
            })
            .collect();
        serde_json::json!({ "rects": rects, "values": self.values }).to_string()
    }
}

/// Frames per second over the last second, from the times frames were
/// drawn: the `fps` a browser test or `tandem-dev bench ui` reads.
#[derive(Debug, Clone, Default)]
pub struct FrameRate {
    /// Frame times (s), oldest first: those of the last second and the
    /// newest one before it.
    times: VecDeque<f64>,
}

impl FrameRate {
    /// Notes a frame drawn at `now_s` and returns the rate: the frames
    /// after the oldest kept one over the time since it (0 before a second
    /// frame). At 1.5 frames/s a plain count of the last second would say
    /// 1 or 2; this says 1.5.
    pub fn frame(&mut self, now_s: f64) -> f64 {
        self.times.push_back(now_s);
        while self.times.len() > 2 && self.times[1] <= now_s - 1.0 {
            self.times.pop_front();
        }
        match (self.times.front(), self.times.len()) {
            (Some(&first), n) if n >= 2 && now_s > first => (n - 1) as f64 / (now_s - first),
            _ => 0.0,
        }
    }
}

/// Adds a drawn frame's figures to `probe`: `fps` (over the last second,
/// at app time `now_s`), the newest record's tick time `drawn_t`, and what
/// was lost on the way: `dropped` (messages, counted by the server's
/// `lagged` and here) and `records_missing` (gaps in the records' grid
/// index), all read off the `live` side. The page writes them on its
/// canvas, the native console into its `--probe-file`.
pub fn frame_figures(probe: &mut Probe, rate: &mut FrameRate, live: &Live, now_s: f64) {
    probe.value("fps", format!("{:.2}", rate.frame(now_s)));
    if let Some(r) = &live.latest {
        probe.value("drawn_t", format!("{:.3}", r.t));
    }
    probe.value("dropped", live.feed.dropped().to_string());
    probe.value("records_missing", live.feed.records_missing.to_string());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_rate_over_the_last_second() {
        let mut r = FrameRate::default();
        assert!(r.frame(0.0).abs() < 1e-9, "one frame is no rate");
        let mut fps = 0.0;
        for i in 1..=100 {
            fps = r.frame(f64::from(i) / 30.0);
        }
        assert!((fps - 30.0).abs() < 1e-6, "{fps}");
        assert!(r.times.len() <= 32, "only the last second is kept");
        // Slow frames: 1.5 per second, not 1 or 2.
        let mut slow = FrameRate::default();
        for i in 0..10 {
            fps = slow.frame(f64::from(i) / 1.5);
        }
        assert!((fps - 1.5).abs() < 1e-6, "{fps}");
        // A pause then a frame: the rate falls at once.
        fps = slow.frame(20.0);
        assert!(fps < 0.1, "{fps}");
    }

    #[test]
    fn json_shape() {
        let mut p = Probe::default();
        p.rect(
            "bap",
            egui::Rect::from_min_size(egui::pos2(1.0, 2.0), egui::vec2(3.0, 4.0)),
        );
        p.value("ticks", "7");
        assert_eq!(
            p.to_json(),
            r#"{"rects":{"bap":[1.0,2.0,3.0,4.0]},"values":{"ticks":"7"}}"#
        );
    }
}
