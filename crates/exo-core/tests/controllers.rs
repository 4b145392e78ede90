//! Paper 001's laws: derivatives fed forward, presets, saturation, reset, internal states.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::cascade::Pair;
use exo_core::control::{
    sampled, BacksteppingSuperTwisting, ContinuousController, Controller, CtSmc, CtSuperTwisting,
    Pid,
};
use exo_core::model::Plant;
use exo_core::prelude::*;
use exo_core::reference::JointTrajectory;
use nalgebra::{SVector, Vector2};

mod support;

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

/// The jets of a law's virtual motor reference agree with the finite difference of its value
/// (first derivative, to 1e-5 relative) and of its first derivative (second, 1e-4) along the
/// closed-loop flow, at three instants of the gait.
fn motor_reference_matches_the_flow(
    motor_reference: impl Fn(&SVector<f64, 8>, &JointTrajectory<2>) -> Pair,
) {
    let plant = SeaLeg::paper();
    let reference = GaitReference::paper().build().unwrap();
    for t in [0.3, 1.7, 4.4] {
        let r = reference.sample(t);
        let x = state_near(&plant, &r);
        let tau = Vector2::new(1.0, -0.5);
        let jets = motor_reference(&x, &r);
        let d1 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = motor_reference(xx, &reference.sample(tt));
            [j[0].d[0], j[1].d[0]]
        });
        let d2 = flow_derivative(&plant, &reference, t, &x, &tau, |tt, xx| {
            let j = motor_reference(xx, &reference.sample(tt));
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
fn ct_smc_motor_reference_derivatives_are_consistent_with_the_flow() {
    let law = CtSmc::new(
        exo_core::control::CtSmcGains {
            phi: 10.0,
            ..exo_core::control::CtSmcGains::paper()
        },
        SeaLeg::paper(),
        50.0,
    )
    .unwrap();
    motor_reference_matches_the_flow(|x, r| law.motor_reference(x, r));
}

#[test]
fn backstepping_motor_reference_derivatives_are_consistent_with_the_flow() {
    let law = BacksteppingSuperTwisting::paper();
    motor_reference_matches_the_flow(|x, r| law.motor_reference(x, r));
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

/// A reference that holds one posture.
struct Still(JointTrajectory<2>);
impl ReferenceSignal for Still {
    type Sample = JointTrajectory<2>;
    fn sample(&self, _t: f64) -> JointTrajectory<2> {
        self.0
    }
}

/// Gains with which PID is locally stable on the Table 2 leg (the paper's are not, A7): the
/// closed loop's largest real part at t = 0 is -0.088 rad/s.
fn stable_pid() -> Pid {
    Pid::new(
        exo_core::control::PidGains {
            kp: Vector2::new(50.0, 5.0),
            ki: Vector2::new(5.0, 1.0),
            kd: Vector2::new(0.3, 0.0),
        },
        50.0,
    )
    .unwrap()
}

fn run_sampled<R: ReferenceSignal<Sample = JointTrajectory<2>>>(
    law: Pid,
    reference: &R,
    x0: &SVector<f64, 8>,
    duration: f64,
) -> TrajectoryLog {
    let plant = SeaLeg::paper();
    let config = SimConfig::new(duration, 1e-3);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 8, 2, 10);
    let s = support::sea_leg_sampled(&plant, &mut sampled(law), reference, x0, &config, &mut log)
        .unwrap();
    assert_eq!(s.status, RunStatus::Completed);
    log
}

#[test]
fn pid_evaluates_eq_11_12() {
    // u = Kp e + Kd e' + Ki xi, xi' = e (unsaturated), on every joint.
    let law = stable_pid();
    let plant = SeaLeg::paper();
    let r = JointTrajectory::hold(Vector2::new(-1.0, -0.4));
    let y = plant.state_on(&Vector2::new(-1.03, -0.35), &Vector2::new(0.2, -0.1));
    let xi = Vector2::new(0.3, -0.7);
    let (u, rate) = law.evaluate(0.0, &y, &xi, &r);
    let e = Vector2::new(0.03, -0.05);
    let ed = Vector2::new(-0.2, 0.1);
    let want = Vector2::new(
        50.0 * e[0] + 0.3 * ed[0] + 5.0 * xi[0],
        5.0 * e[1] + 0.0 * ed[1] + 1.0 * xi[1],
    );
    assert!((u - want).abs().max() < 1e-12, "{u} vs {want}");
    assert!((rate - e).abs().max() < 1e-15, "{rate} vs {e}");
}

#[test]
fn pid_holds_a_posture_with_zero_steady_state_error() {
    // No gravity compensation: the integral must supply the gravity torque. Started at rest
    // 0.1 rad off, the error after 100 s is below 1e-4 rad: the slow integral pole is near
    // -Ki / Kp = -0.1 rad/s, so 100 s is ten time constants (a P+D law alone would keep
    // G(q) / Kp, about 0.05 rad at the hip).
    let plant = SeaLeg::paper();
    let q = Vector2::new(-1.2, -0.3);
    let hold = Still(JointTrajectory::hold(q));
    let x0 = plant.state_on(&(q + Vector2::new(0.1, -0.1)), &Vector2::zeros());
    let log = run_sampled(stable_pid(), &hold, &x0, 100.0);
    let k = log.rows() - 1;
    let err = Vector2::new(log.x[k * 8] - q[0], log.x[k * 8 + 1] - q[1]);
    assert!(err.abs().max() < 1e-4, "final error {err}");
    let pd = Pid::new(
        exo_core::control::PidGains {
            ki: Vector2::zeros(),
            ..*stable_pid().gains()
        },
        50.0,
    )
    .unwrap();
    let log = run_sampled(pd, &hold, &x0, 100.0);
    let hip = (log.x[k * 8] - q[0]).abs();
    assert!(
        hip > 1e-2,
        "without the integral the hip keeps an offset: {hip}"
    );
}

#[test]
fn pid_tracks_the_gait_with_stable_gains() {
    // Two 6.2 s cycles from the reference at 1 kHz. Regression values (commit 9c6d4c8): RMS
    // error 0.029 / 0.032 rad (hip / knee) in cycle 1, 0.024 / 0.018 in cycle 2, peak 0.077
    // rad. Asserted: below 0.05 rad RMS, below 0.1 rad peak, and no growth cycle to cycle.
    let (_, gait, x0) = support::leg_on_gait();
    let log = run_sampled(stable_pid(), &gait, &x0, 12.4);
    let n = 6200;
    let rms = |from: usize, to: usize, i: usize| {
        let s: f64 = (from..to)
            .map(|k| (log.x[k * 8 + i] - log.r[k * 10 + i]).powi(2))
            .sum();
        (s / (to - from) as f64).sqrt()
    };
    let mut peak: f64 = 0.0;
    for k in 0..log.rows() {
        for i in 0..2 {
            peak = peak.max((log.x[k * 8 + i] - log.r[k * 10 + i]).abs());
        }
    }
    for i in 0..2 {
        let (c1, c2) = (rms(0, n, i), rms(n, 2 * n, i));
        assert!(c1 < 0.05 && c2 < 0.05, "joint {i}: {c1} {c2}");
        assert!(c2 <= c1, "joint {i}: error grows, {c1} -> {c2}");
    }
    assert!(peak < 0.1, "peak error {peak}");
}

#[test]
fn backstepping_super_twisting_tracks_in_continuous_time() {
    // The cascade in continuous time (ROS2, 0.1 ms), where its stiff motor loop is resolved:
    // over 1 s from a consistent start the link error stays below 1e-5 rad (measured 2.1e-7
    // at commit 9c6d4c8). Sampled at 1 kHz the same law diverges (the Python suite's
    // test_sampled_linearisation_shows_why_a_1khz_motor_loop_fails).
    let law = BacksteppingSuperTwisting::paper();
    let (s, log) = support::cascade_from_consistent_start(&law, &SimConfig::new(1.0, 1e-4));
    assert_eq!(s.status, RunStatus::Completed);
    let mut peak: f64 = 0.0;
    for k in 0..log.rows() {
        for i in 0..2 {
            peak = peak.max((log.x[k * 18 + i] - log.r[k * 10 + i]).abs());
        }
    }
    assert!(peak < 1e-5, "peak link error {peak}");
}

#[test]
fn ct_super_twisting_integral_state_follows_minus_k2_sign_s() {
    // Eq. (30)'s integral term z' = -K_2 sign(s), s = e' + Lambda e (e = q - q_r) per joint,
    // for either sign of s.
    let law = CtSuperTwisting::paper();
    let (plant, r) = support::leg_and_gait_at(0.8);
    let g = *law.gains();
    for (dq, dqd) in [
        (Vector2::new(0.01, -0.02), Vector2::new(0.1, 0.3)),
        (Vector2::new(-0.02, 0.01), Vector2::new(-0.4, -0.2)),
    ] {
        let y = plant.state_on(&(r.q + dq), &(r.qd + dqd));
        let z = Vector2::new(0.2, -0.1);
        // The law's own states come first in its internal state vector (then the
        // realisation's, left at zero: they do not enter z').
        let mut xc = SVector::zeros();
        xc[0] = z[0];
        xc[1] = z[1];
        let (_, zdot) = law.evaluate(0.8, &y, &xc, &r);
        // motor_reference returns (q_m^des jets, z'), the same z' the law integrates.
        let (_, zdot_reference) = law.motor_reference(&y, &z, &r);
        for i in 0..2 {
            let s_i = dqd[i] + g.lambda[i] * dq[i];
            assert_eq!(zdot[i], -g.k2[i] * s_i.signum(), "z'[{i}], s = {s_i}");
            assert_eq!(zdot_reference[i], zdot[i], "motor_reference's z'[{i}]");
        }
    }
}

#[test]
fn pd_gravity_evaluates_eq_5_with_the_gradient_of_the_potential() {
    // tau = Kp e + Kd e' + G(q) - B_m (q_m' - q_r'), G = dU/dq taken here by a central
    // difference of the leg's potential energy (not by the model's gravity()).
    use exo_core::control::PdGravityGains;
    let plant = SeaLeg::paper();
    let gains = PdGravityGains {
        kp: Vector2::new(40.0, 6.0),
        kd: Vector2::new(0.4, 0.1),
        motor_damping: Vector2::new(0.05, 0.02),
    };
    let law = PdGravity::new(gains, plant, 50.0).unwrap();
    let r = JointTrajectory {
        q: Vector2::new(-1.1, -0.4),
        qd: Vector2::new(0.3, -0.2),
        ..JointTrajectory::hold(Vector2::zeros())
    };
    let q = Vector2::new(-1.05, -0.45);
    let qd = Vector2::new(0.1, 0.05);
    let mut y = plant.state_on(&q, &qd);
    y[6] = 0.7; // motor speeds
    y[7] = -0.3;
    let (tau, _) = law.evaluate(0.0, &y, &SVector::zeros(), &r);
    let h = 1e-6;
    let grad = Vector2::from_fn(|i, _| {
        let mut p = q;
        let mut m = q;
        p[i] += h;
        m[i] -= h;
        (plant.potential_energy(&p) - plant.potential_energy(&m)) / (2.0 * h)
    });
    let want = gains.kp.component_mul(&(r.q - q)) + gains.kd.component_mul(&(r.qd - qd)) + grad
        - gains
            .motor_damping
            .component_mul(&(Vector2::new(0.7, -0.3) - r.qd));
    assert!((tau - want).abs().max() < 1e-6, "{tau} vs {want}");
    assert!(grad.abs().max() > 1.0, "gravity matters here: {grad}");
}

#[test]
fn backstepping_super_twisting_integral_term_follows_eq_43() {
    // The integral state's rate is |s_m|^(1/2) sign(s_m), s_m = e_m' + e_m against the motor
    // reference (35), and it enters the torque as -J K_2 integral (eq. (43)).
    let (plant, r) = support::leg_and_gait_at(1.3);
    let law = BacksteppingSuperTwisting::paper();
    // The law's internal states: its own integral first, then the realisation's.
    let zero = SVector::zeros();
    // Near the motor reference (the stiff inner loop saturates far from it).
    let mut y = law.consistent_start(1.3, &plant.state_on(&r.q, &r.qd), &zero, &r);
    y[4] += 1e-7;
    y[7] -= 1e-5;
    let (tau0, rate) = law.evaluate(1.3, &y, &zero, &r);
    let jets = law.motor_reference(&y, &r);
    let j = SeaLegParams::paper().j;
    let k2 = law.gains().k2;
    for i in 0..2 {
        let sm = (y[6 + i] - jets[i].d[1]) + (y[4 + i] - jets[i].d[0]);
        let want = sm.signum() * sm.abs().sqrt();
        assert!(
            (rate[i] - want).abs() < 1e-9,
            "rate[{i}] {} vs {want}",
            rate[i]
        );
        let mut integral = SVector::zeros();
        integral[i] = 1e-3;
        let (tau, _) = law.evaluate(1.3, &y, &integral, &r);
        assert!(
            tau0.abs().max() < 49.0 && tau.abs().max() < 49.0,
            "unsaturated"
        );
        let d = tau - tau0;
        assert!((d[i] + j[i] * k2[i] * 1e-3).abs() < 1e-9 * (j[i] * k2[i]).max(1.0));
        assert_eq!(d[1 - i], 0.0);
    }
}
