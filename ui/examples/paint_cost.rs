//! What one dashboard frame asks the rasteriser for: vertices, triangles
//! and the pixels they cover (overdraw), by clip rectangle and by colour.
//! Under software WebGL the fill is what a frame costs (docs/dashboard.md,
//! "Speed in the browser").
//! `cargo run -p tandem-ui --example paint_cost [lite]`

use std::collections::HashMap;

use tandem_ui::App;
use tandem_ui::api::fake::{FakeFeed, FakeServer, synthetic_ticks};

fn main() {
    let (w, h) = (1280.0, 720.0);
    let server = FakeServer::new();
    let feed = FakeFeed::connected();
    let mut app = App::new(Box::new(server.api()), Box::new(feed.clone()), 90.0);
    feed.push_ticks(synthetic_ticks(0.0, 10_000), 0);
    let ctx = egui::Context::default();
    // `lite`: as the page paints under a software rasteriser (web_paint.rs).
    if std::env::args().any(|a| a == "lite") {
        ctx.tessellation_options_mut(|o| o.feathering = false);
        ctx.all_styles_mut(|s| s.visuals.panel_fill = egui::Color32::TRANSPARENT);
    }
    let input = || egui::RawInput {
        screen_rect: Some(egui::Rect::from_min_size(
            egui::Pos2::ZERO,
            egui::vec2(w, h),
        )),
        ..egui::RawInput::default()
    };
    let mut prims = Vec::new();
    for _ in 0..3 {
        let mut out = ctx.run_ui(input(), |ui| {
            app.logic(ui.ctx());
            app.ui(ui);
        });
        out.textures_delta.clear();
        prims = ctx.tessellate(out.shapes, out.pixels_per_point);
    }
    let (mut verts, mut tris, mut area) = (0usize, 0usize, 0.0f64);
    let (mut text_tris, mut text_area) = (0usize, 0.0f64);
    let mut by_clip: HashMap<String, (f64, usize)> = HashMap::new();
    let mut by_colour: HashMap<[u8; 4], (f64, usize)> = HashMap::new();
    for p in &prims {
        let egui::epaint::Primitive::Mesh(m) = &p.primitive else {
            continue;
        };
        verts += m.vertices.len();
        tris += m.indices.len() / 3;
        let c = p.clip_rect;
        let key = format!(
            "{:.0},{:.0} {:.0}x{:.0}",
            c.min.x,
            c.min.y,
            c.width(),
            c.height()
        );
        for t in m.indices.chunks_exact(3) {
            let [a, b, d] = [t[0], t[1], t[2]].map(|i| m.vertices[i as usize]);
            let (ab, ad) = (b.pos - a.pos, d.pos - a.pos);
            let px = f64::from((ab.x * ad.y - ab.y * ad.x).abs() / 2.0);
            area += px;
            if a.uv != egui::epaint::WHITE_UV {
                text_tris += 1;
                text_area += px;
            }
            let e = by_clip.entry(key.clone()).or_default();
            e.0 += px;
            e.1 += 1;
            let e = by_colour.entry(a.color.to_array()).or_default();
            e.0 += px;
            e.1 += 1;
        }
    }
    let screen = f64::from(w * h);
    println!(
        "{} primitives, {verts} vertices, {tris} triangles, {:.0} px filled = {:.2} screens",
        prims.len(),
        area,
        area / screen
    );
    println!(
        "of which glyphs (textured): {text_tris} triangles, {:.2} screens",
        text_area / screen
    );
    let mut rows: Vec<_> = by_clip.into_iter().collect();
    rows.sort_by(|a, b| b.1.0.total_cmp(&a.1.0));
    println!("by clip rect (screens, triangles):");
    for (k, (px, n)) in rows.iter().take(15) {
        println!("  {:.3}  {n:6}  {k}", px / screen);
    }
    let mut rows: Vec<_> = by_colour.into_iter().collect();
    rows.sort_by(|a, b| b.1.0.total_cmp(&a.1.0));
    println!("by colour (screens, triangles):");
    for (k, (px, n)) in rows.iter().take(12) {
        println!("  {:.3}  {n:6}  {k:?}", px / screen);
    }
}
