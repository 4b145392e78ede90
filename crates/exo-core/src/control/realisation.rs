//! Realisations of a cascade's virtual motor reference `q_m^des` and its first two time
//! derivatives (paper 001 eq. (25), (35); the paper does not say how it obtained them).
//!
//! - [`MotorReference::Analytic`]: Taylor jets of the law (`crate::math::jet`), with the link
//!   acceleration and jerk predicted by the controller's model. Exact for a smooth law; for
//!   CT-ST-SMC it needs the derivatives of `|s|^(1/2) sign(s)`, which are unbounded at `s = 0`
//!   (ill-posed: floored and truncated, see `docs/assumptions.md` H).
//! - [`MotorReference::CommandFilter`]: the value of `q_m^des` passed through a critically
//!   damped linear filter `w^n / (s + w)^n`, `n = 2` or `3`; its states are the filtered
//!   reference and its derivatives (the backstepping "command filter" of Farrell et al. 2009).
//!   Started in steady state on the initial value (derivative states zero). Adds a lag of
//!   about `n / w` seconds.
//! - [`MotorReference::Levant`]: Levant's robust exact differentiator of order `n` (Levant
//!   2003, Int. J. Control 76(9/10), eq. (9); the recursive form), fed the value of
//!   `q_m^des`: exact after a finite time when `|f^(n+1)| <= L`, with the gains
//!   `lambda_0..5 = 1.1, 1.5, 2, 3, 5, 8` of that paper (valid for `n <= 5`).
//!
//! Each realisation carries at most [`MAX_STATES`] states per joint; a law keeps them in its
//! internal state vector after its own two states (see [`CASCADE_STATES`]).

use crate::control::cascade::{Pair, J3};
use crate::error::{ensure_positive, ExoError, Result};
use nalgebra::SVector;

/// Realisation states per joint (the largest supported filter or differentiator).
pub const MAX_STATES: usize = 4;

/// Internal states of a cascaded law: its own two (CT-ST-SMC's `z`, BS-ST-SMC's integral,
/// unused for CT-SMC), then [`MAX_STATES`] realisation states for the hip and for the knee
/// (unused beyond the realisation's own count). One size for every cascade on purpose: the
/// layout is shared by the laws, paper 001's registry and the Python `xc` columns (see
/// [`crate::control::CtSmc`]).
pub const CASCADE_STATES: usize = 2 + 2 * MAX_STATES;

/// The cascaded laws' internal state vector.
pub type CascadeState = SVector<f64, CASCADE_STATES>;

/// Levant (2003)'s gains `lambda_0 .. lambda_5` of the recursive differentiator (the last
/// equation, on `sign`, uses `lambda_0`; the first, on `|z_0 - f|^(n/(n+1))`, `lambda_n`).
pub const LEVANT_GAINS: [f64; 6] = [1.1, 1.5, 2.0, 3.0, 5.0, 8.0];

/// Supported differentiator orders: `1..=LEVANT_MAX_ORDER` (an order `n` differentiator has
/// `n + 1` states).
pub const LEVANT_MAX_ORDER: usize = MAX_STATES - 1;

/// Order and bandwidth (rad/s) of a command filter chosen by name without them.
pub const FILTER_DEFAULT_ORDER: usize = 2;
/// See [`FILTER_DEFAULT_ORDER`].
pub const FILTER_DEFAULT_BANDWIDTH: f64 = 2.0e4;
/// Order and Lipschitz constant of a Levant differentiator chosen by name without them.
pub const LEVANT_DEFAULT_ORDER: usize = 2;
/// See [`LEVANT_DEFAULT_ORDER`].
pub const LEVANT_DEFAULT_LIPSCHITZ: f64 = 1.0e4;

