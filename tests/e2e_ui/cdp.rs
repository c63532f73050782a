//! The browser tests' Chromium: the DevTools client of the dashboard's
//! benches (tandem-dev's `cdp`, a dev-dependency), plus the picture checks
//! the tests make on its screenshots.

pub use tandem_dev::cdp::{Browser, find_chromium};

/// Decodes a PNG to RGBA8 pixels and its size.
pub fn decode_png(bytes: &[u8]) -> (Vec<u8>, u32, u32) {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::ALPHA);
    let mut reader = decoder.read_info().expect("png header");
    let mut buf = vec![0; reader.output_buffer_size().expect("png size")];
    let info = reader.next_frame(&mut buf).expect("png frame");
    buf.truncate(info.buffer_size());
    (buf, info.width, info.height)
}

/// How many distinct colours an RGBA image has (capped at 10,000): a blank
/// page has one or two.
pub fn distinct_colours(rgba: &[u8]) -> usize {
    let mut seen = std::collections::HashSet::new();
    for px in rgba.chunks_exact(4) {
        seen.insert([px[0], px[1], px[2]]);
        if seen.len() >= 10_000 {
            break;
        }
    }
    seen.len()
}

/// The fraction of pixels that differ between two same-sized images.
pub fn changed_fraction(a: &[u8], b: &[u8]) -> f64 {
    let n = a.len().min(b.len()) / 4;
    let changed = a
        .chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(p, q)| p[..3] != q[..3])
        .count();
    changed as f64 / n.max(1) as f64
}
