//! Paper 000's neural-network iterative learning controller, eq. (9)-(28), on the hybrid
//! sit-to-stand exoskeleton, with the FES / motor shares of the MPC allocation (section 3.4).
//!
//! Per joint `i` the output `ybar_1 = y_i` of the virtual constraints (eq. (5)) and
//! `ybar_2 = y_i'` obey eq. (10), `ybar_2' = sigma^T v_f1 + v_f2 + Omega u_1 + v_g u_2 + v_d`.
//! The controller knows the nominal rigid-body model (its drift `F_nom` and motor decoupling
//! `D = J_y J^-1`) and learns the rest of the drift, `sigma^T v_f1 + v_f2`, and the FES input
//! gain `Omega`:
//!
//! - `v_f2` by a one-hidden-layer network, eq. (11), (13), trained by eq. (17)-(18) on the
//!   iteration-domain error `E_b` of eq. (19) against the previous trial's output at the same
//!   time (`v_f2_{k-1}(t)`, a buffer);
//! - `sigma` by the difference law across iterations, eq. (21),
//!   `sigma_k(t) = sigma_{k-1}(t) - b_q gamma s_k(t) v_f1(t)` (time-indexed buffers);
//! - `Omega` by a linear-in-weights Gaussian network, eq. (12), (14), updated by eq. (20) with
//!   the gain `gamma` the proof needs, `R' = -gamma phi(X) u_1 s`.
//!
//! With `e = ybar_d - ybar_1 = -y_i` (the virtual constraints' desired output is zero) and
//! `s = lambda_1 e + lambda_2 e'`, the total virtual input is
//!
//! `w = -F_hat - (lambda_1 / lambda_2) ybar_2 + alpha_3 s + kappa sat(s / phi) - v`,
//!
//! the sum of the FES channel (15) and the motor channel (26): `Omega_hat u_1 = iota w`,
//! `v_g u_2 = (1 - iota) w`, `iota` the MPC's FES share (eq. (27)). `v` is the integrator (28)
//! with `beta_1 = gamma`. Corrections to the printed equations (docs/assumptions.md, G and
//! Errata): the sign of `alpha_2` (printed negative, which makes the switching term amplify
//! disturbances: here `kappa = 4/3 alpha_2 >= 0`); `gamma` in (20); (21) as a difference law;
//! `E_b` as half a squared scalar error, and its sign (the printed `- xi gamma s_k` moves the
//! network against `sigma`'s update and against the Lyapunov difference (42)-(44) once (42)'s
//! algebra is redone; [`EbSign::Printed`] keeps the printed one); (25)-(26)'s desired terms
//! vanish for these outputs (`ybar_d = 0`). The drift cancellation is split between the
//! channels like the feedback (the paper puts all of it on the FES channel, which cannot
//! carry a body's weight with a fatigued muscle).

use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

use crate::allocation::{AllocationSettings, FesMotorSplit};
use crate::control::hybrid::feedforward;
use crate::control::Controller;
use crate::error::{ensure_finite, ExoError, Result};
use crate::math::lu::Lu;
use crate::model::{JointDynamics, SitToStandExo};
use crate::nn::{GaussianBasis, Mlp};
use crate::reference::{ConstrainedMotion, ManifoldSample, ReferenceSignal};

/// Network input `X = [1, x]`, `x = [theta, theta']` (eq. (11)).
const INPUTS: usize = 5;
/// Regressor `v_f1 = [1, sin(phi_1), sin(phi_2)]` of the linearly parameterised drift.
const REGRESSORS: usize = 3;

crate::error::named_enum! {
    /// Sign of the target in eq. (19)'s `E_b`.
    pub enum EbSign ("Every sign with its name.") {
        /// `E_b = (v_k - v_{k-1} + xi gamma s_k)^2 / 2`: consistent with (21) and the Lyapunov
        /// difference (the default).
        Corrected = "corrected",
        /// As printed: `E_b = (v_k - v_{k-1} - xi gamma s_k)^2 / 2`.
        Printed = "printed",
    }
}

