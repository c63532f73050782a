//! The REST door's state, split by what each handler touches: a
//! handler takes only the pieces it names (axum's `FromRef`), so its
//! signature says what it can reach. Every write into the loop is the
//! [`Operator`]'s; [`Live`] is what the loop shows; the rest are this
//! door's own books and resources.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use axum::extract::FromRef;
use tokio::sync::Semaphore;

use crate::backend::go1::HardwareHandle;
use crate::experiments::ExperimentStore;
use crate::http::Connections;
use crate::live::Live;
use crate::operator::Operator;
use crate::realtime::RealtimeReport;
use crate::recorder::RecorderHandle;
use crate::telemetry::{ClientRegistry, FoxgloveStats};

/// The two tokens: a person's and a script's.
#[derive(Debug)]
pub struct Tokens {
    /// The operator's token (the dashboard's URL, the native console).
    pub operator: String,
    /// The automation token (scripts): it may not reset a person's e-stop,
    /// drive by hand, or start the robot unarmed.
    pub script: String,
}

/// The telemetry sockets' slots and losses.
#[derive(Debug)]
pub struct Sockets {
    /// WebSocket clients' slots: bounded, stalled clients evicted.
    pub clients: Arc<ClientRegistry>,
    /// Messages lost by lagging clients, all together.
    pub lost_messages: AtomicU64,
}

/// What `GET /api/state` reports beyond the loop's own record.
#[derive(Debug)]
pub struct Books {
    /// What real-time support the loop got.
    pub realtime: RealtimeReport,
    /// Open connections, their cap and counters (`crate::http`).
    pub connections: Arc<Connections>,
    /// The hardware links (go1 backend only).
    pub hardware: Option<HardwareHandle>,
    /// The Go2 links (go2 backend only).
    pub go2: Option<crate::backend::go2::Go2Handle>,
    /// The ROS 2 base's links (ros2 backend only).
    pub ros2_base: Option<crate::backend::ros2_base::Ros2BaseHandle>,
    /// The Foxglove port's books.
    pub foxglove: Arc<FoxgloveStats>,
    /// The ROS 2 participant's books.
    pub ros2: Arc<crate::telemetry::Ros2Stats>,
    /// The recorder (absent when recording is off): its health.
    pub recorder: Option<RecorderHandle>,
}

/// The recordings on disk and the downloads streaming them.
#[derive(Debug)]
pub struct Recordings {
    /// The recorder (absent when recording is off): its losses.
    pub recorder: Option<RecorderHandle>,
    /// Where recordings are written (absent when recording is off).
    pub dir: Option<PathBuf>,
    /// Downloads (recordings, run logs) streaming now: at most
    /// `MAX_DOWNLOADS` permits, shared with the experiments' run logs.
    pub downloads: Arc<Semaphore>,
    /// BAP fits of a recorded trial running now: at most `MAX_FITS`.
    pub fits: Arc<Semaphore>,
}

/// Experiment batches and their workers.
#[derive(Debug)]
pub struct Experiments {
    /// The batches.
    pub store: Arc<ExperimentStore>,
    /// The downloads' permits (the same as [`Recordings::downloads`]).
    pub downloads: Arc<Semaphore>,
}

/// Every piece, cheap to clone: the router's state.
#[derive(Debug, Clone)]
pub struct AppState {
    /// Every write into the loop.
    pub operator: Arc<Operator>,
    /// What the loop shows.
    pub live: Arc<Live>,
    /// The tokens.
    pub tokens: Arc<Tokens>,
    /// The telemetry sockets' books.
    pub sockets: Arc<Sockets>,
    /// `GET /api/state`'s other books.
    pub books: Arc<Books>,
    /// Recordings and their downloads.
    pub recordings: Arc<Recordings>,
    /// Experiment batches.
    pub experiments: Arc<Experiments>,
}

macro_rules! pieces {
    ($($field:ident: $piece:ty),* $(,)?) => {$(
        impl FromRef<AppState> for Arc<$piece> {
            fn from_ref(state: &AppState) -> Self {
                state.$field.clone()
            }
        }
    )*};
}

pieces!(
    operator: Operator,
    live: Live,
    tokens: Tokens,
    sockets: Sockets,
    books: Books,
    recordings: Recordings,
    experiments: Experiments,
);
