//! The telemetry pump: a named helper thread that wakes on a steady grid
//! just after the control ticks, drains the record ring, cuts the records
//! into messages of consecutive ticks (≤ 20 ms each), serialises each once
//! and broadcasts it. A bounded broadcast channel: a lagging client loses
//! old messages (and is told), nobody waits, the loop never notices.

use std::sync::Arc;
use std::thread::JoinHandle;

use axum::extract::ws::Utf8Bytes;
use rtrb::Consumer;
use serde::Serialize;
use tandem_core::control::{LagSample, LagWatch};
use tandem_core::loop_stats::LoopStatsSnapshot;
use tandem_core::telemetry::{TelemetryRecord, batches};
use tokio::sync::broadcast;

use super::status::StatusBoard;
use crate::clock;
use tandem_core::trial::record::{AppliedCommand, TimedCommand};

use crate::control::AppliedParams;
use crate::recorder::RecorderHandle;

/// One message: consecutive records, and their JSON, serialised once for
/// every full-rate client.
#[derive(Debug)]
pub struct TelemetryBatch {
    /// The records, oldest first.
    pub records: Box<[TelemetryRecord]>,
    /// `{"type":"telemetry","records":[…]}`.
    pub json: Utf8Bytes,
}

#[derive(Serialize)]
struct Wire<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    records: &'a [TelemetryRecord],
}

impl TelemetryBatch {
    /// Serialises `records` as a telemetry message.
    #[must_use]
    pub fn encode(records: &[TelemetryRecord]) -> Utf8Bytes {
        let wire = Wire {
            kind: "telemetry",
            records,
        };
        serde_json::to_string(&wire).unwrap_or_default().into()
    }
}

/// Pump timing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PumpConfig {
    /// Flush every this long (ns).
    pub flush_ns: u64,
    /// Wake this long after a control tick's deadline (ns).
    pub offset_ns: u64,
    /// The control loop's epoch (ns).
    pub epoch_ns: u64,
    /// SCHED_FIFO priority (0: normal scheduling).
    pub priority: u8,
}

/// Spawns the pump. It ends after the control thread has gone and the ring
/// is drained, dropping the broadcast sender so every client sees the end.
///
/// # Errors
/// The thread could not be spawned.
pub fn spawn_pump(
    mut records: Consumer<TelemetryRecord>,
    mut stats: Consumer<LoopStatsSnapshot>,
    mut applied: Consumer<TimedCommand>,
    board: Arc<StatusBoard>,
    tx: broadcast::Sender<Arc<TelemetryBatch>>,
    recorder: Option<RecorderHandle>,
    config: PumpConfig,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name("tandem-telemetry".to_owned())
        .spawn(move || {
            if config.priority > 0
                && let Err(e) = crate::realtime::set_current_thread_fifo(config.priority)
            {
                tracing::warn!("telemetry pump: {e}");
            }
            let flush_ns = config.flush_ns.max(1);
            let mut next = config.epoch_ns + config.offset_ns;
            let mut buf: Vec<TelemetryRecord> = Vec::with_capacity(records.buffer().capacity());
            let mut lag = LagFeed::default();
            loop {
                clock::sleep_until(next);
                let now = clock::now_ns();
                // Steady grid; after a stall, no burst of catch-up wakes.
                next += flush_ns;
                if next <= now {
                    next += (now - next) / flush_ns * flush_ns + flush_ns;
                }
                let ended = records.is_abandoned();
                while let Ok(r) = records.pop() {
                    buf.push(r);
                }
                let mut snapshot = None;
                while let Ok(s) = stats.pop() {
                    snapshot = Some(s);
                }
                // Recorder, then board, then clients: an API ack that follows
                // the board sees its records (and the parameter set they
                // carry) already handed to the recorder, and a client that
                // has seen a record finds `GET /api/state` already at least
                // as new.
                let mut changes = Vec::new();
                while let Ok(a) = applied.pop() {
                    changes.push(a);
                }
                if let Some(r) = &recorder {
                    record_in_loop_order(r, &buf, &changes);
                }
                for c in changes {
                    if let AppliedCommand::Params { params } = c.command {
                        board.publish_params(AppliedParams {
                            seq: c.cmd_seq,
                            params,
                        });
                    }
                }
                if !buf.is_empty() {
                    buf.iter().for_each(|r| lag.push(r));
                    board.publish_lag(lag.watch.estimate());
                }
                board.publish(buf.last().copied(), snapshot);
                for chunk in batches(&buf) {
                    let batch = TelemetryBatch {
                        records: chunk.into(),
                        json: TelemetryBatch::encode(chunk),
                    };
                    // No receiver is fine: nobody is watching.
                    let _ = tx.send(Arc::new(batch));
                }
                buf.clear();
                if ended {
                    board.mark_loop_ended();
                    break;
                }
            }
        })
}

/// The lag watch fed from the records in loop order: each record's
/// reported velocity is paired with the command the previous record sent
/// (its `v`, or the stand's zero in shadow mode), which was in force until
/// this tick. A gap in the ticks (a dropped record) breaks the pairing.
#[derive(Debug, Default)]
struct LagFeed {
    watch: LagWatch,
    previous: Option<(u64, [f64; 3])>,
}

impl LagFeed {
    fn push(&mut self, r: &TelemetryRecord) {
        let sent = if r.shadow { [0.0; 3] } else { r.v };
        let commanded = match self.previous {
            Some((seq, v)) if seq.wrapping_add(1) == r.seq => Some(v),
            _ => None,
        };
        self.previous = Some((r.seq, sent));
        self.watch.push(&LagSample {
            dt_s: r.dt,
            commanded: commanded.unwrap_or([0.0; 3]),
            reported: r.robot_velocity,
            // No pairing: as if the state were unknown (the watch starts
            // its segment again).
            state_age_s: commanded.and(r.state_age),
        });
    }
}

/// Hands `records` and the commands applied among them to the recorder
/// in the loop's order: each command goes in just before the record of
/// the tick it preceded, so the recorder files it with that tick.
fn record_in_loop_order(
    recorder: &RecorderHandle,
    records: &[TelemetryRecord],
    changes: &[TimedCommand],
) {
    let mut rest = records;
    for change in changes {
        let split = rest
            .iter()
            .position(|r| r.seq >= change.seq)
            .unwrap_or(rest.len());
        let (before, after) = rest.split_at(split);
        if !before.is_empty() {
            recorder.records(before);
        }
        recorder.command(*change);
        rest = after;
    }
    recorder.records(rest);
}