/// A realisation as a caller names it: the keywords `motor_reference` (`"analytic"`,
/// `"filter"`, `"levant"`, or `None` for the law's default), `reference_order`, `bandwidth`
/// (filter) and `lipschitz` (Levant). [`RealisationSpec::resolve`] holds every default and
/// every rule; bindings only fill it in.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RealisationSpec<'a> {
    /// `"analytic"`, `"filter"`, `"levant"`, or `None` for the law's default kind.
    pub kind: Option<&'a str>,
    /// Filter or differentiator order (`None`: the default of the kind).
    pub order: Option<i64>,
    /// Filter bandwidth, rad/s (`None`: the default).
    pub bandwidth: Option<f64>,
    /// Levant's Lipschitz constant (`None`: the default).
    pub lipschitz: Option<f64>,
}

impl RealisationSpec<'_> {
    /// The realisation these settings name, given the law's `default`. Nothing given: the
    /// default itself. A kind without settings takes the default's settings when the default
    /// is of that kind, [`FILTER_DEFAULT_ORDER`] ... otherwise. Settings of the wrong kind are
    /// refused, naming the keyword.
    pub fn resolve(&self, default: MotorReference) -> Result<MotorReference> {
        let order = match self.order {
            Some(n) if n < 1 => {
                return Err(ExoError::out_of_range(
                    "reference_order",
                    "must be at least 1",
                ))
            }
            Some(n) => Some(usize::try_from(n).unwrap_or(usize::MAX)),
            None => None,
        };
        let unset = order.is_none() && self.bandwidth.is_none() && self.lipschitz.is_none();
        let kind = match self.kind {
            Some(k) => k,
            None if unset => return Ok(default),
            None => default.kind(),
        };
        let named = |e: ExoError| match e {
            ExoError::InvalidArgument {
                name: "order",
                reason,
            } => ExoError::out_of_range("reference_order", reason),
            e => e,
        };
        match kind {
            "analytic" if unset => Ok(MotorReference::Analytic),
            "analytic" => Err(ExoError::invalid(
                "motor_reference",
                "'analytic' takes no reference_order, bandwidth or lipschitz",
            )),
            "filter" => {
                if self.lipschitz.is_some() {
                    return Err(ExoError::invalid(
                        "lipschitz",
                        "applies to motor_reference='levant'",
                    ));
                }
                let (d_order, d_bandwidth) = match default {
                    MotorReference::CommandFilter { order, bandwidth } => (order, bandwidth),
                    _ => (FILTER_DEFAULT_ORDER, FILTER_DEFAULT_BANDWIDTH),
                };
                let bandwidth = self.bandwidth.unwrap_or(d_bandwidth);
                ensure_positive("bandwidth", bandwidth)?;
                MotorReference::command_filter(order.unwrap_or(d_order), bandwidth).map_err(named)
            }
            "levant" => {
                if self.bandwidth.is_some() {
                    return Err(ExoError::invalid(
                        "bandwidth",
                        "applies to motor_reference='filter'",
                    ));
                }
                let lipschitz = self.lipschitz.unwrap_or(LEVANT_DEFAULT_LIPSCHITZ);
                ensure_positive("lipschitz", lipschitz)?;
                MotorReference::levant(order.unwrap_or(LEVANT_DEFAULT_ORDER), lipschitz)
                    .map_err(named)
            }
            _ => Err(ExoError::invalid(
                "motor_reference",
                "unknown realisation; expected 'analytic', 'filter' or 'levant'",
            )),
        }
    }
}

/// How `q_m^des'` and `q_m^des''` are obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MotorReference {
    /// Analytic differentiation (Taylor jets) with the model-predicted link acceleration.
    Analytic,
    /// Critically damped command filter `w^order / (s + w)^order`, `order` 2 or 3.
    CommandFilter {
        /// 2 or 3.
        order: usize,
        /// `w`, rad/s (> 0).
        bandwidth: f64,
    },
    /// Levant's robust exact differentiator (built by [`MotorReference::levant`], which
    /// computes its gains).
    Levant {
        /// `n`, 1 to [`LEVANT_MAX_ORDER`] (order 1 estimates no second derivative: 0 is fed).
        order: usize,
        /// `L`, the bound on `|f^(n+1)|` (units of `q_m^des` per s^(n+1), > 0).
        lipschitz: f64,
        /// The gains `lambda_(n-j) L^(1/(n-j+1))` of `order` and `lipschitz`, computed once.
        gains: LevantGains,
    },
}

