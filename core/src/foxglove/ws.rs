//! The Foxglove WebSocket protocol (foxglove/ws-protocol `docs/spec.md`,
//! subprotocol `foxglove.websocket.v1`, and its successor name
//! `foxglove.sdk.v1`, which Foxglove ≥ 2 and the `foxglove` crate speak
//! with the same messages): the JSON messages both ways, the binary
//! frames, and Tandem's parameters as protocol parameters. Pure: the
//! server's session (`tandem_server::foxglove`) does the I/O.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::foxglove::channels::ChannelDef;
use crate::params::Params;

/// The subprotocols served, in the server's order of preference.
pub const SUBPROTOCOLS: [&str; 2] = ["foxglove.sdk.v1", "foxglove.websocket.v1"];

/// Binary opcodes, server to client.
pub mod opcode {
    /// Message data.
    pub const MESSAGE_DATA: u8 = 0x01;
    /// A service call's response.
    pub const SERVICE_CALL_RESPONSE: u8 = 0x03;
    /// Client to server: a service call.
    pub const SERVICE_CALL_REQUEST: u8 = 0x02;
}

/// Status levels.
pub mod level {
    /// Information.
    pub const INFO: u8 = 0;
    /// A warning.
    pub const WARNING: u8 = 1;
    /// An error.
    pub const ERROR: u8 = 2;
}

/// A channel as advertised.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub struct Advertised {
    /// Channel id (the index in `tandem_core::foxglove::channels::channels` plus one).
    pub id: u32,
    /// Topic.
    pub topic: &'static str,
    /// `json`.
    pub encoding: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// JSON Schema text.
    pub schema: &'static str,
    /// `jsonschema`.
    pub schema_encoding: &'static str,
}

impl Advertised {
    /// Channel `k` of the list, id `k + 1`.
    #[must_use]
    pub fn of(k: usize, c: &ChannelDef) -> Self {
        Self {
            id: u32::try_from(k + 1).unwrap_or(u32::MAX),
            topic: c.topic,
            encoding: "json",
            schema_name: c.schema_name,
            schema: c.schema,
            schema_encoding: "jsonschema",
        }
    }
}

/// A service's request or response description.
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub struct ServiceSchema {
    /// `json`.
    pub encoding: &'static str,
    /// Schema name.
    pub schema_name: &'static str,
    /// `jsonschema`.
    pub schema_encoding: &'static str,
    /// JSON Schema text.
    pub schema: String,
}

/// A service as advertised: both the current `request`/`response` and
/// the older `requestSchema`/`responseSchema` (Lichtblick, Studio 1.x).
#[derive(Debug, Clone, Serialize, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub struct Service {
    /// Service id.
    pub id: u32,
    /// Name (`/tandem/start` …).
    pub name: &'static str,
    /// Type name.
    #[serde(rename = "type")]
    pub kind: &'static str,
    /// The request.
    pub request: ServiceSchema,
    /// The response.
    pub response: ServiceSchema,
    /// The request's schema text (older clients).
    pub request_schema: String,
    /// The response's schema text (older clients).
    pub response_schema: String,
}

/// A parameter and its value.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Parameter {
    /// Its name (DESIGN §6).
    pub name: String,
    /// Its value; absent in a set means "unset".
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<Value>,
    /// `float64` for numbers; absent otherwise.
    #[serde(default, rename = "type", skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
}

