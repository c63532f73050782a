//! The protocol codec against the spec's examples and its own frames.

use super::*;

#[test]
fn server_messages_have_the_spec_field_names() {
    let info = ServerMessage::ServerInfo {
        name: "tandem".into(),
        capabilities: vec!["parameters"],
        supported_encodings: vec!["json"],
        metadata: BTreeMap::new(),
        session_id: "1".into(),
    };
    let v: Value = serde_json::from_str(&info.to_text()).expect("json");
    assert_eq!(v["op"], "serverInfo");
    assert_eq!(v["supportedEncodings"][0], "json");
    assert_eq!(v["sessionId"], "1");
    let fail = ServerMessage::ServiceCallFailure {
        service_id: 2,
        call_id: 7,
        message: "no".into(),
    };
    let v: Value = serde_json::from_str(&fail.to_text()).expect("json");
    assert_eq!(
        (
            v["op"].as_str(),
            v["serviceId"].as_u64(),
            v["callId"].as_u64()
        ),
        (Some("serviceCallFailure"), Some(2), Some(7))
    );
    let values = ServerMessage::ParameterValues {
        parameters: vec![],
        id: None,
    };
    assert!(
        !values.to_text().contains("\"id\""),
        "no id when the request had none"
    );
    let c = crate::foxglove::channels::channels();
    let ad: Value = serde_json::to_value(Advertised::of(0, &c[0])).expect("json");
    assert_eq!(
        (
            ad["id"].as_u64(),
            ad["schemaName"].as_str(),
            ad["schemaEncoding"].as_str()
        ),
        (Some(1), Some("tandem.Command"), Some("jsonschema"))
    );
}

#[test]
fn client_messages_parse_as_the_reference_client_sends_them() {
    let m: ClientMessage =
        serde_json::from_str(r#"{"op":"subscribe","subscriptions":[{"id":0,"channelId":3}]}"#)
            .expect("subscribe");
    assert_eq!(
        m,
        ClientMessage::Subscribe {
            subscriptions: vec![Subscription {
                id: 0,
                channel_id: 3
            }]
        }
    );
    let m: ClientMessage = serde_json::from_str(
        r#"{"op":"setParameters","parameters":[{"name":"k1","value":12}],"id":"a"}"#,
    )
    .expect("set");
    let ClientMessage::SetParameters { parameters, id } = m else {
        panic!("{m:?}")
    };
    assert_eq!(id.as_deref(), Some("a"));
    assert_eq!(patch_body(&parameters).expect("body"), br#"{"k1":12}"#);
    let m: ClientMessage =
        serde_json::from_str(r#"{"op":"getParameters","parameterNames":[]}"#).expect("get");
    assert_eq!(
        m,
        ClientMessage::GetParameters {
            parameter_names: vec![],
            id: None
        }
    );
    for unoffered in [
        r#"{"op":"advertise","channels":[]}"#,
        r#"{"op":"fetchAsset","uri":"x","requestId":1}"#,
    ] {
        assert!(
            serde_json::from_str::<ClientMessage>(unoffered).is_ok(),
            "{unoffered}"
        );
    }
    for bad in [r#"{"op":"subscribe"}"#, r#"{"op":"explode"}"#, "[]", "{"] {
        assert!(serde_json::from_str::<ClientMessage>(bad).is_err(), "{bad}");
    }
}

#[test]
fn sets_the_protocol_cannot_carry_are_refused_by_name() {
    let p = |name: &str, value: Option<Value>, kind: Option<&str>| Parameter {
        name: name.into(),
        value,
        kind: kind.map(str::to_owned),
    };
    let (field, rule) =
        patch_body(&[p("k1", Some(1.0.into()), None), p("k2", None, None)]).expect_err("unset");
    assert_eq!(field, "k2");
    assert!(rule.contains("unset"), "{rule}");
    assert_eq!(
        patch_body(&[p("f0", Some("QUJD".into()), Some("byte_array"))])
            .expect_err("bytes")
            .0,
        "f0"
    );
    assert_eq!(
        patch_body(&[p("f0", Some(serde_json::json!([1, 2])), None)])
            .expect_err("array")
            .0,
        "f0"
    );
    let body = patch_body(&[
        p("bap", Some(false.into()), None),
        p("damping_mode", Some("low".into()), None),
    ])
    .expect("ok");
    assert_eq!(
        serde_json::from_slice::<Value>(&body).expect("json"),
        serde_json::json!({"bap": false, "damping_mode": "low"})
    );
}

#[test]
fn every_parameter_is_listed_and_changes_are_found() {
    let params = Params::default();
    let all = parameters_of(&params);
    for name in crate::params::PARAM_NAMES {
        let p = all
            .iter()
            .find(|p| p.name == *name)
            .unwrap_or_else(|| panic!("{name} listed"));
        assert!(p.value.is_some(), "{name}");
    }
    let bap = all.iter().find(|p| p.name == "bap").expect("bap");
    assert_eq!(
        (bap.value.clone(), bap.kind.clone()),
        (Some(Value::Bool(params.bap)), None)
    );
    let k1 = all.iter().find(|p| p.name == "k1").expect("k1");
    assert_eq!(k1.kind.as_deref(), Some("float64"));
    let mut next = params;
    next.k1 += 1.0;
    let diff = changed(&params, &next);
    assert_eq!(diff.len(), 1);
    assert_eq!(diff[0].name, "k1");
    assert_eq!(select(all.clone(), &["k1".into(), "nope".into()]).len(), 1);
    assert_eq!(select(all.clone(), &[]).len(), all.len());
}

#[test]
fn binary_frames_round_trip_and_short_ones_are_refused() {
    let mut out = Vec::new();
    message_data(7, 0x0102_0304_0506_0708, b"{}", &mut out);
    assert_eq!(out[0], opcode::MESSAGE_DATA);
    assert_eq!(u32_at(&out, 1), Some(7));
    assert_eq!(&out[5..13], &0x0102_0304_0506_0708u64.to_le_bytes());
    assert_eq!(&out[13..], b"{}");
    // A request as the reference client frames it.
    let mut req = vec![opcode::SERVICE_CALL_REQUEST];
    for n in [3u32, 9, 4] {
        req.extend_from_slice(&n.to_le_bytes());
    }
    req.extend_from_slice(b"json{\"a\":1}");
    let call = parse_service_call(&req).expect("call");
    assert_eq!(
        (call.service_id, call.call_id, call.encoding, call.data),
        (3, 9, "json", &b"{\"a\":1}"[..])
    );
    let resp = service_response(3, 9, "json", b"{}");
    assert_eq!(resp[0], opcode::SERVICE_CALL_RESPONSE);
    assert_eq!(&resp[13..17], b"json");
    for bad in [&req[..8], &req[..14], &[0x01, 0, 0][..], &[][..]] {
        assert!(parse_service_call(bad).is_err(), "{bad:?}");
    }
    let mut huge = req.clone();
    huge[9..13].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(
        parse_service_call(&huge).is_err(),
        "a declared length past the end"
    );
}
