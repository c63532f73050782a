//! "Export view": the series shown, at the full rate over the time window
//! in view, as CSV, and a PNG of the plots as drawn. The encoders are pure
//! functions; [`super::save`] puts the bytes in a file (native) or a
//! download (web).

use std::fmt::Write as _;
use std::sync::{Arc, Mutex};

use egui::{Color32, ColorImage, Rect, Ui};

use crate::model::plot_prefs::ScreenshotSlot;
use crate::model::{History, Signal};
use crate::state::Dashboard;

/// CSV of `signals` from `history` for every sample with a time in
/// `[t0, t1]`: a header `t (s),f_1 (N),…` and one row per tick.
#[must_use]
pub fn csv(history: &History, signals: &[Signal], (t0, t1): (f64, f64)) -> String {
    let mut out = String::from("t (s)");
    for s in signals {
        match s.unit() {
            "" => write!(out, ",{}", s.label()),
            u => write!(out, ",{} ({u})", s.label()),
        }
        .ok();
    }
    out.push('\n');
    let times = history.times();
    let span = history.span();
    let first = times.lower_bound(t0).max(span.first);
    let end = times.upper_bound(t1).min(span.end);
    for i in first..end {
        write!(out, "{}", times.at(i)).ok();
        for s in signals {
            write!(out, ",{}", history.series(s.index()).at(i)).ok();
        }
        out.push('\n');
    }
    out
}

/// The part of a screenshot inside `rect` (points), clamped to the image.
#[must_use]
pub fn crop(image: &ColorImage, rect: Rect, pixels_per_point: f32) -> ColorImage {
    let [w, h] = image.size;
    let px = |v: f32, max: usize| ((v * pixels_per_point).round().max(0.0) as usize).min(max);
    let (x0, x1) = (px(rect.min.x, w), px(rect.max.x, w));
    let (y0, y1) = (px(rect.min.y, h), px(rect.max.y, h));
    image.region_by_pixels([x0, y0], [x1.saturating_sub(x0), y1.saturating_sub(y0)])
}

/// A PNG (8-bit RGBA) of `image`.
///
/// # Errors
/// When the encoder fails (an empty image).
pub fn png(image: &ColorImage) -> Result<Vec<u8>, String> {
    let [w, h] = image.size;
    let (w32, h32) = (
        u32::try_from(w).map_err(|e| e.to_string())?,
        u32::try_from(h).map_err(|e| e.to_string())?,
    );
    if w32 == 0 || h32 == 0 {
        return Err("nothing to capture".to_owned());
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, w32, h32);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    let rgba: Vec<u8> = image.pixels.iter().flat_map(Color32::to_array).collect();
    writer.write_image_data(&rgba).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// The file names of an export of the window `(t0, t1)`, without the
/// extension.
fn stem(s: &Dashboard, (t0, t1): (f64, f64)) -> String {
    let trial = s.review.as_ref().map_or("live", |r| r.a.name.as_str());
    format!("tandem-{trial}-{t0:.1}s-{t1:.1}s")
}

/// Writes the CSV now and asks the integration for a screenshot of
/// `plots_rect`; [`poll`] writes the PNG when it arrives.
pub fn export_view(ui: &Ui, s: &mut Dashboard, plots_rect: Rect) {
    let window = s.plot_range();
    let signals = s.plots.drawn();
    let stem = stem(s, window);
    let text = csv(s.plot_history(), &signals, window);
    let csv_said = super::save::save(&format!("{stem}.csv"), text.as_bytes(), "text/csv");
    s.plots.export_message = Some(csv_said);
    let slot: ScreenshotSlot = Arc::new(Mutex::new(None));
    let back = Arc::clone(&slot);
    let ctx = ui.ctx().clone();
    ui.ctx().request_screenshot(move |image| {
        if let Ok(mut got) = back.lock() {
            *got = Some(image);
        }
        ctx.request_repaint();
    });
    s.plots.pending_png = Some((slot, plots_rect, stem));
}

/// Writes the PNG once its screenshot has come back.
pub fn poll(ui: &Ui, s: &mut Dashboard) {
    let Some((slot, rect, stem)) = &s.plots.pending_png else {
        return;
    };
    let Some(image) = slot.lock().ok().and_then(|mut g| g.take()) else {
        return;
    };
    let said = match png(&crop(&image, *rect, ui.ctx().pixels_per_point())) {
        Ok(bytes) => super::save::save(&format!("{stem}.png"), &bytes, "image/png"),
        Err(e) => format!("PNG not written: {e}"),
    };
    let csv_said = s.plots.export_message.take().unwrap_or_default();
    s.plots.export_message = Some(format!("{csv_said}; {said}"));
    s.plots.pending_png = None;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_units_and_every_sample_in_the_window() {
        let mut h = History::new(Signal::ALL.len(), 64);
        for k in 0..10u8 {
            let v = f32::from(k);
            h.push_row(f64::from(k) * 0.5, Signal::ALL.iter().map(|_| v));
        }
        let text = csv(&h, &[Signal::F1, Signal::Zeta], (1.0, 2.0));
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "t (s),f_1 (N),ζ");
        assert_eq!(&lines[1..], ["1,2,2", "1.5,3,3", "2,4,4"]);
    }

    #[test]
    fn crop_clamps_and_png_round_trips() {
        let mut image = ColorImage::filled([8, 6], Color32::BLACK);
        image.pixels[2 * 8 + 4] = Color32::from_rgb(255, 0, 0);
        let rect = Rect::from_min_max(egui::pos2(1.0, 0.5), egui::pos2(50.0, 50.0));
        let part = crop(&image, rect, 2.0);
        assert_eq!(part.size, [6, 5]);
        assert_eq!(part.pixels[6 + 2], Color32::from_rgb(255, 0, 0));
        let bytes = png(&part).expect("encodes");
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("a PNG");
        let mut buf = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut buf).expect("a frame");
        assert_eq!((info.width, info.height), (6, 5));
        assert_eq!(&buf[(6 + 2) * 4..(6 + 2) * 4 + 4], &[255, 0, 0, 255]);
        assert!(png(&ColorImage::filled([0, 0], Color32::BLACK)).is_err());
    }
}
