//! Prescribed performance control of paper 002, section III.A-C: M3 (the proposed
//! predefined-time controller) and M2 (a classic prescribed performance controller with a
//! shift function, the paper's ref. \[48\]; its exact form is not given, see below).
//!
//! Both share the neural backstepping layer of section III.C; they differ in the performance
//! function and the error transformation ([`PerformanceForm`]). Per joint `i`, with
//! `e = q - q_c` (the paper's `q_c`; in the tracking experiment the reference of eq. (44),
//! which the paper also calls `q_d`):
//!
//! **M3** ([`PerformanceForm::PredefinedTime`]):
//! ```text
//! rho(t) = ((T - t)/T)^(phi + 1) (1 - rho_inf) + rho_inf, t < T;  rho_inf, t >= T   (13)
//! I(rho) = eta artanh(rho),  eta = rho_inf / artanh(rho_inf)                          (12)
//! chi = tanh(e / eta)                                                                (14)
//! lambda = chi / rho,  theta = lambda / ((1 + lambda)(1 - lambda))                   (15)
//! theta' = w1 e' + w2                                                                (21)
//! w1 = (1 + lambda^2)(1 - tanh^2(e/eta)) / ((1 - lambda^2)^2 eta rho)                (22)
//! w2 = -(1 + lambda^2) chi rho' / ((1 - lambda^2)^2 rho^2)                           (23)
//! ```
//! so that `|e| < I(rho(t))`: infinite at `t = 0`, `rho_inf` from `t = T` on (Remark 2). The
//! paper prints `eta = rho_inf / arctan(rho_inf)`, which breaks `I(rho_inf) = rho_inf`
//! (erratum, `docs/assumptions.md` D-errata).
//!
//! **M2** ([`PerformanceForm::Shifted`]): the classic exponential function (11),
//! `rho(t) = (rho_0 - rho_inf) exp(-phi t) + rho_inf`, applied to the shifted error
//! `e_s = e - psi(t) e(0)` with the shift `psi(t) = (1 - t/T_s)^3` for `t < T_s`, 0 after
//! (`psi(0) = 1`, so `e_s(0) = 0` lies inside the bound for any initial error; `psi` is C^2 at
//! `T_s`). `lambda = e_s / rho`, the transformation (15) unchanged, and
//! `w1 = (1 + lambda^2) / ((1 - lambda^2)^2 rho)`,
//! `w2 = (1 + lambda^2)/(1 - lambda^2)^2 (-psi' e(0)/rho - e_s rho'/rho^2)`.
//! The error is then bound by `psi e(0) - rho < e < psi e(0) + rho`.
//!
//! **Backstepping layer** (both):
//! ```text
//! z1 = theta,  z2 = q' - alpha_bar                                                   (24)
//! v1 = z1 - xi1,  v2 = z2 - xi2                                                       (25)
//! phi1' = -r1 |phi1 - alpha|^(1/2) sign(phi1 - alpha) + phi2                          (26)
//! phi2' = -r2 sign(phi2 - phi1'),    alpha_bar = phi1,  alpha_bar' = phi1'
//! xi1' = -k1 xi1 + w1 (xi2 + (alpha_bar - alpha)) - h1 sign(xi1)                     (27)
//! xi2' = -k2 xi2 - h2 sign(xi2)
//! alpha = q_c' - w1^-1 (k1 z1 + w2)                                                   (30)
//! tau = C0 q' + G0 - tau_h + M0 (-w1 v1 - W^T S(X) - k2 z2 + alpha_bar')
//!       + c_mp M0 v2 / (|v2|^2 + delta^2) [(q' - q_d')^T - (q_d - q)^T - q_d'^T] tau_h (36)
//! W_i' = Q_i [v2_i S(X) - p W_i],  X = [q, q', alpha_bar, alpha_bar']                 (37)
//! ```
//! Corrections and choices (all in `docs/assumptions.md`, D): `alpha'` in (36) is the filter's
//! own derivative `phi1'` (Remark 3/4: the filter exists so that `alpha` is never
//! differentiated; `d alpha_bar / dt = phi1'` exactly); the human torque enters (36) with the
//! sign that cancels it in the corrected (33), `M0^-1 (tau + tau_h - C0 q' - G0)`; the
//! Moore-Penrose term's `(q_d - q)^T tau_h` enters with a minus sign (re-derived from (35),
//! (38) and (39) in `docs/assumptions.md` F2; the paper prints a plus), weighted by
//! `c_mp` ([`HumanInput::mp_weight`], 1 = the paper's law); the
//! Moore-Penrose inverse `(v2^T)^+ = v2 / |v2|^2` is regularised by `delta`; the filter starts
//! on its input (`phi1(0) = alpha(0)`, `phi2(0) = 0`), `xi(0) = 0`, `W(0) = 0`.
//!
//! **At the bound.** The transformation is finite only for `|lambda| < 1`. Where `|lambda|`
//! reaches `lambda_max` (default `1 - 1e-6`) the controller clamps it to `+-lambda_max` (so
//! that `theta` keeps the sign of the error and the law keeps pushing back, instead of the
//! sign flip past the bound), records the event in [`PpcStatus`] (first time and joint, and
//! the count of samples at the bound), and then follows its [`OnBound`] policy: `Continue`
//! (the default, the paper's law with the clamp; the caller must read the status) or
//! `Fallback` (latch to PD + G0 with the given gains for the rest of the run, a safe mode that
//! keeps the arm bounded; the time it took over is in the status). Internal states advance by forward Euler between samples, as on a device. Nothing allocates; the
//! output is finite and saturated for finite input.

