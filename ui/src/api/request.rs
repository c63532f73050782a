//! The REST requests the dashboard makes, each mapped to its method, path
//! and JSON body (the server's routes under `/api`). Every body is a
//! `tandem_core::protocol` request type, the one the server parses.

use tandem_core::control::EstopSource;
use tandem_core::params::ParamsPatch;
use tandem_core::protocol::calibration::LagFitRequest;
use tandem_core::protocol::control::{EmptyBody, EstopBody, ResetBody};
use tandem_core::protocol::preflight::OverrideBody;
use tandem_core::protocol::recordings::BapFitRequest;
use tandem_core::protocol::routes::{self, Route};
use tandem_core::protocol::shadow::ShadowBody;
use tandem_core::protocol::trial::TrialLabels;

/// `POST /api/control/{action}`: the operator's control actions are the
/// model's (which of them the state allows is its business); their route
/// is mapped here with every other request's.
pub use crate::model::control::ControlAction;

impl ControlAction {
    /// The action's name (its route's last segment; probe names).
    #[must_use]
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Start => "start",
            Self::Stop => "stop",
            Self::Estop => "estop",
            Self::Reset { .. } => "reset",
            Self::Manual => "manual",
        }
    }
}

/// `POST /api/sim/hand`: the person's wrench on the object's end, body
/// frame like u_h (N, N, N·m) — the protocol's `HandRequest`, the type the
/// server parses.
pub use tandem_core::protocol::sim::HandRequest as HandForce;

/// `POST /api/sim/scenario`: the scenario and any keys of DESIGN §7's
/// scenario file (the protocol's own request type); the keys left out
/// keep the server's defaults.
pub use tandem_core::protocol::sim::{ScenarioKind, ScenarioPatch, ScenarioRequest};

/// One REST call.
// A patch is the big variant (256 bytes); requests are a few per second,
// so boxing it would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Request {
    /// `GET /api/state`.
    GetState,
    /// `GET /api/params`.
    GetParams,
    /// `PATCH /api/params` with the given fields only.
    PatchParams(ParamsPatch),
    /// `POST /api/control/{action}`.
    Control(ControlAction),
    /// `POST /api/sim/hand`.
    SimHand(HandForce),
    /// `POST /api/sim/scenario`.
    Scenario(ScenarioRequest),
    /// `GET /api/trial`: the labels of the next trials.
    GetTrial,
    /// `PUT /api/trial`: sets them, the whole object.
    PutTrial(TrialLabels),
    /// `GET /api/recordings`: the trials recorded.
    ListRecordings,
    /// `GET /api/recordings/NAME`: a trial's `NAME.trial.json`.
    GetRecording(String),
    /// `GET /api/recordings/NAME.csv`: a trial's whole log CSV.
    GetRecordingCsv(String),
    /// `POST /api/automation/arm` (true) or `…/disarm` (false): whether
    /// a script may start the controller on the robot until the next
    /// e-stop.
    Automation(bool),
    /// `GET /api/preflight`: runs the pre-flight (about 3 s on the robot)
    /// and answers its report and the Start gate.
    GetPreflight,
    /// `POST /api/preflight/override`: goes on without a failed check,
    /// saying why.
    OverridePreflight(OverrideBody),
    /// `PUT /api/shadow`: enter (true) or leave (false) shadow mode.
    PutShadow(bool),
    /// `GET /api/sign-check`: where the guided sign check stands.
    GetSignCheck,
    /// `POST /api/sign-check`: starts it in the running shadow trial.
    StartSignCheck,
    /// `DELETE /api/sign-check`: cancels the running one.
    CancelSignCheck,
    /// `POST /api/calibration/lag`: the robot's lag from a recorded drive.
    CalibrateLag(LagFitRequest),
    /// `POST /api/calibration/bap`: ŝ, b̂ from a recorded cup trial (with
    /// `apply`, the one action that applies the calibration).
    CalibrateBap(BapFitRequest),
}

