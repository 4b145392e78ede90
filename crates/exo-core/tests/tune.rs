//! The particle swarm optimiser and the tuning objective.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use exo_core::control::{CtSmc, PdGravity};
use exo_core::papers::p001::{CostWeights, GainProblem, Normalization, TunableLaw};
use exo_core::prelude::*;
use exo_core::tune::{minimize, PsoConfig, Swarm};

fn small(dims: usize, seed: u64) -> PsoConfig {
    PsoConfig {
        particles: 30,
        iterations: 40,
        cycles: 3,
        lower: vec![-10.0; dims],
        upper: vec![10.0; dims],
        seed,
        ..PsoConfig::paper(dims)
    }
}

#[test]
fn finds_the_minimum_of_a_shifted_quadratic() {
    let target = [3.0, -2.5, 7.0];
    let f = |x: &[f64]| {
        x.iter()
            .zip(target)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
    };
    let swarm = minimize(small(3, 42), f, |_, _, _| {}).unwrap();
    // within 0.05 % of the box width (20) in every coordinate
    for (b, t) in swarm.best().iter().zip(target) {
        assert!((b - t).abs() < 1e-2, "{:?}", swarm.best());
    }
    assert!(swarm.best_cost() < 1e-4);
    assert_eq!(swarm.history().len(), 120);
    assert!(
        swarm.history().windows(2).all(|w| w[1] <= w[0]),
        "best cost never increases"
    );
}

#[test]
fn finds_the_rosenbrock_valley_floor() {
    let f = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
    let swarm = minimize(small(2, 7), f, |_, _, _| {}).unwrap();
    assert!(swarm.best_cost() < 1e-4, "{}", swarm.best_cost());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let f = |x: &[f64]| x.iter().map(|v| v.sin() * v).sum::<f64>();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| minimize(small(4, 11), f, |_, _, _| {}).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.best(), b.best());
    assert_eq!(a.history(), b.history());
}

#[test]
fn ask_tell_equals_minimize_and_the_box_shrinks() {
    let f = |x: &[f64]| x.iter().map(|v| (v - 1.0).abs()).sum::<f64>();
    let config = small(2, 3);
    let auto = minimize(config.clone(), f, |_, _, _| {}).unwrap();
    let mut manual = Swarm::new(config).unwrap();
    let mut widths = Vec::new();
    while !manual.finished() {
        let costs: Vec<f64> = manual.ask().chunks(2).map(f).collect();
        manual.tell(&costs).unwrap();
        let (lo, hi) = manual.bounds();
        widths.push(hi[0] - lo[0]);
    }
    assert_eq!(auto.best(), manual.best());
    // 20 -> 8 -> 3.2 after each cycle (60 % shrink)
    assert!(
        (widths[39] - 8.0).abs() < 1e-12 && (widths[79] - 3.2).abs() < 1e-12,
        "{widths:?}"
    );
    assert!(
        manual.tell(&[0.0; 30]).is_err(),
        "no tell after the last cycle"
    );
}

#[test]
fn bad_settings_are_rejected_by_name() {
    let base = PsoConfig::paper(2);
    let cases = [
        (
            PsoConfig {
                particles: 0,
                ..base.clone()
            },
            "particles",
        ),
        (
            PsoConfig {
                iterations: 0,
                ..base.clone()
            },
            "iterations",
        ),
        (
            PsoConfig {
                upper: vec![0.0, 5000.0],
                ..base.clone()
            },
            "upper",
        ),
        (
            PsoConfig {
                upper: vec![1.0],
                ..base.clone()
            },
            "upper",
        ),
        (
            PsoConfig {
                lower: vec![f64::NAN, 0.0],
                ..base.clone()
            },
            "lower",
        ),
        (
            PsoConfig {
                shrink: 1.0,
                ..base.clone()
            },
            "shrink",
        ),
        (
            PsoConfig {
                c1: -1.0,
                ..base.clone()
            },
            "c1",
        ),
        (
            PsoConfig {
                max_velocity: 0.0,
                ..base.clone()
            },
            "max_velocity",
        ),
    ];
    for (config, name) in cases {
        assert_eq!(Swarm::new(config).unwrap_err().argument(), name);
    }
    let mut swarm = Swarm::new(base).unwrap();
    assert_eq!(swarm.tell(&[1.0; 3]).unwrap_err().argument(), "costs");
}

fn problem(continuous: bool) -> GainProblem {
    GainProblem {
        plant: SeaLeg::paper(),
        model: SeaLeg::paper(),
        reference: GaitReference::paper().build().unwrap(),
        dt: if continuous { 1e-4 } else { 1e-3 },
        control_period: 1e-3,
        continuous,
        settle: 1.0,
        window: 1.0,
        log_every: if continuous { 10 } else { 1 },
        jacobian_every: 1,
        weights: CostWeights::paper(),
        normalization: Normalization::paper(),
        tau_limit: 50.0,
    }
}

