//! Realisations of the cascades' motor-reference derivatives (docs/assumptions.md H): Levant's
//! differentiator on a known signal with bounded noise, the command filter's known response.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::cascade::J3;
use exo_core::control::{LevantDifferentiator, MotorReference};

mod support;

/// f(t) = sin(t) + 0.5 sin(2t) and its derivatives.
fn signal(t: f64) -> [f64; 3] {
    [
        t.sin() + 0.5 * (2.0 * t).sin(),
        t.cos() + (2.0 * t).cos(),
        -t.sin() - 2.0 * (2.0 * t).sin(),
    ]
}

/// A deterministic bounded "noise" of amplitude `eps` (no RNG dependency).
fn noise(k: usize, eps: f64) -> f64 {
    eps * ((k as f64 * 12.9898).sin() * 43758.5453)
        .fract()
        .mul_add(2.0, -1.0)
}

fn worst_errors(order: usize, eps: f64, h: f64) -> [f64; 3] {
    // |f'''| <= 1 + 4 = 5, |f''''| <= 1 + 8 = 9: L = 10 bounds the (n+1)-th derivative for n = 2, 3.
    let mut d = LevantDifferentiator::new(order, 10.0).unwrap();
    let mut worst = [0.0f64; 3];
    let steps = (20.0 / h) as usize;
    for k in 0..steps {
        let t = k as f64 * h;
        d.update(signal(t)[0] + noise(k, eps), h, 1);
        // After the finite-time transient (5 s), compare with the exact derivatives at t + h.
        if t > 5.0 {
            let exact = signal(t + h);
            for (i, w) in worst.iter_mut().enumerate() {
                *w = w.max((d.estimate()[i] - exact[i]).abs());
            }
        }
    }
    worst
}

#[test]
fn levant_recovers_two_derivatives_of_a_noiseless_signal() {
    let e = worst_errors(2, 0.0, 1e-4);
    // Discretisation alone: errors scale with h^(3-i) L; at h = 1e-4 they are tiny.
    assert!(e[0] < 1e-6, "{e:?}");
    assert!(e[1] < 1e-3, "{e:?}");
    assert!(e[2] < 0.05, "{e:?}");
}

#[test]
fn levant_errors_with_bounded_noise_are_of_the_predicted_order() {
    // Levant (2003): with noise |eta| <= eps, |z_i - f^(i)| <= mu_i L^(i/(n+1)) eps^((n+1-i)/(n+1)).
    // n = 2, eps = 1e-4, L = 10: eps^(1/3) ~ 0.046; accuracies stated: 1e-3, 0.02, 0.5.
    let e = worst_errors(2, 1e-4, 1e-4);
    assert!(e[0] < 1e-3, "value {e:?}");
    assert!(e[1] < 2e-2, "first derivative {e:?}");
    assert!(e[2] < 0.5, "second derivative {e:?}");
    // Ten times the noise: the first-derivative error grows (the bound is eps^(2/3)).
    let e10 = worst_errors(2, 1e-3, 1e-4);
    assert!(e10[1] > e[1], "{e10:?} vs {e:?}");
}

#[test]
fn command_filter_tracks_a_ramp_with_its_known_lag() {
    // Order 2 at w: for f = a t the steady-state lag is 2 a / w and the derivative is a.
    for (order, lag_factor) in [(2usize, 2.0), (3, 3.0)] {
        let w = 200.0;
        let r = MotorReference::command_filter(order, w).unwrap();
        let mut x = r.steady_state(0.0);
        let a = 0.5;
        let h = 1e-5;
        let mut t = 0.0;
        for _ in 0..200_000 {
            // RK4 on the filter with the input held over the step.
            let rate = |x: &[f64; 4], t: f64| r.realise(J3::new([a * t, 0.0, 0.0]), x).1;
            let add =
                |x: &[f64; 4], k: &[f64; 4], s: f64| core::array::from_fn(|i| x[i] + s * k[i]);
            let k1 = rate(&x, t);
            let k2 = rate(&add(&x, &k1, h / 2.0), t + h / 2.0);
            let k3 = rate(&add(&x, &k2, h / 2.0), t + h / 2.0);
            let k4 = rate(&add(&x, &k3, h), t + h);
            x = core::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            t += h;
        }
        let (out, _) = r.realise(J3::new([a * t, 0.0, 0.0]), &x);
        let lag = a * t - out.d[0];
        assert!(
            (lag - lag_factor * a / w).abs() < 1e-9,
            "order {order}: lag {lag}"
        );
        assert!(
            (out.d[1] - a).abs() < 1e-9,
            "order {order}: rate {}",
            out.d[1]
        );
        assert!(
            out.d[2].abs() < 1e-8,
            "order {order}: acceleration {}",
            out.d[2]
        );
    }
}

