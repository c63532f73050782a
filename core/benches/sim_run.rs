//! A 12 s simulated run (6000 ticks of controller + world) and a single
//! world step, the cost that bounds experiment batches and the live server.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tandem_core::params::Params;
use tandem_core::sim::{PersonMode, Scenario, ScenarioKind, SimWorld, run_scenario, tick_count};

fn sim(c: &mut Criterion) {
    let mut group = c.benchmark_group("sim_run");
    for kind in [ScenarioKind::Translate, ScenarioKind::Arc] {
        let scenario = Scenario::new(kind);
        group.throughput(Throughput::Elements(tick_count(&scenario)));
        group.bench_function(kind.as_str(), |b| {
            b.iter(|| {
                run_scenario(black_box(&scenario), Params::default(), |row, _| {
                    black_box(row);
                })
                .expect("valid")
            });
        });
    }
    group.finish();
    let mut world =
        SimWorld::new(Scenario::new(ScenarioKind::Arc), PersonMode::Scripted).expect("valid");
    c.bench_function("world_step", |b| {
        b.iter(|| black_box(world.step(black_box([0.1, 0.0, 0.2]), 0.002)));
    });
}

criterion_group!(benches, sim);
criterion_main!(benches);
