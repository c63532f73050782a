//! The harness: the real [`App`] on a [`FakeServer`] and a [`FakeFeed`].

use egui_kittest::Harness;
use tandem_ui::App;
use tandem_ui::api::fake::{FakeFeed, FakeServer};

/// The window size the layout is designed for.
pub const SIZE: egui::Vec2 = egui::vec2(1280.0, 800.0);

/// A running dashboard and its fakes.
pub struct Rig {
    pub harness: Harness<'static, App>,
    pub server: FakeServer,
    pub feed: FakeFeed,
}

/// A dashboard connected to a fresh fake server, settled: one idle
/// record, then a stream that never goes quiet (so the state is fresh and
/// the controls are on).
pub fn live_rig() -> Rig {
    let feed = FakeFeed::connected().with_heartbeat();
    feed.push_ticks(vec![tandem_ui::model::telemetry::TickRecord::default()], 0);
    rig_on(feed)
}

/// A dashboard connected to a fresh fake server, settled, with no
/// telemetry yet (the banner says STALE until some arrives).
pub fn rig() -> Rig {
    rig_on(FakeFeed::connected())
}

/// A dashboard on `feed` and a fresh fake server, settled.
pub fn rig_on(feed: FakeFeed) -> Rig {
    let server = FakeServer::new();
    let app = App::new(Box::new(server.api()), Box::new(feed.clone()), 60.0);
    let harness = Harness::builder().with_size(SIZE).build_ui_state(
        |ui, app: &mut App| {
            app.logic(ui.ctx());
            app.ui(ui);
        },
        app,
    );
    let mut rig = Rig {
        harness,
        server,
        feed,
    };
    rig.harness.run();
    rig
}
