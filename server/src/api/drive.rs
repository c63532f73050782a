//! `GET /ws/drive`: the operator's deadman. One connection at
//! a time holds the drive (a second is closed with 1008 and a reason; the
//! first keeps control). Each valid target, `{"vx","vy","wz","seq"}`, is
//! stamped and passed to the control thread, where it renews the lease;
//! one that is not a number, is out of the drive's limits, has a `seq`
//! that does not increase or does not parse is dropped, counted and
//! answered with what was wrong, and renews nothing. `{"released": true}`
//! or a closed socket ends the drive at the next tick (a ramp to idle).
//! A holder that sends nothing valid for `drive.slot_idle_ms` is closed
//! (1008) and the drive is free for another console.
//! Upgrades from a foreign `Origin` are refused with 403, as for
//! telemetry: a page elsewhere cannot drive the robot; so are upgrades
//! with the automation token: a deadman is a person's hand.

use std::sync::Arc;

use axum::Extension;
use axum::extract::State;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::http::HeaderMap;
use axum::response::Response;
use futures_util::StreamExt;
use tandem_core::control::{Role, operator_only};
use tandem_core::protocol::drive::{DriveRelease, DriveReply, DriveTarget};

use super::error::{ApiError, serde_rule};
use crate::live::Live;
use crate::operator::{DriveHolder, DriveRefusal, Operator};
use crate::origin;

/// A drive message is small: a kilobyte bounds what one costs.
const MAX_MESSAGE_BYTES: usize = 1024;
/// How long the close of an idle holder may take to send.
const CLOSE_WAIT: std::time::Duration = std::time::Duration::from_millis(500);

/// The upgrade: 403 for a foreign `Origin` or the automation token.
pub async fn drive(
    State(op): State<Arc<Operator>>,
    State(live): State<Arc<Live>>,
    Extension(role): Extension<Role>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    operator_only(role)?;
    if !origin::origin_allowed(&headers, &live.allowed_origins) {
        return Err(ApiError::Forbidden {
            message: "drive upgrade refused: foreign Origin".to_owned(),
        });
    }
    Ok(upgrade
        .max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        .on_upgrade(move |socket| session(socket, op)))
}

fn reply(r: &DriveReply) -> Message {
    Message::Text(serde_json::to_string(r).unwrap_or_default().into())
}

fn refused(why: DriveRefusal) -> DriveReply {
    DriveReply::Refused {
        error: why.error,
        field: why.field.map(str::to_owned),
    }
}

fn unreadable(error: impl Into<String>, field: Option<&'static str>) -> DriveRefusal {
    DriveRefusal {
        error: error.into(),
        field,
    }
}

/// What one text message is: a target, a release, or why it cannot be
/// read as either.
enum Read {
    Target(DriveTarget),
    Release,
    Unreadable(DriveRefusal),
}

fn read(text: &str) -> Read {
    if let Ok(r) = serde_json::from_str::<DriveRelease>(text) {
        return if r.released {
            Read::Release
        } else {
            Read::Unreadable(unreadable(
                "`released` must be true (or send a target)",
                Some("released"),
            ))
        };
    }
    match serde_json::from_str(text) {
        Ok(t) => Read::Target(t),
        Err(e) => Read::Unreadable(unreadable(
            format!(
                "not a drive message ({}): send {{\"vx\", \"vy\", \"wz\", \"seq\"}} or {{\"released\": true}}",
                serde_rule(&e)
            ),
            None,
        )),
    }
}

async fn session(mut socket: WebSocket, op: Arc<Operator>) {
    let mut holder = match op.take_drive() {
        Ok(holder) => holder,
        Err(e) => {
            let reason = match e {
                crate::operator::OperatorError::Conflict { message, .. } => message,
                other => other.to_string(),
            };
            let bye = CloseFrame {
                code: 1008,
                reason: reason.into(),
            };
            let _ = socket.send(Message::Close(Some(bye))).await;
            return;
        }
    };
    let limits = holder.limits();
    let hello = DriveReply::Hello {
        v_max_xy: limits.v_max_xy,
        omega_max: limits.omega_max,
        lease_ms: limits.lease_ms,
    };
    if socket.send(reply(&hello)).await.is_err() {
        return;
    }
    // A holder that sends nothing valid for the slot's idle limit loses
    // it: the lease stopped the robot long before; this frees the drive
    // for another console.
    let idle = std::time::Duration::from_millis(limits.slot_idle_ms);
    let mut deadline = tokio::time::Instant::now() + idle;
    loop {
        let msg = match tokio::time::timeout_at(deadline, socket.next()).await {
            Ok(Some(Ok(msg))) => msg,
            Ok(_) => break,
            Err(_) => {
                holder.idle_out();
                let bye = CloseFrame {
                    code: 1008,
                    reason: "no valid drive message for drive.slot_idle_ms: the drive is free for another console".into(),
                };
                // A holder that does not read cannot hold this task either.
                let _ =
                    tokio::time::timeout(CLOSE_WAIT, socket.send(Message::Close(Some(bye)))).await;
                return;
            }
        };
        let answer = match msg {
            Message::Text(text) => answer(&mut holder, text.as_str(), &mut deadline, idle),
            Message::Close(_) => break,
            Message::Binary(_) => {
                Some(holder.refuse(unreadable("drive messages are JSON text", None)))
            }
            _ => None,
        };
        if let Some(why) = answer
            && socket.send(reply(&refused(why))).await.is_err()
        {
            break;
        }
    }
    // Dropping the holder releases the drive: the next tick ramps to idle.
    drop(holder);
}

/// Handles one text message: `None` when it was taken (and the idle
/// deadline moved on), else why it was refused.
fn answer(
    holder: &mut DriveHolder,
    text: &str,
    deadline: &mut tokio::time::Instant,
    idle: std::time::Duration,
) -> Option<DriveRefusal> {
    let taken = match read(text) {
        Read::Target(t) => holder.target(&t),
        Read::Release => {
            holder.release();
            Ok(())
        }
        Read::Unreadable(why) => Err(holder.refuse(why)),
    };
    match taken {
        Ok(()) => {
            *deadline = tokio::time::Instant::now() + idle;
            None
        }
        Err(why) => Some(why),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drive_messages_are_read_or_refused_by_name() {
        assert!(matches!(
            read(r#"{"vx":0.2,"vy":0,"wz":-0.5,"seq":1}"#),
            Read::Target(DriveTarget { seq: 1, .. })
        ));
        assert!(matches!(read(r#"{"released":true}"#), Read::Release));
        assert!(matches!(
            read(r#"{"released":false}"#),
            Read::Unreadable(DriveRefusal {
                field: Some("released"),
                ..
            })
        ));
        for garbage in [
            r#"{"vx":"NaN","vy":0,"wz":0,"seq":1}"#,
            r#"{"vx":0,"vy":0,"wz":0}"#,
            r#"{"vx":0,"vy":0,"wz":0,"seq":1,"x":1}"#,
            "[",
            "null",
        ] {
            assert!(matches!(read(garbage), Read::Unreadable(_)), "{garbage}");
        }
    }
}
