//! The figures of `tandem-dev bench ui`: what one sample reads from the page's
//! probe and the server's state, one run's summary (frames per second,
//! staleness quantiles, telemetry lost) and the comparison across servers.

use serde::Serialize;
use serde_json::Value;

/// One sample: the page's probe values and the server's time, read one
/// right after the other.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Seconds since sampling began.
    pub at: f64,
    /// Frames the page has drawn (`frame`).
    pub frame: Option<u64>,
    /// The page's own frames per second (`fps`).
    pub fps: Option<f64>,
    /// Tick time of the newest record the page has drawn (`drawn_t`).
    pub drawn_t: Option<f64>,
    /// Records the page found missing (`records_missing`).
    pub records_missing: Option<u64>,
    /// Messages the page counts as lost (`dropped`).
    pub dropped: Option<u64>,
    /// The server's newest tick time (`GET /api/state` `t`).
    pub server_t: Option<f64>,
    /// Seconds since the page last wrote its probe (during its last frame).
    pub since_publish_s: Option<f64>,
}

impl Sample {
    /// Reads a sample from the probe's `values` and a state reply.
    #[must_use]
    pub fn read(at: f64, values: &Value, state: &Value) -> Self {
        let num = |k: &str| values[k].as_str().and_then(|s| s.parse::<f64>().ok());
        let int = |k: &str| values[k].as_str().and_then(|s| s.parse::<u64>().ok());
        Self {
            at,
            frame: int("frame"),
            fps: num("fps"),
            drawn_t: num("drawn_t"),
            records_missing: int("records_missing"),
            dropped: int("dropped"),
            server_t: super::ui::state_t(state).ok(),
            since_publish_s: None,
        }
    }
}

/// Nearest-rank quantiles (ms).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Quantiles {
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

/// The nearest-rank `p` quantile of sorted `v` (0 when empty).
#[must_use]
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// One run's figures.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// The server (binary path or address).
    pub label: String,
    /// Its index in the order given.
    pub server: usize,
    /// Round, from 0.
    pub round: usize,
    /// Samples taken.
    pub samples: usize,
    /// Seconds sampled.
    pub seconds: f64,
    /// Frames drawn per second, from the `frame` counter over the run.
    pub frames_per_s: f64,
    /// The page's own `fps`: mean over the samples.
    pub fps_mean: Option<f64>,
    /// Its 5th percentile (the slow seconds).
    pub fps_p5: Option<f64>,
    /// Server time minus the newest drawn tick time (ms).
    pub staleness_ms: Option<Quantiles>,
    /// How old that tick already was when its frame was built: staleness
    /// minus the time since the frame (ms). The rest of the staleness is
    /// the frame's own rasterising and the wait for the next one.
    pub age_at_draw_ms: Option<Quantiles>,
    /// Records that never reached the page over the run (gaps in the grid
    /// index that the loop's own skipped periods do not explain).
    pub records_missing: Option<u64>,
    /// Messages the page counted as lost over the run.
    pub page_dropped: Option<u64>,
    /// Server-side losses over the run.
    pub server_loss: ServerLoss,
    /// 1-minute load average at the start and the end.
    pub loadavg: [f64; 2],
    /// How the page painted (`lite` or `full`, the probe's `paint`).
    pub paint: Option<String>,
}

fn delta<T: Copy>(samples: &[Sample], get: impl Fn(&Sample) -> Option<T>) -> Option<(T, T)> {
    let first = samples.iter().find_map(&get)?;
    let last = samples.iter().rev().find_map(&get)?;
    Some((first, last))
}

/// What the server lost over a run (`GET /api/state` before and after).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct ServerLoss {
    /// Messages lagging clients lost (`telemetry.lost_messages`).
    pub lagged_messages: u64,
    /// Records the control thread could not queue for telemetry
    /// (`loop_stats.telemetry_dropped`).
    pub ring_dropped: u64,
}

impl ServerLoss {
    /// The counters of a state reply.
    #[must_use]
    pub fn of(state: &Value) -> Self {
        Self {
            lagged_messages: state["telemetry"]["lost_messages"].as_u64().unwrap_or(0),
            ring_dropped: state["loop_stats"]["telemetry_dropped"]
                .as_u64()
                .unwrap_or(0),
        }
    }

