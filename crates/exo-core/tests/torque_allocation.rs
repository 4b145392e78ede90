//! Paper 000's MPC allocation: both solvers on the same problem, the QP's update path, the
//! infeasible-when-fatigued case, the fatigue trend, input checks and heap use per solve.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use exo_core::allocation::{
    AllocationInput, AllocationSolver, AllocationStatus, Allocator, AllocatorConfig, Formulation,
};
use exo_core::model::SitToStandExo;

const H: usize = 20;

fn config(solver: AllocationSolver) -> AllocatorConfig {
    let exo = SitToStandExo::sit_to_stand();
    let mut c = AllocatorConfig::new(exo.muscles[0], exo.motor_limit[0]);
    c.horizon = H;
    c.solver = solver;
    // Tight, so that the solvers can be compared to 1e-6 and below.
    c.qp_tolerance = 1e-9;
    c
}

fn sqp() -> AllocationSolver {
    AllocationSolver::Clarabel(Formulation::Sqp {
        max_iterations: 10,
        tolerance: 1e-8,
    })
}

fn gradient() -> AllocationSolver {
    AllocationSolver::Gradient {
        max_iterations: 5000,
        tolerance: 1e-13,
    }
}

struct Problem {
    demand: Vec<f64>,
    gains: [Vec<f64>; 2],
    fatigue: f64,
}

impl Problem {
    /// A knee demand rising from 60 to 110 N m, with the muscles' gains along a sit-to-stand.
    fn new(fatigue: f64) -> Self {
        let exo = SitToStandExo::sit_to_stand();
        let theta = |k: usize| -1.57 + 1.2 * k as f64 / H as f64;
        let demand = (1..=H)
            .map(|k| 60.0 + 50.0 * (k as f64 / H as f64))
            .collect();
        let gains = [0, 1].map(|m| {
            (1..=H)
                .map(|k| exo.muscles[0][m].torque_gain(theta(k), 0.3))
                .collect()
        });
        Self {
            demand,
            gains,
            fatigue,
        }
    }
    fn input(&self, previous: [f64; 2]) -> AllocationInput<'_> {
        AllocationInput {
            demand: &self.demand,
            gains: [&self.gains[0], &self.gains[1]],
            activation: [0.3, 0.0],
            fatigue: [self.fatigue, self.fatigue],
            previous,
        }
    }
}

/// Both muscles' stimulation plans of `a` and `b` agree within `tol`, entry by entry.
fn assert_same_plans(a: &Allocator, b: &Allocator, tol: f64) {
    for m in 0..2 {
        for (x, y) in a.plan(m).iter().zip(b.plan(m)) {
            assert!((x - y).abs() < tol, "{x} vs {y}");
        }
    }
}

#[test]
fn sqp_and_the_table_1_gradient_method_reach_the_same_optimum() {
    let p = Problem::new(0.8);
    let mut qp = Allocator::new(config(sqp())).unwrap();
    let mut gm = Allocator::new(config(gradient())).unwrap();
    let a = qp.step(&p.input([0.3, 0.0])).unwrap();
    let b = gm.step(&p.input([0.3, 0.0])).unwrap();
    assert_eq!(a.status, AllocationStatus::Solved, "{a:?}");
    assert_ne!(b.status, AllocationStatus::Fallback, "{b:?}");
    let rel = (a.cost - b.cost).abs() / a.cost;
    assert!(
        rel < 1e-6,
        "SQP cost {} vs gradient {} (rel {rel:e})",
        a.cost,
        b.cost
    );
    assert_same_plans(&qp, &gm, 1e-3);
    // Warm-started from its own shifted plan, the SQP at its default tolerance needs few QPs.
    let mut default = Allocator::new(config(
        AllocatorConfig::new(SitToStandExo::sit_to_stand().muscles[0], 150.0).solver,
    ))
    .unwrap();
    default.step(&p.input([0.3, 0.0])).unwrap();
    let warm = default.step(&p.input([0.3, 0.0])).unwrap();
    assert!(
        warm.iterations <= 3,
        "warm SQP took {} QPs",
        warm.iterations
    );
    eprintln!(
        "SQP cost {:.9} ({} QPs), gradient {:.9} ({} iterations)",
        a.cost, a.iterations, b.cost, b.iterations
    );
}