#[test]
fn ct_smc_leaves_the_unused_cascade_slots_at_zero() {
    // CT-SMC carries the ten state slots every cascade has (the shared layout, see the
    // `CtSmc` docs): its own two never move, and with the analytic realisation none do; a
    // command filter uses slots 2.. (order 2: two per joint).
    use exo_core::control::{CtSmc, CASCADE_STATES};
    use exo_core::sim::SimConfig;
    assert_eq!(CASCADE_STATES, 10);
    let filter = MotorReference::CommandFilter {
        order: 2,
        bandwidth: 2.0e4,
    };
    for (law, used) in [
        (CtSmc::paper(), vec![]),
        (
            CtSmc::paper().with_realisation(filter).unwrap(),
            vec![2, 3, 6, 7],
        ),
    ] {
        let (_, log) = support::cascade_from_consistent_start(&law, &SimConfig::new(2e-3, 1e-5));
        for slot in 0..CASCADE_STATES {
            let moved = log.x.chunks_exact(18).any(|row| row[8 + slot] != 0.0);
            assert_eq!(moved, used.contains(&slot), "slot {slot}");
        }
    }
}

#[test]
fn a_cascade_of_known_realisation_is_the_cascade_bit_for_bit() {
    // `KnownRealisation` evaluates one branch of `evaluate_cascade` without testing the
    // realisation (paper 001's runner uses it for its continuous-time cascades): the same log,
    // bit for bit, for every law and non-analytic realisation, and for the analytic one.
    use exo_core::control::cascade::{ByRealisation, KnownRealisation};
    use exo_core::control::{clip, BacksteppingSuperTwisting, ContinuousController, CtSmc};
    use exo_core::control::{CtSuperTwisting, CASCADE_STATES};
    use exo_core::reference::JointTrajectory;
    use exo_core::reference::ReferenceSignal;
    use exo_core::sim::SimConfig;
    use nalgebra::{SVector, Vector2};
    fn same_log<L>(law: &L, what: &str)
    where
        L: exo_core::control::CascadeLaw
            + ContinuousController<8, 2, CASCADE_STATES, Reference = JointTrajectory<2>>,
    {
        let config = SimConfig::new(2e-3, 1e-5);
        let (_, direct) = support::cascade_from_consistent_start(law, &config);
        let ByRealisation::Realised(wrapped) = KnownRealisation::of(law) else {
            panic!("{what}: not a filter or a differentiator");
        };
        let (_, through) = support::cascade_from_consistent_start(&wrapped, &config);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&direct.x), bits(&through.x), "{what}: states");
        assert_eq!(bits(&direct.u), bits(&through.u), "{what}: torques");
        assert!(
            direct.x.chunks_exact(18).any(|row| row[10] != 0.0),
            "{what}: realisation idle"
        );
        // The value-only branch against the stages composed by hand with the law's full jets
        // (what `evaluate_cascade` did before it dropped the derivatives), at every logged row.
        let (_, gait, _) = support::leg_on_gait();
        for (k, row) in direct.x.chunks_exact(18).enumerate() {
            let t = direct.t[k];
            let r = gait.sample(t);
            let y = SVector::<f64, 8>::from_column_slice(&row[..8]);
            let xc = SVector::<f64, CASCADE_STATES>::from_column_slice(&row[8..]);
            let own = Vector2::new(xc[0], xc[1]);
            let (outer_state, inner_state) = if law.own_states_are_outer() {
                (own, Vector2::zeros())
            } else {
                (Vector2::zeros(), own)
            };
            let (analytic, outer_rate) = law.outer(&y, &outer_state, &r);
            let (reference, mut rates) = law.realisation().realise_pair(&analytic, &xc);
            let (tau, inner_rate) = law.inner(&y, &reference, &inner_state);
            let own_rate = if law.own_states_are_outer() {
                outer_rate
            } else {
                inner_rate
            };
            rates[0] = own_rate[0];
            rates[1] = own_rate[1];
            let by_hand = (clip(&tau, &law.output_limit()), rates);
            let (u, rate) = law.evaluate(t, &y, &xc, &r);
            assert_eq!(
                bits(u.as_slice()),
                bits(by_hand.0.as_slice()),
                "{what}: u at {t}"
            );
            assert_eq!(
                bits(rate.as_slice()),
                bits(by_hand.1.as_slice()),
                "{what}: rates at {t}"
            );
        }
    }
    let realisations = [
        MotorReference::command_filter(2, 2.0e4).unwrap(),
        MotorReference::command_filter(3, 2.0e4).unwrap(),
        MotorReference::levant(1, 1.0e6).unwrap(),
        MotorReference::levant(2, 1.0e6).unwrap(),
        MotorReference::levant(3, 1.0e6).unwrap(),
    ];
    for m in realisations {
        let what = format!("{m:?}");
        same_log(&CtSmc::paper().with_realisation(m).unwrap(), &what);
        same_log(
            &CtSuperTwisting::paper().with_realisation(m).unwrap(),
            &what,
        );
        same_log(
            &BacksteppingSuperTwisting::paper()
                .with_realisation(m)
                .unwrap(),
            &what,
        );
    }
    let analytic = CtSmc::paper()
        .with_realisation(MotorReference::Analytic)
        .unwrap();
    let ByRealisation::Analytic(wrapped) = KnownRealisation::of(&analytic) else {
        panic!("the analytic realisation");
    };
    let config = SimConfig::new(2e-3, 1e-5);
    let (_, direct) = support::cascade_from_consistent_start(&analytic, &config);
    let (_, through) = support::cascade_from_consistent_start(&wrapped, &config);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&direct.x), bits(&through.x), "analytic: states");
    assert_eq!(bits(&direct.u), bits(&through.u), "analytic: torques");
}
