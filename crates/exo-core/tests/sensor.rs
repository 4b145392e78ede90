#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! The seeded encoder model: determinism, reset, quantisation, noise statistics, derived
//! velocities, argument validation, no allocation in `measure`, and a closed loop through it.

use std::f64::consts::TAU;

use exo_core::prelude::*;
use exo_core::sim::{EncoderSensor, Sensor};
use nalgebra::{SVector, Vector2, Vector3};

mod common;
use common::allocations;

mod support;

/// The 21 Hz control period of paper 001's myRIO.
const PERIOD: f64 = 1.0 / 21.0;

/// A smooth SEA-leg-like state at `t` (angles and their true velocities).
fn leg_state(t: f64) -> SVector<f64, 8> {
    let (a, b) = (0.4 * (2.0 * t).sin(), 0.3 * (3.0 * t).cos());
    let (da, db) = (0.8 * (2.0 * t).cos(), -0.9 * (3.0 * t).sin());
    SVector::<f64, 8>::from([a, b, da, db, a + 0.01, b - 0.02, da, db])
}

/// `n` measurements at the control period along `leg_state`, as raw bits.
fn run(sensor: &mut EncoderSensor<8>, n: usize) -> Vec<[u64; 8]> {
    (0..n)
        .map(|k| {
            let t = k as f64 * PERIOD;
            let y = sensor.measure(t, &leg_state(t));
            core::array::from_fn(|i| y[i].to_bits())
        })
        .collect()
}

#[test]
fn equal_seeds_are_bit_identical_and_different_seeds_differ() {
    let mut a = EncoderSensor::sea_leg(4096.0, 1e-3, 7).unwrap();
    let mut b = EncoderSensor::sea_leg(4096.0, 1e-3, 7).unwrap();
    let mut c = EncoderSensor::sea_leg(4096.0, 1e-3, 8).unwrap();
    let (ra, rb, rc) = (run(&mut a, 200), run(&mut b, 200), run(&mut c, 200));
    assert_eq!(ra, rb);
    assert_ne!(ra, rc);
    // Not just one sample: the two streams differ almost everywhere on the noisy angles.
    let differing = ra.iter().zip(&rc).filter(|(x, y)| x[0] != y[0]).count();
    assert!(differing > 190, "{differing}");
    assert_eq!(a.seed(), 7);
}

#[test]
fn reset_reproduces_the_run() {
    let mut s = EncoderSensor::sea_leg(2048.0, 2e-3, 42).unwrap();
    let first = run(&mut s, 300);
    let again_without_reset = run(&mut s, 300);
    assert_ne!(first, again_without_reset);
    s.reset();
    assert_eq!(run(&mut s, 300), first);
    // And a clone taken after reset is indistinguishable from a fresh sensor.
    s.reset();
    assert_eq!(s, EncoderSensor::sea_leg(2048.0, 2e-3, 42).unwrap());
}

#[test]
fn quantisation_snaps_to_the_nearest_grid_point() {
    let q = 0.01;
    let mut s = EncoderSensor::<3>::new(
        Vector3::new(q, q, 0.0),
        Vector3::zeros(),
        [None, None, None],
        1,
    )
    .unwrap();
    let y = s.measure(0.0, &Vector3::new(0.0149, -0.0151, 0.123_456_789));
    assert_eq!(y[0], 0.01);
    assert_eq!(y[1], -0.02);
    assert_eq!(y[2], 0.123_456_789, "quantum 0 leaves the value exact");

    // A sweep: every output is on the grid and within half a step of the input.
    for k in 0..10_000 {
        let v = -3.0 + k as f64 * 6.0e-4 + 1e-7;
        let y = s.measure(k as f64, &Vector3::new(v, v, v));
        let steps = y[0] / q;
        assert!((steps - steps.round()).abs() < 1e-9, "{v} -> {}", y[0]);
        assert!((y[0] - v).abs() <= 0.5 * q + 1e-12, "{v} -> {}", y[0]);
    }

    // The SEA-leg encoders: noise-free angles are whole counts of 2 pi / counts_per_rev.
    let counts = 4096.0;
    let mut leg = EncoderSensor::sea_leg(counts, 0.0, 3).unwrap();
    for k in 0..500 {
        let t = k as f64 * PERIOD;
        let y = leg.measure(t, &leg_state(t));
        for i in [0, 1, 4, 5] {
            let n = y[i] / (TAU / counts);
            assert!((n - n.round()).abs() < 1e-9, "component {i}: {n}");
            assert!((y[i] - leg_state(t)[i]).abs() <= 0.5 * TAU / counts + 1e-12);
        }
    }
}

