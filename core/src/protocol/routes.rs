//! Every HTTP route of the API, declared once: its method and its path.
//! The server builds its router and its OpenAPI document from these
//! constants, and the dashboard's requests name them, so a route is
//! renamed in one place and a route the router lacks, the document
//! omits or the client misspells fails a test rather than a request.
//!
//! A table of our own rather than utoipa's or aide's derives: the
//! document's schemas already come from the protocol's serde types
//! (`super::schema_for`), and the dashboard (wasm, no axum) needs the
//! same declarations without the server's crates.

/// An HTTP method the API uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// `GET`.
    Get,
    /// `POST`.
    Post,
    /// `PUT`.
    Put,
    /// `PATCH`.
    Patch,
    /// `DELETE`.
    Delete,
}

impl Method {
    /// The method as HTTP writes it (`GET`).
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Get => "GET",
            Self::Post => "POST",
            Self::Put => "PUT",
            Self::Patch => "PATCH",
            Self::Delete => "DELETE",
        }
    }

    /// The method as OpenAPI's path items key it (`get`).
    #[must_use]
    pub const fn openapi_key(self) -> &'static str {
        match self {
            Self::Get => "get",
            Self::Post => "post",
            Self::Put => "put",
            Self::Patch => "patch",
            Self::Delete => "delete",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One route: a method and a path, `{name}` standing for a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Route {
    /// The method.
    pub method: Method,
    /// The path, as the router and the OpenAPI document write it.
    pub path: &'static str,
}

impl Route {
    const fn new(method: Method, path: &'static str) -> Self {
        Self { method, path }
    }

    /// Whether the route answers without a token: liveness only, so a
    /// monitor can watch the server without holding the robot's keys.
    #[must_use]
    pub fn is_public(&self) -> bool {
        *self == HEALTH
    }

    /// The path with each `{…}` segment replaced by the next of `args`,
    /// in order (a segment with no argument left stays as written).
    #[must_use]
    pub fn path_with(&self, args: &[&str]) -> String {
        let mut args = args.iter();
        self.path
            .split('/')
            .map(|segment| {
                if segment.starts_with('{') && segment.ends_with('}') {
                    args.next().map_or(segment, |a| *a)
                } else {
                    segment
                }
            })
            .collect::<Vec<_>>()
            .join("/")
    }
}

use Method::{Delete, Get, Patch, Post, Put};

/// `GET /api/health`: liveness, no token.
pub const HEALTH: Route = Route::new(Get, "/api/health");
/// `GET /api/state`.
pub const STATE: Route = Route::new(Get, "/api/state");
/// `GET /api/params`.
pub const GET_PARAMS: Route = Route::new(Get, "/api/params");
/// `PATCH /api/params`.
pub const PATCH_PARAMS: Route = Route::new(Patch, "/api/params");
/// `POST /api/control/start`.
pub const START: Route = Route::new(Post, "/api/control/start");
/// `POST /api/control/stop`.
pub const STOP: Route = Route::new(Post, "/api/control/stop");
/// `POST /api/control/estop`.
pub const ESTOP: Route = Route::new(Post, "/api/control/estop");
/// `POST /api/control/reset`.
pub const RESET: Route = Route::new(Post, "/api/control/reset");
/// `POST /api/control/manual`.
pub const MANUAL: Route = Route::new(Post, "/api/control/manual");
/// `PUT /api/shadow`: enter or leave shadow mode.
pub const SHADOW: Route = Route::new(Put, "/api/shadow");
/// `POST /api/automation/arm`.
pub const ARM: Route = Route::new(Post, "/api/automation/arm");
/// `POST /api/automation/disarm`.
pub const DISARM: Route = Route::new(Post, "/api/automation/disarm");
/// `GET /api/trial`.
pub const GET_TRIAL: Route = Route::new(Get, "/api/trial");
/// `PUT /api/trial`.
pub const PUT_TRIAL: Route = Route::new(Put, "/api/trial");
/// `POST /api/sim/hand`.
pub const SIM_HAND: Route = Route::new(Post, "/api/sim/hand");
/// `POST /api/sim/scenario`.
pub const SIM_SCENARIO: Route = Route::new(Post, "/api/sim/scenario");
/// `POST /api/calibration/record`.
pub const CALIBRATION_RECORD: Route = Route::new(Post, "/api/calibration/record");
/// `POST /api/calibration/bap`.
pub const CALIBRATION_BAP: Route = Route::new(Post, "/api/calibration/bap");
/// `POST /api/calibration/lag`: the robot's lag from a recorded drive.
pub const CALIBRATION_LAG: Route = Route::new(Post, "/api/calibration/lag");
/// `GET /api/preflight`: runs the pre-flight on the live links (go1).
pub const PREFLIGHT: Route = Route::new(Get, "/api/preflight");
/// `POST /api/preflight/override`.
pub const PREFLIGHT_OVERRIDE: Route = Route::new(Post, "/api/preflight/override");
/// `GET /api/sign-check`: the sign check's progress and verdict.
pub const SIGN_CHECK: Route = Route::new(Get, "/api/sign-check");
/// `POST /api/sign-check`: starts the guided sign check.
pub const SIGN_CHECK_START: Route = Route::new(Post, "/api/sign-check");
/// `DELETE /api/sign-check`: cancels it.
pub const SIGN_CHECK_CANCEL: Route = Route::new(Delete, "/api/sign-check");
/// `POST /api/experiments`.
pub const SUBMIT_EXPERIMENT: Route = Route::new(Post, "/api/experiments");
/// `GET /api/experiments/{id}`.
pub const EXPERIMENT: Route = Route::new(Get, "/api/experiments/{id}");
/// `DELETE /api/experiments/{id}`.
pub const CANCEL_EXPERIMENT: Route = Route::new(Delete, "/api/experiments/{id}");
/// `GET /api/experiments/{id}/runs/{file}`.
pub const EXPERIMENT_RUN: Route = Route::new(Get, "/api/experiments/{id}/runs/{file}");
/// `GET /api/recordings`.
pub const RECORDINGS: Route = Route::new(Get, "/api/recordings");
/// `GET /api/recordings/{file}`.
pub const RECORDING: Route = Route::new(Get, "/api/recordings/{file}");
/// `GET /api/openapi.json`.
pub const OPENAPI: Route = Route::new(Get, "/api/openapi.json");
/// `GET /ws/telemetry`: the telemetry WebSocket.
pub const TELEMETRY_WS: Route = Route::new(Get, "/ws/telemetry");
/// `GET /ws/drive`: manual drive's WebSocket.
pub const DRIVE_WS: Route = Route::new(Get, "/ws/drive");

/// Every route, in the order the document lists them.
pub const ALL: [Route; 33] = [
    HEALTH,
    STATE,
    GET_PARAMS,
    PATCH_PARAMS,
    START,
    STOP,
    ESTOP,
    RESET,
    MANUAL,
    SHADOW,
    ARM,
    DISARM,
    GET_TRIAL,
    PUT_TRIAL,
    SIM_HAND,
    SIM_SCENARIO,
    CALIBRATION_RECORD,
    CALIBRATION_BAP,
    CALIBRATION_LAG,
    PREFLIGHT,
    PREFLIGHT_OVERRIDE,
    SIGN_CHECK,
    SIGN_CHECK_START,
    SIGN_CHECK_CANCEL,
    SUBMIT_EXPERIMENT,
    EXPERIMENT,
    CANCEL_EXPERIMENT,
    EXPERIMENT_RUN,
    RECORDINGS,
    RECORDING,
    OPENAPI,
    TELEMETRY_WS,
    DRIVE_WS,
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_route_is_listed_once_and_filled_in_order() {
        let mut seen = std::collections::BTreeSet::new();
        for r in ALL {
            assert!(seen.insert(r), "{r:?} twice");
            assert!(r.path.starts_with("/api/") || r.path.starts_with("/ws/"));
        }
        assert_eq!(
            EXPERIMENT_RUN.path_with(&["b1", "3.csv"]),
            "/api/experiments/b1/runs/3.csv"
        );
        assert_eq!(RECORDING.path_with(&["t.csv"]), "/api/recordings/t.csv");
        assert_eq!(RECORDING.path_with(&[]), "/api/recordings/{file}");
        assert_eq!(STATE.path_with(&["ignored"]), "/api/state");
    }
}
