//! Closed-loop sit-to-stand and stand-to-sit of paper 000's hybrid exoskeleton under the
//! computed-torque baseline with the MPC allocation.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
mod support;

use exo_core::allocation::{AllocationSettings, FesMotorSplit, FormulationKind, SolverKind};
use exo_core::control::{Controller, HybridComputedTorque, HybridGains};
use exo_core::model::hybrid::fatigue_index;
use exo_core::model::SitToStandExo;
use exo_core::papers::p000::{posture, sit_stand_trial, SitToStandController};
use exo_core::reference::ConstrainedMotion;
use exo_core::sim::{LeadingStateSensor, RunStatus, SimConfig, TrajectoryLog};
use nalgebra::{SVector, Vector2};

const HIP: [f64; 6] = [2.269, 2.269, 1.8, 1.0, 0.2, 0.0];

fn controller(settings: AllocationSettings) -> SitToStandController {
    let plant = SitToStandExo::sit_to_stand();
    let schedule = sit_stand_trial(0.5, 3.0, 2.0, 3.0, -std::f64::consts::FRAC_PI_2, 0.0).unwrap();
    let motion = ConstrainedMotion::sit_to_stand(HIP, schedule).unwrap();
    let split =
        FesMotorSplit::new(plant.muscles, plant.motor_limit, [true, true], &settings).unwrap();
    HybridComputedTorque::new(plant, motion, HybridGains::critically_damped(10.0), split).unwrap()
}

fn run(settings: AllocationSettings) -> (TrajectoryLog, SitToStandController) {
    let plant = SitToStandExo::sit_to_stand();
    let mut c = controller(settings);
    let motion = *c.motion();
    let x0: SVector<f64, 12> = plant.state(&posture::seat_off(), &Vector2::zeros(), 0.0, 1.0);
    let config = SimConfig::new(9.0, 1e-3);
    let limit = SVector::<f64, 6>::from([1.0, 1.0, 1.0, 1.0, 150.0, 150.0]);
    let (summary, log) = support::rk4_run::<_, _, _, _, 12, 4, 6>(
        &plant,
        &mut c,
        &motion,
        &mut LeadingStateSensor,
        &x0,
        &limit,
        &config,
    );
    assert_eq!(summary.status, RunStatus::Completed);
    (log, c)
}

#[test]
fn sit_to_stand_reaches_standing_and_sits_back_within_every_limit() {
    let (log, c) = run(AllocationSettings {
        solver: SolverKind::Clarabel,
        formulation: FormulationKind::Sqp,
        max_iterations: Some(5),
        tolerance: Some(1e-6),
        ..AllocationSettings::default()
    });
    let rows = log.rows();
    let x = |r: usize, i: usize| log.x[r * 12 + i];
    let u = |r: usize, i: usize| log.u[r * 6 + i];
    // Standing at t = 3.5..5.5 s.
    let stand = 4500;
    assert!(
        x(stand, 0).abs() < 0.02 && x(stand, 1).abs() < 0.02,
        "knee {} hip {}",
        x(stand, 0),
        x(stand, 1)
    );
    let end = rows - 1;
    assert!((x(end, 0) + std::f64::consts::FRAC_PI_2).abs() < 0.02);
    let mut max_err: f64 = 0.0;
    for r in 0..rows {
        for i in 0..2 {
            max_err = max_err.max((x(r, i) - log.r[r * 6 + i]).abs());
        }
        for m in 0..4 {
            let mu = x(r, fatigue_index(2, m));
            assert!((0.2..=1.0).contains(&mu));
            assert!((0.0..=1.0).contains(&u(r, m)));
        }
        assert!(u(r, 4).abs() <= 150.0 && u(r, 5).abs() <= 150.0);
    }
    let (counts, rejected) = c.split().counters();
    eprintln!("max tracking error {max_err:.2e} rad; allocations {counts:?}, rejected {rejected}");
    // Regression values (commit 382b8cd): the bounds below sit around the run measured then
    // (tracking error, allocations per joint (at most 180 in 9 s at 50 ms steps), peak knee
    // extensor stimulation); only the limits and counters above are derived.
    assert!(max_err < 0.05);
    assert_eq!(rejected, 0);
    assert!(counts
        .iter()
        .all(|(n, fallbacks)| *n >= 170 && *fallbacks == 0));
    // The knee extensor was used: the FES carried part of the rise.
    let peak_stim = (0..rows).map(|r| u(r, 0)).fold(0.0, f64::max);
    assert!(
        peak_stim > 0.3,
        "peak knee extensor stimulation {peak_stim}"
    );
}

#[test]
fn controller_step_with_the_gradient_allocator_allocates_nothing() {
    let plant = SitToStandExo::sit_to_stand();
    let mut c = controller(AllocationSettings {
        solver: SolverKind::Gradient,
        max_iterations: Some(200),
        tolerance: Some(1e-10),
        ..AllocationSettings::default()
    });
    let motion = *c.motion();
    let y0 = SVector::<f64, 4>::from([-1.5, 2.2, 0.1, -0.1]);
    use exo_core::reference::ReferenceSignal;
    let _: SVector<f64, 6> = c.step(0.0, &y0, &motion.sample(0.0));
    let (n, _) = common::allocations(|| {
        let mut acc = 0.0;
        for k in 1..200 {
            let t = k as f64 * 1e-3;
            let u: SVector<f64, 6> = c.step(t, &y0, &motion.sample(t));
            acc += u[4];
        }
        acc
    });
    assert_eq!(n, 0);
    let _ = plant;
}

#[test]
fn a_torque_scale_the_user_gives_reaches_every_joint_and_the_default_is_per_joint() {
    use exo_core::allocation::default_torque_scale;
    let plant = SitToStandExo::sit_to_stand();
    let scale = |settings: &AllocationSettings| {
        let split =
            FesMotorSplit::new(plant.muscles, plant.motor_limit, [true, true], settings).unwrap();
        [0, 1].map(|i| split.allocator(i).unwrap().config().torque_scale)
    };
    let defaults = scale(&AllocationSettings::default());
    for (scale, muscles) in defaults.iter().zip(&plant.muscles) {
        assert_eq!(*scale, default_torque_scale(muscles));
    }
    assert_ne!(defaults[0], defaults[1], "the two joints' muscles differ");
    let given = AllocationSettings {
        torque_scale: Some(77.0),
        ..AllocationSettings::default()
    };
    assert_eq!(scale(&given), [77.0, 77.0]);
    let bad = AllocationSettings {
        torque_scale: Some(-1.0),
        ..AllocationSettings::default()
    };
    let err = FesMotorSplit::new(plant.muscles, plant.motor_limit, [false, false], &bad)
        .err()
        .unwrap();
    assert!(err.to_string().contains("torque_scale"), "{err}");
}
