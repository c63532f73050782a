//! Assembling and running the server: the control thread around a
//! backend, the telemetry pump, the HTTP API, and the orderly shutdown
//! (zero velocity for at least 10 ticks, then exit).

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use rtrb::RingBuffer;
use tokio::sync::broadcast;

use crate::api::{AppState, Books, Experiments, PageFiles, Recordings, Sockets, Tokens, router};
use crate::backend::go1::Go1Backend;
use crate::backend::go2::Go2Backend;
use crate::backend::ros2_base::Ros2BaseBackend;
use crate::backend::sim::SimBackend;
use crate::backend::{Backend, BackendHandles, BackendKind};
use crate::config::ServerConfig;
use crate::control::panic_hook;
use crate::control::{self, ControlInbox, ControlLinks, ControlThreadConfig, LoopReport};
use crate::error::ServerError;
use crate::experiments::ExperimentStore;
use crate::http::{self, Connections, HttpConfig};
use crate::live::Live;
use crate::operator::{Operator, OperatorParts};
use crate::preflight_board::PreflightBoard;
use crate::recorder::{Recorder, RecorderSetup};
use crate::telemetry::{ClientRegistry, FoxgloveStats, PumpConfig, StatusBoard, spawn_pump};
use crate::trial_labels::LabelStore;

/// The pump wakes this long after each control deadline.
const PUMP_OFFSET_NS: u64 = 300_000;

/// Stats snapshots the ring between loop and pump holds.
const STATS_RING: usize = 64;

/// A started server: control thread and pump running, no HTTP yet.
#[derive(Debug)]
pub struct Server {
    state: AppState,
    control: JoinHandle<LoopReport>,
    pump: JoinHandle<()>,
    shutdown: Arc<AtomicBool>,
    epoch_ns: u64,
    recorder: Option<Recorder>,
    http: HttpConfig,
    connections: Arc<Connections>,
    page: Option<PageFiles>,
    /// Tells the accept loops (HTTP, Foxglove) to stop.
    stop_accepting: tokio::sync::watch::Sender<bool>,
}

impl Server {
    /// Starts the control thread (with the configured backend) and the
    /// telemetry pump. Call inside a tokio runtime.
    ///
    /// # Errors
    /// The backend is unavailable or a thread could not be started.
    pub fn start(config: &ServerConfig, token: String) -> Result<Self, ServerError> {
        match config.backend {
            BackendKind::Sim => {
                let (backend, handle) =
                    SimBackend::new(config.sim).map_err(|e| ServerError::BackendUnavailable {
                        backend: "sim",
                        reason: e.rule,
                    })?;
                let mut backend = backend;
                let handles = BackendHandles {
                    sim: Some(handle),
                    hardware: None,
                    go2: None,
                    ros2_base: None,
                    sim_starts: Some(backend.record_starts()),
                };
                Self::start_with(backend, handles, config, token)
            }
            BackendKind::Go1 => {
                let (backend, handle) =
                    Go1Backend::open(&config.go1).map_err(ServerError::Hardware)?;
                let handles = BackendHandles {
                    sim: None,
                    hardware: Some(handle),
                    go2: None,
                    ros2_base: None,
                    sim_starts: None,
                };
                Self::start_with(backend, handles, config, token)
            }
            BackendKind::Ros2 => {
                let (backend, handle) =
                    Ros2BaseBackend::open(&config.ros2_base, config.ros2.domain)
                        .map_err(ServerError::Ros2Base)?;
                let handles = BackendHandles {
                    sim: None,
                    hardware: None,
                    go2: None,
                    ros2_base: Some(handle),
                    sim_starts: None,
                };
                Self::start_with(backend, handles, config, token)
            }
            BackendKind::Go2 => {
                let (backend, handle) = Go2Backend::open(&config.go2).map_err(ServerError::Go2)?;
                let handles = BackendHandles {
                    sim: None,
                    hardware: None,
                    go2: Some(handle),
                    ros2_base: None,
                    sim_starts: None,
                };
                Self::start_with(backend, handles, config, token)
            }
        }
    }

