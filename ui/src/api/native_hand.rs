//! The hand's timer on native: a named thread that asks the shared
//! [`HandHold`] every 10 ms what is due and posts it with its own ureq
//! agent, so the posts keep their rate however slowly the window draws.

use std::sync::mpsc::SyncSender;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use super::{Endpoint, HandForce, Request, Response};
use crate::model::hold::HandHold;

/// The app's end: renews the hold on the thread's clock.
#[derive(Debug)]
pub struct NativeHand {
    hold: Arc<Mutex<HandHold>>,
    epoch: Instant,
}

impl NativeHand {
    /// Starts the timer thread; failures go to `replies` (and `wake`).
    ///
    /// # Errors
    /// The OS refused to start a thread.
    pub fn start(
        endpoint: &Endpoint,
        replies: SyncSender<Response>,
        wake: impl Fn() + Send + 'static,
    ) -> std::io::Result<Self> {
        let hold = Arc::new(Mutex::new(HandHold::default()));
        let epoch = Instant::now();
        let shared = Arc::clone(&hold);
        let endpoint = endpoint.clone();
        std::thread::Builder::new()
            .name("tandem-ui-hand".to_owned())
            .spawn(move || {
                let agent: ureq::Agent = ureq::Agent::config_builder()
                    .timeout_global(Some(Duration::from_millis(400)))
                    .http_status_as_error(false)
                    .build()
                    .into();
                // Ends when the app (the other owner) is gone.
                while Arc::strong_count(&shared) > 1 {
                    let now = epoch.elapsed().as_secs_f64();
                    let due = shared
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .due(now)
                        .map(crate::model::hold::Due::force);
                    if let Some(force) = due {
                        let request = Request::SimHand(force);
                        if let Err(e) = super::native_http::call(&agent, &endpoint, &request)
                            && replies
                                .try_send(Response {
                                    request,
                                    outcome: Err(e),
                                })
                                .is_ok()
                        {
                            wake();
                        }
                    }
                    std::thread::sleep(Duration::from_millis(10));
                }
            })?;
        Ok(Self { hold, epoch })
    }

    /// Renews (or releases) the hold now.
    pub fn renew(&self, force: Option<HandForce>) {
        let now = self.epoch.elapsed().as_secs_f64();
        self.hold
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .renew(force, now);
    }
}
