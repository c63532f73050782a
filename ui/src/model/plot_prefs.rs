//! What the reader chose about the plots: which plots are shown
//! beside the seven of the paper, which series are hidden, which plots keep
//! a fixed y range, and where the cursor was. Kept in the dashboard's
//! state (`state::Dashboard`) so it lasts across frames and between live
//! and review.

use std::collections::{BTreeMap, HashSet};
use std::sync::{Arc, Mutex};

use super::Signal;
use super::column_reducer::ColumnReducer;

/// One plot of the dashboard. The first seven are the paper's (Fig. 7 and
/// 9) and always shown; the rest are extras the reader picks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlotId {
    /// Chamber forces f_1..f_4 with f_min.
    Forces,
    /// Barrier margin f_m with f0 and 0.
    Margin,
    /// BAP torque F_v and −∂W/∂f_m.
    Bap,
    /// Damping factor ζ.
    Zeta,
    /// Positive power P⁺.
    Power,
    /// Energy E.
    Energy,
    /// Commanded velocities.
    Velocity,
    /// Hand force u_h,x and u_h,y.
    HandForce,
    /// Hand moment τ.
    HandMoment,
    /// Controller pose x, y, θ.
    Pose,
    /// Barrier potential W.
    Potential,
    /// ∂W/∂f_m.
    DwDfm,
}

impl PlotId {
    /// Every plot, in drawing order.
    pub const ALL: [Self; 12] = [
        Self::Forces,
        Self::Margin,
        Self::Bap,
        Self::Zeta,
        Self::Power,
        Self::Energy,
        Self::Velocity,
        Self::HandForce,
        Self::HandMoment,
        Self::Pose,
        Self::Potential,
        Self::DwDfm,
    ];

    /// The paper's seven plots, shown by default and always.
    #[must_use]
    pub fn is_default(self) -> bool {
        (self as usize) < 7
    }

    /// The egui id of the plot (and its name in the probe).
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            Self::Forces => "plot_forces",
            Self::Margin => "plot_fm",
            Self::Bap => "plot_bap",
            Self::Zeta => "plot_zeta",
            Self::Power => "plot_power",
            Self::Energy => "plot_energy",
            Self::Velocity => "plot_velocity",
            Self::HandForce => "plot_hand_force",
            Self::HandMoment => "plot_hand_moment",
            Self::Pose => "plot_pose",
            Self::Potential => "plot_w",
            Self::DwDfm => "plot_dw_dfm",
        }
    }

    /// The probe name of the plot's data area (inside its axes), where the
    /// left edges must line up.
    #[must_use]
    pub fn frame_id(self) -> &'static str {
        match self {
            Self::Forces => "plot_forces_frame",
            Self::Margin => "plot_fm_frame",
            Self::Bap => "plot_bap_frame",
            Self::Zeta => "plot_zeta_frame",
            Self::Power => "plot_power_frame",
            Self::Energy => "plot_energy_frame",
            Self::Velocity => "plot_velocity_frame",
            Self::HandForce => "plot_hand_force_frame",
            Self::HandMoment => "plot_hand_moment_frame",
            Self::Pose => "plot_pose_frame",
            Self::Potential => "plot_w_frame",
            Self::DwDfm => "plot_dw_dfm_frame",
        }
    }

    /// The title above the plot (also the extra plot's name in the menu).
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Self::Forces => "Forces (N)",
            Self::Margin => "Barrier margin f_m (N)",
            Self::Bap => "BAP torque (N·m)",
            Self::Zeta => "Damping factor ζ",
            Self::Power => "Positive power P+ (W)",
            Self::Energy => "Energy E (J)",
            Self::Velocity => "Velocity (m/s, rad/s)",
            Self::HandForce => "Hand force u_h (N)",
            Self::HandMoment => "Hand moment τ (N·m)",
            Self::Pose => "Controller pose (m, rad)",
            Self::Potential => "Potential W (J)",
            Self::DwDfm => "∂W/∂f_m (J/N)",
        }
    }

    /// The signals it draws.
    #[must_use]
    pub fn signals(self) -> &'static [Signal] {
        match self {
            Self::Forces => &[Signal::F1, Signal::F2, Signal::F3, Signal::F4],
            Self::Margin => &[Signal::FM],
            Self::Bap => &[Signal::FV, Signal::NegDwDfm],
            Self::Zeta => &[Signal::Zeta],
            Self::Power => &[Signal::PowerPos],
            Self::Energy => &[Signal::Energy],
            Self::Velocity => &[Signal::Vx, Signal::Vy, Signal::Omega],
            Self::HandForce => &[Signal::HandFx, Signal::HandFy],
            Self::HandMoment => &[Signal::HandTau],
            Self::Pose => &[Signal::PoseX, Signal::PoseY, Signal::PoseTheta],
            Self::Potential => &[Signal::W],
            Self::DwDfm => &[Signal::DwDfm],
        }
    }

    /// The smallest y span the auto-fit shows, in the plot's unit: at rest
    /// a signal is a flat line in the middle, not its numerical noise
    /// blown up to full height.
    #[must_use]
    pub fn min_span(self) -> f64 {
        match self {
            Self::Forces | Self::Margin | Self::HandForce => 5.0,
            Self::Velocity => 0.1,
            Self::Bap
            | Self::Zeta
            | Self::Power
            | Self::Energy
            | Self::HandMoment
            | Self::Pose
            | Self::Potential
            | Self::DwDfm => 0.5,
        }
    }
}

