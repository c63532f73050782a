//! The Foxglove port's books: its settings, where it listens, its
//! clients' slots and what lagging clients lost. The port keeps them and
//! `GET /api/state` reports them, so they live beside the other fan-out's
//! books rather than in either door.

use std::net::SocketAddr;
use std::sync::atomic::AtomicU64;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use tandem_core::protocol::state::FoxgloveReply;

use super::ClientRegistry;
use crate::config::FoxgloveConfig;

/// The port's books, shared with `GET /api/state`.
#[derive(Debug)]
pub struct FoxgloveStats {
    /// The settings.
    pub config: FoxgloveConfig,
    /// Where it listens, once bound.
    pub listening: OnceLock<SocketAddr>,
    /// Clients' slots: bounded, a stalled client evicted.
    pub clients: Arc<ClientRegistry>,
    /// Batches lagging clients lost, all together.
    pub lost_messages: AtomicU64,
}

impl FoxgloveStats {
    /// The books of a port with `config`; `stall_limit` evicts a client
    /// that stops reading, as on the dashboard's socket.
    #[must_use]
    pub fn new(config: FoxgloveConfig, stall_limit: Duration) -> Self {
        Self {
            config,
            listening: OnceLock::new(),
            clients: Arc::new(ClientRegistry::new(config.max_clients, stall_limit)),
            lost_messages: AtomicU64::new(0),
        }
    }

    /// `GET /api/state`'s `foxglove`; `None` while the port is off.
    #[must_use]
    pub fn report(&self) -> Option<FoxgloveReply> {
        let listen = self.listening.get()?;
        Some(FoxgloveReply {
            listen: listen.to_string(),
            control: self.config.control,
            clients: self.clients.count(),
            lost_messages: self
                .lost_messages
                .load(std::sync::atomic::Ordering::Relaxed),
            evicted: self.clients.evicted(),
        })
    }
}
