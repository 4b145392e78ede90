//! Paper 002 part 2: admittance, CLIK, the human, sEMG and the C1/C2/C3 loop.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
mod support;

use exo_core::control::HumanInput;
use exo_core::interaction::*;
use exo_core::papers::p002::{self, *};
use exo_core::reference::JointTrajectory;
use nalgebra::{SMatrix, SVector, Vector2};

type V4 = SVector<f64, 4>;

fn subject(seed: u64) -> HumanParams {
    let q0 = SVector::<f64, 4>::from([0.0, 0.2, 0.0, -2.0]);
    p002::nominal_subject(HriConfig::start_point(&q0), seed)
}

#[test]
fn admittance_without_stiffness_moves_at_force_over_damping() {
    let mut a = Admittance::new(
        Vector2::repeat(1.0),
        Damping::Constant(Vector2::new(80.0, 40.0)),
        Vector2::zeros(),
    )
    .unwrap();
    let f = Vector2::new(2.0, -1.0);
    for _ in 0..5000 {
        a.step(
            1e-3,
            &f,
            &Vector2::zeros(),
            &Vector2::zeros(),
            &Vector2::zeros(),
        );
    }
    // (3) with K = 0: M v' + B v = F, steady v = F / B.
    assert!((a.velocity()[0] - 2.0 / 80.0).abs() < 1e-9);
    assert!((a.velocity()[1] + 1.0 / 40.0).abs() < 1e-9);
}

#[test]
fn admittance_with_stiffness_settles_at_force_over_stiffness() {
    let mut a = Admittance::new(
        Vector2::repeat(1.0),
        Damping::Constant(Vector2::repeat(40.0)),
        Vector2::zeros(),
    )
    .unwrap();
    let xd = Vector2::new(0.1, -0.2);
    let f = Vector2::new(3.0, 0.0);
    let k = Vector2::repeat(300.0);
    for _ in 0..20000 {
        a.step(1e-3, &f, &xd, &Vector2::zeros(), &k);
    }
    let want = xd + f / 300.0;
    assert!((a.position() - want).norm() < 1e-9, "{:?}", a.position());
}

#[test]
fn force_adaptive_damping_falls_with_force() {
    let d = Damping::ForceAdaptive {
        b_min: 30.0,
        b_max: 80.0,
        f_ref: 2.0,
    };
    let b0 = d.at(&Vector2::zeros());
    assert_eq!(b0, Vector2::repeat(80.0));
    let mut last = 80.0;
    for f in [0.5, 1.0, 2.0, 4.0, 8.0] {
        let b = d.at(&Vector2::new(f, -f));
        assert!(b[0] < last && b[0] > 30.0);
        assert_eq!(b[0], b[1], "depends on |F| only");
        last = b[0];
    }
    assert!((d.at(&Vector2::repeat(100.0))[0] - 30.0).abs() < 1e-9);
}

#[test]
fn clik_converges_to_a_reachable_target() {
    let arm = p002::panda4();
    let q0 = V4::from([0.0, 0.2, 0.0, -2.0]);
    let target_q = V4::from([0.2, 0.35, -0.1, -1.8]);
    let (target, _) = arm.forward_kinematics(&target_q);
    let mut clik = Clik::new(400.0, q0).unwrap();
    for _ in 0..5000 {
        clik.step(&arm, &target, 1e-3);
    }
    let (p, _) = arm.forward_kinematics(clik.position());
    assert!(
        (p - target).norm() < 1e-9,
        "residual {:e}",
        (p - target).norm()
    );
    // (5): the rate is K_c J^T e, zero at the target.
    assert!(clik.rate(&arm, &target).norm() < 1e-6);
}