use nalgebra::{SMatrix, SVector};

use super::cascade::sign;
use super::{arm_controller, saturate};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, named, ExoError, Result};
use crate::model::SerialArm;
use crate::nn::RbfNetwork;
use crate::reference::JointTrajectory;

/// The performance function and error transformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PerformanceForm {
    /// M3: the predefined-time function (12)-(13) with the normalisation (14).
    PredefinedTime {
        /// Predefined convergence time `T`, s (paper: 3).
        t_conv: f64,
        /// Exponent parameter `phi` (paper: 3).
        phi: f64,
        /// Steady-state bound `rho_inf` (paper: 0.02), in (0, 1).
        rho_inf: f64,
    },
    /// M2: the classic function (11) on the shifted error `e - psi(t) e(0)`.
    Shifted {
        /// Initial value `rho_0` (> rho_inf).
        rho0: f64,
        /// Steady-state bound `rho_inf`.
        rho_inf: f64,
        /// Decay rate `phi`, 1/s.
        phi: f64,
        /// Shift time `T_s`, s: `psi` reaches 0 there.
        t_shift: f64,
    },
}

impl PerformanceForm {
    fn validate(&self) -> Result<()> {
        match *self {
            Self::PredefinedTime {
                t_conv,
                phi,
                rho_inf,
            } => {
                ensure_positive("t_conv", t_conv)?;
                ensure_non_negative("phi", phi)?;
                ensure_positive("rho_inf", rho_inf)?;
                if rho_inf >= 1.0 {
                    return Err(ExoError::invalid("rho_inf", "must be below 1"));
                }
            }
            Self::Shifted {
                rho0,
                rho_inf,
                phi,
                t_shift,
            } => {
                ensure_positive("rho_inf", rho_inf)?;
                ensure_positive("rho0", rho0)?;
                if rho0 < rho_inf {
                    return Err(ExoError::invalid("rho0", "must not be below rho_inf"));
                }
                ensure_non_negative("phi", phi)?;
                ensure_positive("t_shift", t_shift)?;
            }
        }
        Ok(())
    }

    /// `(rho, rho')` at time `t` since the start: eq. (13) or eq. (11).
    #[inline]
    pub fn rho(&self, t: f64) -> (f64, f64) {
        let t = t.max(0.0);
        match *self {
            Self::PredefinedTime {
                t_conv,
                phi,
                rho_inf,
            } => {
                if t < t_conv {
                    let s = (t_conv - t) / t_conv;
                    let sp = s.powf(phi);
                    (
                        sp * s * (1.0 - rho_inf) + rho_inf,
                        -(phi + 1.0) / t_conv * sp * (1.0 - rho_inf),
                    )
                } else {
                    (rho_inf, 0.0)
                }
            }
            Self::Shifted {
                rho0, rho_inf, phi, ..
            } => {
                let ex = (-phi * t).exp();
                (
                    (rho0 - rho_inf) * ex + rho_inf,
                    -phi * (rho0 - rho_inf) * ex,
                )
            }
        }
    }

    /// `eta = rho_inf / artanh(rho_inf)` of eq. (12) (corrected; 1 for the shifted form).
    #[inline]
    pub fn eta(&self) -> f64 {
        match *self {
            Self::PredefinedTime { rho_inf, .. } => rho_inf / rho_inf.atanh(),
            Self::Shifted { .. } => 1.0,
        }
    }

    /// `(psi, psi')` of the shift function (M2); `(0, 0)` for M3.
    #[inline]
    pub fn shift(&self, t: f64) -> (f64, f64) {
        match *self {
            Self::Shifted { t_shift, .. } if t < t_shift => {
                let s = 1.0 - t.max(0.0) / t_shift;
                (s * s * s, -3.0 * s * s / t_shift)
            }
            _ => (0.0, 0.0),
        }
    }

