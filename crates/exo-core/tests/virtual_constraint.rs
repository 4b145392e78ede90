//! Paper 000's virtual constraints, eq. (5)-(8): Bezier derivatives, outputs, the manifold.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::reference::{
    Bezier, ConstrainedMotion, PhaseMove, PhaseSample, PhaseSchedule, ReferenceSignal,
    VirtualConstraints,
};
use nalgebra::{Matrix2x6, Vector2};

mod support;

fn constraints() -> VirtualConstraints<2, 6> {
    let hip = [1.57, 2.0, 1.9, 1.0, 0.3, 0.0];
    let mut c = Matrix2x6::zeros();
    for (k, v) in hip.iter().enumerate() {
        c[(1, k)] = *v;
    }
    VirtualConstraints::new(
        Vector2::new(1.0, 0.0),
        (-std::f64::consts::FRAC_PI_2, 0.0),
        0,
        c,
    )
    .unwrap()
}

#[test]
fn bezier_derivatives_match_finite_differences_and_endpoints_interpolate() {
    let b = Bezier {
        coefficients: [0.3, -1.0, 2.0, 0.5, 1.5],
    };
    assert!((b.evaluate(0.0).0 - 0.3).abs() < 1e-15);
    assert!((b.evaluate(1.0).0 - 1.5).abs() < 1e-15);
    for i in 0..=20 {
        let w = -0.1 + 1.2 * i as f64 / 20.0;
        let h = 1e-6;
        let (_, d1, d2) = b.evaluate(w);
        let fd1 = (b.evaluate(w + h).0 - b.evaluate(w - h).0) / (2.0 * h);
        let fd2 = (b.evaluate(w + h).1 - b.evaluate(w - h).1) / (2.0 * h);
        assert!((fd1 - d1).abs() < 1e-7 && (fd2 - d2).abs() < 1e-6);
    }
}

#[test]
fn outputs_vanish_on_the_manifold_and_their_derivatives_are_consistent() {
    let vc = constraints();
    let schedule = PhaseSchedule::new(&[PhaseMove {
        start: 0.5,
        duration: 3.0,
        from: -std::f64::consts::FRAC_PI_2,
        to: 0.0,
    }])
    .unwrap();
    let motion = ConstrainedMotion {
        constraints: vc,
        schedule,
    };
    let dt = 1e-5;
    for i in 0..40 {
        let t = 0.1 * i as f64;
        let r = schedule.sample(t);
        let s = motion.sample(t);
        let out = vc.outputs(&s.q, &s.qd, &r);
        assert!(out.y.norm() < 1e-12 && out.y_dot.norm() < 1e-12, "{out:?}");
        // y'' = J theta'' + drift vanishes along the manifold.
        assert!((out.jacobian * s.qdd + out.drift).norm() < 1e-9);
        // The desired motion's derivatives by finite differences.
        let (sp, sm) = (motion.sample(t + dt), motion.sample(t - dt));
        assert!(((sp.q - sm.q) / (2.0 * dt) - s.qd).norm() < 1e-6);
        assert!(((sp.qd - sm.qd) / (2.0 * dt) - s.qdd).norm() < 1e-4);
    }
    // Off the manifold: the Jacobian and y' by finite differences.
    let q = Vector2::new(-0.9, 1.3);
    let qd = Vector2::new(0.4, -0.6);
    let r = PhaseSample {
        rho: -0.8,
        rho_dot: 0.3,
        rho_ddot: 0.1,
    };
    let out = vc.outputs(&q, &qd, &r);
    for k in 0..2 {
        let col = support::partial(&q, k, 1e-6, |q| vc.outputs(q, &qd, &r).y);
        assert!((col - out.jacobian.column(k)).norm() < 1e-8);
    }
    // y' is the time derivative of y along q' and the phase's rho' (both outputs, an error of
    // either sign fails): a central difference in time.
    let h = 1e-6;
    let at = |s: f64| {
        let rs = PhaseSample {
            rho: r.rho + s * r.rho_dot,
            ..r
        };
        vc.outputs(&(q + qd * s), &qd, &rs).y
    };
    let fd = (at(h) - at(-h)) / (2.0 * h);
    assert!(
        (out.y_dot - fd).abs().max() < 1e-8,
        "y' {} vs {fd}",
        out.y_dot
    );
}

#[test]
fn schedule_is_rest_to_rest_and_rejects_bad_moves() {
    let s = PhaseSchedule::new(&[
        PhaseMove {
            start: 0.0,
            duration: 2.0,
            from: -1.0,
            to: 0.0,
        },
        PhaseMove {
            start: 3.0,
            duration: 2.0,
            from: 0.0,
            to: -1.0,
        },
    ])
    .unwrap();
    assert_eq!(s.sample(-1.0).rho, -1.0);
    assert!((s.sample(1.0).rho + 0.5).abs() < 1e-15);
    assert_eq!(s.sample(2.5).rho, 0.0);
    assert_eq!(s.sample(9.0).rho, -1.0);
    for t in [0.0, 2.0, 3.0, 5.0] {
        let p = s.sample(t);
        assert!(p.rho_dot.abs() < 1e-12 && p.rho_ddot.abs() < 1e-12);
    }
    assert!(PhaseSchedule::new(&[]).is_err());
    let bad = PhaseMove {
        start: 0.0,
        duration: 0.0,
        from: 0.0,
        to: 1.0,
    };
    assert_eq!(PhaseSchedule::new(&[bad]).unwrap_err().argument(), "moves");
}
