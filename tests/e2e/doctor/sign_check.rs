//! The sign check end to end: `tandem serve --backend go1 --shadow`
//! against the stand-in Go1 and cup, a person (this test) following the
//! prompts of `GET /api/sign-check` by pushing, pulling and twisting the
//! stand-in cup. On a cup wired right every check passes and a live Start
//! is no longer held by it; each fault the stand-in cup injects (f_x
//! mirrored, two chambers swapped, a dead chamber) is named with its
//! likely cause and holds Start; and through it all the stand-in Go1
//! receives only stand commands.

use std::process::Stdio;
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use tandem_standins::cup_commands::CupCommand;
use tandem_standins::fake_go1::FakeGo1Config;
use tandem_standins::fake_mighty::FakeMightyConfig;

use crate::hardware::rig::{Rig, moving, start_running, waive_preflight};

/// What the person applies in each step: (pull N, turn N·m).
fn target(step: &Value) -> (f64, f64) {
    match step.as_str() {
        Some("push_forward") => (15.0, 0.0),
        // A lateral pull reaches the cup as a counter-clockwise moment.
        Some("pull_left") => (0.0, 0.8),
        Some("twist_clockwise") => (0.0, -0.8),
        _ => (0.0, 0.0),
    }
}

/// Follows the prompts until the check ends: lets go when a step begins,
/// then ramps to the step's force (as a person does: a step of the whole
/// force in one sample would cost a sample at the plausibility gate).
async fn follow_prompts(rig: &Rig) -> Value {
    let start = Instant::now();
    let mut last_step = Value::Null;
    let mut since = Instant::now();
    let (mut pull, mut turn) = (0.0_f64, 0.0_f64);
    loop {
        let (status, reply) = rig.served.api("GET", "/api/sign-check", None).await;
        assert_eq!(status, 200, "{reply}");
        if reply["phase"] != "running" {
            return reply;
        }
        if reply["step"] != last_step {
            last_step = reply["step"].clone();
            since = Instant::now();
            (pull, turn) = (0.0, 0.0);
        }
        let (want_pull, want_turn) = if since.elapsed() < Duration::from_millis(400) {
            (0.0, 0.0)
        } else {
            target(&last_step)
        };
        // 1.5 N and 0.1 N·m every 50 ms: within the gate's jump limits.
        pull += (want_pull - pull).clamp(-1.5, 1.5);
        turn += (want_turn - turn).clamp(-0.1, 0.1);
        let _ = rig.cup.apply(&CupCommand::Pull(pull));
        let _ = rig.cup.apply(&CupCommand::Turn(turn));
        assert!(
            start.elapsed() < Duration::from_secs(90),
            "the sign check never ended: {reply}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Starts a shadow trial and runs the sign check on `cup`; its final
/// reply, with the rig.
async fn sign_check(cup: FakeMightyConfig) -> (Rig, Value) {
    let rig = Rig::start_with(FakeGo1Config::default(), cup, &["--shadow"]);
    // A shadow start is never held by the pre-flight or the sign check.
    start_running(&rig.served).await;
    let (status, reply) = rig
        .served
        .api("POST", "/api/sign-check", Some(json!({})))
        .await;
    assert_eq!(status, 200, "{reply}");
    assert_eq!(reply["phase"], "running");
    assert_eq!(reply["step"], "rest");
    let done = follow_prompts(&rig).await;
    let sent = rig.robot.commands();
    assert!(!sent.is_empty());
    assert!(
        !sent.iter().any(moving),
        "a command that moves the robot during the sign check"
    );
    (rig, done)
}

fn check<'a>(reply: &'a Value, name: &str) -> &'a Value {
    reply["report"]["checks"]
        .as_array()
        .expect("checks")
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no {name}: {reply:#}"))
}

/// `tandem sign-check` against the rig's server.
fn cli(rig: &Rig) -> std::process::Command {
    let mut cmd = crate::support::tandem();
    cmd.args(["sign-check", "--json", "--server", &rig.served.base_url()])
        .args(["--token", crate::support::served::TOKEN])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    cmd
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cup_wired_right_passes_through_the_cli_and_frees_the_start() {
    let rig = Rig::start_with(
        FakeGo1Config::default(),
        FakeMightyConfig::default(),
        &["--shadow"],
    );
    // Before the shadow trial runs, the server refuses, naming the rule.
    let refused = cli(&rig).output().expect("sign-check ran");
    assert!(!refused.status.success());
    let said = String::from_utf8_lossy(&refused.stderr);
    assert!(
        said.contains("409") && said.contains("shadow trial"),
        "{said}"
    );

    start_running(&rig.served).await;
    let child = cli(&rig).spawn().expect("sign-check");
    let since = Instant::now();
    while rig.served.api("GET", "/api/sign-check", None).await.1["phase"] != "running" {
        assert!(since.elapsed() < Duration::from_secs(10), "never started");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let done = follow_prompts(&rig).await;
    let out = child.wait_with_output().expect("sign-check ended");
    let printed: Value = serde_json::from_slice(&out.stdout).expect("its JSON");
    assert!(
        out.status.success(),
        "{printed:#}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(printed, done, "the CLI prints the server's verdict");
    assert_eq!(done["phase"], "passed", "{done:#}");
    let prompts = String::from_utf8_lossy(&out.stderr);
    assert!(
        prompts.contains("step 2/4: push the object forward"),
        "{prompts}"
    );
    let push = check(&done, "sign_push_forward");
    assert!(
        push["value"].as_str().expect("value").starts_with("f_x +1"),
        "{push}"
    );
    assert!(!rig.robot.commands().iter().any(moving));
    let (_, gate) = rig.served.api("GET", "/api/preflight", None).await;
    assert_eq!(gate["sign_check"]["ok"], true, "{gate:#}");
    let held = gate["held"].as_str().unwrap_or_default();
    assert!(!held.contains("sign check"), "{held}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn each_miswiring_is_named_and_holds_the_start() {
    let faults = [
        (
            FakeMightyConfig {
                mirror_fx: true,
                ..FakeMightyConfig::default()
            },
            "sign_push_forward",
            "f_x reads mirrored",
        ),
        (
            FakeMightyConfig {
                swap_chambers: Some((0, 1)),
                ..FakeMightyConfig::default()
            },
            "sign_chambers",
            "P1 and P2 respond as each other: swapped",
        ),
        (
            FakeMightyConfig {
                dead_chamber: Some(2),
                ..FakeMightyConfig::default()
            },
            "sign_chambers",
            "P3 did not respond in any step",
        ),
    ];
    for (cup, name, said) in faults {
        let (rig, done) = sign_check(cup).await;
        assert_eq!(done["phase"], "failed", "{done:#}");
        assert_eq!(done["report"]["first_failed"], name, "{done:#}");
        let failed = check(&done, name);
        let words = format!("{} {}", failed["value"], failed["hint"]);
        assert!(words.contains(said), "{name}: {words}");
        // A live Start stays held, naming the sign check's failure, once
        // the pre-flight is out of the way.
        let gate = waive_preflight(&rig.served).await;
        assert_eq!(gate["start_allowed"], false, "{gate:#}");
        let held = gate["held"].as_str().expect("held");
        assert!(held.contains(&format!("`{name}`")), "{held}");
        let (status, body) = rig.served.api("POST", "/api/control/stop", None).await;
        assert_eq!(status, 200, "{body}");
        rig.served
            .state_until(Duration::from_secs(10), |s| s["control"] == "idle")
            .await;
        // Leaving shadow waits for the stop's ramp to end (its own rule).
        let since = Instant::now();
        loop {
            let (status, body) = rig
                .served
                .api("PUT", "/api/shadow", Some(json!({"shadow": false})))
                .await;
            if status == 200 {
                break;
            }
            assert!(since.elapsed() < Duration::from_secs(10), "{body}");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let (status, refused) = rig.served.api("POST", "/api/control/start", None).await;
        assert_eq!(status, 409, "{refused}");
        let error = refused["error"].as_str().expect("error");
        assert!(error.contains(&format!("`{name}`")), "{refused}");
        assert!(!rig.robot.commands().iter().any(moving));
    }
}
