//! Builds the dashboard's web bundle so that `cargo run --release` (and
//! `cargo test`) serve a fresh page with no manual step:
//!
//! 1. a nested `cargo rustc -p tandem-ui --lib --crate-type cdylib` for
//!    wasm32-unknown-unknown, profile `web`, in its **own target dir**
//!    (`<target>/web-bundle`): the outer cargo holds the lock of its own
//!    build dir for the whole build, so sharing it would deadlock;
//! 2. wasm-bindgen as a library (`wasm-bindgen-cli-support`, pinned to the
//!    same version as the `wasm-bindgen` crate), `--target web` output;
//! 3. every file of `static/` plus the bindgen output, gzipped into
//!    `OUT_DIR`, and an `assets.rs` table that `include_bytes!`s them.
//!
//! `TANDEM_WEB_BUNDLE=skip` builds a placeholder page instead (for quick
//! native-only checks); anything else builds the real bundle.
//! `TANDEM_WEB_NAMES=1` keeps the module's function names (the name
//! section), so a CPU profile of the page (`tandem-dev bench ui --profile`)
//! names the Rust functions; the shipped bundle drops them (smaller).
//! `TANDEM_WEB_CLIPPY=<wrapper>` builds the workspace's crates of the nested
//! build with that compiler wrapper (scripts/check.sh: clippy-driver with
//! warnings denied), which lints the code that only exists on wasm32.

use std::env;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

const WASM_TARGET: &str = "wasm32-unknown-unknown";

fn main() {
    if let Err(e) = run() {
        // A build script reports by failing with a message on stderr.
        eprintln!("tandem-web: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<()> {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR")?);
    let root = manifest.parent().ok_or("no workspace root")?.to_path_buf();
    let out = PathBuf::from(env::var("OUT_DIR")?);
    for watched in [
        "ui/src",
        "ui/Cargo.toml",
        "core/src",
        "core/Cargo.toml",
        "static",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    println!("cargo:rerun-if-env-changed=TANDEM_WEB_BUNDLE");
    println!("cargo:rerun-if-env-changed=TANDEM_WEB_CLIPPY");
    println!("cargo:rerun-if-env-changed=TANDEM_WEB_NAMES");

    let bundle = out.join("bundle");
    if bundle.exists() {
        fs::remove_dir_all(&bundle)?;
    }
    fs::create_dir_all(&bundle)?;
    let skip = env::var("TANDEM_WEB_BUNDLE").is_ok_and(|v| v == "skip");
    if skip {
        fs::write(
            bundle.join("index.html"),
            "<!doctype html><title>Tandem</title><p>This binary was built with \
             TANDEM_WEB_BUNDLE=skip: no dashboard. Rebuild without it.</p>",
        )?;
    } else {
        let wasm = build_wasm(&root, &out)?;
        bindgen(&wasm, &bundle)?;
        copy_dir(&root.join("static"), &bundle)?;
    }
    write_assets(&bundle, &out.join("assets.rs"), skip)
}

/// The nested build's target dir: `<outer target>/web-bundle`, found by
/// walking up from OUT_DIR to the folder cargo tags as a cache (so debug
/// and release builds, tests and clippy share one wasm build).
fn nested_target_dir(out: &Path) -> PathBuf {
    out.ancestors()
        .find(|p| p.join("CACHEDIR.TAG").exists())
        .map_or_else(|| out.join("web-target"), |t| t.join("web-bundle"))
}

/// rustup fetches the targets rust-toolchain.toml names only when it
/// installs the toolchain itself; on a machine that already had 1.95.0 the
/// wasm target is missing. Add it here (one small download, once) so the
/// README's run command needs no manual step on any machine.
fn ensure_wasm_target() -> Result<()> {
    let rustc = env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let sysroot = Command::new(rustc)
        .args(["--print", "sysroot"])
        .output()
        .map_err(|e| format!("cannot ask rustc for its sysroot: {e}"))?;
    let sysroot = PathBuf::from(String::from_utf8(sysroot.stdout)?.trim());
    if sysroot.join("lib/rustlib").join(WASM_TARGET).exists() {
        return Ok(());
    }
    println!("cargo:warning=adding the {WASM_TARGET} target (rustup target add)");
    let status = Command::new("rustup")
        .args(["target", "add", WASM_TARGET])
        .status()
        .map_err(|e| format!("the {WASM_TARGET} target is missing and rustup cannot run: {e}"))?;
    if !status.success() {
        return Err(format!("`rustup target add {WASM_TARGET}` failed ({status})").into());
    }
    Ok(())
}

fn build_wasm(root: &Path, out: &Path) -> Result<PathBuf> {
    ensure_wasm_target()?;
    let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target_dir = nested_target_dir(out);
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args([
            "rustc",
            "-p",
            "tandem-ui",
            "--lib",
            "--crate-type",
            "cdylib",
        ])
        .args(["--target", WASM_TARGET, "--profile", "web", "--locked"])
        .arg("--target-dir")
        .arg(&target_dir);
    // What cargo sets for this build script must not leak into the nested
    // build: host rustflags, clippy as the compiler, the outer target dir.
    for var in [
        "CARGO_ENCODED_RUSTFLAGS",
        "RUSTFLAGS",
        "RUSTC_WORKSPACE_WRAPPER",
        "RUSTC_WRAPPER",
        "CLIPPY_ARGS",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET",
        "CARGO_BUILD_TARGET_DIR",
        "CARGO_PRIMARY_PACKAGE",
        "__CARGO_FIX_PLZ",
    ] {
        cmd.env_remove(var);
    }
    // scripts/check.sh lints the wasm-only code here: its compiler wrapper
    // (clippy-driver, warnings denied) builds the workspace's crates.
    let lint = env::var_os("TANDEM_WEB_CLIPPY");
    if let Some(wrapper) = &lint {
        cmd.env("RUSTC_WORKSPACE_WRAPPER", wrapper);
    }
    cmd.env("CARGO_TERM_PROGRESS_WHEN", "never");
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run cargo for the wasm build: {e}"))?;
    if !status.success() {
        let refused = if lint.is_some() {
            " or clippy refused it (TANDEM_WEB_CLIPPY: its messages are above)"
        } else {
            ""
        };
        return Err(format!(
            "the wasm build of tandem-ui failed ({status}){refused}; is the target installed? \
             `rustup target add {WASM_TARGET}` (rust-toolchain.toml names it)"
        )
        .into());
    }
    Ok(target_dir
        .join(WASM_TARGET)
        .join("web")
        .join("tandem_ui.wasm"))
}

fn bindgen(wasm: &Path, bundle: &Path) -> Result<()> {
    let mut b = wasm_bindgen_cli_support::Bindgen::new();
    b.input_path(wasm)
        .web(true)?
        .typescript(false)
        .remove_name_section(env::var("TANDEM_WEB_NAMES").map_or(true, |v| v != "1"))
        .remove_producers_section(true);
    b.generate(bundle)
        .map_err(|e| format!("wasm-bindgen failed: {e}"))?;
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> Result<()> {
    for entry in fs::read_dir(from)? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            fs::create_dir_all(&dest)?;
            copy_dir(&entry.path(), &dest)?;
        } else {
            fs::copy(entry.path(), dest)?;
        }
    }
    Ok(())
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    for entry in fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            files(&path, out)?;
        } else if path.extension().is_none_or(|e| e != "gz") {
            out.push(path);
        }
    }
    Ok(())
}

