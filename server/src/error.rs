//! Why the server could not start or run.

use thiserror::Error;

/// A server failure (start-up or I/O); handled once, by the binary. A
/// refused configuration comes from `ConfigFile::validate`, before a server
/// exists ([`crate::ConfigError`]); [`ServerError::Config`] is a rule
/// checked again at start on a configuration built another way.
#[derive(Debug, Error)]
pub enum ServerError {
    /// The backend cannot run in this build.
    #[error("backend `{backend}` is not available: {reason}")]
    BackendUnavailable {
        /// Its name.
        backend: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The hardware backend could not open its links.
    #[error("the go1 backend: {0}")]
    Hardware(#[from] crate::backend::go1::Go1BackendError),
    /// The Go2 backend could not start.
    #[error(transparent)]
    Go2(#[from] crate::backend::go2::Go2BackendError),
    /// The ROS 2 base backend could not start.
    #[error(transparent)]
    Ros2Base(#[from] crate::backend::ros2_base::Ros2BaseError),
    /// A configuration rule, checked again at start.
    #[error("{0}")]
    Config(#[from] crate::ConfigError),
    /// A door (the ROS 2 participant) could not open.
    #[error("{door}: {reason}")]
    Door {
        /// Its name.
        door: &'static str,
        /// Why, in its own words.
        reason: String,
    },
    /// An OS call failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: &'static str,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

impl ServerError {
    /// Wraps an I/O error with what was being done.
    pub fn io(context: &'static str) -> impl FnOnce(std::io::Error) -> Self {
        move |source| Self::Io { context, source }
    }
}