/// A y range the reader fixed for one plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedRange {
    /// Whether the plot uses it (off: auto-fit).
    pub on: bool,
    /// Bottom of the range.
    pub min: f64,
    /// Top of the range.
    pub max: f64,
}

/// A PNG of the plots asked for and not yet written: the screenshot comes
/// back from the integration in a later frame, through this slot.
pub type ScreenshotSlot = Arc<Mutex<Option<Arc<egui::ColorImage>>>>;

/// The plots' state beside the dashboard's data.
#[derive(Debug, Default)]
pub struct PlotState {
    /// Extra plots the reader turned on.
    pub extra: HashSet<PlotId>,
    /// Series the reader hid (by a click on their legend entry).
    pub hidden: HashSet<Signal>,
    /// Fixed y ranges, by plot.
    pub fixed: BTreeMap<PlotId, FixedRange>,
    /// The time under the pointer when it was over a plot in the last
    /// frame (the readout's time).
    pub cursor_t: Option<f64>,
    /// The x range the plots showed at the end of the last frame (a window
    /// that differs was set from outside and is applied).
    pub seen_x: Option<(f64, f64)>,
    /// The overlaid trial's series (B of an A/B comparison), decimated.
    pub overlay_reducer: ColumnReducer,
    /// A screenshot for "Export view" on its way, and the plots' rect then.
    pub pending_png: Option<(ScreenshotSlot, egui::Rect, String)>,
    /// What the last export did (its paths, or why it failed).
    pub export_message: Option<String>,
}

impl PlotState {
    /// Whether plot `id` is shown.
    #[must_use]
    pub fn shows(&self, id: PlotId) -> bool {
        id.is_default() || self.extra.contains(&id)
    }

    /// The plots shown, in order.
    pub fn shown(&self) -> impl Iterator<Item = PlotId> + '_ {
        PlotId::ALL.into_iter().filter(|p| self.shows(*p))
    }

    /// Whether series `s` is drawn (its plot shown, the series not hidden).
    #[must_use]
    pub fn draws(&self, s: Signal) -> bool {
        !self.hidden.contains(&s) && self.shown().any(|p| p.signals().contains(&s))
    }

    /// The series drawn, in plot order: what "Export view" writes.
    #[must_use]
    pub fn drawn(&self) -> Vec<Signal> {
        self.shown()
            .flat_map(|p| p.signals().iter().copied())
            .filter(|s| !self.hidden.contains(s))
            .collect()
    }

    /// Hides a shown series or shows a hidden one.
    pub fn toggle_hidden(&mut self, s: Signal) {
        if !self.hidden.remove(&s) {
            self.hidden.insert(s);
        }
    }

    /// The fixed y range of plot `id`, if one is on.
    #[must_use]
    pub fn fixed_range(&self, id: PlotId) -> Option<(f64, f64)> {
        self.fixed
            .get(&id)
            .filter(|r| r.on && r.max > r.min)
            .map(|r| (r.min, r.max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seven_plots_by_default_and_every_signal_has_a_plot() {
        let mut p = PlotState::default();
        assert_eq!(p.shown().count(), 7);
        assert!(!p.draws(Signal::W), "extras are off by default");
        p.extra.insert(PlotId::Potential);
        assert!(p.draws(Signal::W));
        for s in Signal::ALL {
            assert_eq!(
                PlotId::ALL
                    .iter()
                    .filter(|p| p.signals().contains(&s))
                    .count(),
                1,
                "{s:?} is in exactly one plot"
            );
        }
        p.toggle_hidden(Signal::F2);
        assert!(!p.draws(Signal::F2));
        let drawn = p.drawn();
        assert_eq!(drawn.len(), 13 - 1 + 1, "13 paper series, f_2 off, W on");
        assert!(!drawn.contains(&Signal::F2) && drawn.contains(&Signal::W));
        assert_eq!(drawn[..3], [Signal::F1, Signal::F3, Signal::F4]);
        p.toggle_hidden(Signal::F2);
        assert!(p.draws(Signal::F2));
    }

    #[test]
    fn a_fixed_range_counts_only_when_on_and_not_empty() {
        let mut p = PlotState::default();
        let r = FixedRange {
            on: false,
            min: -1.0,
            max: 1.0,
        };
        p.fixed.insert(PlotId::Zeta, r);
        assert_eq!(p.fixed_range(PlotId::Zeta), None);
        p.fixed.insert(PlotId::Zeta, FixedRange { on: true, ..r });
        assert_eq!(p.fixed_range(PlotId::Zeta), Some((-1.0, 1.0)));
        p.fixed.insert(
            PlotId::Zeta,
            FixedRange {
                on: true,
                min: 2.0,
                max: 2.0,
            },
        );
        assert_eq!(p.fixed_range(PlotId::Zeta), None);
    }
}
