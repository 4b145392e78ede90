//! The realisations of `q_m^des'`, `q_m^des''` (command filter, Levant) and the implicit
//! super-twisting terms allocate nothing per step: sampled steps, a continuous-time run and a
//! two-rate run, counted by a global allocator.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, Controller, CtSmc, CtSuperTwisting, Discretisation,
    MotorReference,
};
use exo_core::papers::p001::simulate_multirate;
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use exo_core::sim::{simulate_continuous, IdentitySensor};
use nalgebra::Vector2;

mod common;
use common::allocations;

mod support;

fn realisations() -> [MotorReference; 4] {
    [
        MotorReference::command_filter(2, 2e4).unwrap(),
        MotorReference::command_filter(3, 5e3).unwrap(),
        MotorReference::levant(2, 1e6).unwrap(),
        MotorReference::levant(3, 1e6).unwrap(),
    ]
}

fn step_allocations<C: Controller<8, 2, Reference = JointTrajectory<2>>>(mut c: C) -> usize {
    let reference = GaitReference::paper().build().unwrap();
    let x = SeaLeg::paper().state_on(&Vector2::new(-1.3, -0.4), &Vector2::new(0.1, -0.2));
    allocations(|| {
        let mut acc = 0.0;
        for k in 0..500 {
            let t = k as f64 * 1e-3;
            acc += c.step(t, &x, &reference.sample(t))[0];
        }
        c.reset();
        acc
    })
    .0
}

#[test]
fn sampled_steps_of_every_realisation_do_not_allocate() {
    let implicit = Discretisation::implicit(1e-3).unwrap();
    for r in realisations() {
        let a = CtSmc::paper().with_realisation(r).unwrap();
        let b = CtSuperTwisting::paper().with_realisation(r).unwrap();
        let c = BacksteppingSuperTwisting::paper()
            .with_realisation(r)
            .unwrap();
        assert_eq!(step_allocations(sampled(a)), 0, "{r:?}");
        assert_eq!(step_allocations(sampled(b)), 0, "{r:?}");
        assert_eq!(step_allocations(sampled(c)), 0, "{r:?}");
        let b = b.with_discretisation(implicit).unwrap();
        let c = c.with_discretisation(implicit).unwrap();
        assert_eq!(step_allocations(sampled(b)), 0, "{r:?} implicit");
        assert_eq!(step_allocations(sampled(c)), 0, "{r:?} implicit");
    }
}

#[test]
fn continuous_and_two_rate_runs_with_a_filter_do_not_allocate() {
    let (plant, reference, x0) = support::leg_on_gait();
    let limit = Vector2::repeat(50.0);
    for r in realisations() {
        let law = CtSuperTwisting::paper().with_realisation(r).unwrap();
        let config = SimConfig::new(0.02, 5e-6);
        let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 18, 2, 10);
        let (n, s) = allocations(|| {
            simulate_continuous::<_, _, _, _, 8, 10, 2, 18>(
                &plant, &law, &reference, &mut Rk4, &x0, &limit, &config, &mut log,
            )
        });
        assert_eq!(n, 0, "{r:?}");
        assert_eq!(s.unwrap().status, RunStatus::Completed, "{r:?}");
        let config = SimConfig {
            control_period: 1e-3,
            ..SimConfig::new(0.02, 1e-5)
        };
        let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 10, 2, 10);
        let (n, s) = allocations(|| {
            simulate_multirate(
                &plant,
                &law,
                &reference,
                &mut IdentitySensor,
                &mut Rk4,
                &x0,
                &limit,
                &config,
                &mut log,
            )
        });
        assert_eq!(n, 0, "{r:?} two-rate");
        assert!(s.is_ok());
    }
}