#[test]
fn frozen_fatigue_qp_is_close_to_the_sqp() {
    let p = Problem::new(0.8);
    let mut sqp_alloc = Allocator::new(config(sqp())).unwrap();
    let mut frozen = Allocator::new(config(AllocationSolver::Clarabel(
        Formulation::FrozenFatigue,
    )))
    .unwrap();
    // Two steps, so that the frozen QP's fatigue comes from a real previous plan.
    for _ in 0..6 {
        let a = sqp_alloc.step(&p.input([0.3, 0.0])).unwrap();
        let b = frozen.step(&p.input([0.3, 0.0])).unwrap();
        let du = (a.stimulation[0] - b.stimulation[0]).abs();
        // Measured: 5.9e-3 in stimulation (0.9 %), 6e-6 in relative cost (E6): the SQP
        // anticipates that stimulating now fatigues the muscle and raises w / (mu + U) later.
        assert!(du < 1e-2, "applied stimulation differs by {du}");
        assert!(b.cost >= a.cost - 1e-9 * a.cost);
        assert!((b.cost - a.cost) / a.cost < 1e-4);
        eprintln!(
            "frozen vs SQP: applied stimulation differs by {du:e}, cost {:e} rel",
            (b.cost - a.cost) / a.cost
        );
    }
}

#[test]
fn without_fatigue_dynamics_the_frozen_qp_is_the_sqp() {
    let p = Problem::new(0.8);
    let slow = |solver| {
        let mut c = config(solver);
        for m in &mut c.muscles {
            m.t_fatigue = 1e12;
            m.t_recovery = 1e12;
        }
        Allocator::new(c).unwrap()
    };
    let (mut a, mut b) = (
        slow(sqp()),
        slow(AllocationSolver::Clarabel(Formulation::FrozenFatigue)),
    );
    for _ in 0..2 {
        let x = a.step(&p.input([0.3, 0.0])).unwrap();
        let y = b.step(&p.input([0.3, 0.0])).unwrap();
        assert!(
            (x.stimulation[0] - y.stimulation[0]).abs() < 1e-7,
            "{x:?} {y:?}"
        );
    }
}

#[test]
fn an_updated_solver_gives_the_answer_of_a_freshly_built_one() {
    let mut used = Allocator::new(config(sqp())).unwrap();
    for f in [1.0, 0.9, 0.7, 0.95] {
        used.step(&Problem::new(f).input([0.2, 0.1])).unwrap();
    }
    let p = Problem::new(0.6);
    let a = used.step(&p.input([0.2, 0.1])).unwrap();
    let mut fresh = Allocator::new(config(sqp())).unwrap();
    let b = fresh.step(&p.input([0.2, 0.1])).unwrap();
    assert!(
        (a.cost - b.cost).abs() < 1e-9 * b.cost,
        "{} vs {}",
        a.cost,
        b.cost
    );
    assert_same_plans(&used, &fresh, 1e-5);
}

#[test]
fn demand_beyond_motor_plus_fatigued_fes_is_still_solved_with_slack() {
    let mut p = Problem::new(0.2);
    p.demand.iter_mut().for_each(|d| *d = 240.0);
    for solver in [
        sqp(),
        AllocationSolver::Clarabel(Formulation::FrozenFatigue),
        gradient(),
    ] {
        let mut alloc = Allocator::new(config(solver)).unwrap();
        let a = alloc.step(&p.input([1.0, 0.0])).unwrap();
        assert_ne!(a.status, AllocationStatus::Fallback, "{solver:?}: {a:?}");
        assert!(a.motor_torque > 150.0, "motor must exceed its limit: {a:?}");
        assert!(
            alloc.plan(0).iter().all(|u| *u > 0.99),
            "{:?}",
            alloc.plan(0)
        );
        assert!(alloc.plan(1).iter().all(|u| *u < 1e-3));
    }
}

#[test]
fn fes_share_falls_as_the_muscle_fatigues() {
    let mut shares = Vec::new();
    for f in [1.0, 0.8, 0.6, 0.4, 0.25] {
        let p = Problem::new(f);
        let mut alloc = Allocator::new(config(sqp())).unwrap();
        // Several steps so the share reflects the plan, not the initial activation.
        let mut a = alloc.step(&p.input([0.3, 0.0])).unwrap();
        for _ in 0..5 {
            a = alloc.step(&p.input(a.stimulation)).unwrap();
        }
        shares.push(a.share);
    }
    eprintln!("FES share vs fatigue 1.0..0.25: {shares:?}");
    assert!(shares.windows(2).all(|w| w[1] < w[0]), "{shares:?}");
}

