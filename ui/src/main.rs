//! `tandem-ui`: the native operator console on its own (the same as
//! `tandem ui`).

#[cfg(not(target_arch = "wasm32"))]
fn main() -> eframe::Result {
    use clap::Parser;

    /// Tandem's dashboard as a native window.
    #[derive(Debug, Parser)]
    #[command(name = "tandem-ui", version, about)]
    struct Cli {
        #[command(flatten)]
        args: tandem_ui::native::UiArgs,
    }

    tandem_ui::native::run(&Cli::parse().args)
}

#[cfg(target_arch = "wasm32")]
fn main() {}
