//! The native console's probe, for `tandem-dev bench ui --native`: with
//! `--probe-file PATH` the app adds each frame's figures (the same as the
//! page's: `fps`, `drawn_t`, `dropped`, `records_missing`, `frame`) to its
//! probe and writes the probe's JSON to PATH five times a second (to a
//! temporary file, then renamed, so a reader never sees half of it).

use std::path::PathBuf;

use crate::probe::{FrameRate, frame_figures};
use crate::state::Dashboard;

/// Least time between two writes (app time, s).
const WRITE_EVERY_S: f64 = 0.2;

/// Where and when the probe is written.
#[derive(Debug)]
pub struct ProbeFile {
    path: PathBuf,
    rate: FrameRate,
    next_write_s: f64,
}

impl ProbeFile {
    /// Writes to `path`.
    #[must_use]
    pub fn new(path: PathBuf) -> Self {
        Self {
            path,
            rate: FrameRate::default(),
            next_write_s: 0.0,
        }
    }

    /// A frame was drawn (`frame` is egui's frame counter).
    pub fn frame(&mut self, state: &mut Dashboard, frame: u64) {
        frame_figures(&mut state.probe, &mut self.rate, &state.live, state.now_s);
        state.probe.value("frame", frame.to_string());
        if state.now_s < self.next_write_s {
            return;
        }
        self.next_write_s = state.now_s + WRITE_EVERY_S;
        let tmp = self.path.with_extension("tmp");
        // A failed write only hides the figures from the bench.
        if std::fs::write(&tmp, state.probe.to_json()).is_ok() {
            let _ = std::fs::rename(&tmp, &self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_the_figures_at_most_five_times_a_second() {
        let dir = std::env::temp_dir().join(format!("tandem-probe-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("probe.json");
        let mut file = ProbeFile::new(path.clone());
        let mut s = Dashboard::new(1.0);
        for k in 0..10 {
            s.now_s = f64::from(k) * 0.05;
            file.frame(&mut s, u64::from(k as u8));
        }
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("written")).expect("json");
        // Written at 0.0, 0.2 and 0.4 s: the last write saw frame 8.
        assert_eq!(v["values"]["frame"], "8");
        assert_eq!(v["values"]["fps"], "20.00");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
