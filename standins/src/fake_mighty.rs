//! The stand-in MIGHTY cup: a raw pty whose slave looks like the Teensy's
//! `/dev/ttyACM0`, and a named thread `fake-mighty` that writes one
//! `p3,p4,p5,p1,p2` line per period (10 Hz by default, DESIGN §4) from a
//! [`SimulatedCup`]. Commands change the input, stall the stream (the port
//! stays open, nothing arrives) or lose the vacuum; `write_raw` injects
//! exact bytes for malformed-line tests.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tandem_core::mighty::{Calibration, format_line};
use thiserror::Error;

use crate::cup_commands::{CupCommand, CupScript};
use crate::pty::{Pty, PtyError};
use crate::simulated_cup::{CupInput, SimulatedCup};

/// The paper's sensor rate, Hz.
pub const DEFAULT_RATE_HZ: f64 = 10.0;
/// Slowest stream the stand-in makes, Hz (a line every 10 s).
pub const MIN_RATE_HZ: f64 = 0.1;
/// Fastest stream, Hz: 115200 baud carries about 300 lines of ~35 bytes a
/// second; 1 kHz is already beyond any real cup.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Longest single sleep of the streaming thread, so a stop is seen soon
/// even at the slowest rate.
const STOP_POLL: Duration = Duration::from_millis(20);

/// Checks a line rate: finite and within [`MIN_RATE_HZ`] … [`MAX_RATE_HZ`]
/// (outside it the period is absurd, and 1/rate may not even be a
/// `Duration`: `--rate-hz 1e-300` used to panic).
///
/// # Errors
/// [`FakeMightyError::BadRate`] naming the rule.
pub fn check_rate_hz(rate_hz: f64) -> Result<f64, FakeMightyError> {
    if rate_hz.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate_hz) {
        Ok(rate_hz)
    } else {
        Err(FakeMightyError::BadRate(rate_hz))
    }
}

/// How the stand-in streams.
#[derive(Debug, Clone, PartialEq)]
pub struct FakeMightyConfig {
    /// Lines per second.
    pub rate_hz: f64,
    /// The calibration whose inverse makes the pressures (use the one the
    /// server reads with, so forces come out as scripted).
    pub calibration: Calibration,
    /// Uniform noise amplitude on every pressure (pressure units).
    pub noise_pressure: f64,
    /// Noise seed.
    pub seed: u64,
    /// What the person does at the start.
    pub initial: CupInput,
    /// Timed events, applied as their time comes.
    pub script: CupScript,
    /// Two chambers (0-based, P1…P4) whose pressure columns are swapped on
    /// the wire: a miswired cup, for the pre-flight's bias check.
    pub swap_chambers: Option<(usize, usize)>,
    /// A chamber (0-based) whose pressure stays at its no-load value: a
    /// blocked tube, for the sign check.
    pub dead_chamber: Option<usize>,
    /// The person's pull along x reads the other way: a mirrored f_x (a
    /// mount or a sign fault), for the sign check.
    pub mirror_fx: bool,
}

impl Default for FakeMightyConfig {
    fn default() -> Self {
        Self {
            rate_hz: DEFAULT_RATE_HZ,
            calibration: Calibration::default(),
            noise_pressure: 0.0,
            seed: 1,
            initial: CupInput::default(),
            script: CupScript::default(),
            swap_chambers: None,
            dead_chamber: None,
            mirror_fx: false,
        }
    }
}

/// Why the stand-in could not start.
#[derive(Debug, Error)]
pub enum FakeMightyError {
    /// The pty could not be made.
    #[error(transparent)]
    Pty(#[from] PtyError),
    /// The rate is not finite or outside its range.
    #[error("rate_hz must be finite and within {MIN_RATE_HZ} … {MAX_RATE_HZ} Hz, got {0}")]
    BadRate(f64),
    /// No thread.
    #[error("starting the fake-mighty thread: {0}")]
    Thread(std::io::Error),
}

/// What the stream is doing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CupState {
    /// The person's input.
    pub input: CupInput,
    /// Lines are held back (the port stays open).
    pub stalled: bool,
}

