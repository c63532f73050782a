//! The native operator console: `tandem ui --server URL --token T` (or
//! `cargo run -p tandem-ui -- …`) opens a window rendered with wgpu;
//! `--trial NAME` opens a recorded trial of the server for review,
//! `--open FILE.csv|FILE.mcap` a trial's file (no server needed).

use crate::App;
use crate::api::{Endpoint, NativeApi, NativeFeed};

/// Command-line options of the native console.
#[derive(Debug, Clone, clap::Args)]
pub struct UiArgs {
    /// Base URL of a running `tandem serve`.
    #[arg(long, default_value = "http://127.0.0.1:8080")]
    pub server: String,
    /// API token (as printed by `tandem serve`).
    #[arg(long, default_value = "")]
    pub token: String,
    /// Seconds of full-rate (500 Hz) history kept for the plots.
    #[arg(long, default_value_t = 120.0)]
    pub history_secs: f64,
    /// Opens this recorded trial of the server for review (its name, as
    /// `GET /api/recordings` lists it).
    #[arg(long, value_name = "NAME", conflicts_with = "open")]
    pub trial: Option<String>,
    /// Opens a trial's file for review: `NAME.csv` (with `NAME.trial.json`
    /// beside it, if there is one) or `NAME.mcap`. No server is needed;
    /// without one the live side just reports disconnected.
    #[arg(long, value_name = "FILE")]
    pub open: Option<std::path::PathBuf>,
    /// Writes the dashboard's probe (frames/s, the newest drawn tick,
    /// losses, the banner) as JSON to this file five times a second, for
    /// `tandem-dev bench ui --native`.
    #[arg(long, value_name = "FILE")]
    pub probe_file: Option<std::path::PathBuf>,
}

/// The console's log on stderr: its own lines (the gamepad found, or why
/// there is none) from info up; other crates' stay silent, as they were
/// before the console logged.
#[derive(Debug)]
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, meta: &log::Metadata<'_>) -> bool {
        meta.level() <= log::Level::Info && meta.target().starts_with("tandem")
    }

    fn log(&self, record: &log::Record<'_>) {
        if self.enabled(record.metadata()) {
            eprintln!("{} {}: {}", record.level(), record.target(), record.args());
        }
    }

    fn flush(&self) {}
}

static LOG: StderrLog = StderrLog;

/// Opens the window and runs until it is closed.
///
/// # Errors
/// The window or the renderer could not be created.
pub fn run(args: &UiArgs) -> eframe::Result {
    // A logger the embedding program set already is kept.
    if log::set_logger(&LOG).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
    let endpoint = Endpoint::new(&args.server, &args.token);
    let history_secs = args.history_secs.max(1.0);
    let trial = args.trial.clone();
    let probe_file = args.probe_file.clone();
    // Read before the window opens; a failure is shown in the window.
    let opened = args
        .open
        .as_deref()
        .map(crate::model::trial_file::load_file);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(format!("Tandem — {}", endpoint.base()))
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([800.0, 500.0]),
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        "tandem",
        options,
        Box::new(move |cc| {
            let wake_api = cc.egui_ctx.clone();
            let wake_feed = cc.egui_ctx.clone();
            let api = NativeApi::start(&endpoint, move || wake_api.request_repaint())?;
            let feed = NativeFeed::start(&endpoint, move || wake_feed.request_repaint())?;
            let mut app = App::new(Box::new(api), Box::new(feed), history_secs);
            // Always set: a pad plugged in later is found by its rescan.
            #[cfg(target_os = "linux")]
            app.set_gamepad(Box::new(crate::gamepad::EvdevGamepads::open()));
            if let Some(path) = &probe_file {
                app.write_probe_to(path.clone());
            }
            if let Some(name) = &trial {
                app.open_trial(name);
            }
            match opened {
                Some(Ok(loaded)) => app.open_loaded(loaded),
                Some(Err(e)) => app.state.recordings.error = Some(e),
                None => {}
            }
            Ok(Box::new(app))
        }),
    )
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::UiArgs;

    #[derive(Debug, Parser)]
    struct Cli {
        #[command(flatten)]
        args: UiArgs,
    }

    #[test]
    fn trial_and_open_parse_and_exclude_each_other() {
        let cli = Cli::try_parse_from(["ui", "--trial", "trial-1"]).expect("--trial");
        assert_eq!(cli.args.trial.as_deref(), Some("trial-1"));
        let cli = Cli::try_parse_from(["ui", "--open", "/data/t.mcap"]).expect("--open");
        assert_eq!(
            cli.args.open.as_deref(),
            Some(std::path::Path::new("/data/t.mcap"))
        );
        assert!(Cli::try_parse_from(["ui", "--trial", "a", "--open", "b.csv"]).is_err());
    }
}