/// Gains and sizes of the NN-ILC (none is given in the paper; defaults in
/// docs/assumptions.md, G2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NnIlcParams {
    /// `(lambda_1, lambda_2)` of the sliding surface.
    pub lambda: (f64, f64),
    /// `alpha_3` of (25)-(26).
    pub alpha3: f64,
    /// `kappa = 4/3 alpha_2 >= 0`, the switching gain (sign corrected).
    pub switching: f64,
    /// Boundary layer `phi` of `sat(s / phi)` replacing `sgn(s)` (0: the sign itself).
    pub boundary_layer: f64,
    /// `beta_2` of (28) (`beta_1 = gamma`).
    pub beta2: f64,
    /// `gamma`.
    pub gamma: f64,
    /// `b_q` of (21).
    pub b_q: f64,
    /// `xi` of (19).
    pub xi: f64,
    /// `(kappa_1, kappa_2)` of (17)-(18).
    pub kappa: (f64, f64),
    /// `beta` of (16).
    pub beta: f64,
    /// Hidden units `N_2` of the `v_f2` network.
    pub hidden: usize,
    /// Nodes `N_Omega` of the `Omega` network (Gaussian, centred along the desired motion).
    pub omega_nodes: usize,
    /// Width of the `Omega` network's Gaussians.
    pub omega_width: f64,
    /// Seed of the `v_f2` network's initial weights.
    pub seed: u64,
    /// Learning on (the NN-ILC) or off (the same controller as a non-learning baseline).
    pub learning: bool,
    /// Sign of `E_b`'s target.
    pub eb_sign: EbSign,
    /// A fixed FES share per joint instead of the MPC's (`None`: the MPC).
    pub fixed_share: Option<[f64; 2]>,
}

impl Default for NnIlcParams {
    fn default() -> Self {
        Self {
            lambda: (10.0, 1.0),
            alpha3: 10.0,
            switching: 0.5,
            boundary_layer: 0.05,
            beta2: 1.0,
            gamma: 1.0,
            b_q: 2.0,
            xi: 0.5,
            kappa: (0.05, 0.01),
            beta: 1.0,
            hidden: 8,
            omega_nodes: 9,
            omega_width: 0.6,
            seed: 0,
            learning: true,
            eb_sign: EbSign::Corrected,
            fixed_share: None,
        }
    }
}

impl NnIlcParams {
    fn validate(&self) -> Result<()> {
        let values = [
            self.lambda.0,
            self.lambda.1,
            self.alpha3,
            self.switching,
            self.boundary_layer,
            self.beta2,
            self.gamma,
            self.b_q,
            self.xi,
            self.kappa.0,
            self.kappa.1,
            self.beta,
            self.omega_width,
        ];
        ensure_finite("params", &values)?;
        if values.iter().any(|v| *v < 0.0) {
            return Err(ExoError::invalid("params", "gains must not be negative"));
        }
        if self.lambda.0 <= 0.0 || self.lambda.1 <= 0.0 || self.alpha3 <= 0.0 || self.beta <= 0.0 {
            return Err(ExoError::invalid(
                "params",
                "lambda_1, lambda_2, alpha_3 and beta must be positive",
            ));
        }
        if self.omega_nodes == 0 || self.omega_width <= 0.0 {
            return Err(ExoError::invalid(
                "omega_nodes",
                "need at least one node of positive width",
            ));
        }
        crate::limits::Limit::MaxNodes.check(
            "omega_nodes",
            crate::limits::product(&[self.omega_nodes]),
            "nodes",
            "use fewer omega_nodes (the paper's grid has 9), or raise \
             exoctl.set_limits(max_nodes=...)",
        )?;
        if let Some(s) = self.fixed_share {
            ensure_finite("fixed_share", &s)?;
            if s.iter().any(|v| !(0.0..=1.0).contains(v)) {
                return Err(ExoError::invalid("fixed_share", "must lie in [0, 1]"));
            }
        }
        Ok(())
    }
}

/// What the controller did at its last step (diagnostics).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NnIlcStep {
    /// Sliding variables `s`.
    pub s: [f64; 2],
    /// FES virtual inputs `u_1` (signed stimulation).
    pub u1: [f64; 2],
    /// FES shares `iota` used.
    pub share: [f64; 2],
    /// Learned drift `sigma^T v_f1 + v_f2` per output.
    pub learned_drift: [f64; 2],
    /// `Omega_hat` per joint.
    pub omega: [f64; 2],
}