#[test]
fn costate_gradient_matches_finite_differences() {
    let p = Problem::new(0.7);
    let mut alloc = Allocator::new(config(gradient())).unwrap();
    let u: Vec<f64> = (0..2 * H)
        .map(|i| 0.2 + 0.6 * ((i * 7) % 11) as f64 / 11.0)
        .collect();
    let mut g = vec![0.0; 2 * H];
    let input = p.input([0.4, 0.1]);
    alloc.cost_and_gradient(&u, &input, &mut g).unwrap();
    let mut scratch = vec![0.0; 2 * H];
    for i in 0..2 * H {
        let h = 1e-6;
        let mut up = u.clone();
        up[i] += h;
        let mut um = u.clone();
        um[i] -= h;
        let fd = (alloc.cost_and_gradient(&up, &input, &mut scratch).unwrap()
            - alloc.cost_and_gradient(&um, &input, &mut scratch).unwrap())
            / (2.0 * h);
        assert!(
            (fd - g[i]).abs() < 1e-7 * (1.0 + fd.abs()),
            "{i}: {fd} vs {}",
            g[i]
        );
    }
}

/// The horizon reuses the stages whose inputs did not change (docs/assumptions.md, W2): an
/// allocator that evaluated other plans and inputs before gives the bits of a new one.
#[test]
fn reused_stages_give_the_bits_of_a_fresh_evaluation() {
    let p = Problem::new(0.7);
    let mut other_gains = p.gains.clone();
    other_gains[0][H / 2] *= 1.5;
    let base: Vec<f64> = (0..2 * H)
        .map(|i| if i < H { 0.2 + 0.03 * i as f64 } else { 0.0 })
        .collect();
    let mut late = base.clone();
    late[H - 3] += 0.1; // the extensor's plan changed late: its prefix is reused
    let mut early = base.clone();
    early[H] = 0.4; // the flexor's plan changed at its first stage
    let mut warm = Allocator::new(config(gradient())).unwrap();
    let (mut g_warm, mut g_fresh) = (vec![0.0; 2 * H], vec![0.0; 2 * H]);
    // (plan, activations, gains)
    type Case<'a> = (&'a [f64], [f64; 2], &'a [Vec<f64>; 2]);
    let cases: [Case<'_>; 7] = [
        (&base, [0.3, 0.0], &p.gains),
        (&late, [0.3, 0.0], &p.gains),
        (&base, [0.3, 0.0], &p.gains),
        (&base, [0.3, 0.0], &other_gains),  // only a gain changed
        (&base, [0.3, 1e-3], &other_gains), // only the flexor's activation changed
        (&early, [0.3, 1e-3], &other_gains),
        (&early, [0.3, 1e-3], &other_gains), // the same again
    ];
    for (n, (u, activation, gains)) in cases.into_iter().enumerate() {
        let input = AllocationInput {
            demand: &p.demand,
            gains: [&gains[0], &gains[1]],
            activation,
            fatigue: [p.fatigue, 1.0],
            previous: [0.3, 0.0],
        };
        let mut fresh = Allocator::new(config(gradient())).unwrap();
        let j_warm = warm.cost_and_gradient(u, &input, &mut g_warm).unwrap();
        let j_fresh = fresh.cost_and_gradient(u, &input, &mut g_fresh).unwrap();
        assert_eq!(
            j_warm.to_bits(),
            j_fresh.to_bits(),
            "case {n}: {j_warm} vs {j_fresh}"
        );
        for (i, (x, y)) in g_warm.iter().zip(&g_fresh).enumerate() {
            assert_eq!(x.to_bits(), y.to_bits(), "case {n}, dJ/du[{i}]: {x} vs {y}");
        }
        let c_warm = warm.cost(u, &input).unwrap();
        assert_eq!(c_warm.to_bits(), j_fresh.to_bits(), "case {n}: cost()");
    }
    // A changed gain does change the cost (so the case above tests something).
    let costs = [&p.gains, &other_gains].map(|gains| {
        let input = AllocationInput {
            demand: &p.demand,
            gains: [&gains[0], &gains[1]],
            activation: [0.3, 0.0],
            fatigue: [p.fatigue, 1.0],
            previous: [0.3, 0.0],
        };
        warm.cost(&early, &input).unwrap()
    });
    let (a, b) = (costs[0], costs[1]);
    assert_ne!(a, b);
}

