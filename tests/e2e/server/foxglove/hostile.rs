//! The Foxglove port against clients that do not play by the rules: the
//! handshake's refusals, an e-stop behind a flood of sets, garbage, and a
//! server that stops under a client.

use std::time::Instant;

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use super::*;
use crate::support::ws::upgrade_status;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_handshake_needs_a_foxglove_subprotocol_and_a_control_port_a_trusted_origin() {
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0", "--foxglove-control"]);
    let addr = served
        .foxglove
        .as_deref()
        .expect("port")
        .trim_start_matches("ws://")
        .to_owned();
    let proto = "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n";
    assert!(
        upgrade_status(&addr, "/", "").await.contains(" 400 "),
        "no subprotocol"
    );
    assert!(
        upgrade_status(
            &addr,
            "/",
            "Sec-WebSocket-Protocol: foxglove.websocket.v2\r\n"
        )
        .await
        .contains(" 400 ")
    );
    assert!(
        upgrade_status(&addr, "/", proto).await.contains(" 101 "),
        "a desktop client"
    );
    let foreign = format!("{proto}Origin: https://evil.example\r\n");
    assert!(
        upgrade_status(&addr, "/", &foreign).await.contains(" 403 "),
        "a foreign page on a control port"
    );
    let app = format!("{proto}Origin: https://app.foxglove.dev\r\n");
    assert!(
        upgrade_status(&addr, "/", &app).await.contains(" 101 "),
        "Foxglove's web app"
    );
    // A read-only port takes any page: it can watch and e-stop, nothing more.
    let read_only = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let addr = read_only
        .foxglove
        .as_deref()
        .expect("port")
        .trim_start_matches("ws://")
        .to_owned();
    assert!(upgrade_status(&addr, "/", &foreign).await.contains(" 101 "));
    // A remote address is refused unless allowed, naming the rule.
    let out = crate::support::tandem()
        .args([
            "serve",
            "--listen",
            "127.0.0.1:0",
            "--foxglove",
            "0.0.0.0:0",
        ])
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("foxglove.listen") && stderr.contains("allow"),
        "{stderr}"
    );
}

