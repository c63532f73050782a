//! REST in the browser: `fetch` through ehttp. Replies are queued by the
//! callbacks and collected by [`Api::poll`].

use std::sync::{Arc, Mutex};

use super::{Api, ApiFailure, Endpoint, Request, Response};

/// The real REST client for the browser.
pub struct WebApi {
    endpoint: Endpoint,
    replies: Arc<Mutex<Vec<Response>>>,
    wake: Arc<dyn Fn() + Send + Sync>,
    /// The hand's fixed-rate sender.
    hand: super::web_hand::WebHand,
    /// The manual drive's fixed-rate sender.
    drive: super::web_drive::WebDrive,
}

impl std::fmt::Debug for WebApi {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebApi")
            .field("endpoint", &self.endpoint)
            .finish_non_exhaustive()
    }
}

impl WebApi {
    /// A client of `endpoint`; `wake` repaints the UI after each reply.
    #[must_use]
    pub fn new(endpoint: Endpoint, wake: impl Fn() + Send + Sync + 'static) -> Self {
        let replies = Arc::default();
        let hand = super::web_hand::WebHand::start(&endpoint, Arc::clone(&replies));
        let drive = super::web_drive::WebDrive::start(&endpoint);
        Self {
            endpoint,
            replies,
            wake: Arc::new(wake),
            hand,
            drive,
        }
    }
}

fn method(request: &Request) -> ehttp::Method {
    match request.method() {
        "GET" => ehttp::Method::GET,
        "PATCH" => ehttp::Method::PATCH,
        "PUT" => ehttp::Method::PUT,
        _ => ehttp::Method::POST,
    }
}

impl Api for WebApi {
    fn send(&mut self, request: Request) {
        let mut http = ehttp::Request::get(self.endpoint.http_url(&request.path()))
            .with_method(method(&request));
        if let Some(auth) = self.endpoint.authorization() {
            http = http.with_header("Authorization", auth);
        }
        if let Some(body) = request.body() {
            http = http
                .with_header("Content-Type", "application/json")
                .with_body(body.into_bytes());
        }
        let replies = Arc::clone(&self.replies);
        let wake = Arc::clone(&self.wake);
        ehttp::fetch(http, move |result| {
            let outcome = match result {
                Ok(r) if r.ok => Ok(r.text().unwrap_or_default().to_owned()),
                Ok(r) => Err(ApiFailure::from_response(
                    r.status,
                    r.text().unwrap_or_default(),
                )),
                Err(e) => Err(ApiFailure::transport(format!("server unreachable: {e}"))),
            };
            if let Ok(mut q) = replies.lock() {
                q.push(Response::new(request, outcome));
            }
            wake();
        });
    }

    fn poll(&mut self, out: &mut Vec<Response>) {
        if let Ok(mut q) = self.replies.lock() {
            out.append(&mut q);
        }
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
