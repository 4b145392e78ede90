//! The admittance loop on any arm (`interaction::AdmittanceLoop`): a sensed force moves the
//! arm's task point to the admittance's equilibrium, or at the damper's speed without
//! stiffness; bad settings name the argument.
#![allow(clippy::unwrap_used)]

use exo_core::control::ArmPdGravity;
use exo_core::interaction::{AdmittanceLoop, AdmittanceSettings, Damping};
use exo_core::model::{DhConvention, DhLink, SerialArm, SerialArmParams};
use nalgebra::{Matrix3, SVector, Vector2, Vector3};

/// A planar two-link arm in the base X-Y plane (modified DH, joint axes z, gravity -y).
fn planar_arm() -> SerialArm<2> {
    let link = |a: f64, m: f64, lc: f64| DhLink {
        a,
        alpha: 0.0,
        d: 0.0,
        offset: 0.0,
        mass: m,
        com: Vector3::new(lc, 0.0, 0.0),
        inertia: Matrix3::from_diagonal_element(0.02),
    };
    let rows = [link(0.0, 2.0, 0.2), link(0.4, 1.5, 0.15)];
    SerialArm::new(SerialArmParams::from_dh(
        &rows,
        DhConvention::Modified,
        Vector3::new(0.0, -9.81, 0.0),
        Vector3::new(0.35, 0.0, 0.0),
    ))
    .unwrap()
}

fn settings(stiffness: f64) -> AdmittanceSettings<2> {
    AdmittanceSettings {
        mass: Vector2::repeat(2.0),
        damping: Damping::Constant(Vector2::repeat(40.0)),
        stiffness: Vector2::repeat(stiffness),
        clik_gain: 1000.0,
        period: 1e-3,
        q0: SVector::<f64, 2>::new(-0.9, 1.2),
    }
}

type Loop = AdmittanceLoop<2, 4, ArmPdGravity<2>>;

fn admittance_loop(stiffness: f64) -> Loop {
    let arm = planar_arm();
    let pd = ArmPdGravity::new(SVector::repeat(400.0), SVector::repeat(40.0), arm, 80.0).unwrap();
    AdmittanceLoop::new(arm, pd, settings(stiffness)).unwrap()
}

/// Runs the loop on the arm (RK4, torque held over each 1 ms period) for `seconds` under the
/// sensed force `force`, the arm starting at rest at `q0`; returns the final joint state.
fn run(l: &mut Loop, force: Vector2<f64>, seconds: f64) -> (SVector<f64, 2>, SVector<f64, 2>) {
    let arm = planar_arm();
    let h = 1e-3;
    let (mut q, mut qd) = (settings(0.0).q0, SVector::<f64, 2>::zeros());
    let f = |q: &SVector<f64, 2>, qd: &SVector<f64, 2>, tau: &SVector<f64, 2>| {
        (*qd, arm.forward_dynamics(q, qd, tau).unwrap())
    };
    for k in 0..(seconds / h).round() as usize {
        let tau = l.step(k as f64 * h, &q, &qd, &force);
        let (a1, b1) = f(&q, &qd, &tau);
        let (a2, b2) = f(&(q + a1 * (h / 2.0)), &(qd + b1 * (h / 2.0)), &tau);
        let (a3, b3) = f(&(q + a2 * (h / 2.0)), &(qd + b2 * (h / 2.0)), &tau);
        let (a4, b4) = f(&(q + a3 * h), &(qd + b3 * h), &tau);
        q += (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0);
        qd += (b1 + b2 * 2.0 + b3 * 2.0 + b4) * (h / 6.0);
    }
    (q, qd)
}

fn task_point(q: &SVector<f64, 2>) -> Vector2<f64> {
    let (p, _) = planar_arm().forward_kinematics(q);
    Vector2::new(p[0], p[1])
}

/// With stiffness `K_x`, a constant sensed force `F` settles the admittance at `x_d + F / K_x`
/// (critically damped: `M = 2`, `B = 40`, `K = 200`), and the CLIK and PD+G bring the task point
/// there.
#[test]
fn a_sensed_force_moves_the_task_point_to_the_admittance_equilibrium() {
    let mut l = admittance_loop(200.0);
    let start = task_point(&settings(0.0).q0);
    let force = Vector2::new(4.0, -2.0);
    let (q, qd) = run(&mut l, force, 5.0);
    let expected = start + force / 200.0;
    let xc = *l.commanded_position();
    assert!((xc - expected).norm() < 1e-9, "x_c {xc} vs {expected}");
    let reached = task_point(&q);
    assert!(
        (reached - expected).norm() < 1e-5,
        "task point {reached} vs {expected}"
    );
    assert!(qd.norm() < 1e-4, "still moving: {qd}");
    // The loop restarts where it was built.
    l.reset();
    assert_eq!(*l.commanded_position(), start);
}

/// Without stiffness the admittance is a mass-damper: the task point moves at `F / B`.
#[test]
fn without_stiffness_the_task_point_moves_at_the_damper_speed() {
    let l = admittance_loop(0.0);
    // Towards the base (the start is at 0.62 m of a 0.75 m reach).
    let force = Vector2::new(-3.0, 1.0);
    let (q0, q1) = (
        run(&mut l.clone(), force, 1.5).0,
        run(&mut l.clone(), force, 1.6).0,
    );
    let speed = (task_point(&q1) - task_point(&q0)) / 0.1;
    let expected = force / 40.0;
    // The CLIK's and PD+G's lags change with the pose along the path: within 1 % of the
    // speed (measured 0.4 %).
    assert!(
        (speed - expected).norm() < 1e-2 * expected.norm(),
        "{speed} vs {expected}"
    );
}

#[test]
fn bad_settings_name_the_argument() {
    let arm = planar_arm();
    let pd = ArmPdGravity::new(SVector::repeat(400.0), SVector::repeat(40.0), arm, 80.0).unwrap();
    let mut s = settings(-1.0);
    let e = AdmittanceLoop::<2, 4, _>::new(arm, pd, s).unwrap_err();
    assert!(e.to_string().contains("stiffness"), "{e}");
    s = settings(0.0);
    s.period = 0.0;
    let e = AdmittanceLoop::<2, 4, _>::new(arm, pd, s).unwrap_err();
    assert!(e.to_string().contains("period"), "{e}");
    s = settings(0.0);
    s.mass[1] = 0.0;
    let e = AdmittanceLoop::<2, 4, _>::new(arm, pd, s).unwrap_err();
    assert!(e.to_string().contains("mass"), "{e}");
    s = settings(0.0);
    s.clik_gain = f64::NAN;
    let e = AdmittanceLoop::<2, 4, _>::new(arm, pd, s).unwrap_err();
    assert!(e.to_string().contains("clik_gain"), "{e}");
    let l = AdmittanceLoop::<2, 4, _>::new(arm, pd, settings(0.0)).unwrap();
    let e = l
        .with_rest_point(Vector2::new(f64::INFINITY, 0.0))
        .unwrap_err();
    assert!(e.to_string().contains("rest_point"), "{e}");
}
