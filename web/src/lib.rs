//! `tandem-web`: the dashboard's browser bundle, embedded in the binary.
//!
//! `build.rs` compiles tandem-ui to wasm32, runs wasm-bindgen on it and
//! gzips the result together with `static/` (the page shell); this crate
//! only hands out the files, so `tandem serve` needs nothing on disk.
//!
//! ```
//! let index = tandem_web::asset("/").expect("the page shell");
//! assert_eq!(index.mime, "text/html; charset=utf-8");
//! assert!(!index.decompressed().is_empty());
//! ```

use std::io::Read;

/// One file of the bundle.
#[derive(Debug, Clone, Copy)]
pub struct Asset {
    /// URL path, from `/` (e.g. `/tandem_ui_bg.wasm`).
    pub path: &'static str,
    /// `Content-Type` (`.wasm` is `application/wasm`, which
    /// `WebAssembly.instantiateStreaming` requires).
    pub mime: &'static str,
    /// A strong `ETag` of the content, quotes included.
    pub etag: &'static str,
    /// Uncompressed size (bytes).
    pub size: usize,
    /// The content, gzipped (serve with `Content-Encoding: gzip`).
    pub gzip: &'static [u8],
}

impl Asset {
    /// The content uncompressed, for the rare client that does not accept
    /// gzip.
    #[must_use]
    pub fn decompressed(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.size);
        // The bytes were compressed by build.rs; failing here is a bug.
        if flate2::read::GzDecoder::new(self.gzip)
            .read_to_end(&mut out)
            .is_err()
        {
            out.clear();
        }
        out
    }
}

include!(concat!(env!("OUT_DIR"), "/assets.rs"));

/// The asset served at `path`; `/` is `/index.html`. The query string, if
/// any, is ignored.
#[must_use]
pub fn asset(path: &str) -> Option<&'static Asset> {
    let path = path.split('?').next().unwrap_or(path);
    let path = if path == "/" || path.is_empty() {
        "/index.html"
    } else {
        path
    };
    ASSETS.iter().find(|a| a.path == path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundle_has_the_page_the_glue_and_the_module() {
        let index = asset("/?token=abc").expect("index");
        let html = String::from_utf8(index.decompressed()).expect("utf-8");
        if PLACEHOLDER {
            return;
        }
        assert!(html.contains("<canvas"), "{html}");
        let wasm = asset("/tandem_ui_bg.wasm").expect("wasm module");
        assert_eq!(wasm.mime, "application/wasm");
        assert_eq!(&wasm.decompressed()[..4], b"\0asm");
        assert!(wasm.gzip.len() < wasm.size / 2, "compressed");
        let js = asset("/tandem_ui.js").expect("glue");
        assert!(
            String::from_utf8(js.decompressed())
                .expect("utf-8")
                .contains("start")
        );
    }
}
