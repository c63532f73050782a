//! In-memory stand-ins for the server, for tests and benches: a
//! [`FakeServer`] that answers REST calls at once (validating parameter
//! patches with tandem-core, as the real server does) and records them, and
//! a [`FakeFeed`] the test pushes telemetry into.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use tandem_core::params::Params;

use super::{Api, ApiFailure, FeedEvent, Reply, Request, TelemetryFeed};
use crate::model::telemetry::{Batch, Hello, Lagged, ServerMessage, TickRecord};

#[derive(Debug, Default)]
struct ServerInner {
    params: Params,
    control: String,
    sent: Vec<Request>,
    /// Scripted answers for the next PATCH: (status, body).
    next_patch: VecDeque<(u16, String)>,
    /// Gone: every request fails as if nothing listened.
    unreachable: bool,
}

/// A fake server shared between the test and the [`FakeApi`] it hands out.
#[derive(Debug, Clone, Default)]
pub struct FakeServer {
    inner: Arc<Mutex<ServerInner>>,
}

impl FakeServer {
    /// A server with the default parameters, idle.
    #[must_use]
    pub fn new() -> Self {
        let server = Self::default();
        server.lock().control = "idle".into();
        server
    }

    /// A client of this server, to give to the app.
    #[must_use]
    pub fn api(&self) -> FakeApi {
        FakeApi {
            server: self.clone(),
            ready: Vec::new(),
        }
    }

    /// Every request received, in order.
    #[must_use]
    pub fn sent(&self) -> Vec<Request> {
        self.lock().sent.clone()
    }

    /// The requests that change something (everything but GETs, which the
    /// app also makes on its own to stay in sync).
    #[must_use]
    pub fn commands(&self) -> Vec<Request> {
        self.sent()
            .into_iter()
            .filter(|r| r.method() != "GET")
            .collect()
    }

    /// Forgets the requests received so far.
    pub fn clear_sent(&self) {
        self.lock().sent.clear();
    }

    /// The server's current parameters.
    #[must_use]
    pub fn params(&self) -> Params {
        self.lock().params
    }

    /// The last control action applied ("idle" at first).
    #[must_use]
    pub fn control(&self) -> String {
        self.lock().control.clone()
    }

    /// Makes the next `PATCH /api/params` fail with `status` and `body`
    /// whatever it asks (a server rule the dashboard does not know).
    pub fn fail_next_patch(&self, status: u16, body: &str) {
        self.lock().next_patch.push_back((status, body.to_owned()));
    }

    /// Makes every later request fail without an answer (`false`), as when
    /// the server process is gone, or answer again (`true`).
    pub fn set_reachable(&self, reachable: bool) {
        self.lock().unreachable = !reachable;
    }

    fn lock(&self) -> MutexGuard<'_, ServerInner> {
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn answer(&self, request: &Request) -> Result<String, ApiFailure> {
        let mut s = self.lock();
        s.sent.push(request.clone());
        if s.unreachable {
            return Err(ApiFailure::transport("connection refused"));
        }
        let params_json = |p: &Params| serde_json::to_string(p).unwrap_or_default();
        match request {
            Request::GetParams => Ok(params_json(&s.params)),
            Request::GetState => Ok(serde_json::json!({
                "backend": "sim",
                "control": s.control,
                "params": s.params,
                "links": {"robot": "ok", "sensor": "ok"},
                "loop": {"ticks": 1000, "missed": 0, "late_p99_us": 4.0},
            })
            .to_string()),
            Request::PatchParams(patch) => {
                if let Some((status, body)) = s.next_patch.pop_front() {
                    return Err(ApiFailure::from_response(status, &body));
                }
                let mut params = s.params;
                match params.apply(patch) {
                    Ok(()) => {
                        s.params = params;
                        Ok(params_json(&params))
                    }
                    Err(e) => {
                        let body = serde_json::json!({
                            "error": e.to_string(), "field": e.field, "rule": e.rule,
                        });
                        Err(ApiFailure::from_response(422, &body.to_string()))
                    }
                }
            }
            Request::Control(action) => {
                s.control = action.as_str().to_owned();
                Ok("{}".into())
            }
            Request::SimHand(_) | Request::Scenario(_) => Ok("{}".into()),
        }
    }
}

