//! Paper 000's hybrid plant: the planar chain's dynamics, the muscle model's discretisations
//! and the full FES + motor plant.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use exo_core::model::hybrid::{activation_index, fatigue_index};
use exo_core::model::{JointDynamics, MuscleParams, Plant, SitToStandExo};
use exo_core::papers::p000::posture;
use exo_core::sim::{HeldInput, Integrator, Rk4};
use nalgebra::{SVector, Vector2};

mod support;

fn exo() -> SitToStandExo {
    SitToStandExo::sit_to_stand()
}

fn grid() -> impl Iterator<Item = Vector2<f64>> {
    (0..=12).flat_map(|i| {
        (0..=12).map(move |j| Vector2::new(-2.0 + 0.2 * i as f64, -0.4 + 0.25 * j as f64))
    })
}

#[test]
fn planar_chain_matches_the_closed_form_double_pendulum() {
    let chain = exo().dynamics;
    let [l1, l2] = chain.links;
    for q in grid() {
        let c2 = q[1].cos();
        let m11 = l1.inertia
            + l1.mass * l1.com.powi(2)
            + l2.inertia
            + l2.mass * (l1.length.powi(2) + l2.com.powi(2) + 2.0 * l1.length * l2.com * c2);
        let m12 = l2.inertia + l2.mass * (l2.com.powi(2) + l1.length * l2.com * c2);
        let m22 = l2.inertia + l2.mass * l2.com.powi(2);
        let m = chain.mass_matrix(&q);
        assert!((m[(0, 0)] - m11).abs() < 1e-12 && (m[(0, 1)] - m12).abs() < 1e-12);
        assert!((m[(1, 0)] - m12).abs() < 1e-12 && (m[(1, 1)] - m22).abs() < 1e-12);
        // Upward-vertical angles: U = g (m1 c1 cos phi1 + m2 (l1 cos phi1 + c2 cos phi2)).
        let (p1, p2) = (q[0], q[0] + q[1]);
        let g = chain.gravity;
        let g2 = -l2.mass * g * l2.com * p2.sin();
        let g1 = -(l1.mass * l1.com + l2.mass * l1.length) * g * p1.sin() + g2;
        let gv = chain.gravity(&q);
        assert!((gv[0] - g1).abs() < 1e-10 && (gv[1] - g2).abs() < 1e-10);
        let qd = Vector2::new(0.7, -1.3);
        let h = -l2.mass * l1.length * l2.com * q[1].sin();
        let c = Vector2::new(
            h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            -h * qd[0] * qd[0],
        );
        let cv = chain.coriolis(&q, &qd);
        assert!((cv - c).norm() < 1e-10, "{cv:?} vs {c:?}");
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential_energy() {
    let chain = exo().dynamics;
    for q in grid() {
        let g = chain.gravity(&q);
        for k in 0..2 {
            let fd = support::partial(&q, k, 1e-6, |q| chain.potential_energy(q));
            assert!((fd - g[k]).abs() < 1e-6, "{fd} vs {}", g[k]);
        }
    }
}

#[test]
fn unforced_chain_conserves_energy() {
    // Passive moments and muscles off, no motor: only the rigid chain moves.
    let mut plant = exo();
    for p in &mut plant.passive {
        p.damping = 0.0;
        p.lower.1 = 0.0;
        p.upper.1 = 0.0;
    }
    let q0 = Vector2::new(-1.2, 0.9);
    let x0: SVector<f64, 12> = plant.state(&q0, &Vector2::new(0.3, -0.2), 0.0, 1.0);
    let energy = |x: &SVector<f64, 12>| {
        let (q, qd) = plant.joints(x);
        plant.dynamics.kinetic_energy(&q, &qd) + plant.dynamics.potential_energy(&q)
    };
    let e0 = energy(&x0);
    let mut x = x0;
    let mut rk4 = Rk4;
    let u = SVector::<f64, 6>::zeros();
    for k in 0..5000 {
        let sys = HeldInput { plant: &plant, u };
        x = rk4.step(&sys, k as f64 * 1e-4, &x, 1e-4);
    }
    assert!(
        (energy(&x) - e0).abs() < 1e-6 * e0.abs().max(1.0),
        "{} vs {e0}",
        energy(&x)
    );
}

#[test]
fn fatigue_step_is_exact_for_held_activation_and_its_derivatives_match() {
    let m = exo().muscles[0][0];
    for &(mu, a) in &[(1.0, 0.0), (0.8, 0.5), (0.3, 1.0), (0.25, 0.1)] {
        let dt = 0.05;
        let (next, d_mu, d_a) = m.fatigue_step(mu, a, dt);
        // Reference: RK4 on the fatigue ODE with 1000 substeps.
        let mut y = mu;
        let h = dt / 1000.0;
        for _ in 0..1000 {
            let k1 = m.fatigue_rate(y, a);
            let k2 = m.fatigue_rate(y + 0.5 * h * k1, a);
            let k3 = m.fatigue_rate(y + 0.5 * h * k2, a);
            let k4 = m.fatigue_rate(y + h * k3, a);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        assert!((next - y).abs() < 1e-13, "{next} vs {y}");
        let e = 1e-6;
        let fd_mu = (m.fatigue_step(mu + e, a, dt).0 - m.fatigue_step(mu - e, a, dt).0) / (2.0 * e);
        let fd_a = (m.fatigue_step(mu, a + e, dt).0 - m.fatigue_step(mu, a - e, dt).0) / (2.0 * e);
        assert!((fd_mu - d_mu).abs() < 1e-8 && (fd_a - d_a).abs() < 1e-8);
    }
}

#[test]
fn activation_step_is_the_exact_zero_order_hold_and_stays_in_range() {
    let m: MuscleParams = exo().muscles[1][0];
    // Steps longer than T_a: explicit Euler would overshoot below zero, the exact step cannot.
    for &dt in &[0.01, 0.1, 0.5, 2.0] {
        let next = m.activation_step(1.0, 0.0, dt);
        assert!((0.0..=1.0).contains(&next));
        assert!((next - (-dt / m.t_activation).exp()).abs() < 1e-15);
    }
}

#[test]
fn fatigue_stays_within_its_bounds_under_full_stimulation_and_recovers_at_rest() {
    let plant = exo();
    let q = posture::standing();
    let mut x: SVector<f64, 12> = plant.state(&q, &Vector2::zeros(), 0.0, 1.0);
    let mut u = SVector::<f64, 6>::zeros();
    for m in 0..4 {
        u[m] = 1.0;
    }
    // Hold the joints: only the muscle states evolve (they do not depend on the joints).
    let mut rk4 = Rk4;
    for k in 0..3000 {
        let sys = HeldInput { plant: &plant, u };
        x = rk4.step(&sys, k as f64 * 0.1, &x, 0.1);
        x[0] = q[0];
        x[1] = q[1];
        x[2] = 0.0;
        x[3] = 0.0;
        for m in 0..4 {
            let mu = x[fatigue_index(2, m)];
            assert!((0.2 - 1e-12..=1.0).contains(&mu), "mu {mu}");
        }
    }
    assert!((x[fatigue_index(2, 0)] - 0.2).abs() < 1e-3);
    assert!((x[activation_index(2, 0)] - 1.0).abs() < 1e-9);
    u.fill(0.0);
    for k in 0..3000 {
        let sys = HeldInput { plant: &plant, u };
        x = rk4.step(&sys, k as f64 * 0.1, &x, 0.1);
    }
    assert!(x[fatigue_index(2, 0)] > 0.99);
}

#[test]
fn fes_torque_is_signed_by_muscle_direction_and_motor_is_saturated() {
    let plant = exo();
    let q = Vector2::new(-1.0, 1.0);
    let mut x: SVector<f64, 12> = plant.state(&q, &Vector2::zeros(), 0.0, 1.0);
    x[activation_index(2, 0)] = 1.0; // knee extensor
    x[activation_index(2, 2)] = 1.0; // hip extensor
    let tau = plant.fes_torque(&x);
    assert!(tau[0] > 0.0 && tau[1] < 0.0, "{tau:?}");
    let knee = plant.muscles[0][0];
    assert!((tau[0] - knee.torque_gain(q[0], 0.0)).abs() < 1e-12);
    let u = SVector::<f64, 6>::from([0.0, 0.0, 0.0, 0.0, 1e4, -1e4]);
    let tm = plant.motor_torque(&u);
    assert_eq!(
        tm,
        plant.motor_limit.component_mul(&Vector2::new(1.0, -1.0))
    );
    let dx = <SitToStandExo as Plant<12, 6>>::derivative(&plant, 0.0, &x, &u);
    assert!(dx.iter().all(|v| v.is_finite()));
}

#[test]
fn plant_derivative_allocates_nothing_and_survives_extreme_finite_input() {
    let plant = exo();
    let x: SVector<f64, 12> = plant.state(&posture::seat_off(), &Vector2::new(1.0, -2.0), 0.4, 0.7);
    let u = SVector::<f64, 6>::from([0.5, 0.1, 1.0, 0.0, 80.0, -20.0]);
    let (n, dx) =
        common::allocations(|| <SitToStandExo as Plant<12, 6>>::derivative(&plant, 0.0, &x, &u));
    assert_eq!(n, 0);
    assert!(dx.iter().all(|v| v.is_finite()));
    // Far past the joint limits, huge speeds and commands: finite, no panic.
    let wild: SVector<f64, 12> = plant.state(
        &Vector2::new(40.0, -40.0),
        &Vector2::new(1e6, -1e6),
        2.0,
        -3.0,
    );
    let u = SVector::<f64, 6>::from([1e9, -1e9, 5.0, -5.0, 1e12, -1e12]);
    let dx = <SitToStandExo as Plant<12, 6>>::derivative(&plant, 0.0, &wild, &u);
    assert!(dx.iter().all(|v| v.is_finite()), "{dx:?}");
}

#[test]
fn the_disturbance_torque_enters_the_joint_dynamics() {
    let calm = exo();
    let mut disturbed = exo();
    disturbed.disturbance_amplitude = Vector2::new(5.0, -3.0);
    disturbed.disturbance_frequency = Vector2::new(0.25, 0.25);
    let x: SVector<f64, 12> = calm.state(&Vector2::new(-1.0, 1.2), &Vector2::zeros(), 0.2, 0.9);
    let u = SVector::<f64, 6>::zeros();
    // At t = 1 s, sin(2 pi 0.25) = 1: the disturbance is the amplitude itself.
    let d0 = <SitToStandExo as Plant<12, 6>>::derivative(&calm, 1.0, &x, &u);
    let d1 = <SitToStandExo as Plant<12, 6>>::derivative(&disturbed, 1.0, &x, &u);
    let m = calm.dynamics.mass_matrix(&Vector2::new(-1.0, 1.2));
    let expected = m.lu().solve(&Vector2::new(5.0, -3.0)).unwrap();
    let got = Vector2::new(d1[2] - d0[2], d1[3] - d0[3]);
    assert!((got - expected).norm() < 1e-9, "{got:?} vs {expected:?}");
    // At t = 0 it vanishes.
    assert_eq!(
        <SitToStandExo as Plant<12, 6>>::derivative(&disturbed, 0.0, &x, &u),
        <SitToStandExo as Plant<12, 6>>::derivative(&calm, 0.0, &x, &u)
    );
}

#[test]
fn power_balance_with_fes_motor_damping_and_soft_limits_on() {
    // E = kinetic + gravity potential + the soft limits' potential
    // V_p = k_lo s exp(-(theta - theta_lo) / s) + k_hi s exp((theta - theta_hi) / s), so that
    // dE/dt along the plant's flow must be theta' . (tau_FES + tau_M + d(t)) - b theta'^2:
    // every torque of eq. (2) enters with its sign, checked against the mechanics alone.
    let mut plant = exo();
    plant.disturbance_amplitude = Vector2::new(4.0, -2.5);
    plant.disturbance_frequency = Vector2::new(0.3, 0.7);
    let t = 0.4;
    let passive = plant.passive;
    let energy = |x: &SVector<f64, 12>| {
        let (q, qd) = plant.joints(x);
        let limits: f64 = (0..2)
            .map(|i| {
                let p = passive[i];
                p.lower.1 * p.scale * (-(q[i] - p.lower.0) / p.scale).exp()
                    + p.upper.1 * p.scale * ((q[i] - p.upper.0) / p.scale).exp()
            })
            .sum();
        plant.dynamics.kinetic_energy(&q, &qd) + plant.dynamics.potential_energy(&q) + limits
    };
    // Near both soft limits (so their moments are not negligible) and mid-range.
    let postures = [
        (Vector2::new(-2.05, 2.45), Vector2::new(0.8, -1.1)),
        (Vector2::new(0.05, -0.25), Vector2::new(-0.6, 0.9)),
        (Vector2::new(-1.0, 1.0), Vector2::new(1.3, 0.4)),
    ];
    for (q, qd) in postures {
        let mut x: SVector<f64, 12> = plant.state(&q, &qd, 0.0, 1.0);
        // Every muscle active and part-fatigued; both motors on.
        for m in 0..4 {
            x[activation_index(2, m)] = 0.2 + 0.15 * m as f64;
            x[fatigue_index(2, m)] = 0.9 - 0.1 * m as f64;
        }
        let u = SVector::<f64, 6>::from([0.3, 0.1, 0.6, 0.2, 25.0, -12.0]);
        let xdot = <SitToStandExo as Plant<12, 6>>::derivative(&plant, t, &x, &u);
        let h = 1e-7;
        let de = (energy(&(x + xdot * h)) - energy(&(x - xdot * h))) / (2.0 * h);
        // The FES torque from eq. (1)'s muscle model written out per muscle.
        let fes = Vector2::from_fn(|i, _| {
            (0..2)
                .map(|side| {
                    let m = plant.muscles[i][side];
                    m.direction
                        * x[fatigue_index(2, 2 * i + side)]
                        * x[activation_index(2, 2 * i + side)]
                        * m.torque_gain(q[i], qd[i])
                })
                .sum::<f64>()
        });
        let motor = Vector2::new(25.0, -12.0);
        let d = Vector2::from_fn(|i, _| {
            plant.disturbance_amplitude[i]
                * (std::f64::consts::TAU * plant.disturbance_frequency[i] * t).sin()
        });
        let damping = Vector2::from_fn(|i, _| passive[i].damping * qd[i] * qd[i]);
        let expected = qd.dot(&(fes + motor + d)) - damping.sum();
        assert!(fes.abs().min() > 0.1, "FES torque on both joints: {fes:?}");
        assert!(
            (de - expected).abs() < 1e-5 * expected.abs().max(1.0),
            "q {q:?}: dE/dt {de} vs {expected}"
        );
    }
}
