//! The Foxglove port end to end (issue 15), driven by the protocol's
//! reference client: `@foxglove/ws-protocol`'s `FoxgloveClient` in Node.js
//! (tests/foxglove/client.cjs), once offering each subprotocol. It
//! subscribes to every channel, checks every message against its
//! advertised schema and the 500 Hz stream for gaps, reads and sets the
//! parameters, and calls the services; the effects are checked over
//! REST. Then the handshake's refusals, and the loop's lateness with 20
//! Foxglove and 20 dashboard clients reading at full rate.

use std::process::{Command, Stdio};
use std::time::Instant;

use futures_util::{SinkExt, StreamExt};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use super::*;
use crate::support::foxglove_client;

/// Runs the reference client against `served`; its JSON report. Panics
/// with its failures when a check failed.
fn reference_client(
    dir: &std::path::Path,
    served: &Served,
    subprotocol: &str,
    mode: &str,
) -> Value {
    let ws = served.foxglove.as_deref().expect("a Foxglove port");
    let out = Command::new("node")
        .current_dir(dir)
        .args([
            "client.cjs",
            ws,
            &served.base_url(),
            TOKEN,
            subprotocol,
            mode,
            "3",
        ])
        .stdin(Stdio::null())
        .output()
        .expect("node");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report: Value = serde_json::from_str(stdout.trim()).unwrap_or_else(|e| {
        panic!(
            "{e}: stdout {stdout}, stderr {}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    assert!(
        out.status.success() && report["failures"].as_array().is_some_and(Vec::is_empty),
        "{subprotocol} {mode}: {:#}",
        report["failures"]
    );
    assert_eq!(report["subprotocol"], subprotocol);
    report
}

#[test]
fn the_reference_client_streams_sets_and_estops_over_each_subprotocol() {
    let Some(dir) = foxglove_client() else {
        return;
    };
    let scratch = Scratch::new("foxglove-control");
    let dir_arg = scratch.path("rec");
    let served = Served::start_args(&[
        "--foxglove",
        "127.0.0.1:0",
        "--foxglove-control",
        "--recordings",
        dir_arg.to_str().expect("utf-8"),
    ]);
    for subprotocol in ["foxglove.sdk.v1", "foxglove.websocket.v1"] {
        let report = reference_client(&dir, &served, subprotocol, "control");
        // Every channel of the recordings, and the well-known scene.
        for topic in tandem_core::channels::channels().map(|c| c.topic) {
            assert!(
                report["topics"]
                    .as_array()
                    .expect("topics")
                    .iter()
                    .any(|t| t == topic),
                "{topic}: {}",
                report["topics"]
            );
        }
        assert_eq!(
            report["parameters"], 18,
            "DESIGN §6's 16 numbers, bap and damping_mode"
        );
        assert!(
            report["refusal"]
                .as_str()
                .expect("refusal")
                .contains("v_max_xy"),
            "{report}"
        );
        assert!(
            report["reset_while_running"]
                .as_str()
                .expect("refusal")
                .contains("rule"),
            "{report}"
        );
        assert_eq!(report["foxglove_state"]["control"], true);
        assert!(
            report["foxglove_state"]["clients"].as_u64() >= Some(1),
            "{report}"
        );
    }
    // Each run's start … e-stop is a trial; its MCAP file has the same
    // well-known channels, and the e-stop pressed from Foxglove is its
    // event, with that source, on /events and /log.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mcap = loop {
        let (_, list) = served.api_blocking("GET", "/api/recordings", None);
        let first = list["recordings"]
            .as_array()
            .and_then(|r| r.first().cloned());
        let summary = first.as_ref().and_then(|r| {
            let bytes =
                std::fs::read(dir_arg.join(format!("{}.mcap", r["name"].as_str()?))).ok()?;
            mcap::Summary::read(&bytes).ok().flatten().map(|_| bytes)
        });
        if let Some(bytes) = summary {
            break bytes;
        }
        assert!(Instant::now() < deadline, "no finished recording: {list}");
        std::thread::sleep(Duration::from_millis(100));
    };
    let messages: Vec<_> = mcap::MessageStream::new(&mcap)
        .expect("mcap")
        .collect::<Result<_, _>>()
        .expect("messages");
    for topic in ["/tf", "/scene", "/log", "/events"] {
        assert!(
            messages.iter().any(|m| m.channel.topic == topic),
            "{topic} in the recording"
        );
    }
    assert!(messages.iter().any(|m| {
        m.channel.topic == "/events"
            && serde_json::from_slice::<Value>(&m.data)
                .is_ok_and(|e| e["kind"] == "estop" && e["field"] == "foxglove")
    }));
    assert!(messages.iter().any(|m| {
        m.channel.topic == "/tf"
            && m.channel
                .schema
                .as_ref()
                .is_some_and(|s| s.name == "foxglove.FrameTransform")
    }));
}

#[test]
fn a_read_only_port_refuses_sets_and_every_service_but_the_estop() {
    let Some(dir) = foxglove_client() else {
        return;
    };
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let report = reference_client(&dir, &served, "foxglove.websocket.v1", "readonly");
    assert!(
        report["refusal"]
            .as_str()
            .expect("refusal")
            .contains("read-only"),
        "{report}"
    );
    assert!(
        report["start_refused"]
            .as_str()
            .expect("refusal")
            .contains("--foxglove-control"),
        "{report}"
    );
    assert_eq!(report["foxglove_state"]["control"], false);
}

/// The status line of a raw upgrade request with these extra headers.
async fn handshake_status(addr: &str, extra: &str) -> String {
    let mut tcp = tokio::net::TcpStream::connect(addr).await.expect("connect");
    let request = format!(
        "GET / HTTP/1.1\r\nHost: {addr}\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n\
         Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n{extra}\r\n"
    );
    tcp.write_all(request.as_bytes()).await.expect("write");
    let mut buf = vec![0; 512];
    let n = tokio::time::timeout(Duration::from_secs(5), tcp.read(&mut buf))
        .await
        .expect("an answer")
        .expect("read");
    String::from_utf8_lossy(&buf[..n])
        .lines()
        .next()
        .unwrap_or_default()
        .to_owned()
}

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
        handshake_status(&addr, "").await.contains(" 400 "),
        "no subprotocol"
    );
    assert!(
        handshake_status(&addr, "Sec-WebSocket-Protocol: foxglove.websocket.v2\r\n")
            .await
            .contains(" 400 ")
    );
    assert!(
        handshake_status(&addr, proto).await.contains(" 101 "),
        "a desktop client"
    );
    let foreign = format!("{proto}Origin: https://evil.example\r\n");
    assert!(
        handshake_status(&addr, &foreign).await.contains(" 403 "),
        "a foreign page on a control port"
    );
    let app = format!("{proto}Origin: https://app.foxglove.dev\r\n");
    assert!(
        handshake_status(&addr, &app).await.contains(" 101 "),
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
    assert!(handshake_status(&addr, &foreign).await.contains(" 101 "));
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

/// A WebSocket to the Foxglove port `url`, offering `subprotocol`.
async fn connect_foxglove(url: &str, subprotocol: &str) -> crate::support::ws::Ws {
    let mut request = url.into_client_request().expect("request");
    request.headers_mut().insert(
        "sec-websocket-protocol",
        subprotocol.parse().expect("header"),
    );
    tokio_tungstenite::connect_async(request)
        .await
        .expect("connect")
        .0
}

/// A Foxglove client subscribed to every channel, counting bytes until
/// `stop`.
async fn foxglove_reader(url: String, stop: tokio::sync::watch::Receiver<bool>) -> u64 {
    let mut ws = connect_foxglove(&url, "foxglove.sdk.v1").await;
    let mut bytes = 0;
    let mut stop = stop;
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            msg = ws.next() => match msg {
                Some(Ok(Message::Text(t))) => {
                    let v: Value = serde_json::from_str(t.as_str()).expect("json");
                    if v["op"] == "advertise" {
                        let subs: Vec<Value> = v["channels"].as_array().expect("channels").iter()
                            .map(|c| json!({"id": c["id"], "channelId": c["id"]})).collect();
                        let sub = json!({"op": "subscribe", "subscriptions": subs}).to_string();
                        ws.send(Message::Text(sub.into())).await.expect("subscribe");
                    }
                }
                Some(Ok(Message::Binary(b))) => bytes += b.len() as u64,
                Some(Ok(_)) => {}
                _ => break,
            },
        }
    }
    bytes
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn twenty_foxglove_and_twenty_dashboard_clients_leave_the_loop_within_its_goals() {
    let served = Served::start_args(&["--foxglove", "127.0.0.1:0"]);
    let fox = served.foxglove.clone().expect("port");
    let (stop_tx, stop) = tokio::sync::watch::channel(false);
    let mut foxes = Vec::new();
    for _ in 0..20 {
        foxes.push(tokio::spawn(foxglove_reader(fox.clone(), stop.clone())));
    }
    let mut dashboards = Vec::new();
    for _ in 0..20 {
        let (mut ws, _) = served.telemetry("").await;
        let mut stop = stop.clone();
        dashboards.push(tokio::spawn(async move {
            let mut n = 0u64;
            loop {
                tokio::select! {
                    _ = stop.changed() => break n,
                    m = ws.next() => match m { Some(Ok(_)) => n += 1, _ => break n },
                }
            }
        }));
    }
    served.start_scenario(r#"{"scenario": "arc"}"#);
    let (_, before) = served.api("GET", "/api/state", None).await;
    let started = Instant::now();
    tokio::time::sleep(Duration::from_secs(8)).await;
    let (_, state) = served.api("GET", "/api/state", None).await;
    let _ = stop_tx.send(true);
    let mut fox_bytes = Vec::new();
    for f in foxes {
        fox_bytes.push(f.await.expect("reader"));
    }
    for d in dashboards {
        assert!(d.await.expect("reader") > 100, "a dashboard client read");
    }
    let seconds = started.elapsed().as_secs_f64();
    // Every Foxglove client read the stream: ~10 messages a tick at 500 Hz.
    for b in &fox_bytes {
        assert!(
            *b as f64 > seconds * 500.0 * 5.0 * 100.0,
            "a Foxglove client read {b} bytes in {seconds:.1} s"
        );
    }
    assert_eq!(state["foxglove"]["clients"], 20, "{}", state["foxglove"]);
    assert_eq!(state["telemetry"]["clients"], 20, "{}", state["telemetry"]);
    // DESIGN §2's goal under load: lateness p99 ≤ 250 µs (over the whole
    // run, clients from the start). Its p99.9 and missed-period goals are
    // set by the VM's own 2–14 ms wake-up bursts, which come idle or busy
    // (DESIGN §2: the worst case cannot be bounded here); a busy CI
    // machine breaks them in an 8 s window whatever the clients do, so
    // they are measured by `tandem bench loop` and printed here; late
    // wake-ups are held to stay rare (≤ 0.5 % of ticks), which a loop
    // that waited on its clients would break at once.
    let l = &state["loop"]["lateness"];
    let (p99, p999) = (
        l["p99_us"].as_f64().expect("p99"),
        l["p999_us"].as_f64().expect("p99.9"),
    );
    let work = &state["loop"]["work"];
    let work_p999 = work["p999_us"].as_f64().expect("work p99.9");
    let work_max = work["max_us"].as_f64().expect("work max");
    let ticks = state["loop"]["ticks"].as_u64().expect("ticks") as f64;
    let missed = state["loop"]["overruns"].as_u64().expect("overruns") as f64;
    assert!(p99 <= 250.0, "lateness p99 {p99} µs: {}", state["loop"]);
    let late = state["loop"]["overrun_events"]
        .as_u64()
        .expect("overrun_events") as f64;
    assert!(
        late <= 0.005 * ticks,
        "{late} late wake-ups ({missed} periods missed) of {ticks} ticks: {}",
        state["loop"]
    );
    let lost = state["foxglove"]["lost_messages"].as_u64().expect("lost")
        - before["foxglove"]["lost_messages"].as_u64().unwrap_or(0);
    eprintln!(
        "20+20 clients, {seconds:.1} s: lateness p99 {p99} µs, p99.9 {p999} µs, work p99.9 {work_p999} µs, max {work_max} µs, {late} late wake-ups, {missed} periods missed of {ticks}; Foxglove batches lost {lost}"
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