#[derive(Debug)]
struct Control {
    state: Mutex<CupState>,
    pty: Mutex<Pty>,
    stop: AtomicBool,
    lines_written: AtomicU64,
    lines_dropped: AtomicU64,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // Plain data behind the lock: a panic elsewhere cannot leave it torn.
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

/// The running stand-in. Dropping it stops the thread and closes the pty.
#[derive(Debug)]
pub struct FakeMighty {
    control: Arc<Control>,
    slave_path: PathBuf,
    thread: Option<JoinHandle<()>>,
}

impl FakeMighty {
    /// Opens the pty and starts streaming.
    ///
    /// # Errors
    /// [`FakeMightyError`].
    pub fn start(config: FakeMightyConfig) -> Result<Self, FakeMightyError> {
        let rate_hz = check_rate_hz(config.rate_hz)?;
        let pty = Pty::open_raw()?;
        let slave_path = pty.slave_path().to_owned();
        let control = Arc::new(Control {
            state: Mutex::new(CupState {
                input: config.initial,
                stalled: false,
            }),
            pty: Mutex::new(pty),
            stop: AtomicBool::new(false),
            lines_written: AtomicU64::new(0),
            lines_dropped: AtomicU64::new(0),
        });
        let streamer = Streamer {
            control: Arc::clone(&control),
            cup: SimulatedCup::new(config.calibration, config.noise_pressure, config.seed),
            period: Duration::from_secs_f64(1.0 / rate_hz),
            script: config.script,
            swap: config.swap_chambers.filter(|&(a, b)| a < 4 && b < 4),
            dead: config.dead_chamber.filter(|&i| i < 4),
            mirror_fx: config.mirror_fx,
            calibration: config.calibration,
        };
        let thread = std::thread::Builder::new()
            .name("fake-mighty".into())
            .spawn(move || streamer.run())
            .map_err(FakeMightyError::Thread)?;
        Ok(Self {
            control,
            slave_path,
            thread: Some(thread),
        })
    }

    /// The pty slave's path: give it to `--sensor`.
    #[must_use]
    pub fn slave_path(&self) -> &Path {
        &self.slave_path
    }

    /// Applies a command; returns `false` for [`CupCommand::Quit`].
    pub fn apply(&self, cmd: &CupCommand) -> bool {
        apply(&self.control, cmd)
    }

    /// The input and stall state now.
    #[must_use]
    pub fn state(&self) -> CupState {
        *lock(&self.control.state)
    }

    /// Whether the stream has ended (a script's `quit`).
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(JoinHandle::is_finished)
    }

    /// Writes exact bytes between two lines (test hook for malformed,
    /// partial or overlong lines). Returns whether they were written.
    ///
    /// # Errors
    /// A pty error other than a full buffer.
    pub fn write_raw(&self, bytes: &[u8]) -> std::io::Result<bool> {
        lock(&self.control.pty).write_all_or_drop(bytes)
    }

    /// Lines written so far.
    #[must_use]
    pub fn lines_written(&self) -> u64 {
        self.control.lines_written.load(Ordering::Relaxed)
    }

    /// Lines dropped because nobody was reading the pty.
    #[must_use]
    pub fn lines_dropped(&self) -> u64 {
        self.control.lines_dropped.load(Ordering::Relaxed)
    }
}

