//! Paper 002's M3 (predefined-time prescribed performance with a 7-node RBF network): one
//! control step for the 4-joint arm and for the 7-joint Panda, and one 20 s tracking run of
//! the 4-joint arm (RK4 at 1 ms, 20,000 steps).
//!
//! `cargo bench -p exo-core --bench ppc_step`.
#![allow(missing_docs, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use exo_core::control::{PpcGains, PrescribedPerformance};
use exo_core::model::serial_arm::join_state;
use exo_core::model::SerialArm;
use exo_core::papers::p002;
use exo_core::prelude::*;
use nalgebra::SVector;
use std::hint::black_box;

fn steps(c: &mut Criterion) {
    let arm4 = p002::panda4();
    let mut m3 = PrescribedPerformance::<4, 16, 7>::new(
        p002::m3_form(),
        p002::ppc_gains(),
        arm4.scaled(0.8).unwrap(),
        p002::network().unwrap(),
        true,
        85.0,
    )
    .unwrap();
    let arm7 = SerialArm::panda7();
    let mut m7 = PrescribedPerformance::<7, 28, 7>::new(
        p002::m3_form(),
        PpcGains::uniform(10.0, 30.0, 12.0, 0.01, 1.0),
        arm7.scaled(0.8).unwrap(),
        p002::network().unwrap(),
        true,
        85.0,
    )
    .unwrap();
    let y4: SVector<f64, 8> = join_state(
        &SVector::<f64, 4>::from(p002::Q0),
        &SVector::<f64, 4>::from([0.1, 0.0, -0.1, 0.2]),
    );
    let r4 = JointTrajectory::hold(SVector::<f64, 4>::from([0.01, 0.31, -0.01, 1.58]));
    let y7 = SVector::<f64, 14>::from_fn(|i, _| if i < 7 { 0.1 * i as f64 } else { 0.05 });
    let r7 = JointTrajectory::hold(SVector::<f64, 7>::from_fn(|i, _| 0.1 * i as f64 + 0.01));
    let mut group = c.benchmark_group("paper002_m3_step");
    let mut t = 0.0;
    group.bench_function("n4_d7", |b| {
        b.iter(|| {
            t += 1e-3;
            black_box(m3.step(t, black_box(&y4), &r4))
        })
    });
    let mut t = 0.0;
    group.bench_function("n7_d7", |b| {
        b.iter(|| {
            t += 1e-3;
            black_box(m7.step(t, black_box(&y7), &r7))
        })
    });
    group.finish();

    let reference = p002::DesiredTrajectory::default().reference().unwrap();
    let config = SimConfig::new(20.0, 1e-3);
    let rows = config.counts().unwrap().rows;
    let mut log = TrajectoryLog::new(rows, 8, 4, 0);
    let x0: SVector<f64, 8> = join_state(&SVector::from(p002::Q0), &SVector::zeros());
    let mut group = c.benchmark_group("paper002_m3_tracking");
    group.sample_size(10);
    group.bench_function("20s_at_1ms", |b| {
        b.iter(|| {
            simulate(
                &arm4,
                &mut m3,
                &reference,
                &mut IdentitySensor,
                &mut Rk4,
                &x0,
                &SVector::repeat(85.0),
                &config,
                &mut log,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
