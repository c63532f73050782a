//! tandem-server: the imperative shell around tandem-core.

pub mod experiments;