    /// The bound on the tracking error at time `t` for a run whose initial error was `e0`:
    /// `(lower, upper)`. M3: `-+ eta artanh(rho)` (eq. (18); infinite at `t = 0`); M2:
    /// `psi e0 -+ rho`.
    #[inline]
    pub fn error_bounds(&self, t: f64, e0: f64) -> (f64, f64) {
        let (rho, _) = self.rho(t);
        match self {
            Self::PredefinedTime { .. } => {
                let b = if rho >= 1.0 {
                    f64::INFINITY
                } else {
                    self.eta() * rho.atanh()
                };
                (-b, b)
            }
            Self::Shifted { .. } => {
                let (psi, _) = self.shift(t);
                (psi * e0 - rho, psi * e0 + rho)
            }
        }
    }
}

/// Gains of the backstepping layer (diagonal matrices as vectors), paper 002 section IV.A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpcGains<const N: usize> {
    /// `k_1` of (27), (30).
    pub k1: SVector<f64, N>,
    /// `k_2` of (27), (36).
    pub k2: SVector<f64, N>,
    /// `r_1` of the command filter (26).
    pub r1: SVector<f64, N>,
    /// `r_2` of the command filter (26).
    pub r2: SVector<f64, N>,
    /// `h_1` of the compensator (27).
    pub h1: SVector<f64, N>,
    /// `h_2` of the compensator (27).
    pub h2: SVector<f64, N>,
    /// Learning rates: `Q_i = gamma_i I` of (37).
    pub gamma: SVector<f64, N>,
    /// Leakage `p` of (37).
    pub p: f64,
    /// Regularisation `delta` of the Moore-Penrose term of (36), `(v2^T)^+ ~ v2/(|v2|^2 +
    /// delta^2)`.
    pub delta: f64,
    /// Largest `|lambda|` used in the transformation (< 1); reaching it is a bound event.
    pub lambda_max: f64,
}

impl<const N: usize> PpcGains<N> {
    /// Every joint with the same gains (used for other arm sizes, e.g. the 7-joint benchmark).
    pub fn uniform(k1: f64, k2: f64, r: f64, h: f64, gamma: f64) -> Self {
        Self {
            k1: SVector::repeat(k1),
            k2: SVector::repeat(k2),
            r1: SVector::repeat(r),
            r2: SVector::repeat(r),
            h1: SVector::repeat(h),
            h2: SVector::repeat(h),
            gamma: SVector::repeat(gamma),
            p: 1.0,
            delta: 1e-3,
            lambda_max: 1.0 - 1e-6,
        }
    }

    fn validate(&self) -> Result<()> {
        for i in 0..N {
            ensure_positive("k1", self.k1[i])?;
            for (name, v) in named!(self => k2, r1, r2, h1, h2, gamma) {
                ensure_non_negative(name, v[i])?;
            }
        }
        ensure_non_negative("p", self.p)?;
        ensure_positive("delta", self.delta)?;
        ensure_positive("lambda_max", self.lambda_max)?;
        if self.lambda_max >= 1.0 {
            return Err(ExoError::invalid("lambda_max", "must be below 1"));
        }
        Ok(())
    }
}

/// What the controller reports about a run: whether and when an error reached its bound.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PpcStatus {
    /// Samples at which at least one joint's `|lambda|` reached `lambda_max` (the error at or
    /// past its performance bound).
    pub bound_samples: usize,
    /// Time and joint of the first such sample.
    pub first_bound: Option<(f64, usize)>,
    /// Samples at which an internal rate was not finite (the states were then held).
    pub nonfinite_samples: usize,
    /// Samples computed.
    pub samples: usize,
    /// When [`OnBound::Fallback`] took over (the time of the first bound event), if it did.
    pub fallback_since: Option<f64>,
}

/// What the controller does once an error reaches its bound (always reported in
/// [`PpcStatus`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OnBound<const N: usize> {
    /// Go on with the law, `|lambda|` clamped to `lambda_max` (the paper's law; under a torque
    /// limit it does not recover, see `docs/assumptions.md` D4).
    Continue,
    /// Latch to PD with gravity compensation, `tau = -kp e - kd e' + G0(q)`, for the rest of
    /// the run (until `reset`): a safe mode that keeps the arm bounded.
    Fallback {
        /// Proportional gains, N m/rad.
        kp: SVector<f64, N>,
        /// Derivative gains, N m s/rad.
        kd: SVector<f64, N>,
    },
}

/// The controller's internal states (eq. (26), (27), (37)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpcStates<const N: usize, const D: usize> {
    /// Command filter state `phi_1` (= `alpha_bar`).
    pub phi1: SVector<f64, N>,
    /// Command filter state `phi_2`.
    pub phi2: SVector<f64, N>,
    /// Compensation signal `xi_1`.
    pub xi1: SVector<f64, N>,
    /// Compensation signal `xi_2`.
    pub xi2: SVector<f64, N>,
    /// Weights, one column `W_i` per joint.
    pub w: SMatrix<f64, D, N>,
}