/// The NN-ILC of paper 000 for the 2-DOF sit-to-stand exoskeleton.
#[derive(Debug)]
pub struct NnIlc {
    model: SitToStandExo,
    motion: ConstrainedMotion<2, 6>,
    params: NnIlcParams,
    period: f64,
    split: FesMotorSplit<2>,
    nets: [Mlp<INPUTS>; 2],
    initial_nets: [Mlp<INPUTS>; 2],
    basis: [GaussianBasis<INPUTS>; 2],
    r_hat: [Vec<f64>; 2],
    initial_r_hat: [Vec<f64>; 2],
    /// `sigma_k(t_j)` and `sigma_{k-1}(t_j)`, joint `i`, sample `j` at `(i * n + j) * 3`.
    sigma: Vec<f64>,
    sigma_prev: Vec<f64>,
    /// `v_f2_k(t_j)` and `v_f2_{k-1}(t_j)` at `i * n + j`.
    vf2: Vec<f64>,
    vf2_prev: Vec<f64>,
    samples: usize,
    v: [f64; 2],
    t_start: Option<f64>,
    t_last: Option<f64>,
    trials: u64,
    last: NnIlcStep,
}

/// `v_f1 = [1, sin(phi_1), sin(phi_2)]`: the gravity directions of the thigh and the trunk.
#[inline]
fn regressor(theta: &Vector2<f64>) -> [f64; REGRESSORS] {
    [1.0, theta[0].sin(), (theta[0] + theta[1]).sin()]
}

#[inline]
fn network_input(theta: &Vector2<f64>, theta_dot: &Vector2<f64>) -> SVector<f64, INPUTS> {
    SVector::<f64, INPUTS>::from([1.0, theta[0], theta[1], theta_dot[0], theta_dot[1]])
}

/// `(F_nom, D)`: the nominal output drift and motor decoupling, `y'' = F_nom + D tau`.
fn nominal_output_dynamics(
    model: &SitToStandExo,
    jacobian: &Matrix2<f64>,
    drift: &Vector2<f64>,
    theta: &Vector2<f64>,
    theta_dot: &Vector2<f64>,
) -> Option<(Vector2<f64>, Matrix2<f64>)> {
    let d = &model.dynamics;
    let lu = Lu::new(&d.mass_matrix(theta))?;
    let passive = Vector2::from_fn(|i, _| model.passive[i].moment(theta[i], theta_dot[i]));
    let accel = lu.solve(&(passive - d.coriolis(theta, theta_dot) - d.gravity(theta)));
    let inv = Matrix2::from_columns(&[
        lu.solve(&Vector2::new(1.0, 0.0)),
        lu.solve(&Vector2::new(0.0, 1.0)),
    ]);
    Some((jacobian * accel + drift, jacobian * inv))
}