#[test]
fn human_force_is_stiffness_times_intention_error_plus_tremor() {
    let mut p = p002::nominal_subject(Vector2::new(0.5, 0.0), 3);
    p.tremor_rms = 0.0;
    let h = Human::new(p).unwrap();
    let x = Vector2::new(0.51, 0.02);
    let t = 2.7;
    let (xd, _) = h.intention(t);
    assert!((h.force(t, &x) - (xd - x) * h.stiffness(t)).norm() < 1e-12);
    // Co-contraction and stiffness are largest in the turns (|sin w t| = 1).
    let turn = p.period / 4.0;
    assert!((h.cocontraction(turn) - p.c_hi).abs() < 1e-12);
    assert!((h.cocontraction(0.0) - p.c_lo).abs() < 1e-12);
    // The figure eight of section IV.B: x = c + a sin(w t), y = c + a sin(2 w t).
    let (x4, _) = h.intention(turn);
    assert!((x4 - Vector2::new(0.58, 0.0)).norm() < 1e-12);
}

#[test]
fn tremor_has_its_rms_and_is_seeded() {
    let p = p002::nominal_subject(Vector2::zeros(), 11);
    let h = Human::new(p).unwrap();
    let n = 200_000;
    let dt = 1e-4;
    let mut ms = Vector2::zeros();
    let mut crossings = 0;
    let mut prev = h.tremor(0.0)[0];
    for k in 1..n {
        let f = h.tremor(k as f64 * dt);
        ms += f.component_mul(&f);
        if (f[0] > 0.0) != (prev > 0.0) {
            crossings += 1;
        }
        prev = f[0];
    }
    let rms = (ms / n as f64).map(f64::sqrt);
    for r in rms.iter() {
        assert!((r - 0.3).abs() < 0.03, "tremor rms {r}");
    }
    // Zero crossings of a sum of 8-12 Hz sinusoids over 20 s: about 2 f T, within [8, 12] Hz.
    let f_est = crossings as f64 / (2.0 * n as f64 * dt);
    assert!((7.5..12.5).contains(&f_est), "tremor frequency {f_est}");
    assert_eq!(Human::new(p).unwrap(), h);
    let other = Human::new(HumanParams { seed: 12, ..p }).unwrap();
    assert_ne!(other.tremor(0.3), h.tremor(0.3));
}

#[test]
fn emg_envelope_follows_a_known_amplitude() {
    let rate = 1000.0;
    let mut synth = EmgSynth::new(0.05, 0.01, 5).unwrap();
    let mut proc = EmgProcessor::new(EmgSettings::paper(rate, 1.0)).unwrap();
    // 4 s at c = 0.2, then 4 s at c = 0.8: the envelope settles at E|x| of each level.
    let mut env = Vec::new();
    for k in 0..8000 {
        let c = if k < 4000 { 0.2 } else { 0.8 };
        env.push(proc.push(&synth.sample(c)));
    }
    let mean = |a: &[f64]| a.iter().sum::<f64>() / a.len() as f64;
    let lo = mean(&env[2000..4000]);
    let hi = mean(&env[6000..8000]);
    let want_lo = synth.expected_mean_abs(0.2);
    let want_hi = synth.expected_mean_abs(0.8);
    assert!((lo / want_lo - 1.0).abs() < 0.02, "{lo} vs {want_lo}");
    assert!((hi / want_hi - 1.0).abs() < 0.02, "{hi} vs {want_hi}");
    // The 2.5 Hz low-pass smooths: ripple well below the Gaussian spread of one sample.
    let sd = (env[6000..8000]
        .iter()
        .map(|v| (v - hi).powi(2))
        .sum::<f64>()
        / 2000.0)
        .sqrt();
    // Regression bounds (commit a47d220) for the ripple and the rise below; the window and
    // the filter alone put the rise between 0.1 s and a few tenths of a second.
    assert!(sd < 0.02 * hi, "ripple {sd}");
    // A step takes a few tenths of a second (window 0.1 s + a 2.5 Hz filter), not less.
    let half = 0.5 * (lo + hi);
    let rise = env[4000..].iter().position(|v| *v > half).unwrap();
    assert!((80..400).contains(&rise), "rise {rise} samples");
}

