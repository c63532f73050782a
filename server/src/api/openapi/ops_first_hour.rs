//! The first hour's operations: the pre-flight, its overrides and the
//! sign check (docs/hardware.md), apart from [`super::ops`] so each table
//! fits in a head.

use super::*;
use tandem_core::protocol::routes;

pub(super) const FIRST_HOUR_OPS: &[Op] = &[
    Op {
        route: routes::PREFLIGHT,
        id: "preflight",
        summary: "Run the pre-flight against the server's live links (go1 backend, a 3 s window; nothing is commanded but what the loop sends) and file its verdict: a live Start waits until one has passed in this server's life, or every failed check is overridden. The sim backend answers required false and no report",
        parameters: &[],
        body: None,
        ok: Success::Json(
            200,
            "The report and the Start gate",
            schema::<preflight::PreflightReply>,
        ),
        errors: &[(401, None)],
    },
    Op {
        route: routes::PREFLIGHT_OVERRIDE,
        id: "preflightOverride",
        summary: "Go on without a failed pre-flight check, saying why (operator's token only); the reason goes into every later trial's events as preflight_override",
        parameters: &[],
        body: Some(schema::<preflight::OverrideBody>),
        ok: Success::Json(
            200,
            "The report and the Start gate",
            schema::<preflight::PreflightReply>,
        ),
        errors: &[
            (400, None),
            (401, None),
            (403, Some("The automation token")),
            (409, Some("The sim backend: nothing to override")),
            (415, None),
            (
                422,
                Some(
                    "No pre-flight yet, a check that passed or does not exist, or an empty reason",
                ),
            ),
        ],
    },
    Op {
        route: routes::SUBMIT_EXPERIMENT,
        id: "submitExperiment",
        summary: "Queue a batch of simulated runs",
        parameters: &[],
        body: Some(schema::<experiments::BatchRequest>),
        ok: Success::Json(202, "Queued", schema::<experiments::BatchAccepted>),
        // 422 is `RunErrorBody` (below).
        errors: &[
            (400, Some("Malformed JSON")),
            (401, None),
            (403, None),
            (415, None),
        ],
    },
    Op {
        route: routes::SIGN_CHECK,
        id: "signCheck",
        summary: "Where the guided sign check stands: the step, its prompt, how long its force has held, and the last verdict (checks sign_rest, sign_chambers, sign_push_forward, sign_pull_left, sign_twist_clockwise, each with its likely cause)",
        parameters: &[],
        body: None,
        ok: Success::Json(200, "The progress", schema::<sign_check::SignCheckReply>),
        errors: &[(401, None)],
    },
    Op {
        route: routes::SIGN_CHECK_START,
        id: "startSignCheck",
        summary: "Start the guided sign check (operator's token only) in the shadow trial that is running: the person lets go, pushes the object forward, pulls it to the left and twists it clockwise, each held for a few seconds, while the robot only stands. Its verdict is filed with the pre-flight's: with the go1 backend a live Start waits until one has passed, or its failed checks are overridden",
        parameters: &[],
        body: Some(schema::<control::EmptyBody>),
        ok: Success::Json(200, "Started", schema::<sign_check::SignCheckReply>),
        errors: &[
            (400, None),
            (401, None),
            (403, Some("The automation token")),
            (
                409,
                Some("Not a running shadow trial with both links ok, or one is running"),
            ),
            (415, None),
            (503, Some("The telemetry stream has ended")),
        ],
    },
    Op {
        route: routes::SIGN_CHECK_CANCEL,
        id: "cancelSignCheck",
        summary: "Cancel the running sign check (operator's token only): it ends aborted, judging nothing",
        parameters: &[],
        body: None,
        ok: Success::Json(200, "Cancelled", schema::<sign_check::SignCheckReply>),
        errors: &[
            (401, None),
            (403, Some("The automation token")),
            (409, Some("None is running")),
        ],
    },
];
