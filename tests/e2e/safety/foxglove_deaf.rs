//! Regression test: 32 Foxglove clients that subscribe to everything and
//! never read locked the port out (503) for 10–15 s, until the kernel's
//! autotuned send buffers (megabytes on loopback) had filled and the
//! stall bound evicted them. The port's sockets now have a small send
//! buffer, so a non-reader's queue is full within about a second and a
//! new client takes the slot of the one stuck longest.

use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

use crate::support::served::Served;
use crate::support::ws::Ws;

/// The default `[foxglove] max_clients`.
const MAX_CLIENTS: usize = 32;

/// Opens a session: `Err` with the HTTP status when the port refuses it.
async fn open(url: &str) -> Result<Ws, u16> {
    crate::support::ws::foxglove(url, "foxglove.sdk.v1").await
}

/// A client as Foxglove's app with a layout open, minus the reading:
/// reads up to the channels, subscribes to all of them, and stops.
async fn deaf(url: &str) -> Ws {
    let mut ws = open(url).await.expect("a free slot");
    let channels = crate::support::ws::advertised(&mut ws).await;
    let subs: Vec<Value> = channels
        .iter()
        .map(|c| json!({"id": c["id"], "channelId": c["id"]}))
        .collect();
    let subscribe = json!({"op": "subscribe", "subscriptions": subs}).to_string();
    ws.send(Message::Text(subscribe.into()))
        .await
        .expect("subscribe");
    ws
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
// 32 sessions streaming everything until their buffers fill take both
// cores for a second: the heavy tests' turn, held for the whole test.
#[allow(clippy::await_holding_lock)]
async fn foxglove_clients_that_never_read_give_way_to_a_new_one_within_a_few_seconds() {
    let _turn = crate::support::heavy();
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let url = served.foxglove.clone().expect("a Foxglove port");
    let mut held = Vec::with_capacity(MAX_CLIENTS);
    for _ in 0..MAX_CLIENTS {
        held.push(deaf(&url).await);
    }
    let full = Instant::now();
    let mut refused = 0;
    let newcomer = loop {
        match open(&url).await {
            Ok(ws) => break ws,
            Err(503) if full.elapsed() < Duration::from_secs(20) => {
                refused += 1;
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            Err(status) => panic!("the port answered {status} after {:?}", full.elapsed()),
        }
    };
    let waited = full.elapsed();
    let (_, state) = served.api("GET", "/api/state", None).await;
    eprintln!("a new Foxglove client got in after {waited:?} ({refused} refusals)");
    assert!(
        waited < Duration::from_secs(3),
        "a new client got in only after {waited:?}: {}",
        state["foxglove"]
    );
    assert!(
        state["foxglove"]["evicted"].as_u64() >= Some(1),
        "the non-reader that gave way is counted: {}",
        state["foxglove"]
    );
    drop(newcomer);
    drop(held);
}
