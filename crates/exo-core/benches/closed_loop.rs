//! Closed-loop throughput: SeaLeg + PD+G, RK4, dt = 1 ms, logged every step.
//!
//! `cargo bench -p exo-core --bench closed_loop` reports the time of a 10 s simulation
//! (10,000 steps); steps per second = 10,000 / that time.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use exo_core::prelude::*;
use nalgebra::Vector2;

#[path = "../tests/support/mod.rs"]
mod support;

fn closed_loop(c: &mut Criterion) {
    let (plant, reference, x0) = support::leg_on_gait();
    let config = SimConfig::new(10.0, 1e-3);
    let counts = config.counts().unwrap();
    let mut log = TrajectoryLog::new(counts.rows, 8, 2, 10);
    let mut group = c.benchmark_group("sea_leg_pd_gravity_rk4");
    group.throughput(Throughput::Elements(counts.steps as u64));
    group.bench_function("10s_at_1ms", |b| {
        b.iter(|| {
            let mut controller = exo_core::control::sampled(PdGravity::paper());
            support::sea_leg_sampled(&plant, &mut controller, &reference, &x0, &config, &mut log)
                .unwrap()
        })
    });
    group.finish();
}

/// The pieces of one step, for profiling: a plant derivative, a reference sample, a PD+G step.
fn pieces(c: &mut Criterion) {
    use exo_core::control::Controller;
    use exo_core::model::Plant;
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    let r = reference.sample(1.234);
    let x = plant.state_on(&r.q, &r.qd);
    let mut controller = exo_core::control::sampled(PdGravity::paper());
    let tau = Vector2::new(1.0, 0.1);
    c.bench_function("sea_leg_derivative", |b| {
        b.iter(|| plant.derivative(0.0, std::hint::black_box(&x), &tau))
    });
    c.bench_function("gait_reference_sample", |b| {
        b.iter(|| reference.sample(std::hint::black_box(1.234)))
    });
    c.bench_function("pd_gravity_step", |b| {
        b.iter(|| controller.step(0.0, std::hint::black_box(&x), &r))
    });
}

criterion_group!(benches, closed_loop, pieces);
criterion_main!(benches);
