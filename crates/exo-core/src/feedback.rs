//! The controller traits every engine runs, and output saturation: the room below `sim` and
//! `control` (laws implement these traits; engines depend on them, never on a law).
//!
//! - [`Controller`]: a sampled state machine, stepped once per control period.
//! - [`ContinuousController`]: a law in continuous time with `NC` internal states; [`Sampled`]
//!   runs it as a [`Controller`] (forward Euler between samples), the continuous-time engine
//!   integrates its states with the plant's.
//! - [`clip`] (a law's own limit, NaN kept visible) and [`saturate`] (the engines' last line
//!   of defence, NaN to zero).
//!
//! All working memory is taken at construction; nothing allocates or panics on finite input.

use nalgebra::SVector;

/// A sampled feedback controller producing `NU` commands from an `NY`-dimensional measurement.
pub trait Controller<const NY: usize, const NU: usize> {
    /// The reference sample the controller tracks.
    type Reference: Copy;
    /// Computes the command at time `t`. Called once per control period.
    fn step(&mut self, t: f64, y: &SVector<f64, NY>, r: &Self::Reference) -> SVector<f64, NU>;
    /// Restores the state the controller had right after construction.
    fn reset(&mut self);
}

/// A control law in continuous time with `NC` internal states.
pub trait ContinuousController<const NY: usize, const NU: usize, const NC: usize> {
    /// The reference sample the law tracks.
    type Reference: Copy;
    /// Internal states at the start of a run.
    fn initial_state(&self) -> SVector<f64, NC>;
    /// The state a run should start from when it starts "on the reference": `y` with the
    /// parts the law drives through an inner loop (the motor states of a cascade) moved to
    /// where the law commands them. Default: `y` unchanged.
    fn consistent_start(
        &self,
        _t: f64,
        y: &SVector<f64, NY>,
        _xc: &SVector<f64, NC>,
        _r: &Self::Reference,
    ) -> SVector<f64, NY> {
        *y
    }

    /// The internal states at the first sample of a run, from `xc` (the
    /// [`Self::initial_state`]) and the first measurement: a cascade's command filter starts
    /// in steady state on its first input. Default: `xc` unchanged.
    fn start_states(
        &self,
        _t: f64,
        _y: &SVector<f64, NY>,
        xc: &SVector<f64, NC>,
        _r: &Self::Reference,
    ) -> SVector<f64, NC> {
        *xc
    }

    /// `(command, d/dt internal states)` at time `t`; the command is already saturated.
    fn evaluate(
        &self,
        t: f64,
        y: &SVector<f64, NY>,
        xc: &SVector<f64, NC>,
        r: &Self::Reference,
    ) -> (SVector<f64, NU>, SVector<f64, NC>);
}

/// A continuous-time law run as a sampled controller: its internal states advance by forward
/// Euler over the time elapsed between two calls of [`Controller::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled<C, const NC: usize> {
    law: C,
    xc: SVector<f64, NC>,
    rate: SVector<f64, NC>,
    t_last: Option<f64>,
    /// The last finite command (first `NU` entries), held when a step's is not finite.
    last: [f64; MAX_HELD],
    held: usize,
    last_held: bool,
}

/// The widest command [`Sampled`] can hold (the laws of this crate have 2, 4 or 6 channels).
pub const MAX_HELD: usize = 8;

impl<C, const NC: usize> Sampled<C, NC> {
    /// Wraps `law`, its internal states at `initial`.
    pub fn with_state(law: C, initial: SVector<f64, NC>) -> Self {
        Self {
            law,
            xc: initial,
            rate: SVector::zeros(),
            t_last: None,
            last: [0.0; MAX_HELD],
            held: 0,
            last_held: false,
        }
    }

    /// Steps since the last reset at which a non-finite value inside the law (its command,
    /// or its internal states after a time jump) was refused: the state was not advanced
    /// and the last finite command (zero before the first) was returned instead.
    pub fn held_steps(&self) -> usize {
        self.held
    }

