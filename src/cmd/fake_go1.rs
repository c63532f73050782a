//! `tandem fake-go1`: the stand-in robot on a UDP port (DESIGN §5), for
//! running `tandem serve --backend go1`, or a program on Unitree's SDK, on
//! one machine. `--record` and `--record-states` write what it took and
//! what it sent, so a test can hold a client's view against the wire.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::Context;
use clap::{Args, ValueEnum};
use tandem_core::go1::CrcForm;
use tandem_server::config::go1::parse_level_flag;
use tandem_standins::fake_go1::{
    CommandSink, Corruption, FakeGo1Config, FakeGo1Peer, ReceivedCmd, SentState, Sinks, StateSink,
};

/// `--crc encrypted|plain`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum CrcArg {
    /// The SDK's "encrypted" form: what its client accepts in every mode.
    Encrypted,
    /// The CRC as computed: only an SDK client in developer mode
    /// (`[setDeveloper]`) accepts it; the default client rejects every state.
    Plain,
}

/// Arguments of `tandem fake-go1`.
#[derive(Debug, Args)]
pub struct FakeGo1Args {
    /// Address to listen on (port 0 picks one; the address is printed).
    #[arg(long, default_value = "127.0.0.1:8082")]
    pub listen: SocketAddr,
    /// Velocity-tracking lag, s (0 … 10).
    #[arg(long, default_value_t = 0.1, value_parser = parse_time_constant_s)]
    pub time_constant_s: f64,
    /// Silence after which the robot stands, s (0.01 … 60).
    #[arg(long, default_value_t = 1.0, value_parser = parse_silence_timeout_s)]
    pub silence_timeout_s: f64,
    /// CRC form of the HighStates sent (plain: only an SDK client in
    /// developer mode accepts it).
    #[arg(long, value_enum, default_value_t = CrcArg::Encrypted)]
    pub crc: CrcArg,
    /// Corrupt the CRC of every N-th HighState (0: never).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub corrupt_every: u64,
    /// Take only commands with this levelFlag (e.g. `0x00`, as non-EDU
    /// firmware): others are ignored and the robot reports force stand
    /// (mode 1), as a robot deaf to Tandem's commands does (default: any).
    #[arg(long, value_name = "FLAG", value_parser = parse_level_flag)]
    pub level_flag: Option<u8>,
    /// Answer nothing: take commands and never send a HighState (a robot
    /// in the wrong mode, asleep, or on another network).
    #[arg(long)]
    pub silent: bool,
    /// Write every command received as a CSV row (t_s, mode, gait, vx, vy,
    /// yaw rate, level flag, speed level, foot raise and body height, euler).
    #[arg(long, value_name = "cmds.csv")]
    pub record: Option<PathBuf>,
    /// Write every HighState sent as a CSV row (t_s, corruption, mode, gait,
    /// position, velocity, yaw rate, rpy, body height, foot raise height,
    /// accelerometer).
    #[arg(long, value_name = "states.csv")]
    pub record_states: Option<PathBuf>,
}

/// A number within `range`, or the rule as a clap error.
fn parse_within(text: &str, range: std::ops::RangeInclusive<f64>) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if x.is_finite() && range.contains(&x) {
        Ok(x)
    } else {
        Err(format!(
            "must be finite and within {} … {} s",
            range.start(),
            range.end()
        ))
    }
}

/// `--time-constant-s`: 0 (tracks at once) to 10 s.
fn parse_time_constant_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.0..=10.0)
}

/// `--silence-timeout-s`: 10 ms to a minute.
fn parse_silence_timeout_s(text: &str) -> Result<f64, String> {
    parse_within(text, 0.01..=60.0)
}

/// A CSV file with its header written, flushed.
fn csv_file(path: &PathBuf, header: &str) -> anyhow::Result<BufWriter<File>> {
    let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut out = BufWriter::new(file);
    writeln!(out, "{header}")?;
    out.flush()?;
    Ok(out)
}

