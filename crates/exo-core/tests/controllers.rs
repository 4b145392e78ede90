//! Paper 001's laws: derivatives fed forward, presets, saturation, reset, internal states.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, ContinuousController, Controller, CtSmc, CtSuperTwisting,
    Pid,
};
use exo_core::model::Plant;
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use nalgebra::{SVector, Vector2};

/// A state near the reference at `t`, off it by a little so the surfaces are not zero.
fn state_near(plant: &SeaLeg, r: &JointTrajectory<2>) -> SVector<f64, 8> {
    let mut x = plant.state_on(
        &(r.q + Vector2::new(0.002, -0.003)),
        &(r.qd + Vector2::new(0.01, 0.02)),
    );
    x[4] += 0.001;
    x[7] += 0.05;
    x
}

/// Finite difference of `f` along the closed-loop flow (ideal: controller model = plant).
fn flow_derivative(
    plant: &SeaLeg,
    reference: &exo_core::reference::FourierReference<2>,
    t: f64,
    x: &SVector<f64, 8>,
    tau: &Vector2<f64>,
    f: impl Fn(f64, &SVector<f64, 8>) -> [f64; 2],
) -> [f64; 2] {
    let h = 1e-6;
    let xd = plant.derivative(t, x, tau);
    let p = f(t + h, &(x + xd * h));
    let m = f(t - h, &(x - xd * h));
    let _ = reference;
    [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)]
}

#[test]
fn ct_smc_motor_reference_derivatives_are_consistent_with_the_flow() {
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    let law = CtSmc::new(
        exo_core::control::CtSmcGains {
            phi: 10.0,
            ..exo_core::control::CtSmcGains::paper()
        },
        plant,
        50.0,
    )
    .unwrap();
    for t in [0.3, 1.7, 4.4] {
        let r = reference.sample(t);
        let x = state_near(&plant, &r);
        let tau = Vector2::new(1.0, -0.5);
        let jets = law.motor_reference(&x, &r);
        let d1 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = law.motor_reference(xx, &reference.sample(tt));
            [j[0].d[0], j[1].d[0]]
        });
        let d2 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = law.motor_reference(xx, &reference.sample(tt));
            [j[0].d[1], j[1].d[1]]
        });
        for i in 0..2 {
            assert!(
                (jets[i].d[1] - d1[i]).abs() < 1e-5 * d1[i].abs().max(1.0),
                "t={t} i={i}: {:?} vs {:?}",
                jets[i],
                d1
            );
            assert!(
                (jets[i].d[2] - d2[i]).abs() < 1e-4 * d2[i].abs().max(1.0),
                "t={t} i={i}: {:?} vs {:?}",
                jets[i],
                d2
            );
        }
    }
}

#[test]
fn backstepping_motor_reference_derivatives_are_consistent_with_the_flow() {
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    let law = BacksteppingSuperTwisting::paper();
    for t in [0.3, 1.7, 4.4] {
        let r = reference.sample(t);
        let x = state_near(&plant, &r);
        let tau = Vector2::new(1.0, -0.5);
        let jets = law.motor_reference(&x, &r);
        let d1 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = law.motor_reference(xx, &reference.sample(tt));
            [j[0].d[0], j[1].d[0]]
        });
        let d2 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = law.motor_reference(xx, &reference.sample(tt));
            [j[0].d[1], j[1].d[1]]
        });
        for i in 0..2 {
            assert!((jets[i].d[1] - d1[i]).abs() < 1e-5 * d1[i].abs().max(1.0));
            assert!((jets[i].d[2] - d2[i]).abs() < 1e-4 * d2[i].abs().max(1.0));
        }
    }
}

#[test]
fn presets_carry_table4() {
    assert_eq!(Pid::paper().gains().kp, Vector2::new(786.6276, 108.6608));
    assert_eq!(
        CtSmc::paper().gains().motor.kv,
        Vector2::new(2507.4494, 940.2417)
    );
    assert_eq!(
        CtSuperTwisting::paper().gains().lambda,
        Vector2::new(1303.8952, 26.0235)
    );
    assert_eq!(
        BacksteppingSuperTwisting::paper().gains().k1,
        Vector2::new(6760.7276, 1742.5786)
    );
}