#[test]
fn lowpass_passes_dc_and_attenuates_tremor_band() {
    let rate = 1000.0;
    let settings = EmgSettings {
        rate,
        window: 1,
        cutoff: 2.5,
        mu_max: 1.0,
    };
    // |x| of a constant-sign channel is the signal itself: feed a 10 Hz modulation.
    let mut proc = EmgProcessor::new(settings).unwrap();
    let mut peak = 0.0f64;
    for k in 0..10_000 {
        let t = k as f64 / rate;
        let v = 1.0 + 0.5 * (core::f64::consts::TAU * 10.0 * t).sin();
        let y = proc.push(&SVector::repeat(v));
        if k > 5000 {
            peak = peak.max((y - 1.0).abs());
        }
    }
    // Second-order Butterworth at 2.5 Hz: |H(10 Hz)| = 1/sqrt(1 + 4^4) = 0.062.
    let want = 0.5 / (1.0f64 + 256.0).sqrt();
    assert!((peak / want - 1.0).abs() < 0.05, "{peak} vs {want}");
}

#[test]
fn stiffness_map_spans_k_min_to_k_max() {
    let m = StiffnessMap::new(3.0, 200.0, 600.0).unwrap();
    assert_eq!(m.stiffness(0.0), 200.0);
    let e = (-3.0f64).exp();
    assert!((m.stiffness(1.0) - (200.0 + 400.0 * (1.0 - e) / (1.0 + e))).abs() < 1e-12);
    assert!(m.stiffness(0.3) < m.stiffness(0.6));
    assert_eq!(m.stiffness(2.0), m.stiffness(1.0), "clipped to [0, 1]");
}

#[test]
fn emg_bad_input_is_an_error_not_a_panic() {
    assert!(EmgProcessor::new(EmgSettings::paper(0.0, 1.0)).is_err());
    assert!(EmgProcessor::new(EmgSettings::paper(-5.0, 1.0)).is_err());
    let mut p = EmgProcessor::new(EmgSettings::paper(1000.0, 1.0)).unwrap();
    let mut out = [0.0; 2];
    assert_eq!(
        p.process(&[0.0; 15], &mut out).unwrap_err().argument(),
        "emg"
    );
    let mut nan = [0.1; 16];
    nan[3] = f64::NAN;
    assert_eq!(p.process(&nan, &mut out).unwrap_err().argument(), "emg");
    assert!(p.process(&[0.1; 16], &mut out).is_ok());
}

/// (36)'s Moore-Penrose term as re-derived (F2): its contribution `s` to `v2^T v2'` must turn
/// (35) with (38) into (39): `s + (q_d' - q')^T tau_h = -tau_h^T rho tau_h - (q_d - q)^T K_h
/// (q_d - q)`. The paper's printed `+ (q_d - q)^T` fails this by `2 (q_d - q)^T tau_h`.
#[test]
fn moore_penrose_term_gives_equation_39() {
    let nominal = p002::panda4().scaled(0.8).unwrap();
    let make = || support::ppc4(p002::m3_form(), nominal, 1e6);
    let q = V4::from([0.1, 0.3, -0.1, -1.9]);
    let qd = V4::from([0.2, -0.1, 0.3, 0.1]);
    let kh = SMatrix::<f64, 4, 4>::from_diagonal(&V4::from([30.0, 20.0, 25.0, 10.0]));
    let rho = 0.02;
    let q_hmi = q + V4::from([0.05, -0.02, 0.03, 0.04]);
    let tau_h = kh * (q_hmi - q);
    let qd_hmi = tau_h * rho;
    let r = JointTrajectory::hold(V4::from([0.0, 0.25, 0.0, -1.95]));
    let mut torques = [V4::zeros(); 2];
    let mut v2 = V4::zeros();
    for (w, out) in [0.0, 1.0].into_iter().zip(torques.iter_mut()) {
        let mut c = make();
        c.set_human(HumanInput {
            tau_h,
            q_hmi,
            qd_hmi,
            mp_weight: w,
        })
        .unwrap();
        *out = c.command(0.5, &q, &qd, &r);
        v2 = c.signals().v2;
    }
    let m0 = nominal.mass_matrix(&q);
    let dqdd = m0.try_inverse().unwrap() * (torques[1] - torques[0]);
    let delta = p002::ppc_gains().delta;
    let s = v2.dot(&dqdd) * (v2.norm_squared() + delta * delta) / v2.norm_squared();
    let lhs = s + (qd_hmi - qd).dot(&tau_h);
    let rhs = -tau_h.dot(&(tau_h * rho)) - (q_hmi - q).dot(&(kh * (q_hmi - q)));
    assert!(
        (lhs - rhs).abs() < 1e-8 * rhs.abs().max(1.0),
        "{lhs} vs {rhs}"
    );
}

