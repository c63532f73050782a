//! The drive's one connection is held only while it is used: a console
//! that opens `/ws/drive` and never sends held it forever (a second
//! console was still refused, 1008, after 35 s); now it is closed after
//! `drive.slot_idle_ms` without a valid message, and another console
//! drives. A console that closes its socket, or whose socket is dropped
//! without a close, frees the drive at once.

use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use super::*;

/// A console's socket past its hello.
async fn console(served: &Served) -> Ws {
    let url = format!("ws://{}/ws/drive?token={TOKEN}", served.addr);
    crate::support::ws::connect(&url).await.0
}

/// Waits until `/api/state` says whether the drive is held; the wait.
async fn held_becomes(served: &Served, want: bool, within: Duration) -> Duration {
    let start = Instant::now();
    loop {
        let (_, s) = served.api("GET", "/api/state", None).await;
        if s["drive"]["held"] == want {
            return start.elapsed();
        }
        assert!(
            start.elapsed() < within,
            "held never {want}: {}",
            s["drive"]
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_silent_holder_loses_the_drive_and_a_closed_one_frees_it_at_once() {
    let scratch = Scratch::new("drive-slot");
    let config = scratch.path("tandem.toml");
    std::fs::write(&config, "[drive]\nslot_idle_ms = 400\n").expect("config");
    let served = Served::spawn(serve_command("127.0.0.1:0").arg("--config").arg(&config));

    // A console that opens and sends nothing.
    let mut silent = console(&served).await;
    held_becomes(&served, true, Duration::from_secs(2)).await;
    let closed = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            match silent.next().await {
                Some(Ok(Message::Close(frame))) => break frame,
                Some(Ok(_)) => {}
                _ => break None,
            }
        }
    })
    .await
    .expect("the silent holder is closed");
    let frame = closed.expect("a close frame");
    assert_eq!(u16::from(frame.code), 1008);
    assert!(frame.reason.contains("slot_idle_ms"), "{}", frame.reason);
    held_becomes(&served, false, Duration::from_secs(1)).await;
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert_eq!(s["drive"]["slot_timeouts"], 1, "{}", s["drive"]);

    // Another console takes it and drives; messages keep its slot past
    // the idle limit.
    let mut driver = console(&served).await;
    let (status, reply) = served.api("POST", "/api/control/manual", None).await;
    assert_eq!(status, 200, "{reply}");
    for seq in 1..=40 {
        let m = json!({"vx": 0.1, "vy": 0.0, "wz": 0.0, "seq": seq});
        driver
            .send(Message::Text(m.to_string().into()))
            .await
            .expect("send");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (_, s) = served.api("GET", "/api/state", None).await;
    assert_eq!(
        s["drive"]["held"], true,
        "kept while sending: {}",
        s["drive"]
    );
    assert_eq!(s["drive"]["slot_timeouts"], 1);

    // Closed: free at once, not after the idle limit.
    driver.close(None).await.expect("close");
    let freed = held_becomes(&served, false, Duration::from_secs(2)).await;
    assert!(freed < Duration::from_millis(300), "freed after {freed:?}");
    eprintln!("drive freed {freed:?} after the console's close");
    // Gone without a close frame (a killed console): free at once too.
    let third = console(&served).await;
    held_becomes(&served, true, Duration::from_secs(2)).await;
    drop(third);
    let freed = held_becomes(&served, false, Duration::from_secs(2)).await;
    assert!(freed < Duration::from_millis(300), "freed after {freed:?}");
    eprintln!("drive freed {freed:?} after the console's socket dropped");
}