/// Server to client, as JSON text.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(tag = "op", rename_all = "camelCase", rename_all_fields = "camelCase")]
pub enum ServerMessage {
    /// First message of a connection.
    ServerInfo {
        /// The server's name.
        name: String,
        /// Optional features.
        capabilities: Vec<&'static str>,
        /// Encodings of service calls.
        supported_encodings: Vec<&'static str>,
        /// Facts about the server.
        metadata: BTreeMap<String, String>,
        /// Changes with every server start.
        session_id: String,
    },
    /// Something for the user.
    Status {
        /// [`level`].
        level: u8,
        /// The text.
        message: String,
    },
    /// The channels.
    Advertise {
        /// The channels.
        channels: Vec<Advertised>,
    },
    /// Parameters (answers and updates).
    ParameterValues {
        /// The parameters.
        parameters: Vec<Parameter>,
        /// The request's id, if it had one.
        #[serde(skip_serializing_if = "Option::is_none")]
        id: Option<String>,
    },
    /// The services.
    AdvertiseServices {
        /// The services.
        services: Vec<Service>,
    },
    /// A service call that failed.
    ServiceCallFailure {
        /// The service.
        service_id: u32,
        /// The call.
        call_id: u32,
        /// Why.
        message: String,
    },
}

impl ServerMessage {
    /// The JSON text.
    #[must_use]
    pub fn to_text(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }
}

/// A subscription: the client's id for one channel.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "camelCase")]
pub struct Subscription {
    /// The client's subscription id.
    pub id: u32,
    /// The channel.
    pub channel_id: u32,
}

/// Client to server, as JSON text. Operations Tandem does not offer
/// (client publishing, the connection graph, assets) parse, to be
/// answered with a status naming them.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "op", rename_all = "camelCase", rename_all_fields = "camelCase")]
pub enum ClientMessage {
    /// Start streaming channels.
    Subscribe {
        /// The subscriptions.
        subscriptions: Vec<Subscription>,
    },
    /// Stop streaming.
    Unsubscribe {
        /// The client's ids.
        subscription_ids: Vec<u32>,
    },
    /// Read parameters (none named: all).
    GetParameters {
        /// Names.
        #[serde(default)]
        parameter_names: Vec<String>,
        /// Echoed in the answer.
        #[serde(default)]
        id: Option<String>,
    },
    /// Change parameters.
    SetParameters {
        /// The new values.
        parameters: Vec<Parameter>,
        /// Echoed in the answer.
        #[serde(default)]
        id: Option<String>,
    },
    /// Hear of changes (none named: all).
    SubscribeParameterUpdates {
        /// Names.
        #[serde(default)]
        parameter_names: Vec<String>,
    },
    /// Stop hearing of changes (none named: all).
    UnsubscribeParameterUpdates {
        /// Names.
        #[serde(default)]
        parameter_names: Vec<String>,
    },
    /// Client publishing (not offered).
    Advertise {},
    /// Client publishing (not offered).
    Unadvertise {},
    /// The connection graph (not offered).
    SubscribeConnectionGraph {},
    /// The connection graph (not offered).
    UnsubscribeConnectionGraph {},
    /// Assets (not offered).
    FetchAsset {},
}

/// A service call from the client.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServiceCall<'a> {
    /// The service.
    pub service_id: u32,
    /// The client's call id.
    pub call_id: u32,
    /// The payload's encoding.
    pub encoding: &'a str,
    /// The payload.
    pub data: &'a [u8],
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at + 4)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Reads a binary client message: a service call (opcode 0x02, service
/// id, call id, encoding length and encoding, payload; little-endian).
///
/// # Errors
/// Another opcode, or a frame too short for what it declares.
pub fn parse_service_call(bytes: &[u8]) -> Result<ServiceCall<'_>, String> {
    match bytes.first() {
        Some(&opcode::SERVICE_CALL_REQUEST) => {}
        Some(op) => {
            return Err(format!(
                "binary opcode {op:#04x} is not offered (service calls only)"
            ));
        }
        None => return Err("an empty binary message".to_owned()),
    }
    let short = || "a service call shorter than its header".to_owned();
    let service_id = u32_at(bytes, 1).ok_or_else(short)?;
    let call_id = u32_at(bytes, 5).ok_or_else(short)?;
    let len = u32_at(bytes, 9).ok_or_else(short)? as usize;
    let encoding = bytes
        .get(13..13usize.saturating_add(len))
        .ok_or_else(|| "a service call's encoding runs past its end".to_owned())?;
    let encoding = std::str::from_utf8(encoding)
        .map_err(|_| "a service call's encoding is not UTF-8".to_owned())?;
    Ok(ServiceCall {
        service_id,
        call_id,
        encoding,
        data: &bytes[13 + len..],
    })
}

