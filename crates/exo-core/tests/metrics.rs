//! Metrics on analytic signals with known answers.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::metrics::{
    jerk_index, mse, peak_error, peak_power, peak_torque, phase_lag_deg, Column,
};
use std::f64::consts::TAU;

fn grid(n: usize, dt: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dt).collect()
}

/// `f` on `n` samples `dt` apart from `t = 0`.
fn sampled(n: usize, dt: f64, f: impl Fn(f64) -> f64) -> Vec<f64> {
    grid(n, dt).into_iter().map(f).collect()
}

#[test]
fn constant_offset_gives_its_square_as_mse_and_itself_as_peak_error() {
    let t = grid(1000, 1e-3);
    let r: Vec<f64> = t.iter().map(|t| (3.0 * t).sin()).collect();
    let a: Vec<f64> = r.iter().map(|v| v + 0.02).collect();
    assert!((mse(r.as_slice(), a.as_slice()).unwrap() - 4e-4).abs() < 1e-15);
    assert!((peak_error(r.as_slice(), a.as_slice()).unwrap() - 0.02).abs() < 1e-12);
}

#[test]
fn jerk_index_of_polynomials_is_exact() {
    let dt = 1e-3;
    let n = 2001; // T = 2 s
    let t = grid(n, dt);
    let duration = (n - 1) as f64 * dt;
    // q = t^3: q''' = 6, integral 36 T.
    let cubic: Vec<f64> = t.iter().map(|t| t.powi(3)).collect();
    let ji = jerk_index(dt, cubic.as_slice()).unwrap();
    assert!((ji - 36.0 * duration).abs() < 1e-6 * ji, "{ji}");
    // q = t^4: q''' = 24 t, integral 576 T^3 / 3 (trapezoid error O(dt^2)).
    let quartic: Vec<f64> = t.iter().map(|t| t.powi(4)).collect();
    let ji = jerk_index(dt, quartic.as_slice()).unwrap();
    let exact = 576.0 * duration.powi(3) / 3.0;
    assert!((ji - exact).abs() < 1e-5 * exact, "{ji} vs {exact}");
}

#[test]
fn jerk_index_of_a_sinusoid_over_whole_periods() {
    // q = A sin(w t): q''' = -A w^3 cos(w t), integral over whole periods A^2 w^6 T / 2.
    let (dt, period) = (1e-3, 1.0);
    let (amp, w) = (0.3, TAU / period);
    let q = sampled(2001, dt, |t| amp * (w * t).sin());
    let exact = amp * amp * w.powi(6) * 2.0 / 2.0;
    let ji = jerk_index(dt, q.as_slice()).unwrap();
    assert!((ji - exact).abs() < 1e-4 * exact, "{ji} vs {exact}");
}

#[test]
fn known_delay_gives_known_phase_lag() {
    let (dt, period) = (1e-3, 6.2);
    let shape = |t: f64| (TAU * t / period).sin() + 0.3 * (2.0 * TAU * t / period).cos();
    for delay in [0.0, 0.0071, 0.0523, -0.0134, 0.3] {
        let r = sampled(6200, dt, shape);
        let a = sampled(6200, dt, |t| shape(t - delay));
        let lag = phase_lag_deg(dt, r.as_slice(), a.as_slice(), period, None).unwrap();
        let expected = 360.0 * delay / period;
        assert!((lag - expected).abs() < 0.01, "{lag} vs {expected}");
    }
}

#[test]
fn torque_and_power_peaks() {
    let tau = [1.0, -3.0, 2.0];
    let w = [0.5, 0.1, -2.0];
    assert_eq!(peak_torque(tau.as_slice()).unwrap(), 3.0);
    assert_eq!(peak_power(tau.as_slice(), w.as_slice()).unwrap(), 4.0);
}