#[test]
fn noise_has_the_requested_mean_and_standard_deviation() {
    let std = Vector3::new(0.1, 2.0, 0.0);
    let mut s = EncoderSensor::<3>::new(Vector3::zeros(), std, [None; 3], 2024).unwrap();
    let x = Vector3::new(1.0, -5.0, 0.25);
    let n = 20_000;
    let mut sum = Vector3::<f64>::zeros();
    let mut sum_sq = Vector3::<f64>::zeros();
    let mut cross = 0.0;
    for k in 0..n {
        let e = s.measure(k as f64 * PERIOD, &x) - x;
        sum += e;
        sum_sq += e.component_mul(&e);
        cross += e[0] * e[1];
    }
    let nf = n as f64;
    for i in 0..2 {
        let mean = sum[i] / nf;
        let sd = (sum_sq[i] / nf - mean * mean).sqrt();
        // 5 sigma of the estimators: mean ~ sd / sqrt(n), sample sd ~ sd / sqrt(2 n).
        assert!(
            mean.abs() < 5.0 * std[i] / nf.sqrt(),
            "component {i}: mean {mean}"
        );
        assert!(
            (sd / std[i] - 1.0).abs() < 5.0 / (2.0 * nf).sqrt(),
            "component {i}: sd {sd}"
        );
    }
    // Independent components: the correlation coefficient is ~ 1 / sqrt(n).
    let corr = cross / nf / (std[0] * std[1]);
    assert!(corr.abs() < 5.0 / nf.sqrt(), "correlation {corr}");
    // A zero standard deviation means exactly no noise.
    assert_eq!(sum[2], 0.0);
    assert_eq!(sum_sq[2], 0.0);
}

#[test]
fn derived_velocity_of_a_ramp_is_its_slope() {
    let (offset, slope) = (-0.7, 1.3);
    let q = 1e-9;
    let mut s = EncoderSensor::<2>::new(Vector2::new(q, 0.0), Vector2::zeros(), [None, Some(0)], 5)
        .unwrap();
    // The first sample has nothing to difference against: it reports the true velocity.
    let y0 = s.measure(0.0, &Vector2::new(offset, 0.25));
    assert_eq!(y0[1], 0.25);
    for k in 1..200 {
        let t = k as f64 * PERIOD;
        let y = s.measure(t, &Vector2::new(offset + slope * t, 0.25));
        // Quantisation error of both ends of the difference, over the period.
        assert!((y[1] - slope).abs() <= 2.0 * q / PERIOD, "k {k}: {}", y[1]);
    }
    // Irregular sampling: the difference is over the actual time since the last sample.
    let mut t = 200.0 * PERIOD;
    for h in [0.001, 0.05, 0.013, 0.2] {
        t += h;
        let y = s.measure(t, &Vector2::new(offset + slope * t, 0.25));
        assert!((y[1] - slope).abs() <= 2.0 * q / h, "h {h}: {}", y[1]);
    }
}

#[test]
fn a_zero_time_step_holds_the_previous_derived_velocity() {
    let mut s =
        EncoderSensor::<2>::new(Vector2::zeros(), Vector2::zeros(), [None, Some(0)], 0).unwrap();
    s.measure(0.0, &Vector2::new(0.0, 9.0));
    let y1 = s.measure(0.5, &Vector2::new(1.0, 9.0));
    assert_eq!(y1[1], 2.0);
    // Same instant, a different position: no division by zero, the 2.0 is held.
    let y2 = s.measure(0.5, &Vector2::new(3.0, 9.0));
    assert_eq!(y2, Vector2::new(3.0, 2.0));
    // Time stepping backwards is held too, and the differences resume afterwards.
    let y3 = s.measure(0.25, &Vector2::new(3.0, 9.0));
    assert_eq!(y3[1], 2.0);
    let y4 = s.measure(0.75, &Vector2::new(4.0, 9.0));
    assert_eq!(y4[1], 2.0);
    // A zero step right after the first sample holds the true velocity it reported.
    s.reset();
    s.measure(1.0, &Vector2::new(0.0, 9.0));
    assert_eq!(s.measure(1.0, &Vector2::new(5.0, 9.0))[1], 9.0);
    // Non-finite time or state: no panic.
    let y = s.measure(f64::NAN, &Vector2::new(f64::INFINITY, f64::NAN));
    assert!(y[0].is_infinite());
    let _ = s.measure(2.0, &Vector2::new(1.0, 1.0));
}