impl NnIlc {
    /// The controller on the nominal `model`, tracking `motion`, run every `period` s over
    /// trials of `trial_duration` s; `allocation` configures the MPC that provides the FES
    /// shares (ignored with `params.fixed_share`).
    pub fn new(
        model: SitToStandExo,
        motion: ConstrainedMotion<2, 6>,
        params: NnIlcParams,
        allocation: &AllocationSettings,
        period: f64,
        trial_duration: f64,
    ) -> Result<Self> {
        model.validate()?;
        params.validate()?;
        ensure_finite("period", &[period, trial_duration])?;
        if period <= 0.0 || trial_duration <= 0.0 {
            return Err(ExoError::invalid(
                "period",
                "period and trial_duration must be positive",
            ));
        }
        let samples = (trial_duration / period).ceil() as usize + 2;
        if samples > 50_000_000 {
            return Err(ExoError::invalid(
                "trial_duration",
                "too many samples per trial",
            ));
        }
        let split = FesMotorSplit::new(
            model.muscles,
            model.motor_limit,
            [params.fixed_share.is_none(); 2],
            allocation,
        )?;
        let net = |i: u64| Mlp::<INPUTS>::seeded(params.hidden, params.seed.wrapping_add(i), 1.0);
        let nets = [net(0)?, net(1)?];
        // Omega network: Gaussians centred on the desired motion (states on the manifold at
        // evenly spaced phases of the rise), weights fitted to the nominal muscle model there.
        let rise = motion.schedule.moves()[0];
        let centre = |k: usize| {
            let frac = if params.omega_nodes == 1 {
                0.5
            } else {
                k as f64 / (params.omega_nodes - 1) as f64
            };
            let s = motion.sample(rise.start + frac * rise.duration);
            network_input(&s.q, &s.qd)
        };
        let centres: Vec<SVector<f64, INPUTS>> = (0..params.omega_nodes).map(centre).collect();
        let mut basis = [
            GaussianBasis::new(centres.clone(), params.omega_width)?,
            GaussianBasis::new(centres, params.omega_width)?,
        ];
        let r_hat = Self::fit_omega(&model, &motion, &mut basis, params.beta)?;
        Ok(Self {
            model,
            motion,
            params,
            period,
            split,
            initial_nets: nets.clone(),
            nets,
            basis,
            initial_r_hat: r_hat.clone(),
            r_hat,
            sigma: vec![0.0; 2 * samples * REGRESSORS],
            sigma_prev: vec![0.0; 2 * samples * REGRESSORS],
            vf2: vec![0.0; 2 * samples],
            vf2_prev: vec![0.0; 2 * samples],
            samples,
            v: [0.0; 2],
            t_start: None,
            t_last: None,
            trials: 0,
            last: NnIlcStep::default(),
        })
    }

    /// Initial `R`: least squares along the whole trial so that `psi` of eq. (16) equals the
    /// nominal FES gain `Omega_nom,i = D_ii g_m(theta_i, theta_i')` of the muscle that moves
    /// joint `i` towards positive angles (fresh, fully active).
    fn fit_omega(
        model: &SitToStandExo,
        motion: &ConstrainedMotion<2, 6>,
        basis: &mut [GaussianBasis<INPUTS>; 2],
        beta: f64,
    ) -> Result<[Vec<f64>; 2]> {
        let end = motion.schedule.end() + 0.5;
        let samples = 400;
        let n = basis[0].len();
        let mut out = [vec![0.0; n], vec![0.0; n]];
        for i in 0..2 {
            let mut ata = nalgebra::DMatrix::<f64>::zeros(n, n);
            let mut atb = nalgebra::DVector::<f64>::zeros(n);
            let side = if model.muscles[i][0].direction > 0.0 {
                0
            } else {
                1
            };
            for k in 0..samples {
                let t = end * k as f64 / (samples - 1) as f64;
                let s = motion.sample(t);
                let phase = motion.constraints.phase_of(&s);
                let o = motion.constraints.outputs(&s.q, &s.qd, &phase);
                let Some((_, d)) =
                    nominal_output_dynamics(model, &o.jacobian, &o.drift, &s.q, &s.qd)
                else {
                    continue;
                };
                // psi = Omega_hat + |Omega_hat| + beta (eq. (16)) should start at the nominal gain:
                // fit Omega_hat to (Omega_nom - beta) / 2.
                let nominal = d[(i, i)] * model.muscles[i][side].torque_gain(s.q[i], s.qd[i]);
                let target = 0.5 * (nominal - beta).max(0.0);
                let phi = basis[i].evaluate(&network_input(&s.q, &s.qd));
                for r in 0..n {
                    atb[r] += phi[r] * target;
                    for c in 0..n {
                        ata[(r, c)] += phi[r] * phi[c];
                    }
                }
            }
            let trace = ata.trace().max(1e-12);
            for r in 0..n {
                ata[(r, r)] += 1e-6 * trace;
            }
            let sol = ata
                .cholesky()
                .ok_or_else(|| ExoError::invalid("omega_width", "the Omega fit is singular"))?
                .solve(&atb);
            out[i].copy_from_slice(sol.as_slice());
        }
        Ok(out)
    }

    /// The FES / motor split (muscle estimate, MPC shares, counters).
    pub fn split(&self) -> &FesMotorSplit<2> {
        &self.split
    }

    /// Mutable access to the split (to set the muscle estimate a trial starts from).
    pub fn split_mut(&mut self) -> &mut FesMotorSplit<2> {
        &mut self.split
    }

