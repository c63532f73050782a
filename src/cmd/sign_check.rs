//! `tandem sign-check`: the guided sign check of a running server, at the
//! robot. It starts the check (`POST /api/sign-check`; the server must be
//! running a shadow trial, so the robot only stands), prints each prompt
//! as the server moves to it and how long the force has held, and ends
//! with the verdict's table (the pre-flight's format). Exit status: 0
//! when every check passed, non-zero naming the first failed check, or
//! the server's refusal with its rule.

use std::io::Write;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use tandem_core::protocol::sign_check::{SignCheckPhase, SignCheckReply};

use super::doctor::table;

/// Arguments of `tandem sign-check`.
#[derive(Debug, Args)]
pub struct SignCheckArgs {
    /// The server's address.
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    pub server: String,
    /// The operator's token (default: TANDEM_TOKEN); only the operator
    /// may run the sign check.
    #[arg(long)]
    pub token: Option<String>,
    /// Print the final reply as JSON instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// How often the progress is read.
const POLL: Duration = Duration::from_millis(100);

/// Runs the sign check on the server and waits for its verdict.
///
/// # Errors
/// The server unreachable or refusing, the check aborted, or a failed check.
pub fn run(args: &SignCheckArgs) -> anyhow::Result<()> {
    let token = args
        .token
        .clone()
        .or_else(|| std::env::var("TANDEM_TOKEN").ok())
        .filter(|t| !t.is_empty())
        .context("the operator's token: --token or TANDEM_TOKEN")?;
    let server = Server {
        base: args.server.trim_end_matches('/').to_owned(),
        token,
        agent: ureq::Agent::config_builder()
            .timeout_global(Some(Duration::from_secs(5)))
            .http_status_as_error(false)
            .build()
            .into(),
    };
    let mut reply = server.call("POST", Some("{}"))?;
    let mut shown = None;
    let mut err = std::io::stderr().lock();
    while reply.phase == SignCheckPhase::Running {
        if reply.step != shown {
            writeln!(
                err,
                "\nstep {}/{}: {}",
                reply.step_number, reply.steps, reply.prompt
            )?;
            shown = reply.step;
        }
        write!(
            err,
            "\r  held {:.1} of {:.1} s ({:.0} s left to begin)   ",
            reply.held_s,
            reply.hold_s,
            (reply.step_timeout_s - reply.step_elapsed_s).max(0.0)
        )?;
        err.flush()?;
        std::thread::sleep(POLL);
        reply = server.call("GET", None)?;
    }
    writeln!(err)?;
    let mut out = std::io::stdout().lock();
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&reply)?)?;
    } else if let Some(report) = &reply.report {
        write!(out, "{}", table(report))?;
    }
    out.flush()?;
    match reply.phase {
        SignCheckPhase::Passed => Ok(()),
        SignCheckPhase::Aborted => anyhow::bail!(
            "sign check aborted: {}",
            reply
                .aborted_because
                .as_deref()
                .unwrap_or("no reason given")
        ),
        _ => {
            let first = reply
                .report
                .as_ref()
                .and_then(|r| r.first_failed.clone())
                .unwrap_or_default();
            anyhow::bail!("sign check failed: `{first}` (see its hint)")
        }
    }
}

struct Server {
    base: String,
    token: String,
    agent: ureq::Agent,
}

impl Server {
    /// One request to `/api/sign-check`; a refusal is an error with the
    /// server's message and rule.
    fn call(&self, method: &str, body: Option<&str>) -> anyhow::Result<SignCheckReply> {
        let url = format!("{}{}", self.base, "/api/sign-check");
        let mut builder = ureq::http::Request::builder()
            .method(method)
            .uri(&url)
            .header("Authorization", format!("Bearer {}", self.token));
        if body.is_some() {
            builder = builder.header("Content-Type", "application/json");
        }
        let request = builder.body(body.unwrap_or_default().to_owned())?;
        let mut response = self
            .agent
            .run(request)
            .with_context(|| format!("{method} {url}"))?;
        let status = response.status().as_u16();
        let text = response.body_mut().read_to_string()?;
        if !(200..300).contains(&status) {
            let why: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
            anyhow::bail!(
                "{method} {url}: {status} {}{}",
                why["error"].as_str().unwrap_or(&text),
                why["rule"]
                    .as_str()
                    .map(|r| format!(" ({r})"))
                    .unwrap_or_default()
            );
        }
        serde_json::from_str(&text).with_context(|| format!("{method} {url}: the answer"))
    }
}