#[test]
fn strided_columns_agree_with_slices() {
    let table: Vec<f64> = (0..30).map(|i| (i as f64).sin()).collect(); // 10 rows x 3
    let col = Column::new(&table, 3, 1, 2, 8).unwrap();
    let plain: Vec<f64> = (2..10).map(|r| table[r * 3 + 1]).collect();
    let zeros = vec![0.0; 8];
    assert_eq!(
        mse(&col, zeros.as_slice()).unwrap(),
        mse(plain.as_slice(), zeros.as_slice()).unwrap()
    );
    assert!(Column::new(&table, 3, 3, 0, 1).is_err());
    assert!(Column::new(&table, 3, 0, 5, 6).is_err());
}

#[test]
fn bad_metric_inputs_are_errors_not_panics() {
    let a = [1.0, 2.0];
    let b = [1.0];
    assert_eq!(
        mse(a.as_slice(), b.as_slice()).unwrap_err().argument(),
        "actual"
    );
    assert_eq!(
        mse([].as_slice(), [].as_slice()).unwrap_err().argument(),
        "reference"
    );
    assert_eq!(jerk_index(1e-3, a.as_slice()).unwrap_err().argument(), "q");
    assert_eq!(
        jerk_index(0.0, [0.0; 8].as_slice()).unwrap_err().argument(),
        "dt"
    );
    assert_eq!(
        phase_lag_deg(1e-3, a.as_slice(), a.as_slice(), -1.0, None)
            .unwrap_err()
            .argument(),
        "period"
    );
}

/// The jerk index fed one sample at a time is the batch one, and both equal, bit for bit, the
/// per-sample stencils and trapezoidal rule written out directly (the oracle below, the
/// form the batch metric had before it streamed), for every length from the shortest (5).
#[test]
fn the_streamed_jerk_index_is_the_stencil_formula_bit_for_bit() {
    use exo_core::metrics::JerkIndex;
    fn oracle(dt: f64, p: &[f64]) -> f64 {
        let n = p.len();
        let td = |i: usize| {
            let w = if i >= 2 && i + 2 < n {
                -p[i - 2] + 2.0 * p[i - 1] - 2.0 * p[i + 1] + p[i + 2]
            } else if i == 0 {
                -5.0 * p[0] + 18.0 * p[1] - 24.0 * p[2] + 14.0 * p[3] - 3.0 * p[4]
            } else if i == 1 {
                -3.0 * p[0] + 10.0 * p[1] - 12.0 * p[2] + 6.0 * p[3] - p[4]
            } else if i == n - 2 {
                p[n - 5] - 6.0 * p[n - 4] + 12.0 * p[n - 3] - 10.0 * p[n - 2] + 3.0 * p[n - 1]
            } else {
                3.0 * p[n - 5] - 14.0 * p[n - 4] + 24.0 * p[n - 3] - 18.0 * p[n - 2]
                    + 5.0 * p[n - 1]
            };
            (w * (0.5 / (dt * dt * dt))).powi(2)
        };
        let mut integral = 0.0;
        let mut previous = td(0);
        for i in 1..n {
            let current = td(i);
            integral += 0.5 * (previous + current) * dt;
            previous = current;
        }
        integral
    }
    let dt = 1e-3;
    let q = sampled(400, dt, |t| {
        (7.0 * t).sin() + 0.3 * (31.0 * t).cos() + t * t * t
    });
    for n in 5..q.len() {
        let want = oracle(dt, &q[..n]);
        assert_eq!(
            jerk_index(dt, &q[..n]).unwrap().to_bits(),
            want.to_bits(),
            "n = {n}"
        );
        let mut acc = JerkIndex::new(dt).unwrap();
        q[..n].iter().for_each(|v| acc.push(*v));
        assert_eq!(acc.finish().unwrap().to_bits(), want.to_bits(), "n = {n}");
    }
    let mut short = JerkIndex::new(dt).unwrap();
    (0..4).for_each(|i| short.push(i as f64));
    assert_eq!(short.finish().unwrap_err().argument(), "q");
    assert_eq!(JerkIndex::new(0.0).unwrap_err().argument(), "dt");
}