impl<const N: usize, const D: usize> PpcStates<N, D> {
    fn zeros() -> Self {
        Self {
            phi1: SVector::zeros(),
            phi2: SVector::zeros(),
            xi1: SVector::zeros(),
            xi2: SVector::zeros(),
            w: SMatrix::zeros(),
        }
    }

    fn all_finite(&self) -> bool {
        self.phi1.iter().all(|v| v.is_finite())
            && self.phi2.iter().all(|v| v.is_finite())
            && self.xi1.iter().all(|v| v.is_finite())
            && self.xi2.iter().all(|v| v.is_finite())
            && self.w.iter().all(|v| v.is_finite())
    }
}

/// Signals of the last sample, for logging and tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpcSignals<const N: usize> {
    /// Transformed error `theta` (15).
    pub theta: SVector<f64, N>,
    /// `lambda` (clamped).
    pub lambda: SVector<f64, N>,
    /// Virtual control `alpha` (30).
    pub alpha: SVector<f64, N>,
    /// `v2` (25).
    pub v2: SVector<f64, N>,
    /// Network term `W^T S(X)`.
    pub nn: SVector<f64, N>,
    /// Unsaturated torque (36).
    pub tau_raw: SVector<f64, N>,
}

/// The human side of (36): interaction torque `tau_h` and motion intention `q_d, q_d'` (zero in
/// the tracking experiment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanInput<const N: usize> {
    /// `tau_h` of (2), (6).
    pub tau_h: SVector<f64, N>,
    /// Human motion intention `q_d` of (6).
    pub q_hmi: SVector<f64, N>,
    /// `q_d'`.
    pub qd_hmi: SVector<f64, N>,
    /// Weight `c_mp` of (36)'s Moore-Penrose term (1: the paper's law; 0 drops it).
    pub mp_weight: f64,
}

impl<const N: usize> HumanInput<N> {
    /// No human: zero torque and intention, the Moore-Penrose term at its paper weight 1.
    pub fn none() -> Self {
        let z = SVector::zeros();
        Self {
            tau_h: z,
            q_hmi: z,
            qd_hmi: z,
            mp_weight: 1.0,
        }
    }
}

/// The normalised error `lambda = lam_raw` of (15) kept inside the bound: at or beyond
/// `lambda_max` (or NaN) it is `lambda_max sign(x)`, `x` the error it came from, and flagged.
#[inline]
fn bounded(lam_raw: f64, x: f64, lmax: f64) -> (f64, bool) {
    let at_bound = lam_raw.is_nan() || lam_raw.abs() >= lmax;
    (if at_bound { lmax * sign(x) } else { lam_raw }, at_bound)
}

/// Per-joint result of the error transformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transformed {
    /// `theta` of (15).
    pub theta: f64,
    /// `lambda` (clamped to `+-lambda_max`).
    pub lambda: f64,
    /// `varpi_1` of (22): `theta' = w1 e' + w2`.
    pub w1: f64,
    /// `varpi_2` of (23).
    pub w2: f64,
    /// `|lambda|` reached `lambda_max`.
    pub at_bound: bool,
}

/// M2/M3 for `N` joints, an RBF network with `L = 4 N` inputs and `D` nodes.
#[derive(Debug, Clone, PartialEq)]
pub struct PrescribedPerformance<const N: usize, const L: usize, const D: usize> {
    form: PerformanceForm,
    gains: PpcGains<N>,
    model: SerialArm<N>,
    network: RbfNetwork<L, D>,
    use_network: bool,
    tau_max: SVector<f64, N>,
    human: HumanInput<N>,
    on_bound: OnBound<N>,
    // Working state.
    states: PpcStates<N, D>,
    rates: PpcStates<N, D>,
    t_start: Option<f64>,
    t_last: f64,
    e0: SVector<f64, N>,
    status: PpcStatus,
    signals: PpcSignals<N>,
}

impl<const N: usize, const L: usize, const D: usize> PrescribedPerformance<N, L, D> {
    /// Builds the controller. `model` is the nominal model `M0, C0, G0`; `use_network = false`
    /// drops the network term (and its adaptation) for ablations.
    pub fn new(
        form: PerformanceForm,
        gains: PpcGains<N>,
        model: SerialArm<N>,
        network: RbfNetwork<L, D>,
        use_network: bool,
        tau_max: f64,
    ) -> Result<Self> {
        if L != 4 * N {
            return Err(ExoError::ShapeMismatch {
                name: "network inputs",
                expected: 4 * N,
                got: L,
            });
        }
        form.validate()?;
        gains.validate()?;
        ensure_positive("tau_max", tau_max)?;
        let z = SVector::<f64, N>::zeros();
        Ok(Self {
            form,
            gains,
            model,
            network,
            use_network,
            tau_max: SVector::repeat(tau_max),
            on_bound: OnBound::Continue,
            human: HumanInput::none(),
            states: PpcStates::zeros(),
            rates: PpcStates::zeros(),
            t_start: None,
            t_last: 0.0,
            e0: z,
            status: PpcStatus::default(),
            signals: PpcSignals {
                theta: z,
                lambda: z,
                alpha: z,
                v2: z,
                nn: z,
                tau_raw: z,
            },
        })
    }

