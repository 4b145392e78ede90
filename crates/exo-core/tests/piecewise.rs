//! Piecewise-polynomial references: exact reproduction of known polynomials, the interval
//! search, the extrapolation rules, every refusal, no allocation when sampling, and the
//! run-spec reference enum sampling a Fourier series bit for bit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::sync::Mutex;

use exo_core::limits::Limit;
use exo_core::reference::{
    Extrapolation, FourierReference, GaitReference, JointReference, PiecewisePolynomial,
    PolynomialPieces, ReferenceSignal,
};
use exo_core::ExoError;
use nalgebra::SVector;

mod common;
mod support;
use common::allocations;

/// The limits are process-wide: the test that lowers one holds this lock, as does every test
/// that builds a reference (so none sees the lowered limit).
static LIMITS: Mutex<()> = Mutex::new(());

fn lock() -> std::sync::MutexGuard<'static, ()> {
    LIMITS.lock().unwrap_or_else(|e| e.into_inner())
}

/// `q(t) = 1 + 2 s - 3 s^2 + 0.5 s^3 + 0.25 s^5`, `s = t - 1`, and its derivatives, written out
/// by hand (dyadic coefficients and times: every operation below is exact in f64).
fn known(s: f64) -> [f64; 5] {
    [
        1.0 + 2.0 * s - 3.0 * s * s + 0.5 * s * s * s + 0.25 * s.powi(5),
        2.0 - 6.0 * s + 1.5 * s * s + 1.25 * s.powi(4),
        -6.0 + 3.0 * s + 5.0 * s.powi(3),
        3.0 + 15.0 * s * s,
        30.0 * s,
    ]
}

#[test]
fn a_known_polynomial_is_reproduced_exactly() {
    let _g = lock();
    let p = PolynomialPieces::new(&[1.0, 3.0], 5, &[1.0, 2.0, -3.0, 0.5, 0.0, 0.25]).unwrap();
    for k in 0..=16 {
        let t = 1.0 + 0.125 * k as f64;
        assert_eq!(
            p.evaluate(t, Extrapolation::Hold),
            known(t - 1.0),
            "t = {t}"
        );
    }
}

#[test]
fn derivatives_beyond_the_degree_are_exactly_zero() {
    let _g = lock();
    let cubic = PolynomialPieces::new(&[0.0, 1.0], 3, &[0.3, -1.1, 0.7, 2.9]).unwrap();
    let [_, _, _, jerk, snap] = cubic.evaluate(0.37, Extrapolation::Hold);
    assert_eq!(snap, 0.0);
    assert!((jerk - 6.0 * 2.9).abs() < 1e-12);
    let line = PolynomialPieces::new(&[0.0, 1.0], 1, &[0.5, 2.0]).unwrap();
    assert_eq!(
        line.evaluate(0.5, Extrapolation::Hold),
        [1.5, 2.0, 0.0, 0.0, 0.0]
    );
}