    /// `self` minus an earlier reading.
    #[must_use]
    pub fn since(self, before: Self) -> Self {
        Self {
            lagged_messages: self.lagged_messages.saturating_sub(before.lagged_messages),
            ring_dropped: self.ring_dropped.saturating_sub(before.ring_dropped),
        }
    }
}

/// Summarises a run's samples.
#[must_use]
pub fn summarise(
    label: String,
    round: usize,
    samples: &[Sample],
    server_loss: ServerLoss,
    loadavg: [f64; 2],
) -> RunReport {
    let seconds = match (samples.first(), samples.last()) {
        (Some(a), Some(b)) => b.at - a.at,
        _ => 0.0,
    };
    let frames_per_s = delta(samples, |s| s.frame)
        .map_or(0.0, |(a, b)| b.saturating_sub(a) as f64 / seconds.max(1e-9));
    let mut fps: Vec<f64> = samples.iter().filter_map(|s| s.fps).collect();
    fps.sort_by(f64::total_cmp);
    let mut stale: Vec<f64> = samples
        .iter()
        .filter_map(|s| Some((s.server_t? - s.drawn_t?) * 1e3))
        .collect();
    stale.sort_by(f64::total_cmp);
    let mut age: Vec<f64> = samples
        .iter()
        .filter_map(|s| Some((s.server_t? - s.drawn_t? - s.since_publish_s?) * 1e3))
        .collect();
    age.sort_by(f64::total_cmp);
    let quantiles = |v: &[f64]| {
        (!v.is_empty()).then(|| Quantiles {
            p50: quantile(v, 0.50),
            p99: quantile(v, 0.99),
            max: quantile(v, 1.0),
        })
    };
    RunReport {
        label,
        server: 0,
        round,
        samples: samples.len(),
        seconds,
        frames_per_s,
        fps_mean: (!fps.is_empty()).then(|| fps.iter().sum::<f64>() / fps.len() as f64),
        fps_p5: (!fps.is_empty()).then(|| quantile(&fps, 0.05)),
        staleness_ms: quantiles(&stale),
        age_at_draw_ms: quantiles(&age),
        records_missing: delta(samples, |s| s.records_missing).map(|(a, b)| b.saturating_sub(a)),
        page_dropped: delta(samples, |s| s.dropped).map(|(a, b)| b.saturating_sub(a)),
        server_loss,
        loadavg,
        paint: None,
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "n/a".to_owned(), |v| format!("{v:.digits$}"))
}

impl RunReport {
    /// Telemetry lost over the run, all counts together (the unknown as 0).
    #[must_use]
    pub fn lost(&self) -> u64 {
        self.records_missing.unwrap_or(0)
            + self.page_dropped.unwrap_or(0)
            + self.server_loss.lagged_messages
            + self.server_loss.ring_dropped
    }

    /// One line of text.
    #[must_use]
    pub fn line(&self) -> String {
        let s = self.staleness_ms;
        format!(
            "[{}] round {} {} (paint {}): {:.2} frames/s (probe fps mean {} p5 {}), staleness ms p50/p99/max \
             {}/{}/{} (age when drawn p50 {}), lost: {} records missing, {} page-dropped, {} server-lagged, {} ring-dropped; \
             load {:.2}→{:.2}",
            self.server,
            self.round,
            self.label,
            self.paint.as_deref().unwrap_or("n/a"),
            self.frames_per_s,
            opt(self.fps_mean, 2),
            opt(self.fps_p5, 2),
            opt(s.map(|q| q.p50), 0),
            opt(s.map(|q| q.p99), 0),
            opt(s.map(|q| q.max), 0),
            opt(self.age_at_draw_ms.map(|q| q.p50), 0),
            self.records_missing
                .map_or_else(|| "n/a".to_owned(), |v| v.to_string()),
            self.page_dropped
                .map_or_else(|| "n/a".to_owned(), |v| v.to_string()),
            self.server_loss.lagged_messages,
            self.server_loss.ring_dropped,
            self.loadavg[0],
            self.loadavg[1],
        )
    }
}