impl Request {
    /// The route it takes: its one declaration in the protocol
    /// (`tandem_core::protocol::routes`), which the server's router and
    /// OpenAPI document are built from too.
    #[must_use]
    pub fn route(&self) -> Route {
        match self {
            Self::GetState => routes::STATE,
            Self::GetParams => routes::GET_PARAMS,
            Self::PatchParams(_) => routes::PATCH_PARAMS,
            Self::Control(ControlAction::Start) => routes::START,
            Self::Control(ControlAction::Stop) => routes::STOP,
            Self::Control(ControlAction::Estop) => routes::ESTOP,
            Self::Control(ControlAction::Reset { .. }) => routes::RESET,
            Self::Control(ControlAction::Manual) => routes::MANUAL,
            Self::SimHand(_) => routes::SIM_HAND,
            Self::Scenario(_) => routes::SIM_SCENARIO,
            Self::GetTrial => routes::GET_TRIAL,
            Self::PutTrial(_) => routes::PUT_TRIAL,
            Self::ListRecordings => routes::RECORDINGS,
            Self::GetRecording(_) | Self::GetRecordingCsv(_) => routes::RECORDING,
            Self::Automation(true) => routes::ARM,
            Self::Automation(false) => routes::DISARM,
            Self::GetPreflight => routes::PREFLIGHT,
            Self::OverridePreflight(_) => routes::PREFLIGHT_OVERRIDE,
            Self::PutShadow(_) => routes::SHADOW,
            Self::GetSignCheck => routes::SIGN_CHECK,
            Self::StartSignCheck => routes::SIGN_CHECK_START,
            Self::CancelSignCheck => routes::SIGN_CHECK_CANCEL,
            Self::CalibrateLag(_) => routes::CALIBRATION_LAG,
            Self::CalibrateBap(_) => routes::CALIBRATION_BAP,
        }
    }

