//! The control thread: a named OS thread ticking on the absolute 2 ms
//! grid. Per tick, in order: wait for the deadline (sleep, then spin), plan
//! the tick (skip missed periods, real dt), apply queued commands, read
//! the backend, run the supervisor, send the command (the stand command
//! instead in shadow mode), push one telemetry record, count the
//! statistics. In steady state it never allocates,
//! locks, logs, or makes a syscall other than the sleep and link I/O.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;

use rtrb::Producer;
use tandem_core::control::{
    ControlMode, ControlRequest, DriveMode, EstopSource, LinkStatus, RobotCommand, ShadowGround,
    Supervisor, SupervisorInput, TickSchedule, manual_admitted, sent_command, shadow_change,
};
use tandem_core::loop_stats::{LoopStats, LoopStatsSnapshot};
use tandem_core::params::Params;
use tandem_core::telemetry::{RecordContext, TelemetryRecord};

use tandem_core::trial::record::{AppliedCommand, TimedCommand};

use super::estop_signal;
use super::inbox::{ControlCommand, InboxReceiver};
use super::panic_hook::{self, CONTROL_THREAD_NAME};
use crate::backend::{Backend, TickTime};
use crate::clock;
use crate::config::ControlConfig;
use crate::realtime::{RealtimeReport, make_current_thread_realtime};

/// Zero-velocity ticks sent on shutdown (SIGINT/SIGTERM) before the loop
/// ends, and after a panic before the hook lets the process die.
pub const SHUTDOWN_ZERO_TICKS: u64 = 10;

/// The loop publishes its statistics every this many ticks (0.25 s).
const STATS_EVERY_TICKS: u64 = 125;

/// Commands applied per tick at most (the rest wait for the next one).
const COMMANDS_PER_TICK: usize = 16;

/// Timing and set-up of the loop: `[control]` as validated, whole, and
/// the parameters at start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlThreadConfig {
    /// Period, spin, dt cap, real-time set-up and the supervisor's settings.
    pub control: ControlConfig,
    /// Parameters at start.
    pub params: Params,
    /// Start in shadow mode (`--shadow`, `[go1] shadow`): the loop owns
    /// the flag from then on and changes it only on an operator's request.
    pub shadow: bool,
}

/// The rings and flags the loop talks through.
#[derive(Debug)]
pub struct ControlLinks {
    /// Operator commands in.
    pub commands: InboxReceiver,
    /// One record per tick out.
    pub records: Producer<TelemetryRecord>,
    /// Statistics snapshots out.
    pub stats: Producer<LoopStatsSnapshot>,
    /// Each parameter set the loop swaps in (the loop owns them) and each
    /// request it accepts, with the tick it preceded, out.
    pub applied: Producer<TimedCommand>,
    /// Set to end the loop (after [`SHUTDOWN_ZERO_TICKS`] zero ticks).
    pub shutdown: Arc<AtomicBool>,
    /// The e-stop word ([`estop_signal`]): the loop e-stops whenever it
    /// names a newer press. It bypasses the command ring, so a full ring
    /// cannot delay an e-stop.
    pub estop: Arc<AtomicU64>,
    /// Manual drive's messages in ([`super::drive`]).
    pub drive: super::drive::DriveReader,
    /// Whether the recorder can write: read each tick (one atomic load)
    /// into the record's fault, so every client sees a failed recorder.
    pub recorder: Arc<crate::recorder::RecorderHealth>,
}

/// What the loop hands back when it ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopReport {
    /// Final statistics.
    pub stats: LoopStatsSnapshot,
    /// Zero ticks sent at the end.
    pub zero_ticks: u64,
}

/// A running control thread.
#[derive(Debug)]
pub struct ControlThread {
    /// Join to get the final report.
    pub join: JoinHandle<LoopReport>,
    /// CLOCK_MONOTONIC (ns) of grid point 0 (t = 0).
    pub epoch_ns: u64,
    /// What real-time support the thread got.
    pub realtime: RealtimeReport,
}

