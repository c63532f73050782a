//! The Foxglove hub: one task that turns the telemetry stream into the
//! channels' messages once (not once per client) and hands every batch to
//! the Foxglove sessions through a bounded broadcast. A session that falls
//! behind loses the oldest batches (counted) and slows nobody: neither
//! the loop (which never waits on the pump), nor the dashboard's clients,
//! nor the other Foxglove clients.

use std::sync::Arc;

use axum::body::Bytes;
use tandem_core::control::ControlRequest;
use tandem_core::foxglove::channels::scene::{SceneEncoder, SceneGeometry, SceneMessages};
use tandem_core::foxglove::channels::signals::encode_record;
use tandem_core::foxglove::channels::{EVENTS, LOG, SCENE, TF, encode_event, encode_log};
use tandem_core::foxglove::ws::{Parameter, changed};
use tandem_core::params::Params;
use tandem_core::telemetry::TelemetryRecord;
use tandem_core::trial::recording::{TrialEvent, param_changes, record_events, request_event};
use tokio::sync::broadcast::{self, error::RecvError};

use crate::live::Live;
use crate::telemetry::FoxgloveStats;
use crate::telemetry::TelemetryBatch;

/// One message of a channel: its index in `tandem_core::foxglove::channels`, its
/// time (Unix ns) and its JSON.
#[derive(Debug, Clone)]
pub struct HubMessage {
    /// Channel index.
    pub channel: usize,
    /// Unix ns.
    pub stamp_ns: u64,
    /// JSON.
    pub payload: Bytes,
}

/// What one telemetry batch became.
#[derive(Debug, Default)]
pub struct HubBatch {
    /// The messages, in tick order.
    pub messages: Vec<HubMessage>,
    /// Parameters whose values changed in these ticks.
    pub params_changed: Vec<Parameter>,
}

/// The encoder's state across batches.
struct Encoder {
    scene: SceneEncoder,
    scratch: [Vec<u8>; 5],
    scene_scratch: SceneMessages,
    prev: Option<TelemetryRecord>,
    params: Params,
    params_seq: u64,
    /// Unix ns of the tick time t = 0.
    unix_at_t0_ns: u64,
}

impl Encoder {
    fn stamp(&self, t: f64) -> u64 {
        self.unix_at_t0_ns
            .saturating_add((t.max(0.0) * 1e9).round() as u64)
    }

    fn events(&mut self, r: &TelemetryRecord, live: &Live, out: &mut HubBatch) -> Vec<TrialEvent> {
        let mut events = Vec::new();
        if r.params_seq != self.params_seq {
            // The pump publishes a set before the records carrying its
            // number: the board has it.
            let applied = live.board.applied_params();
            if applied.seq == r.params_seq {
                events.extend(param_changes(&self.params, &applied.params, r.seq, r.t));
                out.params_changed
                    .extend(changed(&self.params, &applied.params));
                self.params = applied.params;
            }
            self.params_seq = r.params_seq;
        }
        if let Some(prev) = &self.prev {
            if let Some(press) = r
                .estop
                .filter(|p| prev.estop.is_none_or(|q| q.seq != p.seq))
            {
                events.push(request_event(r.seq, r.t, ControlRequest::Estop(press)));
            }
            record_events(prev, r, r.t, &mut events);
        }
        events
    }

    /// Keeps up with `records` without encoding them (no session is
    /// listening): the parameters and the last record only.
    fn follow(&mut self, records: &[TelemetryRecord], live: &Live) {
        let mut ignored = HubBatch::default();
        for r in records {
            let _ = self.events(r, live, &mut ignored);
            self.prev = Some(*r);
        }
    }

    fn batch(&mut self, records: &[TelemetryRecord], live: &Live) -> HubBatch {
        let mut out = HubBatch {
            messages: Vec::with_capacity(records.len() * 6),
            ..HubBatch::default()
        };
        for r in records {
            let stamp_ns = self.stamp(r.t);
            for e in self.events(r, live, &mut out) {
                for (channel, payload) in
                    [(EVENTS, encode_event(&e)), (LOG, encode_log(&e, stamp_ns))]
                {
                    out.messages.push(HubMessage {
                        channel,
                        stamp_ns,
                        payload: payload.into(),
                    });
                }
            }
            for b in self
                .scratch
                .iter_mut()
                .chain(&mut self.scene_scratch.transforms)
            {
                b.clear();
            }
            self.scene_scratch.scene.clear();
            encode_record(r, r.t, &mut self.scratch);
            for (channel, payload) in self.scratch.iter().enumerate() {
                out.messages.push(HubMessage {
                    channel,
                    stamp_ns,
                    payload: Bytes::copy_from_slice(payload),
                });
            }
            let due = self.scene.step(r, stamp_ns, &mut self.scene_scratch);
            if due.tf {
                for t in &self.scene_scratch.transforms {
                    out.messages.push(HubMessage {
                        channel: TF,
                        stamp_ns,
                        payload: Bytes::copy_from_slice(t),
                    });
                }
            }
            if due.scene {
                out.messages.push(HubMessage {
                    channel: SCENE,
                    stamp_ns,
                    payload: Bytes::copy_from_slice(&self.scene_scratch.scene),
                });
            }
            self.prev = Some(*r);
        }
        out
    }
}

/// Unix ns of the monotonic time `epoch_ns` (the loop's t = 0).
fn unix_of_monotonic(epoch_ns: u64) -> u64 {
    let unix_now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    let since_epoch = crate::clock::now_ns().saturating_sub(epoch_ns);
    unix_now.saturating_sub(since_epoch)
}

/// Starts the hub: it reads the telemetry broadcast until the pump ends,
/// then drops `tx` (its sessions see the end).
///
/// # Errors
/// The loop has stopped already.
pub fn spawn(
    live: &Arc<Live>,
    stats: &Arc<FoxgloveStats>,
    epoch_ns: u64,
    tx: broadcast::Sender<Arc<HubBatch>>,
) -> Result<tokio::task::JoinHandle<()>, &'static str> {
    let mut rx = live
        .telemetry
        .upgrade()
        .map(|t| t.subscribe())
        .ok_or("the control loop has stopped")?;
    let applied = live.board.applied_params();
    let mut encoder = Encoder {
        scene: SceneEncoder::new(SceneGeometry::default()),
        scratch: Default::default(),
        scene_scratch: SceneMessages::default(),
        prev: None,
        params: applied.params,
        params_seq: applied.seq,
        unix_at_t0_ns: unix_of_monotonic(epoch_ns),
    };
    let (live, stats) = (live.clone(), stats.clone());
    Ok(tokio::spawn(async move {
        loop {
            let batch: Arc<TelemetryBatch> = match rx.recv().await {
                Ok(b) => b,
                Err(RecvError::Lagged(n)) => {
                    // The hub itself fell behind the pump: the sessions
                    // hear of the gap as a loss of their own.
                    tracing::warn!("foxglove hub lagged: {n} telemetry batches lost");
                    stats
                        .lost_messages
                        .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
                    continue;
                }
                Err(RecvError::Closed) => break,
            };
            if tx.receiver_count() == 0 {
                encoder.follow(&batch.records, &live);
                continue;
            }
            let out = encoder.batch(&batch.records, &live);
            // No session: nothing to do (the error only says so).
            let _ = tx.send(Arc::new(out));
        }
    }))
}
