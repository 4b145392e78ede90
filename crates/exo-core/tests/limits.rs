//! Issue 14 in the core: sizes checked against settable limits before reserving, fallible
//! buffers, the interrupt flag, the run-status vocabulary, the sampled laws' rule for
//! non-finite internals, the PSO's best inside the box, a bounded seated rest.
//!
//! The limits and the interrupt flag are process-wide and cargo runs a file's tests on several
//! threads: every test holds `GLOBAL` while it runs.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::Controller;
use exo_core::limits::{self, Limit};
use exo_core::prelude::*;
use exo_core::sim::{RunChecks, RunSummary};
use exo_core::tune::{PsoConfig, Swarm};
use nalgebra::SVector;

mod support;

static GLOBAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn global() -> std::sync::MutexGuard<'static, ()> {
    GLOBAL
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[test]
fn a_log_beyond_the_byte_limit_is_an_error_not_an_abort() {
    let _g = global();
    match TrajectoryLog::try_new(usize::MAX / 4, 8, 2, 0) {
        Err(ExoError::TooLarge { name, asked, .. }) => {
            assert_eq!(name, "log_every");
            assert_eq!(
                asked,
                u64::MAX,
                "an overflowing size is reported as the maximum"
            );
        }
        other => panic!("{other:?}"),
    }
    let config = SimConfig::new(1e6, 1e-3);
    let rows = config.counts().unwrap().rows;
    let err = TrajectoryLog::try_new(rows, 8, 2, 0).unwrap_err();
    assert!(err.to_string().contains("88000000088 bytes"), "{err}");
    assert!(TrajectoryLog::try_new(1000, 8, 2, 0).is_ok());
}

#[test]
fn the_step_limit_bounds_a_run_whatever_its_log() {
    let _g = global();
    let mut config = SimConfig::new(1e7, 1e-3);
    config.log_every = 1_000_000_000;
    assert_eq!(config.counts().unwrap_err().argument(), "duration");
    assert!(SimConfig::new(10.0, 1e-3).counts().is_ok());
}

#[test]
fn settable_limits_and_the_interrupt_flag() {
    let _g = global();
    // (one function: the limits and the flag are process-wide)
    let before = Limit::MaxBytes.get();
    Limit::MaxBytes.set(1000).unwrap();
    assert!(TrajectoryLog::try_new(100, 8, 2, 0).is_err());
    Limit::MaxBytes.set(before).unwrap();
    assert!(TrajectoryLog::try_new(100, 8, 2, 0).is_ok());
    assert!(Limit::MaxBytes.set(0).is_err());
    assert_eq!(Limit::from_key("max_threads"), Some(Limit::MaxThreads));
    assert_eq!(Limit::from_key("max_memory"), None);

    let config = SimConfig::new(1.0, 1e-3);
    let mut log = TrajectoryLog::try_new(config.counts().unwrap().rows, 8, 2, 0).unwrap();
    let run = |log: &mut TrajectoryLog| support::pd_gravity_on_gait(&config, log);
    {
        let _active = limits::ActiveRun::enter();
        limits::request_interrupt();
        assert_eq!(run(&mut log), Err(ExoError::Interrupted));
    }
    // The flag clears when the last run in flight ends.
    assert!(!limits::interrupt_requested());
    assert_eq!(run(&mut log).unwrap().status, RunStatus::Completed);
}