/// Spawns the control thread around `backend`, and waits until it has set
/// itself up (real-time, memory) and fixed its epoch.
///
/// # Errors
/// The thread could not be spawned, or died during set-up.
pub fn spawn<B: Backend>(
    backend: B,
    config: ControlThreadConfig,
    links: ControlLinks,
) -> std::io::Result<ControlThread> {
    let supervisor = Supervisor::new(config.params, config.control.supervisor)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e))?;
    let stats = Box::new(LoopStats::new(config.control.period_ns));
    let (ready_tx, ready_rx) = std::sync::mpsc::sync_channel(1);
    let join = std::thread::Builder::new()
        .name(CONTROL_THREAD_NAME.to_owned())
        .stack_size(2 * 1024 * 1024)
        .spawn(move || {
            let realtime = make_current_thread_realtime(
                config.control.realtime_priority,
                config.control.lock_memory,
            );
            // Start on a whole period from now so set-up costs no overrun.
            let epoch_ns = clock::now_ns() + config.control.period_ns;
            let _ = ready_tx.send((epoch_ns, realtime));
            panic_hook::loop_running(true);
            let report = run_loop(backend, supervisor, stats, config, links, epoch_ns);
            panic_hook::loop_running(false);
            report
        })?;
    let (epoch_ns, realtime) = ready_rx
        .recv()
        .map_err(|_| std::io::Error::other("control thread died during set-up"))?;
    Ok(ControlThread {
        join,
        epoch_ns,
        realtime,
    })
}