    /// Sets what happens at a bound event (default [`OnBound::Continue`]); gains are checked.
    pub fn with_on_bound(mut self, on_bound: OnBound<N>) -> Result<Self> {
        if let OnBound::Fallback { kp, kd } = &on_bound {
            for i in 0..N {
                ensure_non_negative("fallback_kp", kp[i])?;
                ensure_non_negative("fallback_kd", kd[i])?;
            }
        }
        self.on_bound = on_bound;
        Ok(self)
    }

    /// The bound policy.
    pub fn on_bound(&self) -> &OnBound<N> {
        &self.on_bound
    }

    /// The form.
    pub fn form(&self) -> &PerformanceForm {
        &self.form
    }

    /// The gains.
    pub fn gains(&self) -> &PpcGains<N> {
        &self.gains
    }

    /// Output limit per joint.
    pub fn tau_max(&self) -> &SVector<f64, N> {
        &self.tau_max
    }

    /// The network.
    pub fn network(&self) -> &RbfNetwork<L, D> {
        &self.network
    }

    /// Whether the network term is used.
    pub fn uses_network(&self) -> bool {
        self.use_network
    }

    /// The run's status so far (bound events).
    pub fn status(&self) -> &PpcStatus {
        &self.status
    }

    /// Internal states.
    pub fn states(&self) -> &PpcStates<N, D> {
        &self.states
    }

    /// Signals of the last sample.
    pub fn signals(&self) -> &PpcSignals<N> {
        &self.signals
    }

    /// Initial error `e(0)` of the current run (zero before the first step).
    pub fn initial_error(&self) -> &SVector<f64, N> {
        &self.e0
    }

    /// Sets the human input of (36) (held until changed; zero after construction).
    pub fn set_human(&mut self, human: HumanInput<N>) -> Result<()> {
        ensure_finite("tau_h", human.tau_h.as_slice())?;
        ensure_finite("q_hmi", human.q_hmi.as_slice())?;
        ensure_finite("qd_hmi", human.qd_hmi.as_slice())?;
        ensure_finite("mp_weight", &[human.mp_weight])?;
        self.human = human;
        Ok(())
    }

    /// Restores the state after construction (the human input is kept).
    pub fn reset(&mut self) {
        self.states = PpcStates::zeros();
        self.rates = PpcStates::zeros();
        self.t_start = None;
        self.t_last = 0.0;
        self.e0 = SVector::zeros();
        self.status = PpcStatus::default();
    }

    /// Eq. (14)-(15), (21)-(23) for one joint at time `t` (since the start) and error `e`;
    /// `e0` is the joint's initial error (used by the shifted form only).
    #[inline]
    pub fn transform(&self, t: f64, e: f64, e0: f64) -> Transformed {
        let (rho, rho_dot) = self.form.rho(t);
        let lmax = self.gains.lambda_max;
        match self.form {
            PerformanceForm::PredefinedTime { .. } => {
                let eta = self.form.eta();
                let (lambda, at_bound) = bounded((e / eta).tanh() / rho, e, lmax);
                let chi = lambda * rho;
                let l2 = lambda * lambda;
                let den = 1.0 - l2;
                let sech2 = 1.0 - chi * chi;
                Transformed {
                    theta: lambda / den,
                    lambda,
                    w1: (1.0 + l2) * sech2 / (den * den * eta * rho),
                    w2: -(1.0 + l2) * chi * rho_dot / (den * den * rho * rho),
                    at_bound,
                }
            }
            PerformanceForm::Shifted { .. } => {
                let (psi, psi_dot) = self.form.shift(t);
                let es = e - psi * e0;
                let (lambda, at_bound) = bounded(es / rho, es, lmax);
                let es = lambda * rho;
                let l2 = lambda * lambda;
                let den = 1.0 - l2;
                let g = (1.0 + l2) / (den * den);
                Transformed {
                    theta: lambda / den,
                    lambda,
                    w1: g / rho,
                    w2: g * (-psi_dot * e0 / rho - es * rho_dot / (rho * rho)),
                    at_bound,
                }
            }
        }
    }