    /// Starts around any backend (the seam for the hardware backend).
    ///
    /// # Errors
    /// A thread could not be started.
    pub fn start_with<B: Backend>(
        backend: B,
        mut handles: BackendHandles,
        config: &ServerConfig,
        token: String,
    ) -> Result<Self, ServerError> {
        panic_hook::register(backend.emergency_stop());
        // First, before links and files take descriptors.
        let connections = Arc::new(http::connections_at_start(
            &config.http,
            config.telemetry.max_clients,
        ));
        let kind = backend.kind();
        let (inbox, commands) = ControlInbox::new();
        let (records_tx, records_rx) = RingBuffer::new(config.telemetry.ring_ticks);
        let (stats_tx, stats_rx) = RingBuffer::new(STATS_RING);
        let (applied_tx, applied_rx) = RingBuffer::new(control::APPLIED_RING);
        let shutdown = Arc::new(AtomicBool::new(false));
        let estop = Arc::new(AtomicU64::new(0));
        let (drive, drive_reader) = control::drive::drive_channel();
        // Shared with the loop, which shows a failure in every tick's record.
        let recorder_health = Arc::new(crate::recorder::RecorderHealth::new(
            config.recordings_on_failure,
        ));
        let thread = control::spawn(
            backend,
            ControlThreadConfig {
                control: config.control,
                params: config.params,
                // Shadow works on every backend: the send point is the loop's.
                shadow: match kind {
                    BackendKind::Go2 => config.go2.shadow,
                    BackendKind::Ros2 => config.ros2_base.shadow,
                    _ => config.go1.shadow,
                },
            },
            ControlLinks {
                commands,
                records: records_tx,
                stats: stats_tx,
                applied: applied_tx,
                shutdown: shutdown.clone(),
                estop: estop.clone(),
                drive: drive_reader,
                recorder: recorder_health.clone(),
            },
        )
        .map_err(ServerError::io("starting the control thread"))?;
        if let Some(w) = &thread.realtime.warning {
            tracing::warn!("{w}");
        }
        // The trial labels: the API sets them, the recorder reads them at
        // each trial's start.
        let labels = Arc::new(LabelStore::default());
        // The pre-flight's verdict: the operator layer's Start gate reads
        // it, the recorder files its overrides in every trial's events.
        let preflight = Arc::new(PreflightBoard::default());
        let recorder = match &config.recordings_dir {
            Some(dir) => Some(
                Recorder::spawn(
                    RecorderSetup {
                        dir: dir.clone(),
                        backend: kind.as_str(),
                        params: config.params,
                        period_ns: config.control.period_ns,
                        supervisor: config.control.supervisor,
                        labels: labels.clone(),
                        calibration: crate::recorder::calibration_in_force(
                            kind.is_robot(),
                            config.calibration_file(kind),
                        ),
                        health: recorder_health.clone(),
                        max_commands: config.recordings_max_trial_commands,
                        preflight: preflight.clone(),
                    },
                    handles.sim_starts.take(),
                )
                .map_err(ServerError::io("starting the recorder"))?,
            ),
            None => None,
        };
        let experiments = Arc::new(
            ExperimentStore::new(config.experiment_workers)
                .map_err(ServerError::io("starting the experiment workers"))?,
        );
        let board = Arc::new(StatusBoard::new(config.params));
        let (tx, _) = broadcast::channel(config.telemetry.client_backlog_messages);
        let weak = tx.downgrade();
        let pump = spawn_pump(
            records_rx,
            stats_rx,
            applied_rx,
            board.clone(),
            tx,
            recorder.as_ref().map(Recorder::handle),
            PumpConfig {
                flush_ns: config.telemetry.flush_ns,
                offset_ns: PUMP_OFFSET_NS,
                epoch_ns: thread.epoch_ns,
                priority: config.telemetry.fanout_priority,
            },
        )
        .map_err(ServerError::io("starting the telemetry pump"))?;
        let script_token = match &config.script_token {
            Some(t) => t.clone(),
            None => random_token()?,
        };
        if script_token == token {
            return Err(ServerError::Config(crate::config::ConfigError::Invalid {
                field: "server.script_token".to_owned(),
                rule: "must differ from the operator's token (the roles would be one)",
            }));
        }
        let streaming = Arc::new(
            crate::streaming::StreamingRuntime::start()
                .map_err(ServerError::io("starting the streaming workers"))?,
        );
        let recorder_handle = recorder.as_ref().map(Recorder::handle);
        let recordings_dir = recorder.as_ref().map(|r| r.dir().to_path_buf());
        let operator = Arc::new(Operator::new(OperatorParts {
            backend: kind,
            inbox,
            estop,
            board: board.clone(),
            labels,
            recorder: recorder_handle.clone(),
            recordings_dir: recordings_dir.clone(),
            min_free_minutes: config.recordings_min_free_minutes,
            sim: handles.sim,
            sim_world: config.sim_world,
            drive: Arc::new(drive),
            drive_limits: config.control.supervisor.drive,
            preflight,
        }));
        let downloads = Arc::new(tokio::sync::Semaphore::new(crate::api::MAX_DOWNLOADS));
        let state = AppState {
            operator: operator.clone(),
            live: Arc::new(Live {
                backend: kind,
                board,
                telemetry: weak,
                period_s: config.control.period_ns as f64 * 1e-9,
                streaming,
                allowed_origins: config.allowed_origins.clone(),
            }),
            tokens: Arc::new(Tokens {
                operator: token,
                script: script_token,
            }),
            sockets: Arc::new(Sockets {
                clients: Arc::new(ClientRegistry::new(
                    config.telemetry.max_clients,
                    Duration::from_millis(config.telemetry.evict_after_ms),
                )),
                lost_messages: AtomicU64::new(0),
            }),
            books: Arc::new(Books {
                realtime: thread.realtime.clone(),
                connections: connections.clone(),
                hardware: handles.hardware,
                go2: handles.go2,
                ros2_base: handles.ros2_base,
                foxglove: Arc::new(FoxgloveStats::new(
                    config.foxglove,
                    Duration::from_millis(config.telemetry.evict_after_ms),
                )),
                recorder: recorder_handle.clone(),
                ros2: Arc::new(crate::telemetry::Ros2Stats::default()),
            }),
            recordings: Arc::new(Recordings {
                recorder: recorder_handle.clone(),
                dir: recordings_dir,
                downloads: downloads.clone(),
                fits: Arc::new(tokio::sync::Semaphore::new(crate::api::MAX_FITS)),
            }),
            experiments: Arc::new(Experiments {
                store: experiments,
                downloads,
            }),
        };
        // A recorder that cannot write stops the trial as the operator's
        // stop does: a ramped stop through the operator layer, applied and
        // recorded like any other command.
        if let Some(recorder) = &recorder_handle {
            let operator = Arc::downgrade(&operator);
            recorder.health().set_stop(Box::new(move || {
                if let Some(operator) = operator.upgrade() {
                    operator.stop_unwatched();
                }
            }));
        }
        Ok(Self {
            state,
            control: thread.join,
            pump,
            shutdown,
            epoch_ns: thread.epoch_ns,
            recorder,
            http: config.http,
            connections,
            page: None,
            stop_accepting: tokio::sync::watch::channel(false).0,
        })
    }

