//! tandem-core: the pure heart of Tandem.
