//! Review of a recorded trial: what the plots and the top-down
//! view draw when they show a trial instead of the live stream.
//!
//! This file holds the review model (loading a trial, the playhead, the
//! A/B overlay) that the panels draw through the dashboard's state, which
//! chooses between a trial under review and the live stream: the plots
//! read `state::Dashboard`'s `plot_history`, `plot_overlay`,
//! `plot_markers` and `playhead_s`; the top-down view reads its
//! `shown_record` and `shown_path`.

use crate::model::History;
use crate::model::path::Path;
pub use crate::model::review_play::{Align, SPEEDS};
use crate::model::telemetry::TickRecord;
use tandem_core::trial::record::TrialRecord;

/// What kind of moment a marker notes, for its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerKind {
    /// A parameter changed.
    Param,
    /// An e-stop was pressed.
    Estop,
    /// The object detached.
    Detach,
    /// The control mode changed.
    Mode,
    /// Anything else the trial lists.
    Other,
}

/// A moment of a trial drawn as a vertical line on every plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// Trial time (s), on the trial's own time axis.
    pub t: f64,
    /// What it marks.
    pub kind: MarkerKind,
    /// A short text for its tooltip, e.g. `"k1: 0.5 -> 0.8"` (egui's default
    /// fonts have no `→`).
    pub label: String,
}

/// One recorded trial in memory.
#[derive(Debug)]
pub struct LoadedTrial {
    /// The trial's name (its file stem).
    pub name: String,
    /// Every tick of the trial, at the full rate.
    pub history: History,
    /// Its events.
    pub markers: Vec<Marker>,
    /// The robot's path over the whole trial.
    pub path: Path,
    /// Every tick record (for the top-down view at the playhead).
    pub records: Vec<TickRecord>,
    /// Its `NAME.trial.json` (labels, metrics, events), when it came with
    /// one.
    pub info: Option<TrialRecord>,
}

impl LoadedTrial {
    /// A trial from its records and markers (records in time order).
    #[must_use]
    pub fn new(name: impl Into<String>, records: Vec<TickRecord>, markers: Vec<Marker>) -> Self {
        let mut history = History::for_telemetry(
            records.last().map_or(1.0, |r| r.t - records[0].t + 1.0),
            crate::model::telemetry::DEFAULT_DT_S,
        );
        let mut path = Path::new(16_384, 0.005);
        for r in &records {
            history.push_record(r);
            path.offer([r.robot_pose[0], r.robot_pose[1]]);
        }
        Self {
            name: name.into(),
            history,
            markers,
            path,
            records,
            info: None,
        }
    }

    /// Time (s) of the first record (0 without records).
    #[must_use]
    pub fn start_s(&self) -> f64 {
        self.records.first().map_or(0.0, |r| r.t)
    }

    /// Time (s) of the last record (0 without records).
    #[must_use]
    pub fn end_s(&self) -> f64 {
        self.records.last().map_or(0.0, |r| r.t)
    }

    /// The record at or just before trial time `t` (the first one before
    /// the start).
    #[must_use]
    pub fn record_at(&self, t: f64) -> Option<&TickRecord> {
        let i = self.records.partition_point(|r| r.t <= t);
        self.records.get(i.saturating_sub(1))
    }
}

/// The review view: trial A, optionally trial B overlaid, and the playhead.
#[derive(Debug)]
pub struct Review {
    /// The trial the plots show.
    pub a: LoadedTrial,
    /// The trial overlaid on A, if any.
    pub b: Option<LoadedTrial>,
    /// Added to B's times to align them with A's (s).
    pub b_offset_s: f64,
    /// The playhead, in A's time (s).
    pub playhead_s: f64,
    /// Playback: whether the playhead moves.
    pub playing: bool,
    /// Playback speed, one of [`SPEEDS`].
    pub speed: f64,
    /// App time (s) of the last [`Review::advance`] while playing.
    pub last_advance_s: Option<f64>,
    /// How B is aligned with A.
    pub align: Align,
    /// Why the last alignment could not be made, for the review bar.
    pub note: Option<String>,
}

impl Review {
    /// Reviewing `a` alone, the playhead at its start.
    #[must_use]
    pub fn new(a: LoadedTrial) -> Self {
        let playhead_s = a.records.first().map_or(0.0, |r| r.t);
        Self {
            a,
            b: None,
            b_offset_s: 0.0,
            playhead_s,
            playing: false,
            speed: 1.0,
            last_advance_s: None,
            align: Align::Start,
            note: None,
        }
    }
}