impl Drop for FakeMighty {
    fn drop(&mut self) {
        self.control.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn apply(control: &Control, cmd: &CupCommand) -> bool {
    if let CupCommand::Raw(text) = cmd {
        let mut bytes = text.clone().into_bytes();
        bytes.extend_from_slice(b"\r\n");
        // A full pty drops the line, as it drops any other.
        let _ = lock(&control.pty).write_all_or_drop(&bytes);
        return true;
    }
    let mut state = lock(&control.state);
    let input = &mut state.input;
    match *cmd {
        CupCommand::Pull(n) => input.pull_n = n,
        CupCommand::AddPull(n) => input.pull_n += n,
        CupCommand::Turn(t) => input.turn_nm = t,
        CupCommand::AddTurn(t) => input.turn_nm += t,
        CupCommand::Forces(f) => input.chamber_forces_n = Some(f),
        CupCommand::Release => {
            input.pull_n = 0.0;
            input.turn_nm = 0.0;
            input.chamber_forces_n = None;
        }
        CupCommand::VacuumLost(lost) => input.vacuum_lost = lost,
        CupCommand::ToggleVacuum => input.vacuum_lost = !input.vacuum_lost,
        CupCommand::Stall(stalled) => state.stalled = stalled,
        CupCommand::ToggleStall => state.stalled = !state.stalled,
        CupCommand::Raw(_) => {}
        CupCommand::Quit => {
            control.stop.store(true, Ordering::Relaxed);
            return false;
        }
    }
    true
}

/// The streaming thread's state.
struct Streamer {
    control: Arc<Control>,
    cup: SimulatedCup,
    period: Duration,
    script: CupScript,
    swap: Option<(usize, usize)>,
    dead: Option<usize>,
    mirror_fx: bool,
    calibration: Calibration,
}

impl Streamer {
    fn run(mut self) {
        let start = Instant::now();
        let mut next = start;
        let mut due_event = 0;
        while !self.control.stop.load(Ordering::Relaxed) {
            let elapsed_s = start.elapsed().as_secs_f64();
            while let Some(event) = self.script.events.get(due_event) {
                if event.at_s > elapsed_s {
                    break;
                }
                for cmd in event.commands() {
                    apply(&self.control, &cmd);
                }
                due_event += 1;
            }
            let state = *lock(&self.control.state);
            if !state.stalled && !self.control.stop.load(Ordering::Relaxed) {
                let mut input = state.input;
                if self.mirror_fx {
                    input.pull_n = -input.pull_n;
                }
                let mut pressures = self.cup.pressures(&input);
                if let Some(i) = self.dead {
                    // No force reaches it: p_i = a_i p_v + b_i.
                    let cal = &self.calibration;
                    pressures.chambers[i] = cal.a[i] * pressures.vacuum + cal.b[i];
                }
                if let Some((a, b)) = self.swap {
                    pressures.chambers.swap(a, b);
                }
                let line = format_line(&pressures);
                let written = lock(&self.control.pty).write_all_or_drop(line.as_bytes());
                let counter = match written {
                    Ok(true) => &self.control.lines_written,
                    Ok(false) | Err(_) => &self.control.lines_dropped,
                };
                counter.fetch_add(1, Ordering::Relaxed);
            }
            // Fixed-rate grid; after a long stall of this thread, skip ahead.
            next += self.period;
            let mut now = Instant::now();
            if next < now {
                next = now;
            }
            while now < next && !self.control.stop.load(Ordering::Relaxed) {
                std::thread::sleep((next - now).min(STOP_POLL));
                now = Instant::now();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_outside_the_range_are_refused_without_a_panic() {
        for bad in [
            1e-300,
            0.0,
            -1.0,
            0.05,
            1000.5,
            1e300,
            f64::NAN,
            f64::INFINITY,
        ] {
            let e = FakeMighty::start(FakeMightyConfig {
                rate_hz: bad,
                ..FakeMightyConfig::default()
            })
            .expect_err("refused");
            assert!(matches!(e, FakeMightyError::BadRate(_)), "{bad}: {e}");
            assert!(e.to_string().contains("rate_hz must be finite and within"));
        }
        for good in [MIN_RATE_HZ, DEFAULT_RATE_HZ, MAX_RATE_HZ] {
            assert_eq!(check_rate_hz(good).ok(), Some(good));
        }
    }
}