#[allow(clippy::needless_pass_by_value)] // the loop owns its inputs
fn run_loop<B: Backend>(
    mut backend: B,
    mut supervisor: Supervisor,
    mut stats: Box<LoopStats>,
    config: ControlThreadConfig,
    mut links: ControlLinks,
    epoch_ns: u64,
) -> LoopReport {
    let mut schedule =
        TickSchedule::new(epoch_ns, config.control.period_ns, config.control.max_dt_ns);
    let period_s = config.control.period_ns as f64 * 1e-9;
    let mut cmd_seq = 0;
    let mut zero_ticks = 0;
    let mut since_stats = 0;
    let mut signal_pressed = false;
    let mut params_seq = 0;
    let mut shadow = config.shadow;
    // What a change of shadow mode is judged on: the last tick run (none
    // yet: links unknown, so leaving shadow is refused).
    let mut ground = ShadowGround {
        sensor_link: LinkStatus::Down,
        robot_link: LinkStatus::Down,
        ..ShadowGround::default()
    };
    loop {
        clock::wait_until(schedule.next_deadline_ns(), config.control.spin_ns);
        let wake_ns = clock::now_ns();
        let plan = schedule.on_wake(wake_ns);
        for _ in 0..COMMANDS_PER_TICK {
            let Some(popped) = links.commands.pop() else {
                break;
            };
            let cmd = match popped {
                Ok(cmd) => cmd,
                Err(withdrawn) => {
                    cmd_seq = withdrawn;
                    continue;
                }
            };
            cmd_seq = cmd.seq();
            let outcome = match cmd {
                ControlCommand::Request {
                    request: ControlRequest::Manual,
                    ..
                } if shadow => manual_admitted(shadow).map_err(Some),
                ControlCommand::Request { request, .. } => {
                    let was = supervisor.mode();
                    let result = supervisor.request(request);
                    if matches!(
                        supervisor.mode(),
                        ControlMode::Running | ControlMode::Manual
                    ) {
                        // A shadow change later in this batch is judged
                        // on the motion this request just began.
                        ground.commanded = DriveMode::Walk;
                    }
                    if result.is_ok() {
                        match request {
                            ControlRequest::Reset { .. } => backend.reset(),
                            // Only messages from this tick on drive (asked
                            // again while driving, the drive goes on).
                            ControlRequest::Manual if was != ControlMode::Manual => {
                                links.drive.begin(wake_ns);
                            }
                            ControlRequest::Start => {
                                backend.started(plan.index, plan.index as f64 * period_s);
                            }
                            _ => {}
                        }
                        publish(
                            &mut links,
                            &mut stats,
                            plan.index,
                            cmd_seq,
                            AppliedCommand::Request { request },
                        );
                    }
                    result.map(drop).map_err(|e| Some(e.refusal))
                }
                // Validated by the API; an invalid set is refused whole.
                ControlCommand::Params { params, seq } => {
                    let applied = supervisor.set_params(params).map_err(|_| None);
                    if applied.is_ok() {
                        params_seq = seq;
                        publish(
                            &mut links,
                            &mut stats,
                            plan.index,
                            seq,
                            AppliedCommand::Params { params },
                        );
                    }
                    applied
                }
                // Nothing but this request changes shadow mode: not a
                // reset, a start, a fault or a link that comes back.
                ControlCommand::Shadow { shadow: to, .. } => shadow_change(shadow, to, &ground)
                    .map(|()| shadow = to)
                    .map_err(Some),
            };
            links.commands.resolve(cmd_seq, outcome);
        }
        let panicked = panic_hook::panicked();
        let stopping = panicked || links.shutdown.load(Ordering::Relaxed);
        if stopping && !signal_pressed {
            signal_pressed = true;
            estop_signal::press(&links.estop, EstopSource::Signal);
        }
        // After the queued commands: an e-stop pressed before any of them
        // was sent wins over all of them (DESIGN §8).
        if let Some(press) = supervisor.observe_estop(links.estop.load(Ordering::SeqCst)) {
            let request = ControlRequest::Estop(press);
            publish(
                &mut links,
                &mut stats,
                plan.index,
                0,
                AppliedCommand::Request { request },
            );
        }
        let dt_s = plan.dt_ns as f64 * 1e-9;
        let time = TickTime {
            t_s: plan.index as f64 * period_s,
            dt_s,
            now_ns: wake_ns,
        };
        let reading = backend.read(&time);
        let input = SupervisorInput {
            u_h: reading.u_h,
            f: reading.f,
            dt_s,
            detached: reading.detached,
            sensor_link: reading.sensor_link,
            robot_link: reading.robot_link,
            sensor_verdict: reading.sensor_verdict,
            skipped_periods: plan.skipped,
            recording_failed: links.recorder.is_failed(),
            // The lease is judged on the tick clock.
            drive: links.drive.intent(wake_ns),
        };
        let out = supervisor.tick(&input);
        // Where the command is sent, after every path that makes one (the
        // law, manual drive, the ramp, an e-stop): in shadow the robot
        // gets the stand command and the record keeps the computed one.
        let command = if stopping {
            RobotCommand::STOP
        } else {
            sent_command(&out.command, shadow)
        };
        backend.command(&command);
        ground = ShadowGround {
            sensor_link: reading.sensor_link,
            robot_link: reading.robot_link,
            robot_standing: reading.robot_standing,
            commanded: out.command.drive,
        };
        let record = TelemetryRecord::new(
            &out,
            supervisor.params(),
            &RecordContext {
                seq: plan.index,
                period_s,
                robot_pose: reading.robot_pose,
                robot_link: reading.robot_link,
                sensor_link: reading.sensor_link,
                sample_fresh: reading.fresh,
                cmd_seq,
                estop: supervisor.latest_estop(),
                params_seq,
                verdict: input.verdict_in_effect(),
                skipped: plan.skipped,
                cup_detached: reading.detached,
                shadow,
                robot_velocity: reading.robot_velocity,
                sample_age: reading.sample_age_s,
                state_age: reading.state_age_s,
            },
        );
        if links.records.push(record).is_err() {
            stats.telemetry_dropped += 1;
        }
        if plan.dt_capped {
            stats.dt_capped += 1;
        }
        let work_ns = clock::now_ns().saturating_sub(wake_ns);
        stats.record_tick(plan.lateness_ns, plan.period_ns, work_ns, plan.skipped);
        since_stats += 1;
        if since_stats >= STATS_EVERY_TICKS {
            since_stats = 0;
            let _ = links.stats.push(stats.snapshot());
        }
        if stopping {
            zero_ticks += 1;
            if panicked {
                // Keep commanding zero until the panic hook ends the process.
                panic_hook::count_zero_tick_after_panic();
            } else if zero_ticks >= SHUTDOWN_ZERO_TICKS {
                break;
            }
        }
    }
    let snapshot = stats.snapshot();
    let _ = links.stats.push(snapshot);
    LoopReport {
        stats: snapshot,
        zero_ticks,
    }
}

/// Publishes a command the loop applied before tick `seq` (the applied
/// ring: a full ring drops and counts, the loop never waits).
fn publish(
    links: &mut ControlLinks,
    stats: &mut LoopStats,
    seq: u64,
    cmd_seq: u64,
    command: AppliedCommand,
) {
    let c = TimedCommand {
        seq,
        cmd_seq,
        command,
    };
    if links.applied.push(c).is_err() {
        stats.applied_params_dropped += 1;
    }
}