/// The `--record` sink. Floats are written in Rust's shortest form that
/// reads back to the same f32, so a reader can compare them bit for bit.
fn recorder(path: &PathBuf) -> anyhow::Result<CommandSink> {
    let mut out = csv_file(
        path,
        "t_s,mode,gait,vx_m_per_s,vy_m_per_s,yaw_speed_rad_per_s,level_flag,speed_level,\
         foot_raise_height_m,body_height_m,roll_rad,pitch_rad,yaw_rad",
    )?;
    Ok(Box::new(move |r: &ReceivedCmd| {
        let c = &r.cmd;
        let [vx, vy] = c.velocity_m_per_s;
        let [roll, pitch, yaw] = c.euler_rad;
        // Flushed per row so a killed stand-in leaves a complete record; a
        // failing disk loses rows, never the robot's replies.
        let _ = writeln!(
            out,
            "{},{},{},{vx},{vy},{},{},{},{},{},{roll},{pitch},{yaw}",
            r.at_s,
            c.mode.0,
            c.gait.0,
            c.yaw_speed_rad_per_s,
            c.level_flag,
            c.speed_level,
            c.foot_raise_height_m,
            c.body_height_m,
        )
        .and_then(|()| out.flush());
    }))
}

/// The `corruption` column of `--record-states`: 0 none, 1 bad CRC,
/// 2 truncated, 3 bad head.
fn corruption_code(corruption: Option<Corruption>) -> u8 {
    match corruption {
        None => 0,
        Some(Corruption::BadCrc) => 1,
        Some(Corruption::Truncated) => 2,
        Some(Corruption::BadHead) => 3,
    }
}

/// The `--record-states` sink, floats as in [`recorder`].
fn state_recorder(path: &PathBuf) -> anyhow::Result<StateSink> {
    let mut out = csv_file(
        path,
        "t_s,corruption,mode,gait,x_m,y_m,z_m,vx_m_per_s,vy_m_per_s,vz_m_per_s,\
         yaw_speed_rad_per_s,roll_rad,pitch_rad,yaw_rad,body_height_m,foot_raise_height_m,\
         ax_m_per_s2,ay_m_per_s2,az_m_per_s2",
    )?;
    Ok(Box::new(move |sent: &SentState| {
        let s = &sent.state;
        let [x, y, z] = s.position_m;
        let [vx, vy, vz] = s.velocity_m_per_s;
        let [roll, pitch, yaw] = s.imu.rpy_rad;
        let [ax, ay, az] = s.imu.accelerometer_m_per_s2;
        let _ = writeln!(
            out,
            "{},{},{},{},{x},{y},{z},{vx},{vy},{vz},{},{roll},{pitch},{yaw},{},{},{ax},{ay},{az}",
            sent.at_s,
            corruption_code(sent.corruption),
            s.mode.0,
            s.gait.0,
            s.yaw_speed_rad_per_s,
            s.body_height_m,
            s.foot_raise_height_m,
        )
        .and_then(|()| out.flush());
    }))
}

/// Runs the stand-in until killed, printing its address first.
///
/// # Errors
/// The port cannot be bound or the record file cannot be created.
pub fn run(args: &FakeGo1Args) -> anyhow::Result<()> {
    let sinks = Sinks {
        commands: args.record.as_ref().map(recorder).transpose()?,
        states: args
            .record_states
            .as_ref()
            .map(state_recorder)
            .transpose()?,
    };
    let config = FakeGo1Config {
        listen: args.listen,
        time_constant_s: args.time_constant_s,
        silence_timeout_s: args.silence_timeout_s,
        crc_form: match args.crc {
            CrcArg::Plain => CrcForm::Plain,
            CrcArg::Encrypted => CrcForm::Encrypted,
        },
        corrupt_every: args.corrupt_every,
        level_flag: args.level_flag,
        ..FakeGo1Config::default()
    };
    let peer = FakeGo1Peer::spawn_with_sinks(config, sinks, || {})
        .with_context(|| format!("listening on {}", args.listen))?;
    peer.set_muted(args.silent);
    println!("fake-go1 listening on {}", peer.local_addr());
    std::io::stdout().flush()?;
    let mut last = peer.stats();
    loop {
        std::thread::sleep(Duration::from_secs(5));
        let now = peer.stats();
        if now != last {
            eprintln!(
                "fake-go1: {} commands, {} states sent ({} corrupted), {} bad, {} from another client",
                now.commands,
                now.states_sent,
                now.corrupted_sent,
                now.bad_commands,
                now.other_client
            );
            last = now;
        }
    }
}