#[test]
fn the_binary_search_picks_the_interval_holding_t() {
    let _g = lock();
    // Constant k + 1 on interval k of the breakpoints 0, 0.5, 2, 2.25, 7: a wrong interval
    // gives a wrong value; each breakpoint belongs to the interval it starts.
    let breaks = [0.0, 0.5, 2.0, 2.25, 7.0];
    let p = PolynomialPieces::new(&breaks, 0, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    let cases = [
        (0.0, 1.0),
        (0.49, 1.0),
        (0.5, 2.0),
        (1.99, 2.0),
        (2.0, 3.0),
        (2.2, 3.0),
        (2.25, 4.0),
        (7.0, 4.0),
    ];
    for (t, q) in cases {
        assert_eq!(p.evaluate(t, Extrapolation::Hold)[0], q, "t = {t}");
    }
}

#[test]
fn outside_the_range_hold_keeps_the_end_values_and_periodic_repeats() {
    let _g = lock();
    // q = s on [0, 1], then 1 + 2 s on [1, 2]: q(0) = 0, q(2) = 3.
    let p = PolynomialPieces::new(&[0.0, 1.0, 2.0], 1, &[0.0, 1.0, 1.0, 2.0]).unwrap();
    assert_eq!(
        p.evaluate(-5.0, Extrapolation::Hold),
        [0.0, 0.0, 0.0, 0.0, 0.0]
    );
    assert_eq!(
        p.evaluate(2.0, Extrapolation::Hold),
        [3.0, 2.0, 0.0, 0.0, 0.0]
    );
    assert_eq!(
        p.evaluate(9.0, Extrapolation::Hold),
        [3.0, 0.0, 0.0, 0.0, 0.0]
    );
    for t in [0.25, 1.5, 1.75] {
        let inside = p.evaluate(t, Extrapolation::Periodic);
        for cycles in [-3.0, -1.0, 1.0, 4.0] {
            let wrapped = p.evaluate(t + 2.0 * cycles, Extrapolation::Periodic);
            for (a, b) in inside.iter().zip(wrapped.iter()) {
                assert!((a - b).abs() < 1e-12, "t = {t}, cycles = {cycles}");
            }
        }
    }
}

#[test]
fn shared_breakpoints_split_the_joint_axis() {
    let _g = lock();
    // Two intervals, degree 1, three joints: joint j on interval i is (i + 10 j) + (j + 1) s.
    let mut c = Vec::new();
    for i in 0..2 {
        for power in 0..2 {
            for j in 0..3 {
                c.push(if power == 0 {
                    (i + 10 * j) as f64
                } else {
                    (j + 1) as f64
                });
            }
        }
    }
    let r = PiecewisePolynomial::<3>::shared(&[0.0, 1.0, 3.0], 1, &c, Extrapolation::Hold).unwrap();
    let s = r.sample(1.5);
    assert_eq!(s.q, SVector::<f64, 3>::new(1.5, 12.0, 22.5));
    assert_eq!(s.qd, SVector::<f64, 3>::new(1.0, 2.0, 3.0));
    assert_eq!(r.degree(), 1);
    assert_eq!(r.range(), (0.0, 3.0));
}

fn error_name(e: ExoError) -> &'static str {
    e.argument()
}

#[test]
fn every_refusal_names_its_argument() {
    let _g = lock();
    let bad =
        |b: &[f64], d: usize, c: &[f64]| error_name(PolynomialPieces::new(b, d, c).unwrap_err());
    assert_eq!(bad(&[0.0, 1.0], 8, &[0.0; 9]), "degree");
    assert_eq!(bad(&[0.0], 1, &[]), "breakpoints");
    assert_eq!(bad(&[0.0, 2.0, 1.0], 0, &[1.0, 1.0]), "breakpoints");
    assert_eq!(bad(&[0.0, 1.0, 1.0], 0, &[1.0, 1.0]), "breakpoints");
    assert_eq!(bad(&[0.0, f64::NAN], 0, &[1.0]), "breakpoints");
    assert_eq!(bad(&[0.0, 1.0], 1, &[1.0]), "coefficients");
    assert_eq!(bad(&[0.0, 1.0], 1, &[1.0, f64::INFINITY]), "coefficients");
    // Finite coefficients whose value at the end overflows.
    assert_eq!(bad(&[0.0, 1e200], 2, &[0.0, 0.0, 1e200]), "coefficients");
    let shared = PiecewisePolynomial::<2>::shared(&[0.0, 1.0], 1, &[1.0; 3], Extrapolation::Hold);
    assert_eq!(error_name(shared.unwrap_err()), "coefficients");
    let one = PolynomialPieces::new(&[0.0, 1.0], 0, &[1.0]).unwrap();
    let wrong = PiecewisePolynomial::<2>::new(vec![one], Extrapolation::Hold);
    assert_eq!(error_name(wrong.unwrap_err()), "joints");
}

#[test]
fn the_size_is_checked_against_max_bytes_before_reserving() {
    let _g = lock();
    let before = Limit::MaxBytes.get();
    Limit::MaxBytes.set(1000).unwrap();
    let breaks: Vec<f64> = (0..200).map(f64::from).collect();
    let c = vec![0.0; 199 * 4];
    let e = PolynomialPieces::new(&breaks, 3, &c);
    Limit::MaxBytes.set(before).unwrap();
    match e {
        Err(ExoError::TooLarge { name, .. }) => assert_eq!(name, "breakpoints"),
        other => panic!("expected TooLarge, got {other:?}"),
    }
    assert!(PolynomialPieces::new(&breaks, 3, &c).is_ok());
}

