//! `tandem ui --server URL --token T [--history-secs S] [--trial NAME |
//! --open FILE.csv|FILE.mcap]`: the dashboard as
//! a native window (eframe + wgpu), the operator console. The same app as
//! the page `tandem serve` serves at `/`.

use anyhow::anyhow;

/// Opens the window; returns when it is closed.
///
/// # Errors
/// No window system, or no GPU adapter (not even a software one).
pub fn run(args: &tandem_ui::native::UiArgs) -> anyhow::Result<()> {
    tandem_ui::native::run(args).map_err(|e| anyhow!("the dashboard window: {e}"))
}
