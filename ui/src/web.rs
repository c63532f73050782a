//! The browser entry: `static/index.html` calls [`start`] with its canvas.
//! The server is the page's own origin and the token comes from the page's
//! URL (`/?token=T`).

use std::cell::RefCell;

use wasm_bindgen::prelude::*;

use crate::App;
use crate::api::{Endpoint, WebApi, WebFeed};
use crate::probe::Probe;

/// Seconds of full-rate history kept in the browser.
const HISTORY_S: f64 = 90.0;

thread_local! {
    static CANVAS: RefCell<Option<(web_sys::HtmlCanvasElement, String)>> = const { RefCell::new(None) };
}

/// Starts the dashboard in `canvas`.
///
/// # Errors
/// The page has no location, or eframe could not start (no WebGPU and no
/// WebGL2).
#[wasm_bindgen]
pub async fn start(canvas: web_sys::HtmlCanvasElement) -> Result<(), JsValue> {
    eframe::WebLogger::init(log::LevelFilter::Info).ok();
    let location = web_sys::window().ok_or("no window")?.location();
    let origin = location.origin()?;
    let query = web_sys::UrlSearchParams::new_with_str(&location.search()?)?;
    let token = query.get("token").unwrap_or_default();
    // `?trial=NAME` opens that recorded trial for review.
    let trial = query.get("trial").filter(|t| !t.is_empty());
    let endpoint = Endpoint::new(&origin, &token);
    CANVAS.with(|c| *c.borrow_mut() = Some((canvas.clone(), String::new())));
    eframe::WebRunner::new()
        .start(
            canvas,
            eframe::WebOptions::default(),
            Box::new(move |cc| {
                let wake_api = cc.egui_ctx.clone();
                let wake_feed = cc.egui_ctx.clone();
                let api = WebApi::new(endpoint.clone(), move || wake_api.request_repaint());
                let feed = WebFeed::new(&endpoint, move || wake_feed.request_repaint());
                let mut app = App::new(Box::new(api), Box::new(feed), HISTORY_S);
                if let Some(name) = &trial {
                    app.open_trial(name);
                }
                Ok(Box::new(app))
            }),
        )
        .await
}

/// Writes the probe onto the canvas as `data-probe` when it changed.
pub fn publish_probe(probe: &Probe) {
    CANVAS.with(|c| {
        if let Some((canvas, last)) = c.borrow_mut().as_mut() {
            let json = probe.to_json();
            if *last != json {
                // A failed attribute write only hides the probe from tests.
                let _ = canvas.set_attribute("data-probe", &json);
                *last = json;
            }
        }
    });
}