    /// One control sample at time `t` from the joint state `(q, qd)` and the reference `r`.
    pub fn command(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, N> {
        let g = self.gains;
        let first = self.t_start.is_none();
        let t0 = match self.t_start {
            Some(t0) => {
                let h = t - self.t_last;
                if h > 0.0 && h.is_finite() {
                    let s = &mut self.states;
                    let d = &self.rates;
                    s.phi1 += d.phi1 * h;
                    s.phi2 += d.phi2 * h;
                    s.xi1 += d.xi1 * h;
                    s.xi2 += d.xi2 * h;
                    s.w += d.w * h;
                }
                t0
            }
            None => {
                self.e0 = q - r.q;
                self.t_start = Some(t);
                t
            }
        };
        self.t_last = t;
        let tau_rel = t - t0;
        let e = q - r.q;

        // (15), (21)-(23)
        let mut theta = SVector::<f64, N>::zeros();
        let mut lambda = SVector::<f64, N>::zeros();
        let mut w1 = SVector::<f64, N>::zeros();
        let mut w2 = SVector::<f64, N>::zeros();
        let mut bound_joint = None;
        for i in 0..N {
            let tr = self.transform(tau_rel, e[i], self.e0[i]);
            theta[i] = tr.theta;
            lambda[i] = tr.lambda;
            w1[i] = tr.w1;
            w2[i] = tr.w2;
            if tr.at_bound && bound_joint.is_none() {
                bound_joint = Some(i);
            }
        }
        self.status.samples += 1;
        if let Some(i) = bound_joint {
            self.status.bound_samples += 1;
            if self.status.first_bound.is_none() {
                self.status.first_bound = Some((t, i));
            }
        }
        if let OnBound::Fallback { kp, kd } = self.on_bound {
            if self.status.first_bound.is_some() {
                if self.status.fallback_since.is_none() {
                    self.status.fallback_since = self.status.first_bound.map(|(tb, _)| tb);
                }
                // Safe mode: the backstepping states are frozen.
                self.rates = PpcStates::zeros();
                let tau =
                    -kp.component_mul(&e) - kd.component_mul(&(qd - r.qd)) + self.model.gravity(q);
                self.signals.tau_raw = tau;
                return saturate(&tau, &self.tau_max);
            }
        }

        // (30): alpha = q_c' - w1^-1 (k1 z1 + w2). w1 > 0 for |lambda| <= lambda_max.
        let z1 = theta;
        let alpha = SVector::<f64, N>::from_fn(|i, _| {
            r.qd[i] - (g.k1[i] * z1[i] + w2[i]) / w1[i].max(f64::MIN_POSITIVE)
        });
        if first {
            // The command filter starts on its input.
            self.states.phi1 = alpha;
            self.states.phi2 = SVector::zeros();
        }
        let s = self.states;
        // (26)
        let mut phi1_dot = SVector::<f64, N>::zeros();
        let mut phi2_dot = SVector::<f64, N>::zeros();
        for i in 0..N {
            let d = s.phi1[i] - alpha[i];
            phi1_dot[i] = -g.r1[i] * d.abs().sqrt() * sign(d) + s.phi2[i];
            phi2_dot[i] = -g.r2[i] * sign(s.phi2[i] - phi1_dot[i]);
        }
        let alpha_bar = s.phi1;
        let alpha_bar_dot = phi1_dot;
        // (24), (25)
        let z2 = qd - alpha_bar;
        let v1 = z1 - s.xi1;
        let v2 = z2 - s.xi2;
        // (27)
        let xi1_dot = SVector::<f64, N>::from_fn(|i, _| {
            -g.k1[i] * s.xi1[i] + w1[i] * (s.xi2[i] + (alpha_bar[i] - alpha[i]))
                - g.h1[i] * sign(s.xi1[i])
        });
        let xi2_dot =
            SVector::<f64, N>::from_fn(|i, _| -g.k2[i] * s.xi2[i] - g.h2[i] * sign(s.xi2[i]));
        // Network, X = [q, q', alpha_bar, alpha_bar'].
        let (nn, w_dot) = if self.use_network {
            let x = SVector::<f64, L>::from_fn(|k, _| {
                let (blk, i) = (k / N, k % N);
                match blk {
                    0 => q[i],
                    1 => qd[i],
                    2 => alpha_bar[i],
                    _ => alpha_bar_dot[i],
                }
            });
            let basis = self.network.basis(&x);
            let nn = s.w.transpose() * basis;
            // (37)
            let w_dot = SMatrix::<f64, D, N>::from_fn(|j, i| {
                g.gamma[i] * (v2[i] * basis[j] - g.p * s.w[(j, i)])
            });
            (nn, w_dot)
        } else {
            (SVector::zeros(), SMatrix::zeros())
        };
        // (36)
        let (m0, bias) = self.model.mass_matrix_and_bias(q, qd);
        let h = &self.human;
        let inner = -w1.component_mul(&v1) - nn - g.k2.component_mul(&z2) + alpha_bar_dot;
        // (36) with the sign of (q_d - q) re-derived (F2): v2^T (M0^-1 tau part) = scalar makes
        // (35) + (38) give (39).
        let scalar = (qd - h.qd_hmi - (h.q_hmi - q) - h.qd_hmi).dot(&h.tau_h);
        let mp = v2 * (h.mp_weight * scalar / (v2.norm_squared() + g.delta * g.delta));
        let tau_raw = bias - h.tau_h + m0 * (inner + mp);

        let rates = PpcStates {
            phi1: phi1_dot,
            phi2: phi2_dot,
            xi1: xi1_dot,
            xi2: xi2_dot,
            w: w_dot,
        };
        if rates.all_finite() && tau_raw.iter().all(|v| v.is_finite()) {
            self.rates = rates;
        } else {
            self.rates = PpcStates::zeros();
            self.status.nonfinite_samples += 1;
        }
        self.signals = PpcSignals {
            theta,
            lambda,
            alpha,
            v2,
            nn,
            tau_raw,
        };
        // A non-finite raw torque (only from non-finite input) is counted above and saturates
        // to 0 in `saturate`.
        saturate(&tau_raw, &self.tau_max)
    }
}

arm_controller!(
    [const D: usize]
    (1, 2) => PrescribedPerformance<1, 4, D>,
    (2, 4) => PrescribedPerformance<2, 8, D>,
    (3, 6) => PrescribedPerformance<3, 12, D>,
    (4, 8) => PrescribedPerformance<4, 16, D>,
    (5, 10) => PrescribedPerformance<5, 20, D>,
    (6, 12) => PrescribedPerformance<6, 24, D>,
    (7, 14) => PrescribedPerformance<7, 28, D>;
    |law, t, q, qd, r| law.command(t, &q, &qd, r),
    |law| PrescribedPerformance::reset(law)
);

/// M2/M3 for `N` joints (`L = 4 N` network inputs) with one of the network sizes the library
/// compiles: 3, 7 or 15 nodes (a size is a type parameter). The size difference is a few kB,
/// copied once per run: not worth boxing.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum PpcNodes<const N: usize, const L: usize> {
    /// 3 nodes.
    N3(PrescribedPerformance<N, L, 3>),
    /// 7 nodes.
    N7(PrescribedPerformance<N, L, 7>),
    /// 15 nodes.
    N15(PrescribedPerformance<N, L, 15>),
}

