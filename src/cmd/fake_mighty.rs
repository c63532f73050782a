//! `tandem fake-mighty --pty`: the stand-in MIGHTY cup on a pseudo-terminal
//! (DESIGN §4). Prints the pty's path, then streams pressure lines; keys
//! drive it when stdin is a terminal, command lines (`pull 10`, `stall`,
//! `vacuum lost`, …) when it is a pipe.

use std::io::{BufRead, IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use tandem_server::links::calibration_file;
use tandem_standins::cup_commands::{CupCommand, CupScript, parse_command};
use tandem_standins::fake_mighty::{
    DEFAULT_RATE_HZ, FakeMighty, FakeMightyConfig, MAX_RATE_HZ, MIN_RATE_HZ, check_rate_hz,
};
use tandem_standins::keyboard::{KEY_HELP, KeyDecoder, RawTerminal};
use tandem_standins::simulated_cup::CupInput;

/// Arguments of `tandem fake-mighty`.
#[derive(Debug, Args)]
pub struct FakeMightyArgs {
    /// Serve on a new pseudo-terminal (the only mode; accepted for clarity).
    #[arg(long)]
    pub pty: bool,
    /// Also make a symlink to the pty here (e.g. /tmp/mighty), replacing an old link.
    #[arg(long, value_name = "PATH")]
    pub link: Option<PathBuf>,
    /// Lines per second, 0.1 … 1000.
    #[arg(long, default_value_t = DEFAULT_RATE_HZ, value_parser = parse_rate_hz)]
    pub rate_hz: f64,
    /// Calibration whose inverse makes the pressures (use the server's).
    #[arg(long, value_name = "FILE")]
    pub calibration: Option<PathBuf>,
    /// Constant pull away from the robot at the start, N.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = parse_finite)]
    pub pull_n: f64,
    /// Constant yaw moment at the start, N·m.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = parse_finite)]
    pub turn_nm: f64,
    /// JSON script of timed events: {"events": [{"at_s": 1, "pull_n": 10}, …]}.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Uniform noise amplitude on each pressure (pressure units).
    #[arg(long, default_value_t = 0.0, value_parser = parse_non_negative)]
    pub noise: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Swap two chambers' pressure columns on the wire, e.g. `1,4` (P1 and
    /// P4, of 1…4): a miswired cup, the fault the pre-flight's bias check
    /// finds (docs/hardware.md says which swaps it can see at rest).
    #[arg(long, value_name = "A,B", value_parser = parse_swap)]
    pub swap_chambers: Option<(usize, usize)>,
    /// Hold one chamber's pressure at its no-load value, e.g. `3` (of
    /// 1…4): a blocked tube, the fault the sign check names.
    #[arg(long, value_name = "N", value_parser = parse_chamber)]
    pub dead_chamber: Option<usize>,
    /// Read the person's pull along x the other way (a mirrored f_x: a
    /// mount or sign fault), the fault the sign check names.
    #[arg(long)]
    pub mirror_fx: bool,
    /// Stop after this long, s (default: run until `quit`, q or a signal).
    #[arg(long, value_parser = parse_non_negative)]
    pub duration_s: Option<f64>,
}

/// `--rate-hz`: a number within the stand-in's range (a clap error
/// otherwise; `1e-300` used to panic making the period).
fn parse_rate_hz(text: &str) -> Result<f64, String> {
    let rate: f64 = text.parse().map_err(|e| format!("{e}"))?;
    check_rate_hz(rate)
        .map_err(|_| format!("must be finite and within {MIN_RATE_HZ} … {MAX_RATE_HZ} Hz"))
}

/// `--swap-chambers A,B`: two different chambers of 1…4, as 0-based indices.
fn parse_swap(text: &str) -> Result<(usize, usize), String> {
    const RULE: &str = "must be two different chamber numbers of 1…4, e.g. 1,4";
    let (a, b) = text.split_once(',').ok_or(RULE)?;
    let chamber = |t: &str| match t.trim().parse::<usize>() {
        Ok(n @ 1..=4) => Ok(n - 1),
        _ => Err(RULE.to_owned()),
    };
    let (a, b) = (chamber(a)?, chamber(b)?);
    if a == b {
        return Err(RULE.to_owned());
    }
    Ok((a, b))
}

/// `--dead-chamber N`: a chamber number of 1…4, as a 0-based index.
fn parse_chamber(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n @ 1..=4) => Ok(n - 1),
        _ => Err("must be a chamber number of 1…4".to_owned()),
    }
}

