//! End-to-end tests of the `tandem` binary: one test binary made of modules
//! (one link step), each running the real executable. The dashboard's
//! tests that drive Chromium and Xvfb are a binary of their own, `e2e_ui`.

mod calibrate;
mod calibrate_bap;
mod doctor;
mod export;
mod go1_sdk;
mod go2_sdk;
mod hardware;
mod pandas_example;
mod population;
mod recordings_python;
mod replay;
mod ros2;
mod safety;
mod server;
mod sim;
// Shared with `e2e_ui`, which uses parts this binary does not.
#[allow(dead_code)]
mod support;
