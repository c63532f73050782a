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

use std::sync::atomic::Ordering;

use axum::Extension;
use axum::extract::State;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::http::HeaderMap;
use axum::response::Response;
use futures_util::StreamExt;
use tandem_core::control::{DriveLimits, Role, operator_only};
use tandem_core::protocol::drive::{DriveRelease, DriveReply, DriveTarget};

use super::AppState;
use super::error::{ApiError, serde_rule};
use super::origin;

/// A drive message is small: a kilobyte bounds what one costs.
const MAX_MESSAGE_BYTES: usize = 1024;
/// How long the close of an idle holder may take to send.
const CLOSE_WAIT: std::time::Duration = std::time::Duration::from_millis(500);

/// The upgrade: 403 for a foreign `Origin` or the automation token.
pub async fn drive(
    State(state): State<AppState>,
    Extension(role): Extension<Role>,
    headers: HeaderMap,
    upgrade: WebSocketUpgrade,
) -> Result<Response, ApiError> {
    operator_only(role)?;
    if !origin::origin_allowed(&headers, &state.allowed_origins) {
        return Err(ApiError::Forbidden {
            message: "drive upgrade refused: foreign Origin".to_owned(),
        });
    }
    Ok(upgrade
        .max_message_size(MAX_MESSAGE_BYTES)
        .max_frame_size(MAX_MESSAGE_BYTES)
        .on_upgrade(move |socket| session(socket, state)))
}

fn reply(r: &DriveReply) -> Message {
    Message::Text(serde_json::to_string(r).unwrap_or_default().into())
}

fn refused(error: impl Into<String>, field: Option<&str>) -> DriveReply {
    DriveReply::Refused {
        error: error.into(),
        field: field.map(str::to_owned),
    }
}

/// What one text message is: a target to pass on, a release, or why it
/// is refused.
enum Read {
    Target([f64; 3], u64),
    Release,
    Refused(DriveReply),
}

fn read(text: &str, limits: &DriveLimits, last_seq: Option<u64>) -> Read {
    if let Ok(r) = serde_json::from_str::<DriveRelease>(text) {
        return if r.released {
            Read::Release
        } else {
            Read::Refused(refused(
                "`released` must be true (or send a target)",
                Some("released"),
            ))
        };
    }
    let t: DriveTarget = match serde_json::from_str(text) {
        Ok(t) => t,
        Err(e) => {
            let rule = serde_rule(&e);
            return Read::Refused(refused(
                format!(
                    "not a drive message ({rule}): send {{\"vx\", \"vy\", \"wz\", \"seq\"}} or {{\"released\": true}}"
                ),
                None,
            ));
        }
    };
    let caps = [
        ("vx", t.vx, limits.v_max_xy, "m/s"),
        ("vy", t.vy, limits.v_max_xy, "m/s"),
        ("wz", t.wz, limits.omega_max, "rad/s"),
    ];
    for (field, x, cap, unit) in caps {
        if !(x.is_finite() && x.abs() <= cap) {
            return Read::Refused(refused(
                format!(
                    "{field} must be a finite number within ±{cap} {unit} (drive.{})",
                    if field == "wz" {
                        "omega_max"
                    } else {
                        "v_max_xy"
                    }
                ),
                Some(field),
            ));
        }
    }
    if last_seq.is_some_and(|last| t.seq <= last) {
        return Read::Refused(refused("seq must increase with every message", Some("seq")));
    }
    Read::Target([t.vx, t.vy, t.wz], t.seq)
}

async fn session(mut socket: WebSocket, state: AppState) {
    let Some(lease) = state.drive.take() else {
        state
            .drive
            .refused_connections
            .fetch_add(1, Ordering::Relaxed);
        let bye = CloseFrame {
            code: 1008,
            reason: "another console holds the drive; it keeps control".into(),
        };
        let _ = socket.send(Message::Close(Some(bye))).await;
        return;
    };
    let limits = state.drive_limits;
    let hello = DriveReply::Hello {
        v_max_xy: limits.v_max_xy,
        omega_max: limits.omega_max,
        lease_ms: limits.lease_ms,
    };
    if socket.send(reply(&hello)).await.is_err() {
        return;
    }
    let mut last_seq = None;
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
                drop(lease);
                state.drive.slot_timeouts.fetch_add(1, Ordering::Relaxed);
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
        let text = match msg {
            Message::Text(t) => t,
            Message::Close(_) => break,
            Message::Binary(_) => {
                state.drive.refused.fetch_add(1, Ordering::Relaxed);
                if socket
                    .send(reply(&refused("drive messages are JSON text", None)))
                    .await
                    .is_err()
                {
                    break;
                }
                continue;
            }
            _ => continue,
        };
        match read(text.as_str(), &limits, last_seq) {
            Read::Target(v, seq) => {
                last_seq = Some(seq);
                lease.send(v);
                deadline = tokio::time::Instant::now() + idle;
            }
            Read::Release => {
                lease.release();
                deadline = tokio::time::Instant::now() + idle;
            }
            Read::Refused(why) => {
                state.drive.refused.fetch_add(1, Ordering::Relaxed);
                if socket.send(reply(&why)).await.is_err() {
                    break;
                }
            }
        }
    }
    // Dropping the lease releases the drive: the next tick ramps to idle.
    drop(lease);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_within_the_limits_pass_and_everything_else_is_named() {
        let d = DriveLimits::default();
        assert!(matches!(
            read(r#"{"vx":0.2,"vy":0,"wz":-0.5,"seq":1}"#, &d, None),
            Read::Target([0.2, 0.0, -0.5], 1)
        ));
        assert!(matches!(
            read(r#"{"released":true}"#, &d, Some(3)),
            Read::Release
        ));
        let field_of = |text: &str, last| match read(text, &d, last) {
            Read::Refused(DriveReply::Refused { field, .. }) => field,
            _ => panic!("{text} passed"),
        };
        assert_eq!(
            field_of(r#"{"vx":1e9,"vy":0,"wz":0,"seq":1}"#, None).as_deref(),
            Some("vx")
        );
        assert_eq!(
            field_of(r#"{"vx":0,"vy":0.31,"wz":0,"seq":1}"#, None).as_deref(),
            Some("vy")
        );
        assert_eq!(
            field_of(r#"{"vx":0,"vy":0,"wz":0.7,"seq":1}"#, None).as_deref(),
            Some("wz")
        );
        assert_eq!(
            field_of(r#"{"vx":0,"vy":0,"wz":0,"seq":5}"#, Some(5)).as_deref(),
            Some("seq")
        );
        assert_eq!(
            field_of(r#"{"released":false}"#, None).as_deref(),
            Some("released")
        );
        for garbage in [
            r#"{"vx":"NaN","vy":0,"wz":0,"seq":1}"#,
            r#"{"vx":0,"vy":0,"wz":0}"#,
            r#"{"vx":0,"vy":0,"wz":0,"seq":1,"x":1}"#,
            "[",
            "null",
        ] {
            assert!(
                matches!(read(garbage, &d, None), Read::Refused(_)),
                "{garbage}"
            );
        }
    }
}
