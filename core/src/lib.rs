//! tandem-core: the pure heart of Tandem.

pub mod go1;