    /// HTTP method.
    #[must_use]
    pub fn method(&self) -> &'static str {
        self.route().method.as_str()
    }

    /// Path below the server's base URL.
    #[must_use]
    pub fn path(&self) -> String {
        let route = self.route();
        match self {
            Self::GetRecording(name) => route.path_with(&[name]),
            Self::GetRecordingCsv(name) => route.path_with(&[&format!("{name}.csv")]),
            _ => route.path.to_owned(),
        }
    }

    /// JSON body, if the request has one.
    #[must_use]
    pub fn body(&self) -> Option<String> {
        let json = match self {
            Self::GetState | Self::GetParams | Self::GetTrial | Self::GetPreflight => return None,
            Self::ListRecordings | Self::GetRecording(_) | Self::GetRecordingCsv(_) => return None,
            Self::GetSignCheck | Self::CancelSignCheck => return None,
            // The e-stop says who pressed it; a reset names the e-stop.
            Self::Control(ControlAction::Estop) => serde_json::to_string(&EstopBody {
                source: Some(EstopSource::Dashboard),
            }),
            Self::Control(ControlAction::Reset { estop }) => {
                serde_json::to_string(&ResetBody { estop: *estop })
            }
            Self::Control(ControlAction::Start | ControlAction::Stop | ControlAction::Manual)
            | Self::Automation(_)
            | Self::StartSignCheck => serde_json::to_string(&EmptyBody {}),
            Self::PatchParams(p) => serde_json::to_string(p),
            Self::SimHand(h) => serde_json::to_string(h),
            Self::Scenario(s) => serde_json::to_string(s),
            Self::PutTrial(labels) => serde_json::to_string(labels),
            Self::OverridePreflight(o) => serde_json::to_string(o),
            Self::PutShadow(shadow) => serde_json::to_string(&ShadowBody { shadow: *shadow }),
            Self::CalibrateLag(r) => serde_json::to_string(r),
            Self::CalibrateBap(r) => serde_json::to_string(r),
        };
        // These types always serialise; an empty object is a safe fallback.
        Some(json.unwrap_or_else(|_| "{}".into()))
    }

    /// Whether it must not wait behind other requests (stops).
    #[must_use]
    pub fn is_urgent(&self) -> bool {
        matches!(
            self,
            Self::Control(ControlAction::Estop | ControlAction::Stop)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tandem_core::params::DampingMode;

    #[test]
    fn routes_and_bodies() {
        let patch = ParamsPatch {
            damping_mode: Some(DampingMode::Low),
            ..ParamsPatch::default()
        };
        let r = Request::PatchParams(patch);
        assert_eq!((r.method(), r.path().as_str()), ("PATCH", "/api/params"));
        assert_eq!(r.body().as_deref(), Some(r#"{"damping_mode":"low"}"#));
        let e = Request::Control(ControlAction::Estop);
        assert_eq!(e.path(), "/api/control/estop");
        assert_eq!(e.body().as_deref(), Some(r#"{"source":"dashboard"}"#));
        assert!(e.is_urgent());
        let r = Request::Control(ControlAction::Reset { estop: Some(4) });
        assert_eq!(r.path(), "/api/control/reset");
        assert_eq!(r.body().as_deref(), Some(r#"{"estop":4}"#));
        let r = Request::Control(ControlAction::Reset { estop: None });
        assert_eq!(r.body().as_deref(), Some("{}"));
        let s = Request::Scenario(ScenarioRequest {
            scenario: ScenarioKind::Arc,
            keys: ScenarioPatch {
                angle_deg: Some(90.0),
                ..ScenarioPatch::default()
            },
        });
        assert_eq!(
            s.body().as_deref(),
            Some(r#"{"scenario":"arc","angle_deg":90.0}"#)
        );
        assert_eq!(Request::GetState.body(), None);
        let labels = TrialLabels {
            subject: "S 1".into(),
            ..TrialLabels::default()
        };
        let r = Request::PutTrial(labels);
        assert_eq!((r.method(), r.path().as_str()), ("PUT", "/api/trial"));
        assert_eq!(
            r.body().as_deref(),
            Some(r#"{"subject":"S 1","condition":"","notes":""}"#)
        );
        let arm = Request::Automation(true);
        assert_eq!(
            (arm.method(), arm.path().as_str(), arm.body().as_deref()),
            ("POST", "/api/automation/arm", Some("{}"))
        );
        assert_eq!(Request::Automation(false).path(), "/api/automation/disarm");
        assert_eq!(Request::GetTrial.method(), "GET");
        assert_eq!(Request::GetTrial.body(), None);
        let r = Request::GetRecordingCsv("trial-1".into());
        assert_eq!(
            (r.method(), r.path().as_str()),
            ("GET", "/api/recordings/trial-1.csv")
        );
        assert_eq!(r.body(), None);
        let r = Request::GetRecording("trial-1".into());
        assert_eq!(r.path(), "/api/recordings/trial-1");
        assert_eq!(Request::ListRecordings.path(), "/api/recordings");
        let r = Request::GetPreflight;
        assert_eq!(
            (r.method(), r.path().as_str(), r.body()),
            ("GET", "/api/preflight", None)
        );
        let r = Request::OverridePreflight(OverrideBody {
            check: "sensor_rate".into(),
            reason: "bench cup".into(),
        });
        assert_eq!(
            (r.method(), r.path().as_str(), r.body().as_deref()),
            (
                "POST",
                "/api/preflight/override",
                Some(r#"{"check":"sensor_rate","reason":"bench cup"}"#)
            )
        );
        let r = Request::PutShadow(false);
        assert_eq!(
            (r.method(), r.path().as_str(), r.body().as_deref()),
            ("PUT", "/api/shadow", Some(r#"{"shadow":false}"#))
        );
    }

    /// Every body the dashboard sends holds to the schema of the type the
    /// server parses, strictly.
    #[test]
    fn every_body_holds_to_the_servers_request_schema() {
        use tandem_core::protocol::conformance::check;
        use tandem_core::protocol::schema_for;
        let patch = ParamsPatch {
            k1: Some(12.0),
            bap: Some(false),
            ..ParamsPatch::default()
        };
        let cases = [
            (Request::PatchParams(patch), schema_for::<ParamsPatch>()),
            (
                Request::Control(ControlAction::Start),
                schema_for::<tandem_core::protocol::trial::StartBody>(),
            ),
            (
                Request::PutTrial(TrialLabels {
                    subject: "S1".into(),
                    condition: "c".into(),
                    notes: "two\nlines".into(),
                }),
                schema_for::<TrialLabels>(),
            ),
            (
                Request::Control(ControlAction::Stop),
                schema_for::<EmptyBody>(),
            ),
            (
                Request::Control(ControlAction::Estop),
                schema_for::<EstopBody>(),
            ),
            (
                Request::Control(ControlAction::Reset { estop: Some(3) }),
                schema_for::<ResetBody>(),
            ),
            (
                Request::SimHand(HandForce {
                    fx: 1.0,
                    fy: 2.0,
                    tau: 0.5,
                }),
                schema_for::<HandForce>(),
            ),
            (
                Request::Scenario(ScenarioRequest {
                    scenario: ScenarioKind::Translate,
                    keys: ScenarioPatch {
                        distance_m: Some(1.0),
                        ..ScenarioPatch::default()
                    },
                }),
                schema_for::<ScenarioRequest>(),
            ),
            (
                Request::OverridePreflight(OverrideBody {
                    check: "loop".into(),
                    reason: "a busy laptop".into(),
                }),
                schema_for::<OverrideBody>(),
            ),
            (Request::PutShadow(true), schema_for::<ShadowBody>()),
            (
                Request::CalibrateLag(LagFitRequest {
                    trial: "t".into(),
                    apply: false,
                }),
                schema_for::<LagFitRequest>(),
            ),
            (
                Request::CalibrateBap(BapFitRequest {
                    trial: "t".into(),
                    tau_hat: Some(0.15),
                    apply: true,
                }),
                schema_for::<BapFitRequest>(),
            ),
        ];
        for (request, schema) in cases {
            let body = request.body().expect("a body");
            let value: serde_json::Value = serde_json::from_str(&body).expect("json");
            check(&schema, &value).unwrap_or_else(|e| panic!("{request:?}: {e}"));
        }
    }
}