#[test]
fn sampling_does_not_allocate() {
    let _g = lock();
    let breaks: Vec<f64> = (0..=50).map(|i| 0.1 * f64::from(i)).collect();
    let c: Vec<f64> = (0..50 * 6 * 4)
        .map(|i| (f64::from(i) * 0.37).sin())
        .collect();
    let r = PiecewisePolynomial::<4>::shared(&breaks, 5, &c, Extrapolation::Periodic).unwrap();
    let any = JointReference::from(r);
    let (n, acc) = allocations(|| {
        let mut acc = 0.0;
        for k in 0..2000 {
            acc += any.sample(f64::from(k) * 0.0031 - 0.5).qdddd[3];
        }
        acc
    });
    assert_eq!(n, 0);
    assert!(acc.is_finite());
}

#[test]
fn the_reference_enum_samples_a_fourier_series_bit_for_bit() {
    let gait = GaitReference::paper().build().unwrap();
    let any: JointReference<2> = gait.clone().into();
    for k in 0..500 {
        let t = f64::from(k) * 0.0173;
        assert_eq!(any.sample(t), gait.sample(t));
    }
    let f = FourierReference::<1>::new(2.0, SVector::zeros(), vec![], vec![]).unwrap();
    assert_eq!(JointReference::from(f).sample(0.3).q[0], 0.0);
}

/// A piecewise-linear interpolant of the gait at `intervals + 1` points of one cycle, periodic
/// (a crude reference, enough for the run tests below).
fn gait_polyline(intervals: usize) -> PiecewisePolynomial<2> {
    let gait = GaitReference::paper().build().unwrap();
    let period = gait.period();
    let breaks: Vec<f64> = (0..=intervals)
        .map(|i| period * i as f64 / intervals as f64)
        .collect();
    let mut c = Vec::new();
    for w in breaks.windows(2) {
        let (a, b) = (gait.sample(w[0]).q, gait.sample(w[1]).q);
        c.extend_from_slice(a.as_slice());
        c.extend_from_slice(((b - a) / (w[1] - w[0])).as_slice());
    }
    PiecewisePolynomial::shared(&breaks, 1, &c, Extrapolation::Periodic).unwrap()
}

#[test]
fn a_whole_run_on_a_piecewise_reference_does_not_allocate() {
    use exo_core::control::{sampled, PdGravity};
    use exo_core::sim::{SimConfig, TrajectoryLog};
    let _g = lock();
    let (plant, _, x0) = support::leg_on_gait();
    let reference = JointReference::from(gait_polyline(400));
    let mut controller = sampled(PdGravity::paper());
    let config = SimConfig::new(2.0, 1e-3);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 8, 2, 10);
    let (n, summary) = allocations(|| {
        support::sea_leg_sampled(&plant, &mut controller, &reference, &x0, &config, &mut log)
    });
    assert_eq!(n, 0);
    assert!(summary.is_ok());
}

#[test]
fn paper001_run_spec_takes_a_piecewise_reference() {
    use exo_core::control::PdGravity;
    use exo_core::model::SeaLeg;
    use exo_core::papers::p001::{Law, RunSpec};
    let _g = lock();
    let gait = GaitReference::paper().build().unwrap();
    let law = Law::PdGravity(PdGravity::paper());
    let (_, on_gait) = RunSpec::new(SeaLeg::paper(), law, gait.clone(), 1.0, 1e-3)
        .execute()
        .unwrap();
    // The enum's Fourier arm is the series itself: the same run, bit for bit.
    let spec = RunSpec::new(
        SeaLeg::paper(),
        law,
        JointReference::Fourier(gait),
        1.0,
        1e-3,
    );
    let (_, again) = spec.execute().unwrap();
    assert_eq!(on_gait.x, again.x);
    // A polyline through 2000 points of the cycle: close to the gait run, not equal.
    let (_, on_line) = RunSpec::new(SeaLeg::paper(), law, gait_polyline(2000), 1.0, 1e-3)
        .execute()
        .unwrap();
    let diff = on_gait
        .x
        .iter()
        .zip(on_line.x.iter())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff > 0.0 && diff < 1e-2, "{diff}");
}
