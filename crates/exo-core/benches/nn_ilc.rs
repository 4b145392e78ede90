//! NN-ILC timing (paper 000, issue 6): the controller step in microseconds (with the MPC
//! allocation every 50 ms, and with a fixed share), and ten learning iterations of
//! sit-to-stand in wall seconds. Run: `cargo bench -p exo-core --bench nn_ilc`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::time::Instant;

use exo_core::control::Controller;
use exo_core::model::SitToStandExo;
use exo_core::papers::p000::{rest, run_ilc_trial, NnIlc, NnIlcParams, TrialSpec};
use exo_core::reference::ReferenceSignal;
use nalgebra::SVector;

fn controller(params: NnIlcParams, spec: &TrialSpec) -> NnIlc {
    spec.nn_ilc(params).unwrap()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut plant = SitToStandExo::sit_to_stand();
    plant.dynamics.links[1].mass *= 1.15;
    for pair in &mut plant.muscles {
        for m in pair {
            m.peak_torque *= 0.7;
        }
    }
    let mut spec = TrialSpec::new(plant);
    spec.nominal = SitToStandExo::sit_to_stand();
    println!("| measure | median | p99 / note |");
    println!("|---|---|---|");
    for (label, params) in [
        (
            "NN-ILC step, MPC shares (Clarabel SQP every 50 ms)",
            NnIlcParams::default(),
        ),
        (
            "NN-ILC step, fixed shares",
            NnIlcParams {
                fixed_share: Some([0.5, 0.5]),
                ..NnIlcParams::default()
            },
        ),
    ] {
        let mut c = controller(params, &spec);
        let motion = *c.motion();
        let mut times = Vec::new();
        let y = SVector::<f64, 4>::from([-1.5, 2.2, 0.1, -0.1]);
        for k in 0..9000 {
            let t = k as f64 * 1e-3;
            let r = motion.sample(t);
            let start = Instant::now();
            let u: SVector<f64, 6> = c.step(t, &y, &r);
            times.push(start.elapsed().as_secs_f64() * 1e6);
            std::hint::black_box(u);
        }
        let mut sorted = times.clone();
        sorted.sort_by(f64::total_cmp);
        println!(
            "| {label} | {:.2} us | p99 {:.1} us (steps with an allocation are the slow ones) |",
            median(times),
            sorted[sorted.len() * 99 / 100]
        );
    }
    let mut walls = Vec::new();
    for _ in 0..3 {
        let mut c = controller(NnIlcParams::default(), &spec);
        let mut s = spec;
        let start = Instant::now();
        for _ in 0..10 {
            let run = run_ilc_trial(&s, &mut c).unwrap();
            let (a, mu) = run.final_muscle_state();
            let (a, mu) = rest(&s.plant, a, mu, 10.0).unwrap();
            s.activation = a;
            s.fatigue = mu;
            c.reset_trial();
        }
        walls.push(start.elapsed().as_secs_f64());
    }
    println!(
        "| ten learning iterations (9 s trials, RK4 1 ms, control 1 kHz, allocation 20 Hz) | {:.2} s | median of 3 |",
        median(walls)
    );
}