    /// The motion tracked.
    pub fn motion(&self) -> &ConstrainedMotion<2, 6> {
        &self.motion
    }

    /// The parameters.
    pub fn params(&self) -> &NnIlcParams {
        &self.params
    }

    /// Completed trials since construction or [`Self::reset`].
    pub fn trials(&self) -> u64 {
        self.trials
    }

    /// Diagnostics of the last step.
    pub fn last_step(&self) -> &NnIlcStep {
        &self.last
    }

    /// Ends a trial: this trial's `sigma(t)` and `v_f2(t)` become the previous trial's, the
    /// integrator `v` and the trial clock restart, the split forgets its plans. The learned
    /// weights (`W`, `V`, `R`) are kept. The next trial must start from the same initial state
    /// as the desired one (the proof's assumption).
    pub fn reset_trial(&mut self) {
        core::mem::swap(&mut self.sigma, &mut self.sigma_prev);
        core::mem::swap(&mut self.vf2, &mut self.vf2_prev);
        self.start_run();
        self.split.reset();
        self.trials += 1;
    }

    /// Restarts the current trial without ending it: clock, integrator, this trial's buffers
    /// (what the engine does at the start of a run).
    pub fn start_run(&mut self) {
        self.sigma.fill(0.0);
        self.vf2.fill(0.0);
        self.v = [0.0; 2];
        self.t_start = None;
        self.t_last = None;
        self.last = NnIlcStep::default();
    }

    /// Back to the state right after construction: weights re-initialised from the seed,
    /// every buffer cleared, trial count zero.
    pub fn reset(&mut self) {
        self.nets = self.initial_nets.clone();
        for i in 0..2 {
            self.r_hat[i].copy_from_slice(&self.initial_r_hat[i]);
        }
        self.sigma_prev.fill(0.0);
        self.vf2_prev.fill(0.0);
        self.start_run();
        self.split.reset();
        self.trials = 0;
    }
}

impl<const NY: usize, const NU: usize> Controller<NY, NU> for NnIlc {
    type Reference = ManifoldSample<2>;

