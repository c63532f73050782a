//! The dashboard driven headless by egui_kittest, with a fake server and a
//! fake telemetry feed: no GPU, no network. One test binary (link time),
//! one module per area.

mod banner;
mod controls;
mod drive;
mod labels;
mod params;
mod plots;
mod review;
mod snapshots;
mod support;