    /// True when the latest step held the last finite command (a device loop should treat
    /// the measurement or the timing that caused it as a fault).
    pub fn last_step_held(&self) -> bool {
        self.last_held
    }

    /// The wrapped law.
    pub fn law(&self) -> &C {
        &self.law
    }

    /// The current internal states.
    pub fn state(&self) -> &SVector<f64, NC> {
        &self.xc
    }
}

impl<C, const NY: usize, const NU: usize, const NC: usize> Controller<NY, NU> for Sampled<C, NC>
where
    C: ContinuousController<NY, NU, NC>,
{
    type Reference = C::Reference;

    /// One sample. Rule for non-finite internals (docs/assumptions.md I5): a state update
    /// that would make the internal states non-finite is not applied, and a command that is
    /// not finite is replaced by the last finite one (zero before the first); either counts in
    /// [`Sampled::held_steps`] and sets [`Sampled::last_step_held`].
    #[inline]
    fn step(&mut self, t: f64, y: &SVector<f64, NY>, r: &C::Reference) -> SVector<f64, NU> {
        const { assert!(NU <= MAX_HELD, "Sampled holds at most MAX_HELD channels") };
        let mut fault = false;
        if let Some(t_last) = self.t_last {
            let h = t - t_last;
            if h > 0.0 && h.is_finite() {
                let next = self.xc + self.rate * h;
                if next.iter().all(|v| v.is_finite()) {
                    self.xc = next;
                } else {
                    fault = true;
                }
            }
        } else {
            let start = self.law.start_states(t, y, &self.xc, r);
            if start.iter().all(|v| v.is_finite()) {
                self.xc = start;
            }
        }
        let (mut u, rate) = self.law.evaluate(t, y, &self.xc, r);
        if u.iter().all(|v| v.is_finite()) {
            self.last[..NU].copy_from_slice(u.as_slice());
        } else {
            fault = true;
            u = SVector::<f64, NU>::from_fn(|i, _| self.last[i]);
        }
        self.last_held = fault;
        if fault {
            self.held += 1;
        }
        // A non-finite rate (from non-finite input) must not poison the states for good.
        self.rate = if rate.iter().all(|v| v.is_finite()) {
            rate
        } else {
            SVector::zeros()
        };
        self.t_last = Some(t);
        u
    }

    fn reset(&mut self) {
        self.xc = self.law.initial_state();
        self.rate = SVector::zeros();
        self.t_last = None;
        self.last = [0.0; MAX_HELD];
        self.held = 0;
        self.last_held = false;
    }
}

/// Builds the sampled form of a law.
pub fn sampled<C, const NY: usize, const NU: usize, const NC: usize>(law: C) -> Sampled<C, NC>
where
    C: ContinuousController<NY, NU, NC>,
{
    let x0 = law.initial_state();
    Sampled::with_state(law, x0)
}

/// A law's own output limit: clips every channel of `u` to `[-limit_i, limit_i]` and keeps
/// NaN as NaN, so that a non-finite value inside the law stays visible to [`Sampled`] (which
/// then holds the last finite command) instead of silently becoming zero torque. The engines
/// apply [`saturate`] after the law.
#[inline]
pub fn clip<const N: usize>(u: &SVector<f64, N>, limit: &SVector<f64, N>) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| u[i].clamp(-limit[i], limit[i]))
}

/// Clips every channel of `u` to `[-limit_i, limit_i]`; NaN commands become 0 so that a fault
/// upstream can never command an unbounded torque (the engines' last line of defence).
#[inline]
pub fn saturate<const N: usize>(u: &SVector<f64, N>, limit: &SVector<f64, N>) -> SVector<f64, N> {
    SVector::<f64, N>::from_fn(|i, _| {
        let v = u[i];
        if v.is_nan() {
            0.0
        } else {
            v.clamp(-limit[i], limit[i])
        }
    })
}
