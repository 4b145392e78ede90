//! The closed-loop engine: timing, zero-order hold, saturation, divergence, determinism.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::Controller;
use exo_core::model::Plant;
use exo_core::prelude::*;
use exo_core::sim::Integrator;
use nalgebra::Vector1;

mod support;

/// x' = u: an integrator plant, to see the held input exactly.
struct Integrate;
impl Plant<1, 1> for Integrate {
    fn derivative(&self, _t: f64, _x: &Vector1<f64>, u: &Vector1<f64>) -> Vector1<f64> {
        *u
    }
}

/// Commands u = t (so the hold is visible) and counts its calls.
#[derive(Clone)]
struct Clock {
    calls: usize,
}
impl Controller<1, 1> for Clock {
    type Reference = Zero;
    fn step(&mut self, t: f64, _y: &Vector1<f64>, _r: &Zero) -> Vector1<f64> {
        self.calls += 1;
        Vector1::new(t)
    }
    fn reset(&mut self) {
        self.calls = 0;
    }
}

use support::{NoReference, Zero};

/// A 1 s run at 10 ms steps of [`Clock`] on [`Integrate`] from 0, with `tweak` applied to the
/// configuration and the command limited to `limit`: the summary, the log and `Clock`'s calls.
fn run(tweak: impl FnOnce(&mut SimConfig), limit: f64) -> (RunSummary, TrajectoryLog, usize) {
    let mut config = SimConfig::new(1.0, 0.01);
    tweak(&mut config);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 1, 1, 0);
    let (s, calls) = clock_run(&Integrate, 0.0, limit, &config, &mut log).unwrap();
    (s, log, calls)
}

/// A sampled RK4 run of a [`Clock`] (its count left at 99: the engine resets it) on the
/// one-state `plant` from `x0` (no reference, identity sensor), the command limited to
/// `limit`, written into `log`: the summary and the clock's calls.
fn clock_run<P: Plant<1, 1>>(
    plant: &P,
    x0: f64,
    limit: f64,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> exo_core::Result<(RunSummary, usize)> {
    let mut clock = Clock { calls: 99 };
    let summary = simulate(
        plant,
        &mut clock,
        &NoReference,
        &mut IdentitySensor,
        &mut Rk4,
        &Vector1::new(x0),
        &Vector1::new(limit),
        config,
        log,
    )?;
    Ok((summary, clock.calls))
}

use exo_core::sim::RunSummary;

#[test]
fn zero_order_hold_between_control_samples() {
    let (summary, log, calls) = run(|c| c.control_period = 0.1, 10.0);
    assert_eq!(summary.status, RunStatus::Completed);
    assert_eq!(summary.steps, 100);
    assert_eq!(summary.rows, 101);
    assert_eq!(calls, 11, "reset first, then sampled at 0, 0.1, ..., 1.0");
    // x(1) = sum over periods of 0.1 * (held t_k) = 0.1 * (0 + 0.1 + ... + 0.9) = 0.45.
    assert!((log.x[100] - 0.45).abs() < 1e-12, "{}", log.x[100]);
    // the command row holds between samples
    assert_eq!(log.u[15], 0.1);
    assert_eq!(log.u[19], 0.1);
    assert_eq!(log.u[20], 0.2);
}

#[test]
fn saturation_clips_and_is_counted() {
    let (summary, log, _) = run(|_| {}, 0.5);
    assert!(log.u.iter().all(|u| *u <= 0.5));
    assert_eq!(summary.saturated_samples, 51); // at the limit for t = 0.50 .. 1.0
}

#[test]
fn logging_every_n_steps() {
    let (summary, log, _) = run(|c| c.log_every = 10, 10.0);
    assert_eq!(summary.rows, 11);
    assert!((log.t[10] - 1.0).abs() < 1e-12);
}

#[test]
fn bad_timing_is_rejected_with_the_argument_named() {
    let base = SimConfig::new(1.0, 1e-3);
    let cases = [
        (SimConfig { dt: 0.0, ..base }, "dt"),
        (SimConfig { dt: -1e-3, ..base }, "dt"),
        (
            SimConfig {
                duration: 0.0,
                ..base
            },
            "duration",
        ),
        (
            SimConfig {
                duration: f64::NAN,
                ..base
            },
            "duration",
        ),
        (
            SimConfig {
                control_period: 1.5e-3,
                ..base
            },
            "control_period",
        ),
        (
            SimConfig {
                control_period: 0.5e-3,
                ..base
            },
            "control_period",
        ),
        (
            SimConfig {
                duration: 1.00005,
                ..base
            },
            "duration",
        ),
        (
            SimConfig {
                log_every: 0,
                ..base
            },
            "log_every",
        ),
    ];
    for (config, name) in cases {
        assert_eq!(config.counts().unwrap_err().argument(), name, "{config:?}");
    }
}

#[test]
fn too_small_a_log_is_an_error() {
    let config = SimConfig::new(1.0, 0.01);
    let mut log = TrajectoryLog::new(50, 1, 1, 0);
    let err = clock_run(&Integrate, 0.0, 1.0, &config, &mut log).unwrap_err();
    assert_eq!(err.argument(), "log");
}

/// x' = x^2 from x = 1 blows up at t = 1.
struct BlowUp;
impl Plant<1, 1> for BlowUp {
    fn derivative(&self, _t: f64, x: &Vector1<f64>, _u: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(x[0] * x[0])
    }
}

#[test]
fn divergence_stops_the_run_and_is_reported() {
    let config = SimConfig::new(3.0, 0.01);
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, 1, 1, 0);
    let (s, _) = clock_run(&BlowUp, 1.0, 1.0, &config, &mut log).unwrap();
    match s.status {
        RunStatus::Diverged { t } => assert!(t > 0.9 && t < 3.0, "{t}"),
        other => panic!("expected divergence, got {other:?}"),
    }
    assert!(log.x[..s.rows].iter().all(|v| v.is_finite()));
}

#[test]
fn rk4_is_fourth_order() {
    // x' = -x: halving dt divides the error at t = 1 by about 16.
    struct Decay;
    impl Plant<1, 1> for Decay {
        fn derivative(&self, _t: f64, x: &Vector1<f64>, _u: &Vector1<f64>) -> Vector1<f64> {
            -x
        }
    }
    let err = |n: usize| {
        let dt = 1.0 / n as f64;
        let sys = exo_core::sim::HeldInput {
            plant: &Decay,
            u: Vector1::zeros(),
        };
        let mut x = Vector1::new(1.0);
        for k in 0..n {
            x = Rk4.step(&sys, k as f64 * dt, &x, dt);
        }
        (x[0] - (-1.0f64).exp()).abs()
    };
    let ratio = err(20) / err(40);
    assert!((ratio - 16.0).abs() < 1.0, "{ratio}");
}

#[test]
fn runs_are_deterministic_and_reset_the_controller() {
    let config = SimConfig::new(2.0, 1e-3);
    let rows = config.counts().unwrap().rows;
    let mut runs = Vec::new();
    for _ in 0..2 {
        let mut log = TrajectoryLog::new(rows, 8, 2, 10);
        support::pd_gravity_on_gait(&config, &mut log).unwrap();
        runs.push(log);
    }
    assert_eq!(runs[0], runs[1]);
}