/// Every law saturates, and `reset` restores the sampled controller's initial state.
fn saturates_and_resets<C, const NC: usize>(law: C)
where
    C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>> + Clone,
{
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    let mut c = sampled(law.clone());
    let fresh = sampled(law);
    let r = reference.sample(0.0);
    let near = state_near(&plant, &r);
    for k in 0..50 {
        c.step(k as f64 * 1e-3, &near, &reference.sample(k as f64 * 1e-3));
    }
    assert_ne!(c.state(), fresh.state());
    let far = plant.state_on(&(r.q + Vector2::new(0.5, -0.5)), &Vector2::zeros());
    let u = c.step(0.06, &far, &reference.sample(0.06));
    assert!(u.abs().max() == 50.0, "{u:?}");
    c.reset();
    assert_eq!(c.state(), fresh.state());
}

#[test]
fn laws_with_states_saturate_and_reset() {
    saturates_and_resets(Pid::paper());
    saturates_and_resets(CtSuperTwisting::paper());
    saturates_and_resets(BacksteppingSuperTwisting::paper());
}

#[test]
fn pid_conditional_integration_freezes_a_saturated_joint() {
    let law = Pid::paper();
    let plant = SeaLeg::paper();
    let r = JointTrajectory::hold(Vector2::new(-1.0, -0.5));
    let far = plant.state_on(&Vector2::new(-1.5, -0.5), &Vector2::zeros());
    let (u, rate) = law.evaluate(0.0, &far, &Vector2::zeros(), &r);
    assert_eq!(u[0], 50.0);
    assert_eq!(rate[0], 0.0, "hip integral frozen while saturated");
    assert_eq!(rate[1], 0.0, "knee error is zero");
}

#[test]
fn cascades_start_on_their_motor_reference() {
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    let r = reference.sample(1.0);
    let law = CtSmc::paper();
    let y = plant.state_on(&r.q, &r.qd);
    let x = law.consistent_start(1.0, &y, &nalgebra::SVector::zeros(), &r);
    let j = law.motor_reference(&x, &r);
    assert!((x[4] - j[0].d[0]).abs() < 1e-15 && (x[7] - j[1].d[1]).abs() < 1e-12);
    assert_eq!(&x.as_slice()[..4], &y.as_slice()[..4]);
}

/// ROS2 on the continuous-time CT-SMC loop converges to a tiny-step RK4 solution.
#[test]
fn ros2_converges_to_tiny_step_rk4_on_the_stiff_cascade() {
    use exo_core::sim::{simulate_continuous, Ros2};
    let plant = SeaLeg::paper();
    let law = CtSmc::paper();
    let reference = GaitReference::paper().build().unwrap();
    let r0 = reference.sample(0.0);
    // start off the reference so the stiff motor mode is excited (inside the boundary layer,
    // where the law is smooth: convergence orders need a smooth right-hand side)
    let mut x0 = law.consistent_start(0.0, &plant.state_on(&r0.q, &r0.qd), &SVector::zeros(), &r0);
    x0[0] += 1e-5;
    x0[6] += 0.05;
    let duration = 0.05;
    let run = |dt: f64, ros2: bool| -> Vec<f64> {
        let config = SimConfig {
            log_every: (1e-2 / dt).round() as usize,
            ..SimConfig::new(duration, dt)
        };
        let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 18, 2, 10);
        let limit = Vector2::repeat(1e6);
        if ros2 {
            simulate_continuous::<_, _, _, _, 8, 10, 2, 18>(
                &plant,
                &law,
                &reference,
                &mut Ros2::<18>::new(),
                &x0,
                &limit,
                &config,
                &mut log,
            )
            .unwrap();
        } else {
            simulate_continuous::<_, _, _, _, 8, 10, 2, 18>(
                &plant, &law, &reference, &mut Rk4, &x0, &limit, &config, &mut log,
            )
            .unwrap();
        }
        log.x
    };
    let truth = run(2e-6, false);
    let mut errors = Vec::new();
    for dt in [1e-4, 5e-5, 2.5e-5] {
        let x = run(dt, true);
        let err = x
            .iter()
            .zip(truth.iter())
            .enumerate()
            .filter(|(i, _)| i % 18 < 2)
            .map(|(_, (a, b))| (a - b).abs())
            .fold(0.0, f64::max);
        errors.push(err);
    }
    assert!(errors[2] < 1e-6, "{errors:?}");
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
}