impl MotorReference {
    /// A checked command filter.
    pub fn command_filter(order: usize, bandwidth: f64) -> Result<Self> {
        let r = Self::CommandFilter { order, bandwidth };
        r.validate()?;
        Ok(r)
    }

    /// A checked Levant differentiator.
    pub fn levant(order: usize, lipschitz: f64) -> Result<Self> {
        let r = Self::Levant {
            order,
            lipschitz,
            gains: LevantGains::new(order, lipschitz),
        };
        r.validate()?;
        Ok(r)
    }

    /// Checks the settings (order supported, bandwidth or Lipschitz constant positive).
    pub fn validate(&self) -> Result<()> {
        match *self {
            Self::Analytic => Ok(()),
            Self::CommandFilter { order, bandwidth } => {
                if !(2..=3).contains(&order) {
                    return Err(ExoError::invalid(
                        "order",
                        "a command filter has order 2 or 3",
                    ));
                }
                ensure_positive("bandwidth", bandwidth)
            }
            Self::Levant {
                order, lipschitz, ..
            } => {
                if !(1..=LEVANT_MAX_ORDER).contains(&order) {
                    return Err(ExoError::invalid(
                        "order",
                        "Levant's differentiator supports orders 1 to 3 here",
                    ));
                }
                ensure_positive("lipschitz", lipschitz)
            }
        }
    }

    /// States per joint.
    pub fn states(&self) -> usize {
        match *self {
            Self::Analytic => 0,
            Self::CommandFilter { order, .. } => order,
            Self::Levant { order, .. } => order + 1,
        }
    }