    /// Serves `files` at `/` (the dashboard: `tandem serve` hands over
    /// tandem-web's bundle); without, `/` is the API's 404.
    #[must_use]
    pub fn with_page(mut self, files: PageFiles) -> Self {
        self.page = Some(files);
        self
    }

    /// Serves the Foxglove WebSocket port ([`crate::foxglove`]) on
    /// `listener` until the server stops; where it listens.
    ///
    /// # Errors
    /// The control loop has stopped already, or the listener is unusable.
    pub fn serve_foxglove(
        &self,
        listener: tokio::net::TcpListener,
    ) -> Result<SocketAddr, ServerError> {
        let pieces = crate::foxglove::Pieces {
            op: self.state.operator.clone(),
            live: self.state.live.clone(),
            stats: self.state.books.foxglove.clone(),
        };
        crate::foxglove::spawn(
            listener,
            pieces,
            self.epoch_ns,
            self.http,
            self.stop_accepting.subscribe(),
        )
        .map_err(|reason| ServerError::BackendUnavailable {
            backend: "foxglove",
            reason,
        })
    }

    /// Joins the ROS 2 graph ([`crate::ros2`]) with `config`: publishing
    /// until the server stops, and reading the e-stop and stop topics only
    /// with `config.control`. What it announces.
    ///
    /// # Errors
    /// DDS refused the participant, a name breaks ROS 2's rules, or the
    /// control loop has stopped already.
    pub fn serve_ros2(
        &self,
        config: &crate::config::Ros2Config,
    ) -> Result<crate::ros2::Ros2Door, ServerError> {
        let pieces = crate::ros2::Pieces {
            op: self.state.operator.clone(),
            live: self.state.live.clone(),
            epoch_ns: self.epoch_ns,
            books: self.state.books.ros2.clone(),
        };
        crate::ros2::spawn(config, pieces).map_err(|e| ServerError::Door {
            door: "ros2",
            reason: e.to_string(),
        })
    }

