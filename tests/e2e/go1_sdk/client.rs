//! Unitree's SDK as the client, Tandem's stand-in as the robot: the real
//! `tandem fake-go1` binary driven by `tests/go1_sdk/sdk_client_walk.py`
//! (a short stand, lean, walk, turn and stop through the SDK's own `UDP`
//! class at 2 ms). The stand-in records every command it decoded
//! (`--record`) and every state it sent (`--record-states`); the script
//! prints every Recv() code, what the SDK decoded and what it sent. So the
//! test holds the SDK's view against the wire, in both CRC forms the
//! stand-in offers: the default (encrypted) with the SDK's default client,
//! plain with the client in developer mode. And plain with the default
//! client must be refused, as the SDK does with every such state.

use std::io::{BufRead, BufReader};
use std::net::UdpSocket;
use std::path::Path;
use std::process::Stdio;
use std::sync::MutexGuard;
use std::time::Duration;

use serde_json::Value;

use crate::support::child::Killed;
use crate::support::{Scratch, tandem};

/// Recv() of a state accepted.
const ACCEPTED: i64 = 0;
/// Recv() of a CRC error (or a short frame).
const CRC_ERROR: i64 = -3;

/// The state columns of `--record-states` the SDK's decoding is held to,
/// with the path of the same field in the script's `state` object.
const STATE_FIELDS: [(&str, &str, usize); 17] = [
    ("mode", "mode", 0),
    ("gait", "gait", 0),
    ("x_m", "position", 0),
    ("y_m", "position", 1),
    ("z_m", "position", 2),
    ("vx_m_per_s", "velocity", 0),
    ("vy_m_per_s", "velocity", 1),
    ("vz_m_per_s", "velocity", 2),
    ("yaw_speed_rad_per_s", "yaw_speed", 0),
    ("roll_rad", "rpy", 0),
    ("pitch_rad", "rpy", 1),
    ("yaw_rad", "rpy", 2),
    ("body_height_m", "body_height", 0),
    ("foot_raise_height_m", "foot_raise_height", 0),
    ("ax_m_per_s2", "accelerometer", 0),
    ("ay_m_per_s2", "accelerometer", 1),
    ("az_m_per_s2", "accelerometer", 2),
];

/// The command columns of `--record`, with the field of the script's `cmd`.
const CMD_FIELDS: [(&str, &str, usize); 12] = [
    ("level_flag", "level_flag", 0),
    ("mode", "mode", 0),
    ("gait", "gait", 0),
    ("speed_level", "speed_level", 0),
    ("vx_m_per_s", "velocity", 0),
    ("vy_m_per_s", "velocity", 1),
    ("yaw_speed_rad_per_s", "yaw_speed", 0),
    ("roll_rad", "euler", 0),
    ("pitch_rad", "euler", 1),
    ("yaw_rad", "euler", 2),
    ("body_height_m", "body_height", 0),
    ("foot_raise_height_m", "foot_raise_height", 0),
];

/// The three drives take turns, and the heavy tests' turn too: each is a
/// 2 ms loop in Python and a stand-in, and on 2 cores a loop beside them
/// makes the SDK miss states (it must take nine in ten).
fn one_at_a_time() -> MutexGuard<'static, ()> {
    crate::support::heavy()
}

/// A port nobody holds now, for the SDK's local socket.
fn free_port() -> u16 {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
    socket.local_addr().expect("addr").port()
}

/// A CSV of numbers by column name, each cell read as an f32 (the files
/// write floats in their shortest f32 form, so this is exact).
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f32>>,
}

impl Table {
    fn read(path: &Path) -> Self {
        let text = std::fs::read_to_string(path).expect("read csv");
        let mut lines = text.lines();
        let header = lines.next().expect("header");
        let header = header.split(',').map(str::to_owned).collect();
        let rows = lines
            .map(|line| {
                let cell = |c: &str| c.parse().unwrap_or_else(|_| panic!("{c:?} in {line}"));
                line.split(',').map(cell).collect()
            })
            .collect();
        Self { header, rows }
    }

    fn index(&self, name: &str) -> usize {
        let found = self.header.iter().position(|h| h == name);
        found.unwrap_or_else(|| panic!("no column {name}"))
    }
}

/// One drive: the script's ticks and what the stand-in recorded.
struct Drive {
    ticks: Vec<Value>,
    summary: Value,
    states: Table,
    cmds: Table,
}