#[test]
fn sea_leg_velocities_are_whole_counts_per_period() {
    // At 21 Hz a 4096-count encoder resolves velocity in steps of 2 pi / 4096 * 21 rad/s.
    let counts = 4096.0;
    let resolution = TAU / counts / PERIOD;
    let mut s = EncoderSensor::sea_leg(counts, 0.0, 11).unwrap();
    let first = s.measure(0.0, &leg_state(0.0));
    for i in [2, 3, 6, 7] {
        assert_eq!(first[i], leg_state(0.0)[i], "first sample: true velocity");
    }
    for k in 1..400 {
        let t = k as f64 * PERIOD;
        let y = s.measure(t, &leg_state(t));
        for i in [2, 3, 6, 7] {
            let n = y[i] / resolution;
            assert!((n - n.round()).abs() < 1e-6, "k {k}, component {i}: {n}");
            // A difference of quantised angles tracks the mean velocity over the period.
            let mean_velocity = (leg_state(t)[i - 2] - leg_state(t - PERIOD)[i - 2]) / PERIOD;
            assert!((y[i] - mean_velocity).abs() <= resolution + 1e-9);
        }
    }
}

#[test]
fn bad_arguments_are_rejected_by_name() {
    let ok = Vector3::new(0.01, 0.0, 0.0);
    let none = [None; 3];
    let arg = |r: exo_core::Result<EncoderSensor<3>>| r.unwrap_err().argument();

    assert_eq!(
        arg(EncoderSensor::new(
            Vector3::new(f64::NAN, 0.0, 0.0),
            ok,
            none,
            0
        )),
        "quantum"
    );
    assert_eq!(
        arg(EncoderSensor::new(
            Vector3::new(0.0, -1e-3, 0.0),
            ok,
            none,
            0
        )),
        "quantum"
    );
    assert_eq!(
        arg(EncoderSensor::new(
            ok,
            Vector3::new(0.0, 0.0, f64::INFINITY),
            none,
            0
        )),
        "noise_std"
    );
    assert_eq!(
        arg(EncoderSensor::new(
            ok,
            Vector3::new(-0.1, 0.0, 0.0),
            none,
            0
        )),
        "noise_std"
    );
    for bad in [
        [None, Some(3), None],          // out of range
        [None, Some(usize::MAX), None], // far out of range
        [None, Some(1), None],          // itself
        [None, Some(0), Some(1)],       // from a derived component
    ] {
        assert_eq!(
            arg(EncoderSensor::new(ok, ok, bad, 0)),
            "velocity_from",
            "{bad:?}"
        );
    }
    assert!(EncoderSensor::new(ok, ok, [None, Some(0), Some(0)], 0).is_ok());

    for counts in [0.0, -4096.0, f64::NAN, f64::INFINITY] {
        assert_eq!(
            EncoderSensor::sea_leg(counts, 0.0, 0)
                .unwrap_err()
                .argument(),
            "counts_per_rev"
        );
    }
    for std in [-1e-3, f64::NAN] {
        assert_eq!(
            EncoderSensor::sea_leg(4096.0, std, 0)
                .unwrap_err()
                .argument(),
            "angle_noise_std"
        );
    }
}

#[test]
fn measure_and_reset_do_not_allocate() {
    let mut s = EncoderSensor::sea_leg(4096.0, 1e-3, 99).unwrap();
    let states: Vec<_> = (0..1000).map(|k| leg_state(k as f64 * PERIOD)).collect();
    let (n, acc) = allocations(|| {
        let mut acc = 0.0;
        for (k, x) in states.iter().enumerate() {
            acc += s.measure(k as f64 * PERIOD, x)[2];
        }
        s.reset();
        acc += s.measure(0.0, &states[0])[0];
        acc
    });
    assert_eq!(n, 0);
    assert!(acc.is_finite());
}

#[test]
fn closes_the_loop_at_21_hz_reproducibly() {
    let (plant, reference, x0) = support::leg_on_gait();
    let mut config = SimConfig::new(2.0, PERIOD / 50.0);
    config.control_period = PERIOD;
    let limit = Vector2::repeat(50.0);
    let mut sensor = EncoderSensor::sea_leg(4096.0, 1e-3, 2026).unwrap();
    let mut once = || {
        let mut controller = exo_core::control::sampled(PdGravity::paper());
        support::rk4_run(
            &plant,
            &mut controller,
            &reference,
            &mut sensor,
            &x0,
            &limit,
            &config,
        )
    };
    let (s1, l1) = once();
    // The engine resets the sensor, so a second run with the same sensor is bit-identical.
    let (s2, l2) = once();
    assert_eq!(s1.status, RunStatus::Completed);
    assert_eq!(s1.control_samples, 43);
    assert_eq!(s1, s2);
    assert_eq!(l1, l2);
}
