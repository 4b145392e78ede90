//! Particle swarm optimisation, paper 001's variant (section 3.1, eq. (53)-(54)).
//!
//! ```text
//! V_i <- w V_i + c1 r1 (P_best,i - X_i) + c2 r2 (G_best - X_i)      (53)
//! X_i <- X_i + V_i                                                   (54)
//! ```
//!
//! with `r1, r2 ~ U(0, 1)` per dimension, the velocity clipped to a fraction of the search box
//! and the position to the box, the inertia `w` decaying linearly from `w_start` to `w_end`
//! over each cycle's iterations, and at each new cycle the box shrunk by `shrink` (60 %)
//! around the global best (clipped to the initial box), the particles re-seeded uniformly in
//! it with zero velocity; personal and global bests carry over.
//!
//! The swarm is an ask/tell state machine: [`Swarm::ask`] gives the positions to evaluate,
//! [`Swarm::tell`] takes their costs. All random numbers are drawn inside the swarm from one
//! seeded generator in a fixed order, so the result depends only on the seed and the costs:
//! evaluating the particles in parallel, on any number of threads or machines, gives
//! bit-identical runs.

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, ExoError, Result};

/// PSO settings; `paper()` gives section 3.1's values.
#[derive(Debug, Clone, PartialEq)]
pub struct PsoConfig {
    /// Particles (150).
    pub particles: usize,
    /// Iterations per cycle (50).
    pub iterations: usize,
    /// Cycles (4).
    pub cycles: usize,
    /// Lower bound of the initial box per dimension (0).
    pub lower: Vec<f64>,
    /// Upper bound of the initial box per dimension (5000).
    pub upper: Vec<f64>,
    /// Fraction by which the box shrinks at each new cycle (0.6).
    pub shrink: f64,
    /// Inertia at the start of a cycle (0.9).
    pub w_start: f64,
    /// Inertia at the end of a cycle (0.45).
    pub w_end: f64,
    /// Cognitive coefficient `c1` (2).
    pub c1: f64,
    /// Social coefficient `c2` (2).
    pub c2: f64,
    /// Velocity limit as a fraction of the current box width (0.1).
    pub max_velocity: f64,
    /// Generator seed (42).
    pub seed: u64,
}

impl PsoConfig {
    /// Section 3.1's settings for `dims` gains, each searched in `[0, 5000]`.
    pub fn paper(dims: usize) -> Self {
        Self {
            particles: 150,
            iterations: 50,
            cycles: 4,
            lower: vec![0.0; dims],
            upper: vec![5000.0; dims],
            shrink: 0.6,
            w_start: 0.9,
            w_end: 0.45,
            c1: 2.0,
            c2: 2.0,
            max_velocity: 0.1,
            seed: 42,
        }
    }

    /// Checks every setting.
    pub fn validate(&self) -> Result<()> {
        if self.particles == 0 {
            return Err(ExoError::invalid("particles", "must be at least 1"));
        }
        if self.iterations == 0 {
            return Err(ExoError::invalid("iterations", "must be at least 1"));
        }
        if self.cycles == 0 {
            return Err(ExoError::invalid("cycles", "must be at least 1"));
        }
        if self.lower.is_empty() {
            return Err(ExoError::invalid("lower", "needs at least one dimension"));
        }
        if self.lower.len() != self.upper.len() {
            return Err(ExoError::ShapeMismatch {
                name: "upper",
                expected: self.lower.len(),
                got: self.upper.len(),
            });
        }
        ensure_finite("lower", &self.lower)?;
        ensure_finite("upper", &self.upper)?;
        if self.lower.iter().zip(&self.upper).any(|(l, u)| u <= l) {
            return Err(ExoError::invalid(
                "upper",
                "must exceed lower in every dimension (empty box)",
            ));
        }
        if !(0.0..1.0).contains(&self.shrink) {
            return Err(ExoError::invalid("shrink", "must be in [0, 1)"));
        }
        ensure_non_negative("w_start", self.w_start)?;
        ensure_non_negative("w_end", self.w_end)?;
        ensure_non_negative("c1", self.c1)?;
        ensure_non_negative("c2", self.c2)?;
        ensure_positive("max_velocity", self.max_velocity)?;
        crate::limits::Limit::MaxEvaluations.check(
            "particles",
            crate::limits::product(&[self.particles, self.iterations, self.cycles]),
            "objective evaluations (particles x iterations x cycles)",
            "use fewer particles, iterations or cycles, or raise \
             exoctl.set_limits(max_evaluations=...)",
        )?;
        Ok(())
    }