    /// Short name: `"analytic"`, `"filter"` or `"levant"`.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Analytic => "analytic",
            Self::CommandFilter { .. } => "filter",
            Self::Levant { .. } => "levant",
        }
    }

    /// Realisation states in steady state on the value `f` (derivative states zero).
    pub fn steady_state(&self, f: f64) -> [f64; MAX_STATES] {
        let mut w = [0.0; MAX_STATES];
        if self.states() > 0 {
            w[0] = f;
        }
        w
    }

    /// One joint: from the value `f` of `q_m^des` and the realisation states `w`, the realised
    /// reference `[value, first, second derivative]` and the states' rates. `analytic` is the
    /// law's own jet, returned unchanged by [`MotorReference::Analytic`].
    #[inline]
    pub fn realise(&self, analytic: J3, w: &[f64; MAX_STATES]) -> (J3, [f64; MAX_STATES]) {
        let f = analytic.d[0];
        let mut rate = [0.0; MAX_STATES];
        match *self {
            Self::Analytic => (analytic, rate),
            Self::CommandFilter { order, bandwidth } => {
                let wb = bandwidth;
                if order == 2 {
                    // (s + w)^2: p0'' + 2 w p0' + w^2 p0 = w^2 f.
                    let acc = wb * wb * (f - w[0]) - 2.0 * wb * w[1];
                    rate[0] = w[1];
                    rate[1] = acc;
                    (J3::new([w[0], w[1], acc]), rate)
                } else {
                    // (s + w)^3.
                    rate[0] = w[1];
                    rate[1] = w[2];
                    rate[2] = wb * wb * wb * (f - w[0]) - 3.0 * wb * wb * w[1] - 3.0 * wb * w[2];
                    (J3::new([w[0], w[1], w[2]]), rate)
                }
            }
            Self::Levant { order, gains, .. } => {
                levant_rates(order, &gains, f, w, &mut rate);
                (levant_reference(order, w), rate)
            }
        }
    }

    /// Both joints, on the law's state vector `xc` (realisation states after the law's two).
    #[inline]
    pub fn realise_pair(&self, analytic: &Pair, xc: &CascadeState) -> (Pair, CascadeState) {
        let mut rates = CascadeState::zeros();
        let mut out = *analytic;
        if matches!(self, Self::Analytic) {
            return (out, rates);
        }
        let w: [[f64; MAX_STATES]; 2] =
            core::array::from_fn(|i| core::array::from_fn(|k| xc[2 + i * MAX_STATES + k]));
        let realised: [(J3, [f64; MAX_STATES]); 2] = match *self {
            // Both joints' differentiators in lockstep (`levant_rates_of_signals`).
            Self::Levant { order, gains, .. } => {
                let [mut hip, mut knee] = [[0.0; MAX_STATES]; 2];
                let f = [analytic[0].d[0], analytic[1].d[0]];
                levant_rates_of_signals(order, &gains, f, [&w[0], &w[1]], [&mut hip, &mut knee]);
                [
                    (levant_reference(order, &w[0]), hip),
                    (levant_reference(order, &w[1]), knee),
                ]
            }
            _ => core::array::from_fn(|i| self.realise(analytic[i], &w[i])),
        };
        for (i, (jet, rate)) in realised.iter().enumerate() {
            out[i] = *jet;
            for (k, r) in rate.iter().enumerate() {
                rates[2 + i * MAX_STATES + k] = *r;
            }
        }
        (out, rates)
    }

    /// `xc` with the realisation states in steady state on `analytic`'s values.
    pub fn start_pair(&self, analytic: &Pair, xc: &CascadeState) -> CascadeState {
        let mut x = *xc;
        for (i, jet) in analytic.iter().enumerate() {
            let w = self.steady_state(jet.d[0]);
            for (k, v) in w.iter().enumerate() {
                x[2 + i * MAX_STATES + k] = *v;
            }
        }
        x
    }
}

/// The reference a Levant differentiator of order `order` realises from its states `w`:
/// `[z_0, z_1, z_2]` (order 1 estimates no second derivative: 0).
#[inline(always)]
fn levant_reference(order: usize, w: &[f64; MAX_STATES]) -> J3 {
    let second = if order >= 2 { w[2] } else { 0.0 };
    J3::new([w[0], w[1], second])
}

/// The indices within a cascade's state vector that carry dynamics: the law's first `own`
/// states, then the realisation's states of each joint. Returns the indices and their count
/// (the rest of the vector stays at zero with zero rate, and is left out of a linearisation).
pub fn active_states(own: usize, realisation: &MotorReference) -> ([usize; CASCADE_STATES], usize) {
    let mut idx = [0; CASCADE_STATES];
    let mut n = 0;
    for i in 0..own.min(2) {
        idx[n] = i;
        n += 1;
    }
    for joint in 0..2 {
        for k in 0..realisation.states() {
            idx[n] = 2 + joint * MAX_STATES + k;
            n += 1;
        }
    }
    (idx, n)
}

/// The gains `k_j = lambda_(n-j) L^(1/(n-j+1))` and exponents `p_j = (n-j)/(n-j+1)`,
/// `j = 0..=n`, of Levant's order-`n` differentiator with Lipschitz constant `L` (see
/// [`levant_rates`]). They depend on the settings only, so they are computed once when the
/// differentiator is built (the same `powf` and division as in the equation, hence the same
/// values), not at every evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevantGains {
    k: [f64; LEVANT_GAINS.len()],
    // Data, not constants: LLVM rewrites `powf(x, 0.5)` with a constant 0.5 as `sqrt(x)`,
    // which differs from libm's `pow` in the last bit for some `x` (docs/assumptions.md X).
    p: [f64; LEVANT_GAINS.len()],
}