/// The [`Api`] of a [`FakeServer`]: answers on the next poll.
#[derive(Debug)]
pub struct FakeApi {
    server: FakeServer,
    ready: Vec<Reply>,
}

impl Api for FakeApi {
    fn send(&mut self, request: Request) {
        let outcome = self.server.answer(&request);
        self.ready.push(Reply { request, outcome });
    }

    fn poll(&mut self, out: &mut Vec<Reply>) {
        out.append(&mut self.ready);
    }
}

/// A telemetry feed the test fills; clones share one queue.
#[derive(Debug, Clone, Default)]
pub struct FakeFeed {
    queue: Arc<Mutex<VecDeque<FeedEvent>>>,
    reconnects: Arc<Mutex<Vec<String>>>,
}

impl FakeFeed {
    /// An open feed that has said hello (backend "sim").
    #[must_use]
    pub fn connected() -> Self {
        let feed = Self::default();
        feed.push(FeedEvent::Opened);
        feed.push(FeedEvent::Message(ServerMessage::Hello(Hello {
            schema_version: 1,
            backend: "sim".into(),
            period_s: 0.002,
            params: None,
        })));
        feed
    }

    /// The reasons the app gave each time it asked for a reconnect.
    #[must_use]
    pub fn reconnects(&self) -> Vec<String> {
        self.reconnects
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Queues an event.
    pub fn push(&self, event: FeedEvent) {
        self.queue
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push_back(event);
    }

    /// Queues one batch of ticks, after a `lagged` note if `lost` > 0.
    pub fn push_ticks(&self, records: Vec<TickRecord>, lost: u64) {
        if lost > 0 {
            self.push(FeedEvent::Message(ServerMessage::Lagged(Lagged {
                lost_messages: lost,
                lost_messages_total: lost,
            })));
        }
        self.push(FeedEvent::Message(ServerMessage::Telemetry(Batch {
            records,
        })));
    }
}

impl TelemetryFeed for FakeFeed {
    fn poll(&mut self, out: &mut Vec<FeedEvent>) {
        out.extend(
            self.queue
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .drain(..),
        );
    }

    /// Drops what was queued (the old socket's data) and reports the close,
    /// as the real feeds do.
    fn reconnect(&mut self, reason: &str) {
        self.reconnects
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .push(reason.to_owned());
        let mut queue = self.queue.lock().unwrap_or_else(PoisonError::into_inner);
        queue.clear();
        queue.push_back(FeedEvent::Closed {
            reason: reason.to_owned(),
            retry_in_s: 0.25,
        });
    }
}

/// `n` ticks of a plausible run from `t0_s` (2 ms apart): forces swinging
/// around −10 N, a slow forward walk, growing energy. For tests and demos.
#[must_use]
pub fn synthetic_ticks(t0_s: f64, n: usize) -> Vec<TickRecord> {
    (0..n)
        .map(|k| {
            #[allow(clippy::cast_precision_loss)]
            let t = t0_s + k as f64 * 0.002;
            let s = (t * 2.0).sin();
            let f = [
                -10.0 + 8.0 * s,
                -12.0 - 6.0 * s,
                -9.0 + 4.0 * s,
                -11.0 - 7.0 * s,
            ];
            TickRecord {
                t,
                v: [0.3 + 0.1 * s, 0.05 * s, 0.2 * (t * 0.7).cos()],
                u_h: [8.0 + 3.0 * s, 1.0, 0.5 * s],
                f,
                f_m: 15.0 + 10.0 * s,
                w: 0.5 + 0.4 * s,
                dw_dfm: -0.3 - 0.25 * s,
                f_v: 0.8 * s,
                zeta: 0.55 + 0.45 * (t * 1.3).cos(),
                power: 3.0 * s + 1.0,
                energy: t * 1.5,
                pose: [0.3 * t, 0.05 * t, 0.1 * t],
                robot_pose: [0.3 * t, 0.05 * t, 0.1 * t],
                control: tandem_core::control::ControlMode::Running,
                ..TickRecord::default()
            }
        })
        .collect()
}
