//! `tandem serve` end to end: the real binary on a free port, its REST API
//! over plain HTTP and its telemetry over a WebSocket (the harness is
//! `crate::support`). The tests are in the submodules.

mod api;
mod calibration_trial;
mod drive;
#[cfg(feature = "ui")]
mod drive_console;
mod drive_slot;
mod experiments;
mod experiments_population;
mod foxglove;
mod overrun;
mod recordings;
mod safety;
mod telemetry;
mod trial_labels;
pub(crate) mod trial_replay;
mod trial_replay_warm;

use std::time::Duration;

use serde_json::{Value, json};

use crate::support::http::request_async;
use crate::support::served::{Served, TOKEN, serve_command};
use crate::support::ws::{Ws, next_json, records_until};
use crate::support::{Scratch, tandem};

const DT: f64 = 0.002;

/// Keeps the operator's hand on the object (the sim zeroes it after 500 ms).
fn keep_pulling(served: &Served, fx: f64) -> tokio::task::JoinHandle<()> {
    let addr = served.addr.clone();
    tokio::spawn(async move {
        loop {
            request_async(
                &addr,
                "POST",
                "/api/sim/hand",
                Some(TOKEN),
                Some(json!({"fx": fx})),
            )
            .await;
            tokio::time::sleep(Duration::from_millis(40)).await;
        }
    })
}

fn t_of(r: &Value) -> f64 {
    r["t"].as_f64().expect("t")
}