#[test]
fn bad_configuration_and_input_name_the_argument() {
    let mut c = config(sqp());
    c.horizon = 0;
    assert_eq!(Allocator::new(c).unwrap_err().argument(), "horizon");
    let mut c = config(sqp());
    c.step = -1.0;
    assert_eq!(Allocator::new(c).unwrap_err().argument(), "step");
    let mut c = config(sqp());
    c.weights.u_offset = 0.0;
    c.muscles[0].mu_min = 0.0;
    assert_eq!(Allocator::new(c).unwrap_err().argument(), "weights");
    let mut alloc = Allocator::new(config(sqp())).unwrap();
    let p = Problem::new(1.0);
    let mut input = p.input([0.0, 0.0]);
    input.fatigue = [1.5, 1.0];
    assert_eq!(alloc.step(&input).unwrap_err().argument(), "fatigue");
    let short = vec![1.0; H - 1];
    let mut input = p.input([0.0, 0.0]);
    input.demand = &short;
    assert_eq!(alloc.step(&input).unwrap_err().argument(), "demand");
    let nan = vec![f64::NAN; H];
    let mut input = p.input([0.0, 0.0]);
    input.gains[1] = &nan;
    assert_eq!(alloc.step(&input).unwrap_err().argument(), "gains");
}

#[test]
fn heap_use_per_allocation() {
    let p = Problem::new(0.8);
    let mut gm = Allocator::new(config(gradient())).unwrap();
    gm.step(&p.input([0.3, 0.0])).unwrap();
    let (n, _) = common::allocations(|| gm.step(&p.input([0.3, 0.0])).unwrap());
    assert_eq!(n, 0, "the gradient method allocated {n} times");
    for solver in [
        sqp(),
        AllocationSolver::Clarabel(Formulation::FrozenFatigue),
        AllocationSolver::Interior(Formulation::FrozenFatigue),
        AllocationSolver::Interior(Formulation::Sqp {
            max_iterations: 10,
            tolerance: 1e-8,
        }),
    ] {
        let mut qp = Allocator::new(config(solver)).unwrap();
        // From the first allocation on: Clarabel's timers are nested once at construction
        // (`allocation::qp::quiet_timers`, docs/assumptions.md E7), so no solve allocates.
        let counts: Vec<(usize, u32)> = (0..6)
            .map(|_| {
                let (n, a) = common::allocations(|| qp.step(&p.input([0.3, 0.0])).unwrap());
                (n, a.iterations)
            })
            .collect();
        eprintln!("{solver:?}: heap allocations per allocation (count, QPs): {counts:?}");
        assert!(
            counts.iter().all(|&(n, _)| n == 0),
            "{solver:?}: {counts:?}"
        );
        if matches!(solver, AllocationSolver::Clarabel(Formulation::Sqp { .. })) {
            // Several QPs within one allocation, each solve allocation-free too.
            assert!(counts.iter().any(|&(_, qps)| qps > 1), "{counts:?}");
        }
    }
}

#[test]
fn a_failed_solve_falls_back_to_the_warm_start_and_is_counted() {
    let p = Problem::new(0.8);
    // Clarabel allowed a single interior-point iteration: it stops at MaxIterations, which
    // must not reach the device.
    let mut c = config(sqp());
    c.qp_max_iterations = 1;
    let mut starved = Allocator::new(c).unwrap();
    for call in 1..=3u64 {
        let out = starved.step(&p.input([0.3, 0.0])).unwrap();
        assert_eq!(out.status, AllocationStatus::Fallback, "{out:?}");
        // The warm start: the previous stimulation held (then the previous plan shifted).
        assert_eq!(out.stimulation, [0.3, 0.0]);
        assert!(out.cost.is_finite());
        assert_eq!(starved.counters(), (call, call));
    }
    c.qp_max_iterations = 0;
    assert_eq!(
        Allocator::new(c).unwrap_err().argument(),
        "qp_max_iterations"
    );
}

