//! The generic arm's rigid-body dynamics, the Rust core alone: `mass_matrix` (CRBA),
//! `forward_dynamics` (CRBA + Cholesky), `rnea` (inverse dynamics), `gravity` and `bias` on
//! the 7-joint Panda read from `tests/fixtures/urdf/panda.urdf` (the chain the Python
//! benchmark `benchmarks/bench_device.py` compares with Pinocchio) and on the double pendulum.
//!
//! `cargo bench -p exo-core --bench dynamics` (criterion). For instruction counts under
//! valgrind, `cargo bench -p exo-core --bench dynamics --no-run`, then run the bench binary it
//! names with `--callgrind WHAT` (`mass_matrix`, `forward_dynamics`, `rnea`, `gravity`, `bias`,
//! `mass_matrix_and_bias` or `none`, the set-up alone) under `valgrind --tool=callgrind`: it
//! makes 1000 calls of that function on the Panda and nothing else, so `(count(WHAT) -
//! count(none)) / 1000` is the instructions per call.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use criterion::{criterion_group, Criterion};
use exo_core::model::{SerialArm, UrdfChain};
use nalgebra::SVector;
use std::hint::black_box;

const PANDA: &str = include_str!("../../../tests/fixtures/urdf/panda.urdf");
const PENDULUM: &str = include_str!("../../../tests/fixtures/urdf/double_pendulum.urdf");

fn panda() -> SerialArm<7> {
    UrdfChain::parse(PANDA, "panda_link0", "panda_link8")
        .unwrap()
        .arm::<7>()
        .unwrap()
}

fn pendulum() -> SerialArm<2> {
    UrdfChain::parse(PENDULUM, "base_link", "link2")
        .unwrap()
        .arm::<2>()
        .unwrap()
}

/// A deterministic state of `N` joints (angles, speeds, accelerations, torques).
fn state<const N: usize>(k: usize) -> [SVector<f64, N>; 4] {
    core::array::from_fn(|j| {
        SVector::<f64, N>::from_fn(|i, _| (0.37 * (i + 1) as f64 + 0.11 * (j + k) as f64).sin())
    })
}

fn bench_arm<const N: usize>(c: &mut Criterion, name: &str, arm: &SerialArm<N>) {
    let [q, qd, qdd, tau] = state::<N>(0);
    let mut group = c.benchmark_group(format!("dynamics_{name}"));
    group.bench_function("mass_matrix", |b| {
        b.iter(|| black_box(arm.mass_matrix(black_box(&q))))
    });
    group.bench_function("forward_dynamics", |b| {
        b.iter(|| black_box(arm.forward_dynamics(black_box(&q), &qd, &tau)))
    });
    group.bench_function("rnea", |b| {
        b.iter(|| black_box(arm.rnea(black_box(&q), &qd, &qdd, 1.0)))
    });
    group.bench_function("gravity", |b| {
        b.iter(|| black_box(arm.gravity(black_box(&q))))
    });
    group.bench_function("bias", |b| {
        b.iter(|| black_box(arm.bias(black_box(&q), &qd)))
    });
    group.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_arm(c, "panda7", &panda());
    bench_arm(c, "double_pendulum", &pendulum());
}

criterion_group!(benches, dynamics);

/// `--callgrind WHAT`: 1000 calls of `WHAT` on the Panda, for instruction counts.
fn callgrind(what: &str) {
    let arm = panda();
    let states: Vec<[SVector<f64, 7>; 4]> = (0..1000).map(state::<7>).collect();
    let mut sink = 0.0;
    for [q, qd, qdd, tau] in &states {
        sink += match what {
            "mass_matrix" => arm.mass_matrix(black_box(q))[(0, 0)],
            "forward_dynamics" => arm.forward_dynamics(black_box(q), qd, tau).unwrap()[0],
            "rnea" => arm.rnea(black_box(q), qd, qdd, 1.0)[0],
            "gravity" => arm.gravity(black_box(q))[0],
            "bias" => arm.bias(black_box(q), qd)[0],
            "mass_matrix_and_bias" => {
                let (m, b) = arm.mass_matrix_and_bias(black_box(q), qd);
                m[(0, 0)] + b[0]
            }
            "none" => black_box(q)[0],
            other => panic!("--callgrind: unknown function {other}"),
        };
    }
    println!("{what}: checksum {sink}");
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--callgrind") {
        callgrind(args.get(i + 1).map_or("none", String::as_str));
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