impl LevantGains {
    /// Order `n <= 5` (a larger one is taken as 5); the caller checks the order and `L`.
    fn new(n: usize, lipschitz: f64) -> Self {
        let n = n.min(LEVANT_GAINS.len() - 1);
        let mut k = [0.0; LEVANT_GAINS.len()];
        let mut p = [0.0; LEVANT_GAINS.len()];
        for j in 0..=n {
            let m = (n - j) as f64; // exponent numerator
            k[j] = LEVANT_GAINS[n - j] * lipschitz.powf(1.0 / (m + 1.0));
            p[j] = m / (m + 1.0);
        }
        Self { k, p }
    }
}

/// `|x|^p sign(x)`.
#[inline(always)]
fn signed_power(x: f64, p: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.abs().powf(p).copysign(x)
    }
}

/// `sign(x)` (0 at 0), which is [`signed_power`]`(x, 0)`: `powf(|x|, 0)` is 1 for every `x`.
#[inline(always)]
fn sign(x: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        1.0_f64.copysign(x)
    }
}

/// Levant (2003) eq. (9), the recursive differentiator of order `n` on `f`:
/// `z_j' = v_j`, `v_j = -lambda_(n-j) L^(1/(n-j+1)) |z_j - v_(j-1)|^((n-j)/(n-j+1))
/// sign(z_j - v_(j-1)) + z_(j+1)` for `j < n` (`v_(-1) = f`), and
/// `z_n' = -lambda_0 L sign(z_n - v_(n-1))`, with the gains and exponents `gains` (built for
/// `n`). Writes the rates of `z_0..z_n` into `rate`. Any order 1 to 5 (the published gains;
/// another writes nothing); `n + 1 <= MAX_STATES` or 6 is checked by the caller.
#[inline]
pub fn levant_rates(n: usize, gains: &LevantGains, f: f64, z: &[f64], rate: &mut [f64]) {
    levant_rates_of_signals(n, gains, [f], [z], [rate]);
}

/// [`levant_rates`] of `J` differentiators with the same settings on the signals `f`, in
/// lockstep: equation `j` of every signal before equation `j + 1` of any (the signals are
/// independent, so each gets the values it would get alone; the independent `powf` calls
/// side by side let the processor overlap them).
#[inline(always)]
fn levant_rates_of_signals<const J: usize>(
    n: usize,
    gains: &LevantGains,
    f: [f64; J],
    z: [&[f64]; J],
    rate: [&mut [f64]; J],
) {
    // One unrolled body per order.
    match n {
        1 => levant_rates_of::<1, J>(gains, f, z, rate),
        2 => levant_rates_of::<2, J>(gains, f, z, rate),
        3 => levant_rates_of::<3, J>(gains, f, z, rate),
        4 => levant_rates_of::<4, J>(gains, f, z, rate),
        5 => levant_rates_of::<5, J>(gains, f, z, rate),
        _ => {}
    }
}

/// [`levant_rates_of_signals`] of the order `N`.
#[inline(always)]
fn levant_rates_of<const N: usize, const J: usize>(
    g: &LevantGains,
    f: [f64; J],
    z: [&[f64]; J],
    rate: [&mut [f64]; J],
) {
    let mut previous = f;
    for j in 0..N {
        for i in 0..J {
            let v = -g.k[j] * signed_power(z[i][j] - previous[i], g.p[j]) + z[i][j + 1];
            rate[i][j] = v;
            previous[i] = v;
        }
    }
    for i in 0..J {
        rate[i][N] = -g.k[N] * sign(z[i][N] - previous[i]);
    }
}

/// Levant's differentiator as a stand-alone estimator of a measured signal, integrated by
/// forward Euler at a fixed sample period (as on a device); up to order 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevantDifferentiator {
    order: usize,
    gains: LevantGains,
    z: [f64; 6],
    started: bool,
}

