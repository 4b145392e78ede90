//! Paper 000's NN-ILC: learning over repeated sit-to-stand trials under model mismatch.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use exo_core::model::SitToStandExo;
use exo_core::papers::p000::{
    rest, run_ilc_trial, EbSign, NnIlc, NnIlcParams, TrialSpec, DEFAULT_HIP,
};

fn mismatched() -> SitToStandExo {
    let mut p = SitToStandExo::sit_to_stand();
    p.dynamics.links[1].mass *= 1.15;
    p.dynamics.links[1].inertia *= 1.15;
    p.dynamics.links[0].mass *= 1.1;
    for pair in &mut p.muscles {
        for m in pair {
            m.peak_torque *= 0.7;
        }
    }
    p
}

fn controller(params: NnIlcParams, spec: &TrialSpec) -> NnIlc {
    spec.nn_ilc(params).unwrap()
}

/// `params` with a fixed half-and-half split, on the mismatched plant, and a measurement
/// `[q (2), q' (2)]` near the seat (for single steps).
fn half_split(params: NnIlcParams) -> (NnIlc, nalgebra::SVector<f64, 4>) {
    let spec = TrialSpec::new(mismatched());
    let params = NnIlcParams {
        fixed_share: Some([0.5, 0.5]),
        ..params
    };
    let y = nalgebra::SVector::<f64, 4>::from([-1.5, 2.2, 0.1, -0.1]);
    (controller(params, &spec), y)
}

fn rms(log: &exo_core::sim::TrajectoryLog) -> [f64; 2] {
    let n = log.rows();
    let mut acc = [0.0; 2];
    for r in 0..n {
        for (i, a) in acc.iter_mut().enumerate() {
            let e = log.x[r * 12 + i] - log.r[r * 6 + i];
            *a += e * e;
        }
    }
    [(acc[0] / n as f64).sqrt(), (acc[1] / n as f64).sqrt()]
}

fn learning_curve(params: NnIlcParams, trials: usize) -> Vec<[f64; 2]> {
    learning_curve_on(mismatched(), params, trials)
}

fn learning_curve_on(plant: SitToStandExo, params: NnIlcParams, trials: usize) -> Vec<[f64; 2]> {
    let mut spec = TrialSpec::new(plant);
    spec.nominal = SitToStandExo::sit_to_stand();
    spec.hip = DEFAULT_HIP;
    let mut c = controller(params, &spec);
    let mut out = Vec::new();
    for _ in 0..trials {
        let run = run_ilc_trial(&spec, &mut c).unwrap();
        out.push(rms(&run.log));
        let (a, mu) = run.final_muscle_state();
        let (a, mu) = rest(&spec.plant, a, mu, 10.0).unwrap();
        spec.activation = a;
        spec.fatigue = mu;
        c.reset_trial();
    }
    out
}

#[test]
fn learning_reduces_the_error_over_iterations_under_model_mismatch() {
    let curve = learning_curve(NnIlcParams::default(), 10);
    let baseline = learning_curve(
        NnIlcParams {
            learning: false,
            ..NnIlcParams::default()
        },
        10,
    );
    for i in 0..2 {
        // Monotone up to 1 % (fatigue changes the plant a little between trials).
        for w in curve.windows(2) {
            assert!(w[1][i] <= 1.01 * w[0][i], "joint {i}: {curve:?}");
        }
        let reduction = 1.0 - curve[9][i] / curve[0][i];
        assert!(
            reduction > 0.5,
            "joint {i}: only {:.0} %",
            100.0 * reduction
        );
        // And it beats the same controller without learning at every iteration.
        for (c, b) in curve.iter().zip(&baseline) {
            assert!(c[i] < b[i]);
        }
    }
}

#[test]
fn the_printed_e_b_sign_learns_worse_than_the_corrected_one() {
    let corrected = learning_curve(NnIlcParams::default(), 3);
    let printed = learning_curve(
        NnIlcParams {
            eb_sign: EbSign::Printed,
            ..NnIlcParams::default()
        },
        3,
    );
    for k in 0..3 {
        assert!(printed[k][0] > corrected[k][0] && printed[k][1] > corrected[k][1]);
    }
}