#[test]
fn the_status_is_the_most_severe_condition_and_events_keep_first_times() {
    let _g = global();
    let mut config = SimConfig::new(0.01, 1e-3);
    config.log_every = 1;
    let mut s = {
        // A completed summary from a real run of a trivial loop.
        let mut log = TrajectoryLog::try_new(11, 8, 2, 0).unwrap();
        support::pd_gravity_on_gait(&config, &mut log).unwrap()
    };
    assert_eq!(s.status, RunStatus::Completed);
    s.flag(RunStatus::Saturated { t: 0.5 });
    s.flag(RunStatus::LostTracking { t: 0.7 });
    s.flag(RunStatus::Saturated { t: 0.1 });
    assert_eq!(s.status, RunStatus::LostTracking { t: 0.7 });
    let events: Vec<RunStatus> = s.events().into_iter().flatten().collect();
    assert_eq!(
        events,
        vec![
            RunStatus::LostTracking { t: 0.7 },
            RunStatus::Saturated { t: 0.5 }
        ]
    );
    assert_eq!(s.status.name(), "lost_tracking");
    assert!(RunChecks {
        saturation_share: 1.5,
        ..RunChecks::default()
    }
    .validate()
    .is_err());
    let _: fn(&mut RunSummary, RunStatus) = RunSummary::flag;
}

#[test]
fn an_unstable_step_leaves_the_envelope() {
    let _g = global();
    let config = SimConfig::new(0.3, 0.02);
    let mut log = TrajectoryLog::try_new(config.counts().unwrap().rows, 8, 2, 0).unwrap();
    let mut s = support::pd_gravity_on_gait(&config, &mut log).unwrap();
    assert_eq!(
        s.status,
        RunStatus::Completed,
        "only non-finite states are flagged in-loop"
    );
    s.check_log(
        &log,
        &[0, 1, 4, 5],
        &[2, 3, 6, 7],
        &[50.0, 50.0],
        &RunChecks::default(),
    );
    assert!(
        matches!(s.status, RunStatus::LeftEnvelope { .. }),
        "{:?}",
        s.status
    );
}

#[test]
fn a_sampled_law_holds_its_last_finite_command() {
    let _g = global();
    let plant = SeaLeg::paper();
    let mut c = sampled(CtSmc::paper());
    let r = JointTrajectory::<2> {
        q: nalgebra::Vector2::new(0.1, 0.2),
        qd: nalgebra::Vector2::zeros(),
        qdd: nalgebra::Vector2::zeros(),
        qddd: nalgebra::Vector2::zeros(),
        qdddd: nalgebra::Vector2::zeros(),
    };
    let y = plant.state_on(&r.q, &r.qd);
    let good = c.step(0.0, &y, &r);
    assert!(good.iter().all(|v| v.is_finite()));
    assert!(!c.last_step_held());
    let held = c.step(1e-3, &SVector::<f64, 8>::repeat(1e200), &r);
    assert!(c.last_step_held());
    assert_eq!(held, good);
    assert_eq!(c.held_steps(), 1);
    c.reset();
    assert_eq!(c.held_steps(), 0);
}

#[test]
fn pso_never_returns_a_point_outside_the_box() {
    let _g = global();
    let mut config = PsoConfig::paper(2);
    config.lower = vec![100.0, 100.0];
    config.upper = vec![200.0, 200.0];
    config.particles = 5;
    config.iterations = 3;
    config.cycles = 2;
    let mut swarm = Swarm::new(config).unwrap();
    while !swarm.finished() {
        swarm.tell(&[f64::NAN; 5]).unwrap();
    }
    assert_eq!(swarm.finite_evaluations(), 0);
    assert!(swarm.best().iter().all(|v| (100.0..=200.0).contains(v)));
    let mut huge = PsoConfig::paper(2);
    huge.particles = 1 << 62;
    assert_eq!(Swarm::new(huge).unwrap_err().argument(), "particles");
}

#[test]
fn the_seated_rest_is_bounded() {
    let _g = global();
    let exo = exo_core::model::SitToStandExo::sit_to_stand();
    let start = std::time::Instant::now();
    let (a, mu) = exo_core::papers::p000::rest(&exo, [0.5; 4], [0.5; 4], f64::MAX).unwrap();
    assert!(start.elapsed().as_secs_f64() < 1.0);
    assert!(a.iter().all(|v| v.abs() < 1e-12));
    assert!(mu.iter().all(|v| (v - 1.0).abs() < 1e-12));
}