#[test]
fn loop_step_does_not_allocate_and_runs_are_deterministic() {
    let cfg = HriConfig::new(Strategy::C3, subject(4));
    let mut lp = HriLoop::new(&cfg).unwrap();
    for _ in 0..10 {
        lp.step();
    }
    let (n, _) = common::allocations(|| {
        let mut acc = 0.0;
        for _ in 0..500 {
            acc += lp.step().force[0];
        }
        acc
    });
    assert_eq!(n, 0, "the loop step allocated");
    let mut short = cfg;
    short.duration = 2.0;
    let a = run(&short, 1).unwrap();
    let b = run(&short, 1).unwrap();
    assert_eq!(a, b);
    assert!(a.diverged_at.is_none());
}

#[test]
fn batch_equals_serial_in_order() {
    let mut cfgs = Vec::new();
    for (i, s) in [Strategy::C1, Strategy::C2, Strategy::C3]
        .into_iter()
        .enumerate()
    {
        let mut c = HriConfig::new(s, subject(20 + i as u64));
        c.duration = 1.5;
        cfgs.push(c);
    }
    let batch = run_batch(&cfgs, 5);
    for (c, b) in cfgs.iter().zip(batch) {
        assert_eq!(run(c, 5).unwrap(), b.unwrap());
    }
    // Same with a single-thread pool: the thread count does not matter.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let one = pool.install(|| run_batch(&cfgs, 5));
    for (c, b) in cfgs.iter().zip(one) {
        assert_eq!(run(c, 5).unwrap(), b.unwrap());
    }
}

#[test]
fn controller_survives_non_finite_sensor_input() {
    let cfg = HriConfig::new(Strategy::C3, subject(2));
    let mut c = HriController::new(&cfg).unwrap();
    let q = cfg.q0;
    let qd = V4::zeros();
    let bad_f = Vector2::new(f64::NAN, 1.0);
    let mut bad_emg = SVector::<f64, CHANNELS>::repeat(0.1);
    bad_emg[2] = f64::INFINITY;
    for k in 0..50 {
        let tau = c.step(k as f64 * 1e-3, 1e-3, &q, &qd, &bad_f, &bad_emg);
        assert!(tau.iter().all(|v| v.is_finite() && v.abs() <= 85.0));
    }
    let tau = c.step(
        0.05,
        1e-3,
        &(q * f64::NAN),
        &qd,
        &Vector2::zeros(),
        &bad_emg,
    );
    assert!(tau.iter().all(|v| v.is_finite()));
    assert!(c.admittance().position().iter().all(|v| v.is_finite()));
}

#[test]
fn invalid_parameters_are_errors() {
    let mut cfg = HriConfig::new(Strategy::C2, subject(1));
    cfg.params.c2_b_max = 10.0;
    assert_eq!(run(&cfg, 1).unwrap_err().argument(), "b_max");
    let mut cfg = HriConfig::new(Strategy::C3, subject(1));
    cfg.human.c_hi = 1.5;
    assert!(run(&cfg, 1).is_err());
    let mut cfg = HriConfig::new(Strategy::C1, subject(1));
    cfg.dt = 0.0;
    assert!(run(&cfg, 1).is_err());
}

