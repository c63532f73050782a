//! The cursor readout: with the pointer over any plot, the time under it
//! and every series' value there (the nearest sample of the history drawn,
//! and of the overlaid trial B); otherwise the record shown now (the newest
//! live, the playhead's in review).

use crate::model::{History, Signal};
use crate::state::Dashboard;

const N: usize = Signal::ALL.len();

/// The values the headers show this frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Readout {
    /// The cursor time (s), when the pointer was over a plot.
    pub time: Option<f64>,
    a: [Option<f32>; N],
    b: [Option<f32>; N],
}

/// The sample of `h` nearest `t`, unless `t` is off its data (by more
/// than 10 ms): off a trial's end the readout shows no value, not the last.
fn near(h: &History, t: f64) -> Option<u64> {
    let (first, last) = h.time_range()?;
    (t >= first - 0.01 && t <= last + 0.01)
        .then(|| h.nearest(t))
        .flatten()
}

impl Readout {
    /// The readout for the cursor time of the last frame.
    #[must_use]
    pub fn new(s: &Dashboard) -> Self {
        let mut out = Self {
            time: s.plots.cursor_t,
            a: [None; N],
            b: [None; N],
        };
        match s.plots.cursor_t {
            Some(t) => {
                let h = s.plot_history();
                if let Some(i) = near(h, t) {
                    for sig in Signal::ALL {
                        out.a[sig.index()] = Some(h.series(sig.index()).at(i));
                    }
                }
                if let Some((b, offset)) = s.plot_overlay()
                    && let Some(i) = near(b, t - offset)
                {
                    for sig in Signal::ALL {
                        out.b[sig.index()] = Some(b.series(sig.index()).at(i));
                    }
                }
            }
            None => {
                if let Some(r) = s.shown_record() {
                    for sig in Signal::ALL {
                        out.a[sig.index()] = Some(sig.of(r));
                    }
                }
            }
        }
        out
    }

    /// The legend text of `signal`: its name and value(s).
    #[must_use]
    pub fn text(&self, signal: Signal) -> String {
        let mut text = signal.label().to_owned();
        if let Some(v) = self.a[signal.index()] {
            text.push_str(&format!(" {v:.2}"));
        }
        if let Some(v) = self.b[signal.index()] {
            text.push_str(&format!(" (B {v:.2})"));
        }
        text
    }
}