impl LevantDifferentiator {
    /// Order `n` (1 to 5) and Lipschitz constant `L` of `f^(n)` (> 0).
    pub fn new(order: usize, lipschitz: f64) -> Result<Self> {
        if !(1..=5).contains(&order) {
            return Err(ExoError::invalid(
                "order",
                "Levant's differentiator: orders 1 to 5 (the published gains)",
            ));
        }
        ensure_positive("lipschitz", lipschitz)?;
        Ok(Self {
            order,
            gains: LevantGains::new(order, lipschitz),
            z: [0.0; 6],
            started: false,
        })
    }

    /// The estimates `z_0 .. z_n` (the signal and its first `n` derivatives).
    pub fn estimate(&self) -> &[f64] {
        &self.z[..=self.order]
    }

    /// Feeds the sample `f` and advances the states by `h` seconds (explicit Euler, split into
    /// `substeps` equal steps). The first sample initialises `z_0 = f`.
    pub fn update(&mut self, f: f64, h: f64, substeps: usize) {
        if !self.started {
            self.z[0] = f;
            self.started = true;
        }
        let n = substeps.max(1);
        let step = h / n as f64;
        let mut rate = [0.0; 6];
        for _ in 0..n {
            levant_rates(self.order, &self.gains, f, &self.z, &mut rate);
            for (z, r) in self.z.iter_mut().zip(rate.iter()).take(self.order + 1) {
                *z += step * r;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_name_the_argument() {
        let e = MotorReference::command_filter(4, 100.0).unwrap_err();
        assert!(e.to_string().contains("order"), "{e}");
        let e = MotorReference::command_filter(2, 0.0).unwrap_err();
        assert!(e.to_string().contains("bandwidth"), "{e}");
        let e = MotorReference::levant(4, 1.0).unwrap_err();
        assert!(e.to_string().contains("order"), "{e}");
        let e = MotorReference::levant(2, -1.0).unwrap_err();
        assert!(e.to_string().contains("lipschitz"), "{e}");
        assert!(LevantDifferentiator::new(6, 1.0).is_err());
        assert!(LevantDifferentiator::new(2, f64::NAN).is_err());
    }

    #[test]
    fn levant_pair_in_lockstep_is_each_joint_alone() {
        let analytic = [J3::new([0.2, 1.0, 3.0]), J3::new([-0.4, 0.5, 2.0])];
        let mut xc = CascadeState::zeros();
        for (k, v) in xc.iter_mut().enumerate() {
            *v = (k as f64 * 0.37).sin() * 0.3;
        }
        for order in 1..=LEVANT_MAX_ORDER {
            let r = MotorReference::levant(order, 1e6).unwrap();
            let (out, rates) = r.realise_pair(&analytic, &xc);
            assert_eq!((rates[0], rates[1]), (0.0, 0.0));
            for (i, jet) in analytic.iter().enumerate() {
                let base = 2 + i * MAX_STATES;
                let w: [f64; MAX_STATES] = core::array::from_fn(|k| xc[base + k]);
                let (alone, rate) = r.realise(*jet, &w);
                assert_eq!(out[i].d.map(f64::to_bits), alone.d.map(f64::to_bits));
                for (k, v) in rate.iter().enumerate() {
                    assert_eq!(rates[base + k].to_bits(), v.to_bits(), "order {order}");
                    assert_eq!(*v != 0.0, k <= order, "order {order}, state {k}");
                }
            }
        }
    }

    #[test]
    fn filter_in_steady_state_stays() {
        let r = MotorReference::command_filter(3, 50.0).unwrap();
        let w = r.steady_state(0.7);
        let (out, rate) = r.realise(J3::new([0.7, 0.0, 0.0]), &w);
        assert_eq!(out.d, [0.7, 0.0, 0.0]);
        assert!(rate.iter().all(|v| *v == 0.0));
    }
}