    fn step(&mut self, t: f64, y: &SVector<f64, NY>, r: &ManifoldSample<2>) -> SVector<f64, NU> {
        const {
            assert!(
                NY == 4 && NU == 6,
                "measures [theta, theta'], commands [u_F, u_M]"
            )
        };
        let theta = Vector2::new(y[0], y[1]);
        let theta_dot = Vector2::new(y[2], y[3]);
        let p = self.params;
        let t0 = *self.t_start.get_or_insert(t);
        let dt = self.t_last.map_or(0.0, |tl| (t - tl).max(0.0));
        self.t_last = Some(t);
        let j = (((t - t0) / self.period).round().max(0.0) as usize).min(self.samples - 1);

        let vc = &self.motion.constraints;
        let out = vc.outputs(&theta, &theta_dot, &vc.phase_of(r));
        let Some((f_nom, decoupling)) =
            nominal_output_dynamics(&self.model, &out.jacobian, &out.drift, &theta, &theta_dot)
        else {
            return SVector::zeros();
        };
        let x = network_input(&theta, &theta_dot);
        let vf1 = regressor(&theta);
        let (l1, l2) = p.lambda;
        let mut w = Vector2::zeros();
        let mut step = NnIlcStep::default();
        for i in 0..2 {
            // s = lambda_1 e + lambda_2 e' with e = -y.
            let s = -(l1 * out.y[i] + l2 * out.y_dot[i]);
            // Eq. (28), beta_1 = gamma (forward Euler over the sample).
            self.v[i] += dt * (-p.gamma * s - p.beta2 * self.v[i]);
            let base = (i * self.samples + j) * REGRESSORS;
            let mut sigma = [0.0; REGRESSORS];
            for (q, sq) in sigma.iter_mut().enumerate() {
                let prev = self.sigma_prev[base + q];
                // Eq. (21) as a difference law across iterations.
                *sq = if p.learning {
                    prev - p.b_q * p.gamma * s * vf1[q]
                } else {
                    prev
                };
                self.sigma[base + q] = *sq;
            }
            let prev_vf2 = self.vf2_prev[i * self.samples + j];
            let vf2 = if p.learning {
                let sign = match p.eb_sign {
                    EbSign::Corrected => -1.0,
                    EbSign::Printed => 1.0,
                };
                // Eq. (17)-(19): one gradient step towards v_{k-1}(t) -+ xi gamma s_k(t).
                let target = prev_vf2 + sign * p.xi * p.gamma * s;
                self.nets[i].descend(&x, target, p.kappa.0, p.kappa.1);
                self.nets[i].forward(&x)
            } else {
                self.nets[i].forward(&x)
            };
            self.vf2[i * self.samples + j] = vf2;
            let learned = sigma
                .iter()
                .zip(vf1.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>()
                + vf2;
            let f_hat = f_nom[i] + learned;
            let switching = if p.boundary_layer > 0.0 {
                (s / p.boundary_layer).clamp(-1.0, 1.0)
            } else {
                s.signum()
            };
            w[i] = -f_hat - (l1 / l2) * out.y_dot[i] + p.alpha3 * s + p.switching * switching
                - self.v[i];
            step.s[i] = s;
            step.learned_drift[i] = learned;
        }
        // The MPC's FES shares (eq. (27)), from the torque the whole virtual input demands.
        let decoupling = Lu::new(&decoupling);
        let tau_demand = decoupling
            .as_ref()
            .map_or_else(Vector2::zeros, |lu| lu.solve(&w));
        let share = match p.fixed_share {
            Some(s) => s,
            None => {
                let motion = &self.motion;
                let model = &self.model;
                let _ = self.split.split(t, &theta, &theta_dot, &tau_demand, |tk| {
                    let s = motion.sample(tk);
                    (feedforward(model, &s), s.q, s.qd)
                });
                [0, 1].map(|i| self.split.last_allocation(i).map_or(0.0, |a| a.share))
            }
        };
        // Motor channel (26): D tau_M = (1 - iota) w.
        let motor_accel = Vector2::new((1.0 - share[0]) * w[0], (1.0 - share[1]) * w[1]);
        let tau_m = decoupling
            .as_ref()
            .map_or_else(Vector2::zeros, |lu| lu.solve(&motor_accel));
        let mut u = SVector::<f64, NU>::zeros();
        let mut stimulation = SMatrix::<f64, 2, 2>::zeros();
        for i in 0..2 {
            // FES channel (15)-(16): psi = Omega_hat + rho(Omega_hat) + beta.
            let phi = self.basis[i].evaluate(&x);
            let omega: f64 = phi
                .iter()
                .zip(self.r_hat[i].iter())
                .map(|(a, b)| a * b)
                .sum();
            let psi = omega + omega.abs() + p.beta;
            let u1 = (share[i] * w[i] / psi).clamp(-1.0, 1.0);
            let u1 = if u1.is_finite() { u1 } else { 0.0 };
            // Eq. (20) with gamma: R' = -gamma phi u_1 s.
            if p.learning {
                let s = step.s[i];
                for (rh, ph) in self.r_hat[i].iter_mut().zip(phi.iter()) {
                    *rh -= dt * p.gamma * ph * u1 * s;
                }
            }
            // u_1 > 0 drives the muscle that moves the joint towards positive angles.
            let positive = if self.model.muscles[i][0].direction > 0.0 {
                0
            } else {
                1
            };
            let side = if u1 >= 0.0 { positive } else { 1 - positive };
            stimulation[(i, side)] = u1.abs();
            u[2 * i + side] = u1.abs();
            let limit = self.model.motor_limit[i];
            u[4 + i] = if tau_m[i].is_finite() {
                tau_m[i].clamp(-limit, limit)
            } else {
                0.0
            };
            step.u1[i] = u1;
            step.share[i] = share[i];
            step.omega[i] = omega;
        }
        // The muscle estimate follows the stimulation actually applied.
        self.split.override_stimulation(&stimulation);
        self.last = step;
        u
    }

    /// Called by the engine at the start of every run: restarts the trial (clock, integrator
    /// `v`, this trial's buffers) and keeps everything learned (the weights and the previous
    /// trial's `sigma(t)`, `v_f2(t)`). The full reset is [`NnIlc::reset`].
    fn reset(&mut self) {
        self.start_run();
    }
}
