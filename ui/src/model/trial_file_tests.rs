//! The MCAP reader against a file written the way the recorder writes one
//! (server/src/recorder/mcap_out.rs): the same topics and JSON messages,
//! five per record at the record's log time, `/events` beside them, and a
//! file cut off before its summary.

use std::collections::BTreeMap;
use std::io::Cursor;

use mcap::records::MessageHeader;
use serde_json::json;
use tandem_core::control::{ControlMode, LinkStatus};
use tandem_core::trial::recording::TrialEvent;

use super::*;
use crate::model::review::MarkerKind;
use tandem_core::foxglove::channels::signals::RECORD_TOPICS;

const START_NS: u64 = 1_765_000_000_123_456_789;

/// The five messages of record `k` (t = k · 2 ms), as `encode_record`
/// writes them.
fn messages(k: u64) -> [serde_json::Value; 5] {
    let t = k as f64 * 0.002;
    let x = k as f64;
    let control = if k < 150 { "running" } else { "estopped" };
    [
        json!({"t": t, "v": [0.1 * x, 0.0, -0.5], "zeta": 0.9, "power": 1.5,
            "energy": 0.01 * x, "control": control, "dt": 0.002}),
        json!({"t": t, "f": [-1.0, -2.0, -3.0, -4.0 - x], "u_h": [2.0, -1.0, 0.25],
            "fresh": true}),
        json!({"t": t, "f_m": 5.0, "W": 0.5, "dW_dfm": -0.25, "F_v": 0.125,
            "barrier_violated": false, "detached": k >= 190}),
        json!({"t": t, "pose": [0.01 * x, 0.0, 0.0], "robot_pose": [0.02 * x, 0.0, 0.0]}),
        json!({"t": t, "robot_link": "ok", "sensor_link": "stale"}),
    ]
}

/// 200 records and two events; `finish` writes the summary.
fn written(finish: bool) -> Vec<u8> {
    let mut w = mcap::WriteOptions::new()
        .profile("")
        .create(Cursor::new(Vec::new()))
        .expect("writer");
    // The record channels in `encode_record`'s order, then `/events`.
    let ids: Vec<u16> = RECORD_TOPICS
        .iter()
        .chain(&["/events"])
        .map(|topic| {
            let schema = w
                .add_schema("tandem.X", "jsonschema", b"{}")
                .expect("schema");
            w.add_channel(schema, topic, "json", &BTreeMap::new())
                .expect("channel")
        })
        .collect();
    let mut sequence = 0;
    let mut send = |w: &mut mcap::Writer<_>, id: u16, t: f64, data: &[u8]| {
        sequence += 1;
        let log_time = START_NS + (t * 1e9).round() as u64;
        let header = MessageHeader {
            channel_id: id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        w.write_to_known_channel(&header, data).expect("message");
    };
    for k in 0..200u64 {
        let t = k as f64 * 0.002;
        for (data, id) in messages(k).iter().zip(&ids) {
            send(&mut w, *id, t, data.to_string().as_bytes());
        }
        if k == 150 {
            let e = TrialEvent {
                field: "dashboard".into(),
                to: "2".into(),
                ..TrialEvent::new(k, t, "estop")
            };
            let json = serde_json::to_vec(&e).expect("json");
            send(&mut w, ids[5], t, &json);
        }
        if k == 100 {
            w.flush().expect("a chunk");
        }
    }
    if finish {
        w.finish().expect("finish");
    } else {
        w.flush().expect("a chunk");
    }
    w.into_inner().into_inner()
}

#[test]
fn an_mcap_trial_reads_back_as_its_records_and_events() {
    let trial = trial_from_mcap("t", &written(true)).expect("reads");
    assert_eq!(trial.records.len(), 200);
    let r = &trial.records[160];
    assert_eq!(r.t, 0.32);
    assert_eq!(r.v, [16.0, 0.0, -0.5]);
    assert_eq!(r.control, ControlMode::Estopped);
    assert_eq!(r.f, [-1.0, -2.0, -3.0, -164.0]);
    assert_eq!((r.u_h, r.sample_fresh), ([2.0, -1.0, 0.25], true));
    assert_eq!((r.f_m, r.w, r.dw_dfm, r.f_v), (5.0, 0.5, -0.25, 0.125));
    assert_eq!(r.robot_pose, [3.2, 0.0, 0.0]);
    assert_eq!(r.sensor_link, LinkStatus::Stale);
    assert!(!r.detached && trial.records[195].detached);
    assert_eq!(trial.history.time_range(), Some((0.0, 0.398)));
    assert_eq!(trial.markers.len(), 1, "the file's events, not guesses");
    assert_eq!(trial.markers[0].kind, MarkerKind::Estop);
    assert_eq!(trial.markers[0].t, 0.3);
    assert_eq!(trial.markers[0].label, "e-stop #2 (dashboard)");
}

#[test]
fn a_cut_off_mcap_opens_up_to_its_last_whole_record() {
    let whole = written(false);
    // Three quarters in: inside the second chunk (records 101..200, about
    // half of the file, followed only by its small message index).
    let cut = &whole[..whole.len() * 3 / 4];
    let trial = trial_from_mcap("t", cut).expect("the first chunk reads");
    let n = trial.records.len();
    assert!((101..200).contains(&n), "{n} records");
    // A record cut short (some of its five messages missing) is dropped.
    assert!(
        trial
            .records
            .iter()
            .all(|r| r.sensor_link == LinkStatus::Stale),
        "every record whole"
    );
    assert_eq!(trial.records[n - 1].t, (n - 1) as f64 * 0.002);
    assert!(trial_from_mcap("t", b"not an mcap").is_err());
}
