//! tandem-dev: the developers' tools for Tandem, kept out of the `tandem`
//! binary a lab installs, which has no use for a browser driver. The
//! library is the part other crates build on: [`cdp`], the small Chrome
//! DevTools Protocol client that the dashboard's benches (this crate's
//! `tandem-dev` binary) and the browser end-to-end tests (tests/e2e_ui, as
//! a dev-dependency) drive headless Chromium with.

pub mod cdp;
