//! Where the key widgets are on screen, by name. egui draws into one canvas,
//! so a browser test cannot find a button in the DOM; the web build
//! publishes these rectangles (and a few values) on the canvas element as
//! `data-probe` JSON for the test to read.

use std::collections::BTreeMap;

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

#[cfg(test)]
mod tests {
    use super::*;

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