/// `$body` with `$c` bound to the controller of every network size of a [`PpcNodes`].
macro_rules! each_ppc_nodes {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            $crate::control::ppc::PpcNodes::N3($c) => $body,
            $crate::control::ppc::PpcNodes::N7($c) => $body,
            $crate::control::ppc::PpcNodes::N15($c) => $body,
        }
    };
}
pub(crate) use each_ppc_nodes;

/// Everything that builds M2/M3 on an `N`-joint arm besides the nominal model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpcSettings<const N: usize> {
    /// The performance function (M3: predefined time; M2: shifted).
    pub form: PerformanceForm,
    /// The backstepping gains.
    pub gains: PpcGains<N>,
    /// Network size: 3, 7 or 15.
    pub nodes: usize,
    /// Range of the centres on each input (the centres lie on the diagonal of `[lo, hi]^L`).
    pub centre_range: (f64, f64),
    /// Node width.
    pub width: f64,
    /// Whether the network term is used (false: the ablation).
    pub use_network: bool,
    /// Torque limit, N m.
    pub tau_max: f64,
    /// What to do once an error reaches its bound.
    pub on_bound: OnBound<N>,
}

impl<const N: usize> PpcSettings<N> {
    /// Checks the network size (the law's own checks run in [`PpcSettings::build`]).
    pub fn validate(&self) -> Result<()> {
        match self.nodes {
            3 | 7 | 15 => Ok(()),
            _ => Err(ExoError::invalid(
                "nodes",
                "must be one of 3, 7, 15 (the compiled network sizes)",
            )),
        }
    }

    /// The controller, with `model` as the nominal arm `M0, C0, G0` (`L = 4 N`).
    pub fn build<const L: usize>(&self, model: SerialArm<N>) -> Result<PpcNodes<N, L>> {
        PpcNodes::build(self, model)
    }

    /// The scalar keywords [`PpcSettings::set_scalar`] takes.
    pub const SCALARS: [&'static str; 7] = [
        "width", "tau_max", "t_conv", "phi", "rho_inf", "rho0", "t_shift",
    ];