    /// The handlers' state (for [`router`] and tests).
    #[must_use]
    pub fn state(&self) -> AppState {
        self.state.clone()
    }

    /// The operator layer: every write into the loop, from any door.
    #[must_use]
    pub fn operator(&self) -> Arc<Operator> {
        self.state.operator.clone()
    }

    /// CLOCK_MONOTONIC (ns) of t = 0 of the telemetry.
    #[must_use]
    pub fn epoch_ns(&self) -> u64 {
        self.epoch_ns
    }

    /// Serves HTTP on `listener` until `shutdown` resolves, then stops.
    /// HTTP goes on serving while the loop stops (an e-stop still gets
    /// in), with the connection cap and timeouts of [`crate::http`].
    ///
    /// # Errors
    /// Never at present (connection errors end that connection).
    pub async fn serve(
        self,
        listener: tokio::net::TcpListener,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> Result<LoopReport, ServerError> {
        let mut app = router(self.state.clone());
        if let Some(files) = self.page {
            app = app.layer(axum::Extension(files));
        }
        let stop_http = self.stop_accepting.clone();
        let http = tokio::spawn(http::serve(
            listener,
            app,
            self.http,
            self.connections.clone(),
            stop_http.subscribe(),
        ));
        shutdown.await;
        tracing::info!("shutting down: commanding zero velocity");
        let report = self.stop().await;
        let _ = stop_http.send(true);
        let _ = tokio::time::timeout(Duration::from_secs(2), http).await;
        Ok(report)
    }

    /// Ends the loop (at least 10 zero-velocity ticks), drains telemetry,
    /// lets WebSocket clients (the dashboard's and Foxglove's) close, and
    /// returns the loop's report.
    pub async fn stop(self) -> LoopReport {
        self.shutdown.store(true, Ordering::SeqCst);
        let control = self.control;
        let report = tokio::task::spawn_blocking(move || control.join())
            .await
            .ok()
            .and_then(Result::ok)
            .unwrap_or_default();
        let pump = self.pump;
        let _ = tokio::task::spawn_blocking(move || pump.join()).await;
        // Every record is with the recorder now: close the open trial.
        if let Some(recorder) = self.recorder {
            let _ = tokio::task::spawn_blocking(move || recorder.close()).await;
        }
        let wait_clients = async {
            while self.state.sockets.clients.count() > 0
                || self.state.books.foxglove.clients.count() > 0
            {
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
        };
        let _ = tokio::time::timeout(Duration::from_secs(1), wait_clients).await;
        report
    }
}

/// The dashboard URL for a bound address (an unspecified address shows as
/// loopback, where the browser on this machine finds it).
#[must_use]
pub fn dashboard_url(addr: SocketAddr, token: &str) -> String {
    let mut shown = addr;
    if shown.ip().is_unspecified() {
        shown.set_ip(std::net::Ipv4Addr::LOCALHOST.into());
    }
    format!("http://{shown}/?token={token}")
}

/// A fresh random token: 128 bits as 32 hex digits.
///
/// # Errors
/// The OS random source failed.
pub fn random_token() -> Result<String, ServerError> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| ServerError::Io {
        context: "reading the OS random source",
        source: std::io::Error::other(e.to_string()),
    })?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}