fn mime(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js") => "text/javascript; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("css") => "text/css; charset=utf-8",
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("ico") => "image/x-icon",
        Some("json") => "application/json",
        _ => "application/octet-stream",
    }
}

/// FNV-1a: a stable content hash for the ETag.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn write_assets(bundle: &Path, table: &Path, placeholder: bool) -> Result<()> {
    let mut list = Vec::new();
    files(bundle, &mut list)?;
    list.sort();
    let mut rs =
        String::from("/// Every file of the bundle, gzipped.\npub static ASSETS: &[Asset] = &[\n");
    for path in &list {
        let raw = fs::read(path)?;
        let gz_path = PathBuf::from(format!("{}.gz", path.display()));
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
        enc.write_all(&raw)?;
        fs::write(&gz_path, enc.finish()?)?;
        let rel = path
            .strip_prefix(bundle)?
            .to_string_lossy()
            .replace('\\', "/");
        rs.push_str(&format!(
            "    Asset {{ path: {:?}, mime: {:?}, etag: \"\\\"{:016x}\\\"\", size: {}, gzip: include_bytes!({:?}) }},\n",
            format!("/{rel}"),
            mime(path),
            fnv1a(&raw),
            raw.len(),
            gz_path.display().to_string(),
        ));
    }
    rs.push_str("];\n");
    rs.push_str(&format!(
        "/// Whether this is the placeholder page of `TANDEM_WEB_BUNDLE=skip`.\npub const PLACEHOLDER: bool = {placeholder};\n"
    ));
    fs::write(table, rs)?;
    Ok(())
}
