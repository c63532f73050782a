//! The native console under Xvfb: `tandem ui` against a running
//! `tandem serve`, rendered by wgpu on a software driver (lavapipe, or GL
//! on llvmpipe), and a screenshot of the X screen that shows it.
//!
//! Needs `Xvfb` and ImageMagick's `import`: skipped loudly without them,
//! except in CI (`CI=true`), where it fails.

use std::io::Read;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::cdp::{decode_png, distinct_colours};
use crate::external::{required, screenshot_dir};
use crate::support::served::{Served, TOKEN};
use crate::support::tandem;

fn on_path(name: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
}

/// Xvfb on a display it picks itself (`-displayfd`), killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Self {
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x800x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("start Xvfb");
        let mut out = child.stdout.take().expect("stdout");
        let mut number = String::new();
        let mut byte = [0u8; 1];
        while out.read(&mut byte).is_ok_and(|n| n == 1) && byte[0] != b'\n' {
            number.push(char::from(byte[0]));
        }
        assert!(!number.is_empty(), "Xvfb gave no display number");
        Self {
            child,
            display: format!(":{}", number.trim()),
        }
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn the_native_console_renders_under_xvfb() {
    let _turn = crate::one_at_a_time();
    if !required(
        "Xvfb and ImageMagick (native screenshot test)",
        on_path("Xvfb") && on_path("import"),
    ) {
        return;
    }
    let served = Served::start();
    served.start_scenario(r#"{"scenario":"translate","move_time_s":20.0}"#);
    let x = Xvfb::start();
    let mut ui = Killed(
        tandem()
            .args(["ui", "--server", &served.base_url(), "--token", TOKEN])
            .env("DISPLAY", &x.display)
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start tandem ui"),
    );
    let shot = screenshot_dir().join("native.png");
    let start = Instant::now();
    let mut colours = 0;
    // Wait for a window with the dashboard in it: many colours on screen.
    while start.elapsed() < Duration::from_secs(90) {
        std::thread::sleep(Duration::from_secs(2));
        if let Some(status) = ui.0.try_wait().expect("try_wait") {
            let mut err = String::new();
            if let Some(mut e) = ui.0.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            panic!("tandem ui exited early ({status}): {err}");
        }
        let ok = Command::new("import")
            .args(["-display", &x.display, "-window", "root"])
            .arg(&shot)
            .status()
            .is_ok_and(|s| s.success());
        if ok && let Ok(bytes) = std::fs::read(&shot) {
            colours = distinct_colours(&decode_png(&bytes).0);
            if colours > 200 {
                // Let a few seconds of telemetry fill the plots for the
                // person who looks at the picture.
                std::thread::sleep(Duration::from_secs(3));
                let _ = Command::new("import")
                    .args(["-display", &x.display, "-window", "root"])
                    .arg(&shot)
                    .status();
                break;
            }
        }
    }
    eprintln!("native screenshot: {} ({colours} colours)", shot.display());
    assert!(
        colours > 200,
        "the window did not render: {colours} colours on the X screen"
    );
}
