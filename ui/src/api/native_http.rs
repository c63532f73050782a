//! REST on native: two named worker threads running ureq (plain HTTP; the
//! lab LAN needs no TLS). Stops (e-stop, stop) have their own worker so they
//! never wait behind a slow request. Queues are bounded: a full one fails
//! the request at once instead of blocking the UI.

use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::time::Duration;

use super::{Api, ApiFailure, Endpoint, Request, Response};

const QUEUE: usize = 64;

/// Largest answer read (bytes): ureq's default of 10 MB, except a whole
/// trial's CSV (about 128 KB per second of trial).
const BODY_LIMIT: u64 = 10 << 20;
/// Largest trial CSV read (bytes): a little over an hour of trial.
const CSV_LIMIT: u64 = 1 << 30;
/// Time for a whole trial CSV to arrive (the others get 5 s).
const CSV_TIMEOUT: Duration = Duration::from_secs(120);

/// The real REST client for the native app.
#[derive(Debug)]
pub struct NativeApi {
    normal: SyncSender<Request>,
    urgent: SyncSender<Request>,
    replies: Receiver<Response>,
    /// Failures decided on this thread (queue full, worker gone).
    local: Vec<Response>,
    /// The hand's fixed-rate sender.
    hand: super::native_hand::NativeHand,
    /// The manual drive's fixed-rate sender.
    drive: super::native_drive::NativeDrive,
}

impl NativeApi {
    /// Starts the workers. `wake` is called after each reply so the UI
    /// repaints (an `egui::Context::request_repaint`).
    ///
    /// # Errors
    /// The OS refused to start a thread.
    pub fn start(
        endpoint: &Endpoint,
        wake: impl Fn() + Send + Clone + 'static,
    ) -> std::io::Result<Self> {
        let (reply_tx, replies) = sync_channel(QUEUE * 4);
        let normal = spawn_worker("tandem-ui-http", endpoint, reply_tx.clone(), wake.clone())?;
        let hand = super::native_hand::NativeHand::start(endpoint, reply_tx.clone(), wake.clone())?;
        let drive = super::native_drive::NativeDrive::start(endpoint, wake.clone())?;
        let urgent = spawn_worker("tandem-ui-http-stop", endpoint, reply_tx, wake)?;
        Ok(Self {
            normal,
            urgent,
            replies,
            local: Vec::new(),
            hand,
            drive,
        })
    }
}

impl Api for NativeApi {
    fn send(&mut self, request: Request) {
        let queue = if request.is_urgent() {
            &self.urgent
        } else {
            &self.normal
        };
        let why = match queue.try_send(request) {
            Ok(()) => return,
            Err(TrySendError::Full(r)) => (r, "request queue full: server too slow"),
            Err(TrySendError::Disconnected(r)) => (r, "HTTP worker stopped"),
        };
        self.local.push(Response {
            request: why.0,
            outcome: Err(ApiFailure::transport(why.1)),
        });
    }

    fn poll(&mut self, out: &mut Vec<Response>) {
        out.append(&mut self.local);
        out.extend(self.replies.try_iter());
    }

    fn hold_hand(&mut self, force: Option<super::HandForce>, _now_s: f64) {
        self.hand.renew(force);
    }

    fn hold_drive(&mut self, target: Option<[f64; 3]>, _now_s: f64) {
        self.drive.renew(target);
    }

    fn drive_link(&self) -> super::DriveLink {
        self.drive.link()
    }
}

fn spawn_worker(
    name: &str,
    endpoint: &Endpoint,
    replies: SyncSender<Response>,
    wake: impl Fn() + Send + 'static,
) -> std::io::Result<SyncSender<Request>> {
    let (tx, rx) = sync_channel::<Request>(QUEUE);
    let endpoint = endpoint.clone();
    std::thread::Builder::new()
        .name(name.to_owned())
        .spawn(move || {
            let agent: ureq::Agent = ureq::Agent::config_builder()
                .timeout_global(Some(Duration::from_secs(5)))
                .http_status_as_error(false)
                .build()
                .into();
            // Ends when the app drops its sender.
            for request in rx {
                let outcome = call(&agent, &endpoint, &request);
                // The app is gone if this fails; nothing left to do.
                if replies.send(Response::new(request, outcome)).is_err() {
                    break;
                }
                wake();
            }
        })?;
    Ok(tx)
}

pub(super) fn call(
    agent: &ureq::Agent,
    endpoint: &Endpoint,
    request: &Request,
) -> Result<String, ApiFailure> {
    let mut builder = ureq::http::Request::builder()
        .method(request.method())
        .uri(endpoint.http_url(&request.path()));
    if let Some(auth) = endpoint.authorization() {
        builder = builder.header("Authorization", auth);
    }
    let body = request.body();
    if body.is_some() {
        builder = builder.header("Content-Type", "application/json");
    }
    let mut http_request = builder
        .body(body.unwrap_or_default())
        .map_err(|e| ApiFailure::transport(format!("bad request: {e}")))?;
    let whole_trial = matches!(request, Request::GetRecordingCsv(_));
    if whole_trial {
        http_request = agent
            .configure_request(http_request)
            .timeout_global(Some(CSV_TIMEOUT))
            .build();
    }
    let mut response = agent
        .run(http_request)
        .map_err(|e| ApiFailure::transport(format!("server unreachable: {e}")))?;
    let status = response.status().as_u16();
    let text = response
        .body_mut()
        .with_config()
        .limit(if whole_trial { CSV_LIMIT } else { BODY_LIMIT })
        .read_to_string()
        .map_err(|e| ApiFailure::transport(format!("reading the answer: {e}")))?;
    if (200..300).contains(&status) {
        Ok(text)
    } else {
        Err(ApiFailure::from_response(status, &text))
    }
}