/// A finite number.
fn parse_finite(text: &str) -> Result<f64, String> {
    let x: f64 = text.parse().map_err(|e| format!("{e}"))?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err("must be finite".to_owned())
    }
}

/// A finite number ≥ 0.
fn parse_non_negative(text: &str) -> Result<f64, String> {
    match parse_finite(text)? {
        x if x >= 0.0 => Ok(x),
        _ => Err("must be finite and >= 0".to_owned()),
    }
}

/// Runs the stand-in cup.
///
/// # Errors
/// Bad arguments, files, or no pty.
pub fn run(args: &FakeMightyArgs) -> anyhow::Result<()> {
    let script = match &args.script {
        Some(path) => CupScript::load(path)?,
        None => CupScript::default(),
    };
    let config = FakeMightyConfig {
        rate_hz: args.rate_hz,
        calibration: calibration_file::load(args.calibration.as_deref())?,
        noise_pressure: args.noise,
        seed: args.seed,
        initial: CupInput {
            pull_n: args.pull_n,
            turn_nm: args.turn_nm,
            ..CupInput::default()
        },
        script,
        swap_chambers: args.swap_chambers,
        dead_chamber: args.dead_chamber,
        mirror_fx: args.mirror_fx,
    };
    let cup = Arc::new(FakeMighty::start(config).context("starting the stand-in cup")?);
    if let Some(link) = &args.link {
        replace_symlink(cup.slave_path(), link)?;
    }
    println!("{}", cup.slave_path().display());
    std::io::stdout().flush()?;

    let stdin = std::io::stdin();
    let interactive = stdin.is_terminal();
    // Held by this thread, so the terminal is restored however we leave.
    let _raw = if interactive {
        eprintln!(
            "fake-mighty on {}; {KEY_HELP}\r",
            cup.slave_path().display()
        );
        Some(RawTerminal::enable(std::io::stdin()).context("raw mode on the terminal")?)
    } else {
        None
    };
    let input_cup = Arc::clone(&cup);
    std::thread::Builder::new()
        .name("fake-mighty-input".into())
        .spawn(move || {
            if interactive {
                keys(&input_cup);
            } else {
                command_lines(&input_cup);
            }
        })
        .context("starting the input thread")?;

    // A duration too long for the clock (1e300 s) is as good as none.
    let end = args
        .duration_s
        .and_then(|s| Duration::try_from_secs_f64(s).ok())
        .and_then(|d| Instant::now().checked_add(d));
    while !cup.is_finished() && end.is_none_or(|e| Instant::now() < e) {
        std::thread::sleep(Duration::from_millis(20));
    }
    if let Some(link) = &args.link {
        let _ = std::fs::remove_file(link);
    }
    Ok(())
}

/// Points `link` at `target`, replacing an existing symlink (never a file).
fn replace_symlink(target: &Path, link: &Path) -> anyhow::Result<()> {
    if let Ok(meta) = std::fs::symlink_metadata(link) {
        if !meta.file_type().is_symlink() {
            anyhow::bail!("--link {}: exists and is not a symlink", link.display());
        }
        std::fs::remove_file(link).with_context(|| format!("removing old {}", link.display()))?;
    }
    std::os::unix::fs::symlink(target, link)
        .with_context(|| format!("linking {} to {}", link.display(), target.display()))
}

/// Keyboard control; prints the state after every key.
fn keys(cup: &FakeMighty) {
    let mut decoder = KeyDecoder::default();
    let mut byte = [0u8; 1];
    let mut stdin = std::io::stdin().lock();
    while let Ok(1) = stdin.read(&mut byte) {
        let Some(cmd) = decoder.push(byte[0]) else {
            continue;
        };
        if !cup.apply(&cmd) {
            return;
        }
        let s = cup.state();
        eprint!(
            "\r\x1b[Kpull {:+.1} N  turn {:+.2} N·m  vacuum {}  stream {}",
            s.input.pull_n,
            s.input.turn_nm,
            if s.input.vacuum_lost { "LOST" } else { "held" },
            if s.stalled { "STALLED" } else { "on" }
        );
    }
}

/// One command per stdin line; errors are reported and skipped. At end of
/// input the stream goes on (a background run has /dev/null as stdin).
fn command_lines(cup: &FakeMighty) {
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else { return };
        match parse_command(&line) {
            Ok(Some(CupCommand::Quit)) => {
                cup.apply(&CupCommand::Quit);
                return;
            }
            Ok(Some(cmd)) => {
                cup.apply(&cmd);
            }
            Ok(None) => {}
            Err(e) => eprintln!("fake-mighty: {e}"),
        }
    }
}