#[test]
fn runs_are_deterministic_and_reset_returns_to_construction() {
    let a = learning_curve(NnIlcParams::default(), 2);
    let b = learning_curve(NnIlcParams::default(), 2);
    assert_eq!(a, b);
    let spec = {
        let mut s = TrialSpec::new(mismatched());
        s.nominal = SitToStandExo::sit_to_stand();
        s
    };
    let mut c = controller(NnIlcParams::default(), &spec);
    let first = run_ilc_trial(&spec, &mut c).unwrap().log.x;
    c.reset_trial();
    let second = run_ilc_trial(&spec, &mut c).unwrap().log.x;
    assert_ne!(
        first, second,
        "the second trial must use what the first learned"
    );
    c.reset();
    assert_eq!(c.trials(), 0);
    assert_eq!(run_ilc_trial(&spec, &mut c).unwrap().log.x, first);
}

#[test]
fn the_step_allocates_nothing() {
    use exo_core::control::Controller;
    use exo_core::reference::ReferenceSignal;
    let (mut c, y) = half_split(NnIlcParams::default());
    let motion = *c.motion();
    let _: nalgebra::SVector<f64, 6> = c.step(0.0, &y, &motion.sample(0.0));
    let (n, _) = common::allocations(|| {
        let mut acc = 0.0;
        for k in 1..500 {
            let t = k as f64 * 1e-3;
            let u: nalgebra::SVector<f64, 6> = c.step(t, &y, &motion.sample(t));
            acc += u[4];
        }
        acc
    });
    assert_eq!(n, 0);
    // Non-finite measurements give a finite (zero or bounded) command, no panic.
    let bad = nalgebra::SVector::<f64, 4>::from([f64::NAN, 0.0, f64::INFINITY, 0.0]);
    let u: nalgebra::SVector<f64, 6> = c.step(0.6, &bad, &motion.sample(0.6));
    assert!(u.iter().all(|v| v.is_finite()));
}

#[test]
fn controllers_can_move_between_threads() {
    fn is_send<T: Send>() {}
    is_send::<NnIlc>();
    is_send::<exo_core::allocation::Allocator>();
}

#[test]
fn one_step_of_the_learning_laws_moves_each_estimate_the_right_way() {
    use exo_core::control::Controller;
    use exo_core::reference::ReferenceSignal;
    // The same measurement and reference sample three times, so the networks see the same
    // input (same basis phi). No MLP learning (kappa = 0, its output stays 0): the learned
    // drift is sigma . v_f1 alone.
    let (mut c, y) = half_split(NnIlcParams {
        kappa: (0.0, 0.0),
        ..NnIlcParams::default()
    });
    let motion = *c.motion();
    let r = motion.sample(0.0);
    let _: nalgebra::SVector<f64, 6> = c.step(0.0, &y, &r);
    let first = *c.last_step();
    let _: nalgebra::SVector<f64, 6> = c.step(1e-3, &y, &r);
    let second = *c.last_step();
    let _: nalgebra::SVector<f64, 6> = c.step(2e-3, &y, &r);
    let third = *c.last_step();
    for i in 0..2 {
        // Eq. (21), first trial (sigma_prev = 0): sigma = -b_q gamma s v_f1, so the learned
        // drift sigma . v_f1 = -b_q gamma s |v_f1|^2 has the sign of -s.
        assert!(first.s[i] != 0.0);
        assert!(
            first.learned_drift[i] * first.s[i] < 0.0,
            "joint {i}: drift {} for s {}",
            first.learned_drift[i],
            first.s[i]
        );
        // Eq. (20): R' = -gamma phi u_1 s, so Omega_hat = phi . R moves by
        // -dt gamma |phi|^2 u_1 s between the second and the third step (the first has
        // dt = 0).
        let push = second.u1[i] * second.s[i];
        assert!(push != 0.0, "joint {i}");
        let moved = third.omega[i] - second.omega[i];
        assert!(
            moved != 0.0 && moved.signum() == -push.signum(),
            "joint {i}: Omega moved {moved} for u1 s = {push}"
        );
    }
}