impl Drive {
    /// `tandem fake-go1` with `crc` (none: its default) against the SDK's
    /// client, in developer mode or not.
    fn run(python: &Path, crc: Option<&str>, developer: bool) -> Self {
        let scratch = Scratch::new(&format!(
            "go1-sdk-client-{}-{developer}",
            crc.unwrap_or("default")
        ));
        let (cmds, states) = (scratch.path("cmds.csv"), scratch.path("states.csv"));
        let mut fake = tandem();
        fake.args(["fake-go1", "--listen", "127.0.0.1:0", "--record"])
            .arg(&cmds)
            .arg("--record-states")
            .arg(&states);
        if let Some(crc) = crc {
            fake.args(["--crc", crc]);
        }
        let mut robot = Killed(
            fake.stdout(Stdio::piped())
                .stderr(Stdio::null())
                .spawn()
                .expect("fake-go1"),
        );
        let mut line = String::new();
        let stdout = robot.0.stdout.take().expect("stdout");
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("address line");
        let addr = line
            .trim()
            .strip_prefix("fake-go1 listening on ")
            .expect(&line)
            .to_owned();
        let mut client = std::process::Command::new(python);
        client.arg(super::script("sdk_client_walk.py")).args([
            "--robot",
            &addr,
            "--local-port",
            &free_port().to_string(),
        ]);
        if developer {
            client.arg("--developer");
        }
        let out = client.output().expect("python");
        assert!(
            out.status.success(),
            "sdk_client_walk.py: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        // The last reply is written just after it is sent.
        std::thread::sleep(Duration::from_millis(200));
        drop(robot);
        let mut ticks: Vec<Value> = String::from_utf8_lossy(&out.stdout)
            .lines()
            // The SDK prints lines of its own ("UDP Initialized…").
            .filter(|l| l.starts_with('{'))
            .map(|l| serde_json::from_str(l).expect("a JSON line"))
            .collect();
        let summary = ticks.pop().expect("summary")["summary"].clone();
        Self {
            ticks,
            summary,
            states: Table::read(&states),
            cmds: Table::read(&cmds),
        }
    }

    /// Recv() codes, tick by tick.
    fn codes(&self) -> Vec<i64> {
        self.ticks
            .iter()
            .map(|t| t["recv"].as_i64().expect("recv"))
            .collect()
    }

    fn count(&self, code: i64) -> usize {
        self.codes().iter().filter(|c| **c == code).count()
    }

    /// Ticks from the first that brought a state (any code but "nothing").
    fn after_first_state(&self) -> usize {
        let first = self.codes().iter().position(|c| *c != -1);
        self.ticks.len() - first.expect("a state arrived")
    }

    /// Every HighCmd the stand-in decoded is the one the SDK sent, in order.
    fn check_commands(&self) -> usize {
        let sent: Vec<&Value> = self.ticks.iter().map(|t| &t["cmd"]).collect();
        assert_eq!(self.cmds.rows.len(), sent.len(), "HighCmds decoded vs sent");
        for (k, (row, cmd)) in self.cmds.rows.iter().zip(&sent).enumerate() {
            for (column, field, i) in CMD_FIELDS {
                let decoded = row[self.cmds.index(column)];
                let value = &cmd[field];
                let value = value.get(i).unwrap_or(value);
                let value = value.as_f64().expect("a number") as f32;
                assert!(
                    decoded.to_bits() == value.to_bits(),
                    "command {k}: {column} decoded {decoded}, the SDK sent {value} ({cmd})"
                );
            }
        }
        sent.len()
    }

    /// Every state the SDK accepted is one the stand-in sent, in the order
    /// sent, field for field (bit for bit).
    fn check_states(&self) -> usize {
        let sent: Vec<&Vec<f32>> = self.states.rows.iter().collect();
        let columns: Vec<usize> = STATE_FIELDS
            .iter()
            .map(|(c, _, _)| self.states.index(c))
            .collect();
        let corruption = self.states.index("corruption");
        let same = |row: &Vec<f32>, state: &Value| {
            row[corruption].abs() < 0.5
                && STATE_FIELDS
                    .iter()
                    .zip(&columns)
                    .all(|((_, field, i), column)| {
                        let value = &state[*field];
                        let value = value.get(*i).unwrap_or(value).as_f64().expect("number") as f32;
                        row[*column].to_bits() == value.to_bits()
                    })
        };
        let mut next = 0;
        let mut matched = 0;
        for tick in self.ticks.iter().filter(|t| t["recv"] == ACCEPTED) {
            let state = &tick["state"];
            let found = sent[next..].iter().position(|row| same(row, state));
            let found = found.unwrap_or_else(|| panic!("tick {}: the SDK decoded a state the stand-in did not send after #{next}: {state}", tick["tick"]));
            next += found + 1;
            matched += 1;
        }
        matched
    }

    /// The SDK's view at the end of each phase of the drive: what the
    /// stand-in says it does, as a program on the SDK reads it.
    fn check_behaviour(&self) {
        let last = |phase: &str| {
            let mut ticks = self.ticks.iter().filter(|t| t["phase"] == phase);
            &ticks.next_back().unwrap_or_else(|| panic!("no {phase}"))["state"]
        };
        let f = |v: &Value| v.as_f64().expect("number");
        let lean = last("lean");
        assert_eq!(
            (lean["mode"].as_u64(), lean["gait"].as_u64()),
            (Some(1), Some(0)),
            "{lean}"
        );
        assert!(f(&lean["rpy"][0]) > 0.2, "roll {lean}");
        assert!(f(&last("bow")["rpy"][1]) < -0.17, "pitch");
        assert!(f(&last("look")["rpy"][2]) > 0.27, "yaw");
        let crouch = last("crouch");
        assert!(f(&crouch["body_height"]) < 0.22, "body height {crouch}");
        let walk = last("walk");
        assert_eq!(
            (walk["mode"].as_u64(), walk["gait"].as_u64()),
            (Some(2), Some(1)),
            "{walk}"
        );
        assert!(f(&walk["velocity"][0]) > 0.35, "{walk}");
        assert!(f(&walk["position"][0]) > 0.05, "{walk}");
        assert!((f(&last("high-step")["foot_raise_height"]) - 0.10).abs() < 1e-6);
        assert!(f(&last("arc")["yaw_speed"]) > 0.6);
        assert!(f(&last("spin")["yaw_speed"]) < -1.0);
        let stop = last("stop");
        assert_eq!(stop["mode"].as_u64(), Some(0), "{stop}");
        assert!(f(&stop["velocity"][0]).abs() < 0.05, "{stop}");
        // A standing Go1's body: weight on four feet, twelve servoing
        // joints, a charged battery.
        let forces: Vec<f64> = (0..4).map(|i| f(&stop["foot_force"][i])).collect();
        assert!(
            forces.iter().all(|n| (250.0..350.0).contains(n)),
            "{forces:?}"
        );
        assert!((0..12).all(|i| stop["motor_mode"][i] == 0x0A), "{stop}");
        assert!(f(&stop["q"][2]) < -1.0, "a calf folded back: {stop}");
        assert!(f(&stop["soc"]) > 50.0, "{stop}");
    }

    /// Checks the drive in a CRC form the client accepts and prints its counts.
    fn check_accepted(&self, label: &str) {
        let (ticks, accepted) = (self.ticks.len(), self.count(ACCEPTED));
        let commands = self.check_commands();
        let matched = self.check_states();
        let sent = self.states.rows.len();
        eprintln!(
            "go1 sdk client, {label}: {ticks} ticks; {commands} HighCmds sent by the SDK, \
             {} decoded by the stand-in; {sent} HighStates sent, {accepted} accepted by the \
             SDK (Recv 0), {matched} matched to the recorded states; {} CRC errors; codes {}",
            self.cmds.rows.len(),
            self.count(CRC_ERROR),
            self.summary["recv_codes"],
        );
        assert_eq!(self.count(CRC_ERROR), 0, "every state passes the SDK's CRC");
        let after = self.after_first_state();
        assert!(
            accepted * 10 >= after * 9,
            "{accepted} of {after} ticks brought a state"
        );
        assert_eq!(matched, accepted);
        self.check_behaviour();
    }
}

#[test]
fn sdk_default_client_accepts_the_stand_ins_default_crc() {
    let Some(python) = super::sdk_python() else {
        return;
    };
    let _turn = one_at_a_time();
    let drive = Drive::run(&python, None, false);
    drive.check_accepted("fake-go1 default CRC (encrypted), SDK default mode");
}

#[test]
fn sdk_developer_client_accepts_plain_crc() {
    let Some(python) = super::sdk_python() else {
        return;
    };
    let _turn = one_at_a_time();
    let drive = Drive::run(&python, Some("plain"), true);
    drive.check_accepted("fake-go1 --crc plain, SDK in [setDeveloper]");
}

#[test]
fn sdk_default_client_rejects_plain_crc() {
    let Some(python) = super::sdk_python() else {
        return;
    };
    let _turn = one_at_a_time();
    let drive = Drive::run(&python, Some("plain"), false);
    let commands = drive.check_commands();
    let (rejected, after) = (drive.count(CRC_ERROR), drive.after_first_state());
    eprintln!(
        "go1 sdk client, fake-go1 --crc plain, SDK default mode: {} ticks; {commands} HighCmds \
         decoded; {} HighStates sent, {} accepted, {rejected} CRC errors; codes {}",
        drive.ticks.len(),
        drive.states.rows.len(),
        drive.count(ACCEPTED),
        drive.summary["recv_codes"],
    );
    assert_eq!(
        drive.count(ACCEPTED),
        0,
        "a plain-CRC state accepted by the default client"
    );
    assert!(
        rejected * 10 >= after * 9,
        "{rejected} of {after} ticks rejected"
    );
}
