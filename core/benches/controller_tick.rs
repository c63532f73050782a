//! One controller tick (DESIGN §3), near and far from the barrier.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use tandem_core::admittance::{Controller, ControllerInput};
use tandem_core::mighty::WrenchMap;
use tandem_core::params::Params;

fn tick(c: &mut Criterion) {
    let map = WrenchMap::default();
    for (name, f) in [
        ("tick_relaxed", [-5.0, -6.0, -4.0, -5.5]),
        ("tick_near_barrier", [-10.0, -42.0, -41.0, -9.0]),
    ] {
        let mut controller = Controller::new(Params::default()).expect("valid");
        let input = ControllerInput {
            u_h: map.apply(&f),
            f,
            dt_s: 0.002,
        };
        c.bench_function(name, |b| {
            b.iter(|| black_box(controller.step(black_box(&input))));
        });
    }
    c.bench_function("wrench_map", |b| {
        b.iter(|| black_box(map.apply(black_box(&[-5.0; 4]))));
    });
}

criterion_group!(benches, tick);
criterion_main!(benches);
