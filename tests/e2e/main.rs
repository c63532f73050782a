//! End-to-end tests of the `tandem` binary: one test binary made of modules
//! (one link step), each running the real executable.

mod browser;
mod calibrate;
mod cdp;
mod hardware;
mod native_ui;
mod replay;
mod server;
mod sim;
mod support;