/// A message-data frame for subscription `sub` into `out` (cleared).
pub fn message_data(sub: u32, stamp_ns: u64, payload: &[u8], out: &mut Vec<u8>) {
    out.clear();
    out.reserve(13 + payload.len());
    out.push(opcode::MESSAGE_DATA);
    out.extend_from_slice(&sub.to_le_bytes());
    out.extend_from_slice(&stamp_ns.to_le_bytes());
    out.extend_from_slice(payload);
}

/// A service call's response frame.
#[must_use]
pub fn service_response(service_id: u32, call_id: u32, encoding: &str, data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(13 + encoding.len() + data.len());
    out.push(opcode::SERVICE_CALL_RESPONSE);
    out.extend_from_slice(&service_id.to_le_bytes());
    out.extend_from_slice(&call_id.to_le_bytes());
    out.extend_from_slice(&u32::try_from(encoding.len()).unwrap_or(0).to_le_bytes());
    out.extend_from_slice(encoding.as_bytes());
    out.extend_from_slice(data);
    out
}

/// Every parameter of `params` (DESIGN §6, with `bap` and
/// `damping_mode`), by name: numbers as `float64`.
#[must_use]
pub fn parameters_of(params: &Params) -> Vec<Parameter> {
    let Ok(Value::Object(map)) = serde_json::to_value(params) else {
        return Vec::new();
    };
    map.into_iter()
        .map(|(name, value)| Parameter {
            kind: value.is_number().then(|| "float64".to_owned()),
            name,
            value: Some(value),
        })
        .collect()
}

/// The parameters of `all` that `names` asks for (none named: all).
#[must_use]
pub fn select(all: Vec<Parameter>, names: &[String]) -> Vec<Parameter> {
    if names.is_empty() {
        return all;
    }
    all.into_iter()
        .filter(|p| names.contains(&p.name))
        .collect()
}

/// The parameters whose values differ between `old` and `new`.
#[must_use]
pub fn changed(old: &Params, new: &Params) -> Vec<Parameter> {
    let before = parameters_of(old);
    parameters_of(new)
        .into_iter()
        .zip(before)
        .filter(|(n, o)| n.value != o.value)
        .map(|(n, _)| n)
        .collect()
}

/// A set as the body of `PATCH /api/params` (`{"k1": 12, …}`), so a set
/// takes the same path: its validation, acknowledgement and trial event.
///
/// # Errors
/// `(field, rule)` for a value the protocol cannot carry to a parameter:
/// an unset (no value), a byte array, an array, an object.
pub fn patch_body(parameters: &[Parameter]) -> Result<Vec<u8>, (String, &'static str)> {
    let mut body = serde_json::Map::new();
    for p in parameters {
        let value = match (&p.value, p.kind.as_deref()) {
            (_, Some("byte_array" | "float64_array")) => {
                return Err((
                    p.name.clone(),
                    "must be a number, a boolean or a string, not an array",
                ));
            }
            (None | Some(Value::Null), _) => {
                return Err((
                    p.name.clone(),
                    "cannot be unset: every parameter always has a value",
                ));
            }
            (Some(Value::Array(_) | Value::Object(_)), _) => {
                return Err((p.name.clone(), "must be a number, a boolean or a string"));
            }
            (Some(v), _) => v.clone(),
        };
        body.insert(p.name.clone(), value);
    }
    Ok(serde_json::to_vec(&Value::Object(body)).unwrap_or_default())
}

#[cfg(test)]
mod tests;