    /// `"predefined"` (M3) or `"shifted"` (M2).
    pub const fn form_name(form: &PerformanceForm) -> &'static str {
        match form {
            PerformanceForm::PredefinedTime { .. } => "predefined",
            PerformanceForm::Shifted { .. } => "shifted",
        }
    }

    /// `"continue"` or `"fallback"`.
    pub const fn on_bound_name(on_bound: &OnBound<N>) -> &'static str {
        match on_bound {
            OnBound::Continue => "continue",
            OnBound::Fallback { .. } => "fallback",
        }
    }

    /// Sets the scalar keyword `name` (one of [`PpcSettings::SCALARS`]); a parameter of the
    /// other form (`t_conv` for M2; `rho0`, `t_shift` for M3) is accepted and unused, as the
    /// Python signature always allowed. `false` when `name` is not a scalar keyword.
    pub fn set_scalar(&mut self, name: &str, v: f64) -> bool {
        use PerformanceForm::{PredefinedTime as Pt, Shifted as Sh};
        match (name, &mut self.form) {
            ("width", _) => self.width = v,
            ("tau_max", _) => self.tau_max = v,
            ("t_conv", Pt { t_conv: x, .. })
            | ("rho0", Sh { rho0: x, .. })
            | ("t_shift", Sh { t_shift: x, .. })
            | ("phi", Pt { phi: x, .. } | Sh { phi: x, .. })
            | ("rho_inf", Pt { rho_inf: x, .. } | Sh { rho_inf: x, .. }) => *x = v,
            ("t_conv" | "rho0" | "t_shift", _) => {}
            _ => return false,
        }
        true
    }
}

impl<const N: usize, const L: usize> PpcNodes<N, L> {
    /// The controller of `settings`, with `model` as the nominal arm `M0, C0, G0`.
    pub fn build(settings: &PpcSettings<N>, model: SerialArm<N>) -> Result<Self> {
        settings.validate()?;
        let s = settings;
        let (lo, hi) = s.centre_range;
        macro_rules! make {
            ($d:literal, $v:ident) => {
                Self::$v(
                    PrescribedPerformance::<N, L, $d>::new(
                        s.form,
                        s.gains,
                        model,
                        RbfNetwork::diagonal(lo, hi, s.width)?,
                        s.use_network,
                        s.tau_max,
                    )?
                    .with_on_bound(s.on_bound)?,
                )
            };
        }
        Ok(match s.nodes {
            3 => make!(3, N3),
            15 => make!(15, N15),
            _ => make!(7, N7),
        })
    }

    /// The network size.
    pub fn nodes(&self) -> usize {
        match self {
            Self::N3(_) => 3,
            Self::N7(_) => 7,
            Self::N15(_) => 15,
        }
    }
    /// The bound events of the current run.
    pub fn status(&self) -> PpcStatus {
        each_ppc_nodes!(self, c => *c.status())
    }
    /// The performance function.
    pub fn form(&self) -> PerformanceForm {
        each_ppc_nodes!(self, c => *c.form())
    }
    /// The gains.
    pub fn gains(&self) -> PpcGains<N> {
        each_ppc_nodes!(self, c => *c.gains())
    }
    /// The policy at a bound.
    pub fn on_bound(&self) -> OnBound<N> {
        each_ppc_nodes!(self, c => *c.on_bound())
    }
    /// Whether the network term is used.
    pub fn uses_network(&self) -> bool {
        each_ppc_nodes!(self, c => c.uses_network())
    }
    /// Output limit per joint.
    pub fn tau_max(&self) -> SVector<f64, N> {
        each_ppc_nodes!(self, c => *c.tau_max())
    }
    /// `e(0)` of the current run.
    pub fn initial_error(&self) -> SVector<f64, N> {
        each_ppc_nodes!(self, c => *c.initial_error())
    }
    /// One control sample (see [`PrescribedPerformance::command`]).
    #[inline]
    pub fn command(
        &mut self,
        t: f64,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        r: &JointTrajectory<N>,
    ) -> SVector<f64, N> {
        each_ppc_nodes!(self, c => c.command(t, q, qd, r))
    }
    /// Restores the state after construction.
    pub fn reset(&mut self) {
        each_ppc_nodes!(self, c => PrescribedPerformance::reset(c))
    }
    /// Sets the human side of (36) for the next samples.
    pub fn set_human(&mut self, human: HumanInput<N>) -> Result<()> {
        each_ppc_nodes!(self, c => c.set_human(human))
    }
}

arm_controller!(
    []
    (1, 2) => PpcNodes<1, 4>,
    (2, 4) => PpcNodes<2, 8>,
    (3, 6) => PpcNodes<3, 12>,
    (4, 8) => PpcNodes<4, 16>,
    (5, 10) => PpcNodes<5, 20>,
    (6, 12) => PpcNodes<6, 24>,
    (7, 14) => PpcNodes<7, 28>;
    |law, t, q, qd, r| law.command(t, &q, &qd, r),
    |law| PpcNodes::reset(law)
);