/// A binary service call frame (opcode 0x02, service, call, encoding).
fn service_call_frame(service: u32, call: u32, body: &[u8]) -> Vec<u8> {
    let mut f = vec![0x02];
    for n in [service, call, 4] {
        f.extend_from_slice(&n.to_le_bytes());
    }
    f.extend_from_slice(b"json");
    f.extend_from_slice(body);
    f
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_estop_call_behind_a_flood_of_sets_is_pressed_and_answered() {
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0", "--foxglove-control"]);
    let url = served.foxglove.clone().expect("port");
    let mut ws = connect_foxglove(&url, "foxglove.websocket.v1").await;
    let mut estop_id = None;
    while estop_id.is_none() {
        let Some(Ok(Message::Text(t))) = ws.next().await else {
            panic!("the server's hello")
        };
        let v: Value = serde_json::from_str(t.as_str()).expect("json");
        if v["op"] == "advertiseServices" {
            estop_id = v["services"]
                .as_array()
                .expect("services")
                .iter()
                .find(|s| s["name"] == "/tandem/estop")
                .and_then(|s| s["id"].as_u64());
        }
    }
    // 300 sets at once (each waits for the loop), garbage, then the e-stop.
    for i in 0..300 {
        let set = json!({"op": "setParameters", "parameters": [{"name": "k1", "value": 10.0 + f64::from(i % 7)}], "id": format!("s{i}")});
        ws.feed(Message::Text(set.to_string().into()))
            .await
            .expect("send");
    }
    ws.feed(Message::Text("{not json".into()))
        .await
        .expect("send");
    ws.feed(Message::Binary(vec![0x02, 1].into()))
        .await
        .expect("send");
    let estop = u32::try_from(estop_id.expect("estop")).expect("id");
    ws.feed(Message::Binary(service_call_frame(estop, 9, b"{}").into()))
        .await
        .expect("send");
    ws.flush().await.expect("flush");
    let sent = Instant::now();
    let (mut refused_busy, mut errors) = (0, 0);
    let answer = loop {
        let msg = tokio::time::timeout(Duration::from_secs(5), ws.next())
            .await
            .expect("an answer within 5 s");
        match msg {
            Some(Ok(Message::Binary(b))) if b.first() == Some(&0x03) => break b,
            Some(Ok(Message::Text(t))) => {
                let v: Value = serde_json::from_str(t.as_str()).expect("json");
                if v["op"] == "serviceCallFailure" {
                    panic!("the e-stop was refused: {v}");
                }
                if v["op"] == "status" && v["level"] == 2 {
                    errors += 1;
                    refused_busy += usize::from(
                        v["message"]
                            .as_str()
                            .is_some_and(|m| m.contains("already wait")),
                    );
                }
            }
            Some(Ok(_)) => {}
            other => panic!("the socket ended: {other:?}"),
        }
    };
    let reply: Value = serde_json::from_slice(&answer[17..]).expect("reply json");
    assert_eq!(reply["control"], "estopped", "{reply}");
    assert!(
        sent.elapsed() < Duration::from_secs(2),
        "the e-stop answered in {:?}",
        sent.elapsed()
    );
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "estopped");
    assert_eq!(state["estop"]["source"], "foxglove");
    assert!(
        errors >= 2,
        "the garbage was answered with errors: {errors}"
    );
    eprintln!(
        "{refused_busy} sets refused while 8 waited; e-stop answered in {:?}",
        sent.elapsed()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stopping_server_closes_its_foxglove_clients_and_exits() {
    let mut served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let url = served.foxglove.clone().expect("port");
    let mut ws = connect_foxglove(&url, "foxglove.sdk.v1").await;
    // The hello arrives; then the server is told to stop.
    let first = tokio::time::timeout(Duration::from_secs(5), ws.next())
        .await
        .expect("hello");
    assert!(matches!(first, Some(Ok(Message::Text(_)))), "{first:?}");
    served.sigterm();
    let closed = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            match ws.next().await {
                Some(Ok(Message::Close(frame))) => break frame.map(|f| u16::from(f.code)),
                None | Some(Err(_)) => break None,
                Some(Ok(_)) => {}
            }
        }
    })
    .await
    .expect("the client is closed within 5 s of SIGTERM");
    assert!(
        closed.is_none_or(|code| code == 1001),
        "close code {closed:?}"
    );
    let status = served
        .wait_exit(Duration::from_secs(10))
        .expect("the server exits");
    assert!(status.success(), "{status:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn garbage_gets_one_clear_error_each_and_changes_nothing() {
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0", "--foxglove-control"]);
    let url = served.foxglove.clone().expect("port");
    let (_, params_before) = served.api("GET", "/api/params", None).await;
    let mut ws = connect_foxglove(&url, "foxglove.websocket.v1").await;
    let bad_subs: Vec<Value> = (0..10_000)
        .map(|i| json!({"id": i, "channelId": 1000 + i}))
        .collect();
    let requests = [
        "{not json".to_owned(),
        json!({"op": "explode"}).to_string(),
        json!({"op": "subscribe", "subscriptions": bad_subs}).to_string(),
        json!({"op": "setParameters", "parameters": [{"name": "k1"}], "id": "unset"}).to_string(),
        json!({"op": "setParameters", "parameters": [{"name": "nope", "value": 1}]}).to_string(),
        json!({"op": "setParameters", "parameters": [{"name": "k1", "value": f64::NAN.to_string()}]}).to_string(),
    ];
    for r in &requests {
        ws.send(Message::Text(r.clone().into()))
            .await
            .expect("send");
    }
    let mut errors = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(5);
    while errors.len() < requests.len() && Instant::now() < deadline {
        let Ok(Some(Ok(msg))) = tokio::time::timeout(Duration::from_secs(2), ws.next()).await
        else {
            break;
        };
        if let Message::Text(t) = msg {
            let v: Value = serde_json::from_str(t.as_str()).expect("json");
            if v["op"] == "status" && v["level"] == 2 {
                errors.push(v["message"].as_str().unwrap_or_default().to_owned());
            }
        }
    }
    assert_eq!(errors.len(), requests.len(), "one error each: {errors:#?}");
    // Sets are answered by tasks of their own: in any order.
    let one = |what: &str, pred: &dyn Fn(&str) -> bool| {
        assert!(errors.iter().any(|e| pred(e)), "{what}: {errors:#?}");
    };
    one("the bad subscriptions in one status", &|e| {
        e.contains("no channel 1000") && e.contains("9995 more")
    });
    one("the unset named", &|e| {
        e.contains("k1") && e.contains("unset")
    });
    one("the unknown parameter named", &|e| e.contains("nope"));
    one("a string for a number names the field", &|e| {
        e.contains("`k1`") && e.contains("invalid type")
    });
    // A message over the bound ends that client, nothing else.
    let huge = "x".repeat(2 << 20);
    let _ = ws.send(Message::Text(huge.into())).await;
    let ended = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            match ws.next().await {
                None | Some(Err(_) | Ok(Message::Close(_))) => break,
                Some(Ok(_)) => {}
            }
        }
    })
    .await;
    assert!(ended.is_ok(), "an oversized message ends its connection");
    let (_, state) = served.api("GET", "/api/state", None).await;
    assert_eq!(state["control"], "idle", "nothing moved");
    assert_eq!(state["params"], params_before, "nothing changed");
    let _again = connect_foxglove(&url, "foxglove.websocket.v1").await;
}
