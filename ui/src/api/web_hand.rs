//! The hand's timer in the browser: a `setInterval` every 10 ms asks the
//! shared [`HandHold`] what is due and posts it with `fetch`, so the posts
//! keep their rate between frames (as long as the page's main thread is
//! not blocked by one long frame).

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::{Arc, Mutex};

use wasm_bindgen::JsCast;
use wasm_bindgen::closure::Closure;
use web_time::Instant;

use super::{ApiFailure, Endpoint, HandForce, Request, Response};
use crate::model::hold::HandHold;

/// The app's end: renews the hold; the interval lives as long as it does.
pub struct WebHand {
    hold: Rc<RefCell<HandHold>>,
    epoch: Instant,
    interval: Option<(i32, Closure<dyn FnMut()>)>,
}

impl std::fmt::Debug for WebHand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebHand").finish_non_exhaustive()
    }
}

impl WebHand {
    /// Starts the interval; failures go to `replies`. Without a window
    /// (not in a page) nothing is ever posted.
    pub fn start(endpoint: &Endpoint, replies: Arc<Mutex<Vec<Response>>>) -> Self {
        let hold = Rc::new(RefCell::new(HandHold::default()));
        let epoch = Instant::now();
        let shared = Rc::clone(&hold);
        let endpoint = endpoint.clone();
        let tick = Closure::<dyn FnMut()>::new(move || {
            let now = epoch.elapsed().as_secs_f64();
            let Some(force) = shared
                .borrow_mut()
                .due(now)
                .map(crate::model::hold::Due::force)
            else {
                return;
            };
            let request = Request::SimHand(force);
            let mut http = ehttp::Request::post(
                endpoint.http_url(&request.path()),
                request.body().unwrap_or_default().into_bytes(),
            )
            .with_header("Content-Type", "application/json");
            if let Some(auth) = endpoint.authorization() {
                http = http.with_header("Authorization", auth);
            }
            let replies = Arc::clone(&replies);
            ehttp::fetch(http, move |result| {
                let failure = match result {
                    Ok(r) if r.ok => return,
                    Ok(r) => ApiFailure::from_response(r.status, r.text().unwrap_or_default()),
                    Err(e) => ApiFailure::transport(format!("server unreachable: {e}")),
                };
                if let Ok(mut q) = replies.lock() {
                    q.push(Response {
                        request,
                        outcome: Err(failure),
                    });
                }
            });
        });
        let interval = web_sys::window().and_then(|w| {
            w.set_interval_with_callback_and_timeout_and_arguments_0(
                tick.as_ref().unchecked_ref(),
                10,
            )
            .ok()
        });
        Self {
            hold,
            epoch,
            interval: interval.map(|id| (id, tick)),
        }
    }

    /// Renews (or releases) the hold now.
    pub fn renew(&self, force: Option<HandForce>) {
        let now = self.epoch.elapsed().as_secs_f64();
        self.hold.borrow_mut().renew(force, now);
    }
}

impl Drop for WebHand {
    fn drop(&mut self) {
        if let (Some((id, _)), Some(w)) = (&self.interval, web_sys::window()) {
            w.clear_interval_with_handle(*id);
        }
    }
}