#[test]
fn controller_survives_extreme_finite_input() {
    for s in [Strategy::C1, Strategy::C2, Strategy::C3] {
        let cfg = HriConfig::new(s, subject(2));
        let mut c = HriController::new(&cfg).unwrap();
        let qd = V4::repeat(1e6);
        for k in 0..200 {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let f = Vector2::new(1e300 * sign, -1e300);
            let emg = SVector::<f64, CHANNELS>::repeat(1e300 * sign);
            let q = V4::repeat(1e8 * sign);
            let tau = c.step(k as f64 * 1e-3, 1e-3, &q, &qd, &f, &emg);
            assert!(
                tau.iter().all(|v| v.is_finite() && v.abs() <= 85.0),
                "{s:?}: {tau:?}"
            );
        }
    }
}

/// The admittance model (3) with no human force must not create energy. Per axis, with
/// `e = x_c - x_d` and semi-implicit Euler at period `h` (velocity first), the storage
/// `S = M v^2 / 2 + K e^2 / 2 - h K e v / 2 - h B v^2 / 4` changes over one step by exactly
/// `-h B (v_k + v_(k+1))^2 / 4 <= 0` (derivation in `docs/assumptions.md` K): conserved
/// without damping, never rising with it.
fn storage(a: &Admittance, m: &Vector2<f64>, k: &Vector2<f64>, b: &Vector2<f64>, h: f64) -> f64 {
    let (x, v) = (a.position(), a.velocity());
    (0..2)
        .map(|i| {
            0.5 * m[i] * v[i] * v[i] + 0.5 * k[i] * x[i] * x[i]
                - 0.5 * h * k[i] * x[i] * v[i]
                - 0.25 * h * b[i] * v[i] * v[i]
        })
        .sum()
}

#[test]
fn admittance_with_zero_human_force_creates_no_energy() {
    let m = Vector2::new(2.0, 1.5);
    let k = Vector2::new(400.0, 250.0);
    let h = 1e-3;
    let zero = Vector2::zeros();
    let start = Vector2::new(0.05, -0.03);
    for (damping, b) in [
        (Damping::Constant(Vector2::zeros()), Vector2::zeros()),
        (
            Damping::Constant(Vector2::new(30.0, 5.0)),
            Vector2::new(30.0, 5.0),
        ),
        (
            // With no force the adaptive damping sits at b_max.
            Damping::ForceAdaptive {
                b_min: 5.0,
                b_max: 60.0,
                f_ref: 10.0,
            },
            Vector2::repeat(60.0),
        ),
    ] {
        let mut a = Admittance::new(m, damping, start).unwrap();
        let s0 = storage(&a, &m, &k, &b, h);
        let mut prev = s0;
        for _ in 0..20_000 {
            let v0 = *a.velocity();
            a.step(h, &zero, &zero, &zero, &k);
            let s = storage(&a, &m, &k, &b, h);
            let v1 = a.velocity();
            let dissipated: f64 = (0..2)
                .map(|i| 0.25 * h * b[i] * (v0[i] + v1[i]).powi(2))
                .sum();
            assert!(
                (s - prev + dissipated).abs() < 1e-12 * s0,
                "{damping:?}: {prev} -> {s}, dissipated {dissipated}"
            );
            assert!(s <= prev + 1e-12 * s0, "{damping:?}: {prev} -> {s}");
            prev = s;
        }
        if b == Vector2::zeros() {
            assert!((prev - s0).abs() < 1e-9 * s0, "{prev} vs {s0}");
        } else {
            // Damped: 20 s is many time constants; the energy has gone.
            assert!(prev < 1e-6 * s0, "{damping:?}: {prev} of {s0}");
        }
    }
}