/// A closed-loop knee sequence along a rise (the allocation bench's): demand and gains over
/// the horizon drift with time, the muscles follow the applied stimulation (activation and
/// fatigue as the plant integrates them). Runs `solvers` side by side, each on its own state,
/// and returns per solver the applied stimulations, costs and interior-point iterations.
fn rise(solvers: &[AllocatorConfig], steps: usize) -> Vec<(Vec<[f64; 2]>, Vec<f64>, u32)> {
    let exo = SitToStandExo::sit_to_stand();
    solvers
        .iter()
        .map(|config| {
            let mut alloc = Allocator::new(*config).unwrap();
            let h = config.horizon;
            let (mut a, mut mu, mut prev) = ([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]);
            let (mut applied, mut costs, mut inner) = (Vec::new(), Vec::new(), 0);
            for step in 0..steps {
                let mut demand = vec![0.0; h];
                let mut gains = [vec![0.0; h], vec![0.0; h]];
                for k in 1..=h {
                    let t = (step + k) as f64 * config.step;
                    let phase = (t / 6.0).fract();
                    let theta = -1.57 + 1.5 * (std::f64::consts::PI * phase).sin();
                    demand[k - 1] = 40.0
                        + 80.0 * (1.0 - phase) * (2.0 * std::f64::consts::PI * phase).cos().abs();
                    for (g, muscle) in gains.iter_mut().zip(&exo.muscles[0]) {
                        g[k - 1] = muscle.torque_gain(theta, 0.3);
                    }
                }
                let out = alloc
                    .step(&AllocationInput {
                        demand: &demand,
                        gains: [&gains[0], &gains[1]],
                        activation: a,
                        fatigue: mu,
                        previous: prev,
                    })
                    .unwrap();
                assert_eq!(out.status, AllocationStatus::Solved, "step {step}: {out:?}");
                for m in 0..2 {
                    let muscle = exo.muscles[0][m];
                    mu[m] = muscle.fatigue_step(mu[m], a[m], config.step).0;
                    a[m] = muscle.activation_step(a[m], out.stimulation[m], config.step);
                }
                prev = out.stimulation;
                applied.push(out.stimulation);
                costs.push(out.cost);
                inner += out.inner_iterations;
            }
            (applied, costs, inner)
        })
        .collect()
}

#[test]
fn the_interior_point_method_gives_clarabels_answer() {
    let exo = SitToStandExo::sit_to_stand();
    for formulation in [
        Formulation::FrozenFatigue,
        Formulation::Sqp {
            max_iterations: 5,
            tolerance: 1e-4,
        },
    ] {
        for tolerance in [1e-6, 1e-9] {
            let mut clarabel = AllocatorConfig::new(exo.muscles[0], exo.motor_limit[0]);
            clarabel.solver = AllocationSolver::Clarabel(formulation);
            clarabel.qp_tolerance = tolerance;
            let mut interior = clarabel;
            interior.solver = AllocationSolver::Interior(formulation);
            // 6 s: one whole rise of the sequence, 120 allocations in closed loop.
            let runs = rise(&[clarabel, interior], 120);
            let (mut du, mut dj) = (0.0_f64, 0.0_f64);
            for (i, (u, j)) in runs[0].0.iter().zip(&runs[0].1).enumerate() {
                for (x, y) in u.iter().zip(&runs[1].0[i]) {
                    du = du.max((x - y).abs());
                }
                dj = dj.max((j - runs[1].1[i]).abs() / j.abs().max(1e-12));
            }
            eprintln!(
                "{formulation:?} at {tolerance:e}: applied stimulation within {du:.2e}, cost \
                 within {dj:.2e} relative; interior-point iterations {} (Clarabel {})",
                runs[1].2, runs[0].2
            );
            // Both solve the same QP to `tolerance`: the answers differ by the tolerance times
            // the QP's conditioning, not by a formulation error (which would be >= 1e-3).
            let bound = if tolerance < 1e-8 { 1e-6 } else { 1e-4 };
            assert!(du < bound, "{formulation:?} at {tolerance:e}: {du:e}");
            assert!(dj < bound, "{formulation:?} at {tolerance:e}: {dj:e}");
        }
    }
}