/// Every run, then each server's mean over its rounds and its ratio to the
/// first server's.
#[must_use]
pub fn format_report(reports: &[RunReport]) -> String {
    let mut out = String::new();
    for r in reports {
        out += &r.line();
        out.push('\n');
    }
    let servers = reports.iter().map(|r| r.server).max().map_or(0, |m| m + 1);
    let mean = |i: usize, f: &dyn Fn(&RunReport) -> Option<f64>| {
        let v: Vec<f64> = reports
            .iter()
            .filter(|r| r.server == i)
            .filter_map(f)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    };
    let base_fps = mean(0, &|r| Some(r.frames_per_s));
    let base_p99 = mean(0, &|r| r.staleness_ms.map(|q| q.p99));
    for i in 0..servers {
        let label = reports
            .iter()
            .find(|r| r.server == i)
            .map_or("", |r| r.label.as_str());
        let fps = mean(i, &|r| Some(r.frames_per_s));
        let p99 = mean(i, &|r| r.staleness_ms.map(|q| q.p99));
        let worst = reports
            .iter()
            .filter(|r| r.server == i)
            .filter_map(|r| r.staleness_ms.map(|q| q.max))
            .reduce(f64::max);
        let lost: u64 = reports
            .iter()
            .filter(|r| r.server == i)
            .map(RunReport::lost)
            .sum();
        let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) if b > 0.0 => format!("{:.2}×", a / b),
            _ => "n/a".to_owned(),
        };
        out += &format!(
            "[{i}] {label}: mean {} frames/s ({} of [0]), staleness p99 {} ms ({} of [0]), \
             worst {} ms, lost {lost}\n",
            opt(fps, 2),
            ratio(fps, base_fps),
            opt(p99, 0),
            ratio(p99, base_p99),
            opt(worst, 0),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(at: f64, frame: u64, drawn: f64, server: f64, missing: u64) -> Sample {
        Sample {
            at,
            frame: Some(frame),
            fps: Some(frame as f64),
            drawn_t: Some(drawn),
            records_missing: Some(missing),
            dropped: Some(0),
            server_t: Some(server),
            since_publish_s: Some(0.02),
        }
    }

    #[test]
    fn a_run_summarises_rate_staleness_and_loss() {
        let samples = [
            sample(0.0, 10, 1.0, 1.05, 4),
            sample(1.0, 20, 2.0, 2.2, 4),
            sample(2.0, 40, 3.0, 3.1, 14),
        ];
        let server = ServerLoss {
            lagged_messages: 2,
            ring_dropped: 1,
        };
        let r = summarise("x".into(), 0, &samples, server, [0.5, 0.6]);
        assert!((r.frames_per_s - 15.0).abs() < 1e-9);
        let q = r.staleness_ms.expect("staleness");
        assert!((q.p50 - 100.0).abs() < 1e-6, "{q:?}");
        assert!((q.max - 200.0).abs() < 1e-6, "{q:?}");
        let age = r.age_at_draw_ms.expect("age");
        assert!(
            (age.p50 - 80.0).abs() < 1e-6,
            "20 ms since the frame: {age:?}"
        );
        assert_eq!(r.records_missing, Some(10), "counted over the run only");
        assert_eq!(r.lost(), 13);
        assert!(format_report(&[r]).contains("1.00× of [0]"));
    }

    #[test]
    fn an_old_page_without_the_new_probe_values_still_counts_frames() {
        let values = serde_json::json!({"frame": "7", "ticks": "100"});
        let s = Sample::read(0.5, &values, &serde_json::json!({"t": 3.0}));
        assert_eq!((s.frame, s.drawn_t, s.server_t), (Some(7), None, Some(3.0)));
        let later = Sample {
            at: 1.5,
            frame: Some(9),
            ..s
        };
        let r = summarise(
            "old".into(),
            1,
            &[s, later],
            ServerLoss::default(),
            [0.0; 2],
        );
        assert!((r.frames_per_s - 2.0).abs() < 1e-9);
        assert!(r.staleness_ms.is_none() && r.fps_mean.is_none());
        assert!(r.line().contains("n/a"));
    }

    #[test]
    fn server_losses_count_from_the_first_reading() {
        let state = |lagged: u64, ring: u64| {
            serde_json::json!({"telemetry": {"lost_messages": lagged},
                "loop_stats": {"telemetry_dropped": ring}})
        };
        let loss = ServerLoss::of(&state(7, 3)).since(ServerLoss::of(&state(5, 3)));
        assert_eq!((loss.lagged_messages, loss.ring_dropped), (2, 0));
    }

    #[test]
    fn nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert!((quantile(&v, 0.05) - 5.0).abs() < 1e-9);
        assert!((quantile(&v, 0.99) - 99.0).abs() < 1e-9);
        assert!(quantile(&[], 0.5).abs() < 1e-9);
    }
}
