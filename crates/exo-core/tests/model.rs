//! The SEA leg model: structural properties of eq. (1)-(4).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::model::sea_leg::{join, split};
use exo_core::prelude::*;
use exo_core::sim::{HeldInput, Integrator};
use nalgebra::{Matrix2, Vector2};

mod support;

fn grid() -> impl Iterator<Item = Vector2<f64>> {
    // Table 2's range of motion: hip -1/4 .. pi/2 rad, knee 0 .. 2 rad; in the model's
    // convention the knee spans both signs, so test the full circle for it.
    (0..=20).flat_map(|i| {
        (0..=40).map(move |j| {
            Vector2::new(
                -0.25 - std::f64::consts::FRAC_PI_2 + i as f64 * 0.1,
                -3.2 + j as f64 * 0.16,
            )
        })
    })
}

fn plants() -> [SeaLeg; 2] {
    [
        SeaLeg::paper(),
        SeaLeg::new(SeaLegParams::paper_with_human()).unwrap(),
    ]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_over_range_of_motion() {
    for plant in plants() {
        for q in grid() {
            let m = plant.mass_matrix(&q);
            assert_eq!(m[(0, 1)], m[(1, 0)]);
            assert!(m[(0, 0)] > 0.0);
            assert!(
                m.determinant() > 1e-6,
                "det M = {} at {q:?}",
                m.determinant()
            );
            let eig = m.symmetric_eigenvalues();
            assert!(eig.min() > 0.0);
        }
    }
}

#[test]
fn mass_matrix_derivative_minus_two_coriolis_is_skew_symmetric() {
    for plant in plants() {
        for q in grid() {
            let qd = Vector2::new(0.7 * q[1].sin() + 0.3, -1.1 * q[0].cos() + 0.2);
            // dM/dt = sum_i dM/dq_i qd_i, by central differences.
            let mut mdot = Matrix2::zeros();
            for i in 0..2 {
                mdot += support::partial(&q, i, 1e-6, |q| plant.mass_matrix(q)) * qd[i];
            }
            let n = mdot - 2.0 * plant.coriolis_matrix(&q, &qd);
            let sym = n + n.transpose();
            assert!(sym.abs().max() < 1e-8, "N + N^T = {sym} at {q:?}");
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    for plant in plants() {
        for q in grid() {
            for i in 0..2 {
                let fd = support::partial(&q, i, 1e-6, |q| plant.potential_energy(q));
                assert!((fd - plant.gravity(&q)[i]).abs() < 1e-7);
            }
        }
    }
}

#[test]
fn energy_is_conserved_without_damping_or_input() {
    let params = SeaLegParams {
        b: Vector2::zeros(),
        ..SeaLegParams::paper()
    };
    let plant = SeaLeg::new(params).unwrap();
    let q = Vector2::new(-1.2, -0.4);
    let qd = Vector2::new(0.5, -0.8);
    let qm = q + Vector2::new(0.05, -0.03);
    let mut x = join(&q, &qd, &qm, &Vector2::new(0.0, 1.0));
    let e0 = plant.energy(&x);
    let dt = 1e-4;
    let sys = HeldInput {
        plant: &plant,
        u: Vector2::zeros(),
    };
    let mut worst: f64 = 0.0;
    for k in 0..100_000 {
        x = Rk4.step(&sys, k as f64 * dt, &x, dt);
        worst = worst.max(((plant.energy(&x) - e0) / e0.abs()).abs());
    }
    assert!(worst < 1e-6, "relative energy drift {worst:e} over 10 s");
}

#[test]
fn power_balance_motor_damping_dissipates() {
    // dE/dt = tau . qm' - qm' B qm' - qe' D qe' : an independent check of the derivative.
    let params = SeaLegParams {
        link_damping: Vector2::new(0.3, 0.1),
        human: Some(exo_core::model::HumanSegments::paper()),
        ..SeaLegParams::paper()
    };
    let plant = SeaLeg::new(params).unwrap();
    let x = join(
        &Vector2::new(-1.3, -0.5),
        &Vector2::new(0.4, -0.9),
        &Vector2::new(-1.25, -0.52),
        &Vector2::new(0.6, 0.2),
    );
    let tau = Vector2::new(3.0, -1.5);
    let xdot = plant.derivative(0.0, &x, &tau);
    let h = 1e-7;
    let de = (plant.energy(&(x + xdot * h)) - plant.energy(&(x - xdot * h))) / (2.0 * h);
    let (_, qd, _, qdm) = split(&x);
    let expected = tau.dot(&qdm)
        - qdm.dot(&params.b.component_mul(&qdm))
        - qd.dot(&params.link_damping.component_mul(&qd));
    assert!((de - expected).abs() < 1e-6, "dE/dt {de} vs {expected}");
}

#[test]
fn state_on_holds_the_links_still_against_gravity() {
    for plant in plants() {
        let q = Vector2::new(-1.3, -0.6);
        let x = plant.state_on(&q, &Vector2::zeros());
        let qdd = plant.link_acceleration(&x);
        assert!(qdd.abs().max() < 1e-12);
    }
}

#[test]
fn invalid_parameters_are_rejected() {
    let bad = SeaLegParams {
        j: Vector2::new(0.0, 0.01),
        ..SeaLegParams::paper()
    };
    assert_eq!(SeaLeg::new(bad).unwrap_err().argument(), "j");
    let bad = SeaLegParams {
        m1: f64::NAN,
        ..SeaLegParams::paper()
    };
    assert_eq!(SeaLeg::new(bad).unwrap_err().argument(), "m1");
    let bad = SeaLegParams {
        i1: 0.0,
        i2: 0.0,
        m1: 0.0,
        ..SeaLegParams::paper()
    };
    assert!(SeaLeg::new(bad).is_err());
}

#[test]
fn generic_equations_agree_with_the_f64_path() {
    use exo_core::math::Jet;
    for plant in plants() {
        for q in grid() {
            let qd = Vector2::new(0.3 - q[1], 0.2 * q[0]);
            let qm = q + Vector2::new(0.02, -0.05);
            let x = join(&q, &qd, &qm, &Vector2::zeros());
            let expected = plant.link_acceleration(&x);
            let got = plant.link_acceleration_of([q[0], q[1]], [qd[0], qd[1]], [qm[0], qm[1]]);
            assert!((got[0] - expected[0]).abs() < 1e-9 * expected[0].abs().max(1.0));
            assert!((got[1] - expected[1]).abs() < 1e-9 * expected[1].abs().max(1.0));
            // rigid_torque(q, qd, qd, qdd) must give back the spring torque that caused qdd
            let tau = plant.rigid_torque([q[0], q[1]], [qd[0], qd[1]], [qd[0], qd[1]], got);
            let spring = plant.spring_torque(&x);
            assert!((tau[0] - spring[0]).abs() < 1e-9 && (tau[1] - spring[1]).abs() < 1e-9);
            // on jets, the value part is the same computation
            let jq = [
                Jet::<3>::new([q[0], qd[0], 0.0]),
                Jet::new([q[1], qd[1], 0.0]),
            ];
            let jqd = [
                Jet::<3>::new([qd[0], got[0], 0.0]),
                Jet::new([qd[1], got[1], 0.0]),
            ];
            let jqm = [
                Jet::<3>::new([qm[0], 0.0, 0.0]),
                Jet::new([qm[1], 0.0, 0.0]),
            ];
            let a = plant.link_acceleration_of(jq, jqd, jqm);
            assert!((a[0].d[0] - got[0]).abs() < 1e-12 * got[0].abs().max(1.0));
        }
    }
}

#[test]
fn jets_give_the_link_jerk_of_a_simulated_motion() {
    use exo_core::math::Jet;
    // q''' from jets of (q, q', q_m) against a finite difference of q'' along the flow.
    let plant = SeaLeg::paper();
    let x = join(
        &Vector2::new(-1.3, -0.4),
        &Vector2::new(0.5, -0.7),
        &Vector2::new(-1.22, -0.38),
        &Vector2::new(0.9, 0.3),
    );
    let tau = Vector2::new(0.0, 0.0);
    let (q, qd, qm, qdm) = split(&x);
    let qdd = plant.link_acceleration(&x);
    let j = |v: f64, d: f64| Jet::<2>::new([v, d]);
    let a = plant.link_acceleration_of(
        [j(q[0], qd[0]), j(q[1], qd[1])],
        [j(qd[0], qdd[0]), j(qd[1], qdd[1])],
        [j(qm[0], qdm[0]), j(qm[1], qdm[1])],
    );
    let h = 1e-6;
    let xd = plant.derivative(0.0, &x, &tau);
    let fd = (plant.link_acceleration(&(x + xd * h)) - plant.link_acceleration(&(x - xd * h)))
        / (2.0 * h);
    assert!(
        (a[0].d[1] - fd[0]).abs() < 1e-5 * fd[0].abs().max(1.0),
        "{:?} {fd}",
        a[0]
    );
    assert!((a[1].d[1] - fd[1]).abs() < 1e-5 * fd[1].abs().max(1.0));
}
