//! Speed targets of the simulation core (criterion):
//! one FK solve (target <= 5 us), one control tick, a whole fig7 run
//! (target: 100 s simulated in under 0.1 s, >= 1000x real time), and the
//! same run on the physical plant in the same group (target: at most 1.5x
//! the linear plant's time).

use compliance_sim::{Geometry, Hand, Scenario, Simulation};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn forward_kinematics(c: &mut Criterion) {
    let g = Geometry::new(&compliance_sim::device::kinematics::GeometryParams::default());
    let h = Hand::new(0.004, -0.008, -0.003, 0.01, -0.02, 0.015);
    let l = g.inverse(&h).unwrap();
    // Warm start from a pose 0.1 mm / 1 mrad away, as between two control ticks.
    let guess = h + Hand::new(1e-4, -1e-4, 1e-4, 1e-3, -1e-3, 1e-3);
    c.bench_function("fk_solve_warm", |b| {
        b.iter(|| {
            g.forward(black_box(&l), black_box(&guess), 1e-10, 20)
                .unwrap()
        })
    });
    c.bench_function("fk_solve_cold", |b| {
        b.iter(|| g.forward(black_box(&l), &Hand::zeros(), 1e-10, 20).unwrap())
    });
}

fn control_tick(c: &mut Criterion) {
    let mut sim = Simulation::new(Scenario::load("fig7").unwrap());
    sim.run_until(5.0);
    c.bench_function("control_tick_with_plant", |b| b.iter(|| sim.tick()));
}

fn fig7_run(c: &mut Criterion) {
    let scenario = Scenario::load("fig7").unwrap();
    let mut group = c.benchmark_group("experiment");
    group.sample_size(10);
    group.bench_function("fig7_100s", |b| {
        b.iter(|| compliance_sim::study::experiment::run(black_box(&scenario)))
    });
    let physical = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/examples/fig7-physical.toml"
    ))
    .unwrap();
    group.bench_function("fig7_physical_100s", |b| {
        b.iter(|| compliance_sim::study::experiment::run(black_box(&physical)))
    });
    group.finish();
}

criterion_group!(benches, forward_kinematics, control_tick, fig7_run);
criterion_main!(benches);
