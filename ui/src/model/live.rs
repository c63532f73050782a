//! The live side: what the telemetry stream brought (the full-rate history,
//! the robot's path, the newest record, the counters), the connection it
//! comes on, and whether the server takes the token. Together they say
//! whether what the dashboard shows is live ([`crate::model::banner`]);
//! [`Live::apply`] is the one way telemetry gets in.

use crate::model::History;
use crate::model::feed::{FeedEvent, FeedStatus};
use crate::model::path::Path;
use crate::model::telemetry::{DEFAULT_DT_S, ServerMessage, TickRecord};

/// The live stream and its connection.
#[derive(Debug)]
pub struct Live {
    /// Telemetry connection.
    pub feed: FeedStatus,
    /// Plotted history at the full rate.
    pub history: History,
    /// The robot's path.
    pub path: Path,
    /// The newest tick record.
    pub latest: Option<TickRecord>,
    /// Tick records received in all.
    pub ticks_received: u64,
    /// App time (s) the last telemetry records arrived.
    pub last_telemetry_s: Option<f64>,
    /// The server refused the token (HTTP 401) on the last request.
    pub auth_refused: bool,
}

impl Live {
    /// Nothing heard yet, with room for `history_secs` at the control rate.
    #[must_use]
    pub fn new(history_secs: f64) -> Self {
        Self {
            feed: FeedStatus::default(),
            history: History::for_telemetry(history_secs, DEFAULT_DT_S),
            path: Path::default(),
            latest: None,
            ticks_received: 0,
            last_telemetry_s: None,
            auth_refused: false,
        }
    }

    /// Applies what the telemetry connection reported, at app time `now_s`.
    pub fn apply(&mut self, event: &FeedEvent, now_s: f64) {
        self.feed.apply(event, now_s);
        match event {
            FeedEvent::Message(ServerMessage::Lagged(lagged)) => {
                self.feed.count_server_drops(lagged.lost_messages);
            }
            FeedEvent::Message(ServerMessage::Telemetry(batch)) => {
                for r in &batch.records {
                    let restarted = self
                        .history
                        .time_range()
                        .is_some_and(|(_, last)| r.t < last);
                    if restarted {
                        // Time went back: the server restarted (or a new
                        // run began); the history restarts with it.
                        self.path.clear();
                        self.feed.notice = Some("the server restarted: new run".into());
                    }
                    self.history.push_record(r);
                    self.path.offer([r.robot_pose[0], r.robot_pose[1]]);
                }
                self.ticks_received += batch.records.len() as u64;
                // Any telemetry message says the stream is alive.
                self.last_telemetry_s = Some(now_s);
                if let Some(last) = batch.records.last() {
                    self.latest = Some(*last);
                }
            }
            _ => {}
        }
    }

    /// Seconds since telemetry last arrived at app time `now_s` (`None`
    /// before the first).
    #[must_use]
    pub fn telemetry_age_s(&self, now_s: f64) -> Option<f64> {
        self.last_telemetry_s.map(|t| (now_s - t).max(0.0))
    }
}

// Exact: the times are the ones pushed.
#[cfg(test)]
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use crate::model::telemetry::Batch;

    fn batch(times: &[f64]) -> FeedEvent {
        let records = times
            .iter()
            .map(|&t| TickRecord {
                t,
                robot_pose: [t, 0.0, 0.0],
                ..TickRecord::default()
            })
            .collect();
        FeedEvent::Message(ServerMessage::Telemetry(Batch { records }))
    }

    #[test]
    fn records_fill_the_history_and_a_restart_starts_the_path_over() {
        let mut live = Live::new(10.0);
        assert_eq!(live.telemetry_age_s(1.0), None);
        live.apply(&FeedEvent::Opened, 0.0);
        live.apply(&batch(&[0.0, 0.002, 0.004]), 1.0);
        assert_eq!(live.ticks_received, 3);
        assert_eq!(live.latest.map(|r| r.t), Some(0.004));
        assert_eq!(live.history.time_range(), Some((0.0, 0.004)));
        assert_eq!(live.telemetry_age_s(1.5), Some(0.5));
        assert!(live.feed.notice.is_none());
        live.apply(&batch(&[0.001]), 2.0);
        assert_eq!(
            live.feed.notice.as_deref(),
            Some("the server restarted: new run")
        );
        assert_eq!(live.ticks_received, 4);
    }
}
