//! Frame preparation with 10 k, 100 k and 1 M points of history per signal,
//! 12 signals: the decimation a frame does before drawing.
//!
//! - `live_10s`: the live view, the newest 10 s (5,000 samples) on 600
//!   pixel columns: what the dashboard does 30 times a second.
//! - `whole_history`: the whole history zoomed out on 600 columns: the
//!   worst case, where every sample is in view.
//! - `full_frame`: a complete egui frame of the dashboard (all panels and
//!   plots laid out and tessellated, no GPU) with that history, the view
//!   zoomed out to all of it.
//!
//! `cargo bench -p tandem-ui --bench frame_prep`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use tandem_ui::model::{ColumnReducer, History, View};

const SIGNALS: usize = 12;
const COLUMNS: usize = 600;
const DT_S: f64 = 0.002;

fn filled(points: usize) -> History {
    let mut h = History::new(SIGNALS, points);
    for k in 0..points {
        let t = k as f64 * DT_S;
        let base = (t * 3.0).sin() as f32;
        h.push_row(t, (0..SIGNALS).map(|s| base * (s as f32 + 1.0)));
    }
    h
}

fn decimation(c: &mut Criterion) {
    let mut group = c.benchmark_group("frame_prep");
    for points in [10_000usize, 100_000, 1_000_000] {
        let history = filled(points);
        let (first, last) = history.time_range().unwrap_or((0.0, 1.0));
        let mut d = ColumnReducer::default();
        group.bench_with_input(BenchmarkId::new("live_10s", points), &points, |b, _| {
            let view = View {
                start_s: last - 10.0,
                end_s: last,
                columns: COLUMNS,
            };
            b.iter(|| {
                d.prepare(&history, view);
                d.point_count()
            });
        });
        group.bench_with_input(
            BenchmarkId::new("whole_history", points),
            &points,
            |b, _| {
                let view = View {
                    start_s: first,
                    end_s: last,
                    columns: COLUMNS,
                };
                b.iter(|| {
                    d.prepare(&history, view);
                    d.point_count()
                });
            },
        );
    }
    group.finish();
}

fn full_frame(c: &mut Criterion) {
    use tandem_ui::App;
    use tandem_ui::api::fake::{FakeFeed, FakeServer, synthetic_ticks};

    let mut group = c.benchmark_group("full_frame");
    group.sample_size(20);
    for points in [10_000usize, 100_000, 1_000_000] {
        let server = FakeServer::new();
        let feed = FakeFeed::connected();
        let secs = points as f64 * DT_S;
        let mut app = App::new(Box::new(server.api()), Box::new(feed.clone()), secs);
        for chunk in 0..points / 10_000 {
            feed.push_ticks(synthetic_ticks(chunk as f64 * 20.0, 10_000), 0);
        }
        let ctx = egui::Context::default();
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 800.0),
            )),
            ..egui::RawInput::default()
        };
        let frame = |app: &mut App| {
            let mut out = ctx.run_ui(input(), |ui| {
                app.logic(ui.ctx());
                app.ui(ui);
            });
            out.textures_delta.clear();
            ctx.tessellate(out.shapes, out.pixels_per_point).len()
        };
        frame(&mut app);
        app.state.window.live = false;
        app.state.window.frozen = app.state.live.history.time_range().unwrap_or((0.0, 1.0));
        frame(&mut app);
        group.bench_with_input(BenchmarkId::new("zoomed_out", points), &points, |b, _| {
            b.iter(|| frame(&mut app));
        });
    }
    group.finish();
}

criterion_group!(benches, decimation, full_frame);
criterion_main!(benches);
