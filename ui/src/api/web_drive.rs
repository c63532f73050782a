//! The drive's transport in the browser: a Web Worker
//! (`js/drive_worker.js`) owns `/ws/drive` and sends the held target at
//! 25 Hz on a thread of its own, since the page's main thread blocks for a
//! whole frame (~0.1–0.3 s under software WebGL), longer than the
//! server's 150 ms lease: a `setInterval` on the main thread lost the
//! drive between frames. The page posts the target to it every frame (it
//! is the hold's renewal), `null` to let go; a key-up of Shift or the
//! window's blur posts `null` at once, without waiting for a frame. What
//! the socket says comes back as messages into the [`DriveLink`].

use std::cell::RefCell;
use std::rc::Rc;

use serde::Deserialize;
use wasm_bindgen::JsCast;
use wasm_bindgen::closure::Closure;

use super::Endpoint;
use super::drive_link::{DriveLink, DriveSocket};

/// The worker's source, run from a `blob:` URL (no file to serve).
const WORKER_JS: &str = include_str!("js/drive_worker.js");

/// A message from the worker.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum FromWorker {
    Socket { socket: String },
    Text { text: String },
    Closed { closed: String },
    Sent { sent: u64 },
}

/// The app's end: posts the hold to the worker; the worker and the
/// listeners live as long as it does.
pub struct WebDrive {
    worker: Option<web_sys::Worker>,
    link: Rc<RefCell<DriveLink>>,
    _from_worker: Option<Closure<dyn FnMut(web_sys::MessageEvent)>>,
    /// `keyup` and `blur` on the window: a release that waits for no frame.
    release: Option<Closure<dyn FnMut(web_sys::Event)>>,
}

impl std::fmt::Debug for WebDrive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebDrive").finish_non_exhaustive()
    }
}

fn spawn_worker() -> Option<web_sys::Worker> {
    let parts = js_array_of(WORKER_JS);
    let options = web_sys::BlobPropertyBag::new();
    options.set_type("text/javascript");
    let blob = web_sys::Blob::new_with_str_sequence_and_options(&parts, &options).ok()?;
    let url = web_sys::Url::create_object_url_with_blob(&blob).ok()?;
    web_sys::Worker::new(&url).ok()
}

fn js_array_of(s: &str) -> wasm_bindgen::JsValue {
    // A one-element sequence of strings, as `new Blob([s])` takes.
    let parts = web_sys::js_sys::Array::new();
    parts.push(&wasm_bindgen::JsValue::from_str(s));
    parts.into()
}

fn post(worker: &web_sys::Worker, json: &str) {
    let _ = worker.post_message(&wasm_bindgen::JsValue::from_str(json));
}

impl WebDrive {
    /// Starts the worker for `endpoint`'s drive socket. Without a window
    /// or workers (not in a page) nothing is ever sent, and the link says
    /// why.
    pub fn start(endpoint: &Endpoint) -> Self {
        let link = Rc::new(RefCell::new(DriveLink::default()));
        let Some(worker) = spawn_worker() else {
            link.borrow_mut()
                .on_closed("this browser cannot start the drive's worker");
            return Self {
                worker: None,
                link,
                _from_worker: None,
                release: None,
            };
        };
        let shared = Rc::clone(&link);
        let from_worker =
            Closure::<dyn FnMut(web_sys::MessageEvent)>::new(move |e: web_sys::MessageEvent| {
                let Some(text) = e.data().as_string() else {
                    return;
                };
                let mut l = shared.borrow_mut();
                match serde_json::from_str::<FromWorker>(&text) {
                    Ok(FromWorker::Socket { socket }) if socket == "open" => l.on_open(),
                    Ok(FromWorker::Socket { .. }) => l.socket = DriveSocket::Connecting,
                    Ok(FromWorker::Text { text }) => l.on_text(&text),
                    Ok(FromWorker::Closed { closed }) => l.on_closed(closed),
                    Ok(FromWorker::Sent { sent }) => l.sent += sent,
                    Err(_) => {}
                }
            });
        worker.set_onmessage(Some(from_worker.as_ref().unchecked_ref()));
        post(
            &worker,
            &serde_json::json!({ "url": endpoint.drive_url() }).to_string(),
        );
        // Shift let go or the window left: released now, between frames.
        // A deadman still held elsewhere (a gamepad) is renewed by the
        // next frame.
        let releasing = worker.clone();
        let release = Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
            let shift_up = e
                .dyn_ref::<web_sys::KeyboardEvent>()
                .is_some_and(|k| k.key() == "Shift");
            // The window's own blur, not an element's inside the page.
            let window_blur = e.type_() == "blur"
                && e.target()
                    .is_some_and(|t| t.dyn_ref::<web_sys::Window>().is_some());
            if shift_up || window_blur {
                post(&releasing, r#"{"target":null}"#);
            }
        });
        let listening = web_sys::window().is_some_and(|w| {
            ["keyup", "blur"].iter().all(|kind| {
                w.add_event_listener_with_callback(kind, release.as_ref().unchecked_ref())
                    .is_ok()
            })
        });
        Self {
            worker: Some(worker),
            link,
            _from_worker: Some(from_worker),
            release: listening.then_some(release),
        }
    }

    /// Renews (or lets go of) the deadman's target now.
    pub fn renew(&self, target: Option<[f64; 3]>) {
        if let Some(w) = &self.worker {
            post(w, &serde_json::json!({ "target": target }).to_string());
        }
    }

    /// What the page knows of the connection.
    #[must_use]
    pub fn link(&self) -> DriveLink {
        self.link.borrow().clone()
    }
}

impl Drop for WebDrive {
    fn drop(&mut self) {
        if let Some(w) = &self.worker {
            // The worker's socket goes with it: the server takes a closed
            // drive socket as a release.
            w.terminate();
        }
        if let (Some(release), Some(w)) = (&self.release, web_sys::window()) {
            for kind in ["keyup", "blur"] {
                let _ =
                    w.remove_event_listener_with_callback(kind, release.as_ref().unchecked_ref());
            }
        }
    }
}