    /// Total number of objective evaluations (saturating; [`PsoConfig::validate`] bounds it).
    pub fn budget(&self) -> usize {
        self.particles
            .saturating_mul(self.iterations)
            .saturating_mul(self.cycles)
    }
}

/// The swarm's state.
#[derive(Debug, Clone)]
pub struct Swarm {
    config: PsoConfig,
    dims: usize,
    rng: Xoshiro256PlusPlus,
    lo: Vec<f64>,
    hi: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
    pbest: Vec<f64>,
    pbest_cost: Vec<f64>,
    gbest: Vec<f64>,
    gbest_cost: f64,
    cycle: usize,
    iteration: usize,
    history: Vec<f64>,
    finite: usize,
}

impl Swarm {
    /// A swarm with its particles placed uniformly in the initial box.
    pub fn new(config: PsoConfig) -> Result<Self> {
        config.validate()?;
        let dims = config.lower.len();
        const HINT: &str = "use fewer particles, or raise exoctl.set_limits(max_bytes=...)";
        let n = config
            .particles
            .checked_mul(dims)
            .ok_or(ExoError::invalid("particles", "too many particles x gains"))?;
        let vec = |len: usize, v: f64| crate::limits::try_vec("particles", len, v, HINT);
        let mut swarm = Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(config.seed),
            lo: config.lower.clone(),
            hi: config.upper.clone(),
            x: vec(n, 0.0)?,
            v: vec(n, 0.0)?,
            pbest: vec(n, 0.0)?,
            pbest_cost: vec(config.particles, f64::INFINITY)?,
            gbest: vec(dims, 0.0)?,
            gbest_cost: f64::INFINITY,
            cycle: 0,
            iteration: 0,
            history: crate::limits::try_with_capacity(
                "iterations",
                config.iterations.saturating_mul(config.cycles),
                "use fewer iterations or cycles",
            )?,
            finite: 0,
            dims,
            config,
        };
        swarm.scatter();
        // Until a particle returns a finite cost the best is the first particle's position:
        // always inside the box, never an arbitrary point outside it.
        swarm.gbest.copy_from_slice(&swarm.x[..dims]);
        swarm.pbest.copy_from_slice(&swarm.x);
        Ok(swarm)
    }

    fn scatter(&mut self) {
        for p in 0..self.config.particles {
            for d in 0..self.dims {
                let u: f64 = self.rng.random();
                self.x[p * self.dims + d] = self.lo[d] + u * (self.hi[d] - self.lo[d]);
                self.v[p * self.dims + d] = 0.0;
            }
        }
    }

    /// Number of gains per particle.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// The positions to evaluate, particle-major (`particles x dims`).
    pub fn ask(&self) -> &[f64] {
        &self.x
    }

    /// True once every cycle's iterations have been told.
    pub fn finished(&self) -> bool {
        self.cycle >= self.config.cycles
    }

    /// Takes the costs of the positions from [`Swarm::ask`] (NaN counts as +infinity), updates
    /// the bests and moves the swarm (eq. (53)-(54)).
    pub fn tell(&mut self, costs: &[f64]) -> Result<()> {
        if self.finished() {
            return Err(ExoError::invalid("costs", "the swarm has finished"));
        }
        if costs.len() != self.config.particles {
            return Err(ExoError::ShapeMismatch {
                name: "costs",
                expected: self.config.particles,
                got: costs.len(),
            });
        }
        let d = self.dims;
        for (p, &c) in costs.iter().enumerate() {
            let c = if c.is_nan() { f64::INFINITY } else { c };
            if c.is_finite() {
                self.finite += 1;
            }
            if c < self.pbest_cost[p] {
                self.pbest_cost[p] = c;
                self.pbest[p * d..(p + 1) * d].copy_from_slice(&self.x[p * d..(p + 1) * d]);
            }
            if c < self.gbest_cost {
                self.gbest_cost = c;
                self.gbest.copy_from_slice(&self.x[p * d..(p + 1) * d]);
            }
        }
        self.history.push(self.gbest_cost);
        self.iteration += 1;
        if self.iteration >= self.config.iterations {
            self.iteration = 0;
            self.cycle += 1;
            if !self.finished() {
                self.shrink_box();
                self.scatter();
            }
            return Ok(());
        }
        let span = (self.config.iterations.max(2) - 1) as f64;
        let frac = (self.iteration - 1) as f64 / span;
        let w = self.config.w_start + (self.config.w_end - self.config.w_start) * frac;
        for p in 0..self.config.particles {
            for k in 0..d {
                let i = p * d + k;
                let r1: f64 = self.rng.random();
                let r2: f64 = self.rng.random();
                let vmax = self.config.max_velocity * (self.hi[k] - self.lo[k]);
                let v = w * self.v[i]
                    + self.config.c1 * r1 * (self.pbest[i] - self.x[i])
                    + self.config.c2 * r2 * (self.gbest[k] - self.x[i]);
                self.v[i] = v.clamp(-vmax, vmax);
                self.x[i] = (self.x[i] + self.v[i]).clamp(self.lo[k], self.hi[k]);
            }
        }
        Ok(())
    }

    fn shrink_box(&mut self) {
        let keep = 1.0 - self.config.shrink;
        for k in 0..self.dims {
            let half = 0.5 * keep * (self.hi[k] - self.lo[k]);
            let (l0, u0) = (self.config.lower[k], self.config.upper[k]);
            let centre = self.gbest[k];
            // The new box keeps its width 2 * half, shifted inside the initial box when the best
            // sits near one of its edges (decided on the centre, not on a rounded difference).
            let (lo, hi) = if centre - half < l0 {
                (l0, (l0 + 2.0 * half).min(u0))
            } else if centre + half > u0 {
                ((u0 - 2.0 * half).max(l0), u0)
            } else {
                (centre - half, centre + half)
            };
            self.lo[k] = lo;
            self.hi[k] = hi.max(lo);
        }
    }

    /// The best position found.
    pub fn best(&self) -> &[f64] {
        &self.gbest
    }

    /// Its cost (+infinity while no particle returned a finite cost).
    pub fn best_cost(&self) -> f64 {
        self.gbest_cost
    }

    /// Evaluations told so far that returned a finite cost (0 means the best is only the
    /// first particle's starting point: nothing was evaluated successfully).
    pub fn finite_evaluations(&self) -> usize {
        self.finite
    }

    /// The best cost after each iteration.
    pub fn history(&self) -> &[f64] {
        &self.history
    }

    /// The current search box.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lo, &self.hi)
    }
}

/// Runs the whole swarm on `objective`, each iteration's particles evaluated in parallel
/// (rayon); `on_iteration(done, total, best_cost)` is called after each iteration.
pub fn minimize<F>(
    config: PsoConfig,
    objective: F,
    mut on_iteration: impl FnMut(usize, usize, f64),
) -> Result<Swarm>
where
    F: Fn(&[f64]) -> f64 + Sync,
{
    use rayon::prelude::*;
    let mut swarm = Swarm::new(config)?;
    let total = swarm.config.iterations * swarm.config.cycles;
    let mut done = 0;
    while !swarm.finished() {
        crate::limits::check_interrupt()?;
        let costs: Vec<f64> = swarm.ask().par_chunks(swarm.dims).map(&objective).collect();
        swarm.tell(&costs)?;
        done += 1;
        on_iteration(done, total, swarm.best_cost());
    }
    Ok(swarm)
}