#[test]
fn the_objective_ranks_table4_gains_above_poor_ones() {
    let p = problem(false);
    p.validate().unwrap();
    let table4 = <PdGravity as TunableLaw>::gain_vector(&PdGravity::paper());
    let good = p.cost::<PdGravity>(&table4);
    let weak = p.cost::<PdGravity>(&[5.0, 1.0, 0.1, 0.0]);
    assert!(good.is_finite() && good < weak, "{good} vs {weak}");
    // an absurd gain set saturates far beyond 50 N m: the penalty dominates
    let wild = p.cost::<PdGravity>(&[5000.0, 5000.0, 0.0, 0.0]);
    assert!(wild > 1e4, "{wild}");
    assert_eq!(
        p.cost::<PdGravity>(&[1.0, 2.0]),
        f64::INFINITY,
        "wrong gain count"
    );
}

#[test]
fn cascades_are_scored_in_continuous_time() {
    let p = problem(true);
    let table4 = <CtSmc as TunableLaw>::gain_vector(&CtSmc::paper());
    let cost = p.cost::<CtSmc>(&table4);
    // Regression value (commit 3f500d5): a bound around the cost measured then; the property
    // tested is that the cascade's cost is finite in continuous time (sampled, it diverges).
    assert!(cost.is_finite() && cost < 3.0, "{cost}");
}

/// Eq. (52) as it was computed before the objective was scored online: the run logged (the
/// reference with it), then the batch metrics on the log's window. The oracle of
/// `the_online_objective_is_the_logged_one_bit_for_bit`.
fn cost_from_log<L: TunableLaw>(p: &GainProblem, gains: &[f64]) -> f64 {
    use exo_core::metrics::{jerk_index, mse, Column};
    let law = L::from_gains(gains, p.model, f64::MAX).unwrap().into_law();
    let config = SimConfig {
        t0: 0.0,
        duration: p.settle + p.window,
        dt: p.dt,
        control_period: if p.continuous { p.dt } else { p.control_period },
        log_every: p.log_every,
    };
    let width = if p.continuous { 8 + law.states() } else { 8 };
    let mut log = TrajectoryLog::new(config.counts().unwrap().rows, width, 2, 10);
    let status = law
        .run_unsaturated(&p.plant, &p.reference, &config, p.continuous, 1, &mut log)
        .unwrap();
    if let RunStatus::Diverged { t } = status {
        let horizon = p.settle + p.window;
        return exo_core::papers::p001::DIVERGED_COST * (2.0 - (t / horizon).clamp(0.0, 1.0));
    }
    let sample = p.dt * p.log_every as f64;
    let first = (p.settle / sample).round() as usize;
    let rows = log.rows() - first;
    let n = &p.normalization;
    let mut terms = [0.0; 3];
    for j in 0..2 {
        let q = Column::new(&log.x, width, j, first, rows).unwrap();
        let qd = Column::new(&log.x, width, 2 + j, first, rows).unwrap();
        let qr = Column::new(&log.r, 10, j, first, rows).unwrap();
        let qdr = Column::new(&log.r, 10, 2 + j, first, rows).unwrap();
        terms[0] += 0.5 * Normalization::scale(mse(&qr, &q).unwrap(), n.mse_pos);
        terms[1] += 0.5 * Normalization::scale(mse(&qdr, &qd).unwrap(), n.mse_vel);
        terms[2] += 0.5 * Normalization::scale(jerk_index(sample, &q).unwrap(), n.jerk);
    }
    let excess = log.u[first * 2..]
        .iter()
        .map(|u| (u.abs() - p.tau_limit).max(0.0))
        .fold(0.0, f64::max);
    let w = &p.weights;
    w.mse_pos * terms[0] + w.mse_vel * terms[1] + w.jerk * terms[2] + w.torque * excess
}

/// The objective computed as the run goes is the one its log gives, to the last bit: Table
/// 4's gains, weak ones, ones that saturate far beyond 50 N m, ones that diverge; sampled and
/// logged every step or every 3rd, and a cascade in continuous time.
#[test]
fn the_online_objective_is_the_logged_one_bit_for_bit() {
    let table4 = <PdGravity as TunableLaw>::gain_vector(&PdGravity::paper());
    let mut every3 = problem(false);
    every3.log_every = 3;
    for p in [problem(false), every3] {
        for g in [
            table4.clone(),
            vec![5.0, 1.0, 0.1, 0.0],
            vec![5000.0, 5000.0, 0.0, 0.0],
            vec![4000.0, 3000.0, 2500.0, 4000.0],
        ] {
            let (online, logged) = (p.cost::<PdGravity>(&g), cost_from_log::<PdGravity>(&p, &g));
            assert_eq!(
                online.to_bits(),
                logged.to_bits(),
                "{g:?}: {online} vs {logged}"
            );
        }
    }
    let mut p = problem(true);
    p.settle = 0.05;
    p.window = 0.05;
    let g = <CtSmc as TunableLaw>::gain_vector(&CtSmc::paper());
    let (online, logged) = (p.cost::<CtSmc>(&g), cost_from_log::<CtSmc>(&p, &g));
    assert!(online.is_finite());
    assert_eq!(online.to_bits(), logged.to_bits(), "{online} vs {logged}");
}
