//! Paper 001's hardware-like two-rate loop of a cascaded law: the outer link stage sampled (zero-order hold of the
//! motor reference, extrapolated with its derivatives), the inner motor stage in continuous
//! time with the plant.
//!
//! This is the hardware-like reading of paper 001's cascades: its myRIO closed the link loop
//! at 21 Hz, and a motor drive runs its own loop far faster. With Table 4's inner gains that
//! loop has poles near `-K_v / J` (about -2e5 rad/s), so a sampled inner loop would need more
//! than about 125 kHz; it is integrated here with the plant instead (an L-stable integrator
//! handles the stiffness), which is the most favourable drive one can assume.
//!
//! A law whose realisation of `q_m^des'`, `q_m^des''` is a command filter or Levant's
//! differentiator runs it in the drive: fed the value of the last outer sample (zero-order
//! hold), its states advanced by RK4 at every integration step `dt` and its output held and
//! extrapolated over the step. With the analytic realisation the outer sample's jets are held
//! and extrapolated over the whole outer period.
//!
//! The loop itself (logging, checks, divergence) is `sim`'s; this file holds its body.

use nalgebra::{SMatrix, SVector, Vector2};

use crate::control::cascade::{extrapolate, Pair, J3};
use crate::control::realisation::{CascadeState, MotorReference};
use crate::control::CascadeLaw;
use crate::error::Result;
use crate::feedback::saturate;
use crate::model::{forward_difference_jacobian, Plant};
use crate::reference::{JointTrajectory, LogRow, ReferenceSignal};
use crate::sim::engine::{
    at_limit, check_run, run_loop, LoopBody, RunSummary, Sensor, SimConfig, TrajectoryLog,
};
use crate::sim::integrator::{Integrator, OdeSystem};

/// Plant plus inner stage, state `[x (8), inner states (2)]`, with the motor reference held
/// from the last outer sample.
struct InnerLoop<'a, P, L> {
    plant: &'a P,
    law: &'a L,
    held: Pair,
    t_held: f64,
    limit: Vector2<f64>,
}

impl<P: Plant<8, 2>, L: CascadeLaw> InnerLoop<'_, P, L> {
    fn command(&self, t: f64, z: &SVector<f64, 10>) -> (Vector2<f64>, Vector2<f64>) {
        let x = SVector::<f64, 8>::from_fn(|i, _| z[i]);
        let zi = Vector2::new(z[8], z[9]);
        let reference = extrapolate(&self.held, t - self.t_held);
        let (tau, rate) = self.law.inner(&x, &reference, &zi);
        (saturate(&tau, &self.limit), rate)
    }
}

impl<P: Plant<8, 2>, L: CascadeLaw> OdeSystem<10> for InnerLoop<'_, P, L> {
    fn rhs(&self, t: f64, z: &SVector<f64, 10>) -> SVector<f64, 10> {
        let x = SVector::<f64, 8>::from_fn(|i, _| z[i]);
        let (u, rate) = self.command(t, z);
        let xdot = self.plant.derivative(t, &x, &u);
        SVector::<f64, 10>::from_fn(|i, _| if i < 8 { xdot[i] } else { rate[i - 8] })
    }

    fn jacobian(&self, t: f64, z: &SVector<f64, 10>) -> SMatrix<f64, 10, 10> {
        self.jacobian_from(t, z, &self.rhs(t, z))
    }

    fn jacobian_from(
        &self,
        t: f64,
        z: &SVector<f64, 10>,
        fz: &SVector<f64, 10>,
    ) -> SMatrix<f64, 10, 10> {
        forward_difference_jacobian(|zp| self.rhs(t, zp), z, fz)
    }
}

/// Runs the two-rate loop: outer stage every `config.control_period` from the `sensor`'s
/// measurement (its states advanced by forward Euler), inner stage and plant integrated at
/// `config.dt`. The log's state rows are `[x (8), inner states (2)]`; command rows the
/// applied torque.
#[allow(clippy::too_many_arguments)]
pub fn simulate_multirate<L: CascadeLaw>(
    plant: &impl Plant<8, 2>,
    law: &L,
    reference: &impl ReferenceSignal<Sample = JointTrajectory<2>>,
    sensor: &mut impl Sensor<8, 8>,
    integrator: &mut impl Integrator<10>,
    x0: &SVector<f64, 8>,
    u_limit: &Vector2<f64>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary> {
    let counts = check_run(config, x0, u_limit, log, (10, JointTrajectory::<2>::WIDTH))?;
    sensor.reset();
    integrator.reset();
    let limit = u_limit.zip_map(&law.output_limit(), f64::min);
    let inner = InnerLoop {
        plant,
        law,
        held: [J3::new([0.0; 3]); 2],
        t_held: config.t0,
        limit,
    };
    let realisation = law.realisation();
    let mut body = TwoRate {
        analytic: matches!(realisation, MotorReference::Analytic),
        realisation,
        filter: CascadeState::zeros(),
        sampled_reference: inner.held,
        inner,
        reference,
        sensor,
        integrator,
        steps_per_control: counts.steps_per_control,
        control_period: config.control_period,
        outer_state: Vector2::zeros(),
        outer_rate: Vector2::zeros(),
    };
    let z0 = SVector::<f64, 10>::from_fn(|i, _| if i < 8 { x0[i] } else { 0.0 });
    run_loop(&mut body, z0, &counts, config, log)
}

/// The two-rate loop's body and state between outer samples.
struct TwoRate<'a, 's, P, L, R, S, I> {
    inner: InnerLoop<'a, P, L>,
    reference: &'a R,
    sensor: &'s mut S,
    integrator: &'s mut I,
    realisation: MotorReference,
    analytic: bool,
    /// Realisation states (slots 2.. of a cascade's state vector) and the value they are fed.
    filter: CascadeState,
    sampled_reference: Pair,
    steps_per_control: usize,
    control_period: f64,
    outer_state: Vector2<f64>,
    outer_rate: Vector2<f64>,
}

impl<P, L, R, S, I> LoopBody<10, 2> for TwoRate<'_, '_, P, L, R, S, I>
where
    P: Plant<8, 2>,
    L: CascadeLaw,
    R: ReferenceSignal<Sample = JointTrajectory<2>>,
    S: Sensor<8, 8>,
    I: Integrator<10>,
{
    type Row = JointTrajectory<2>;

    fn at(
        &mut self,
        k: usize,
        t: f64,
        z: &SVector<f64, 10>,
        log_now: bool,
        summary: &mut RunSummary,
    ) -> Option<(Vector2<f64>, JointTrajectory<2>)> {
        if k % self.steps_per_control == 0 {
            if k > 0 {
                self.outer_state += self.outer_rate * self.control_period;
            }
            let x = SVector::<f64, 8>::from_fn(|i, _| z[i]);
            let y = self.sensor.measure(t, &x);
            let law = self.inner.law;
            let (held, rate) = law.outer(&y, &self.outer_state, &self.reference.sample(t));
            if k == 0 {
                self.filter = self.realisation.start_pair(&held, &self.filter);
            }
            self.sampled_reference = held;
            self.inner.held = if self.analytic {
                held
            } else {
                self.realisation.realise_pair(&held, &self.filter).0
            };
            self.inner.t_held = t;
            self.outer_rate = if rate.iter().all(|v| v.is_finite()) {
                rate
            } else {
                Vector2::zeros()
            };
            summary.control_samples += 1;
            // Counted at the outer samples, so that saturated / control samples is a share.
            if at_limit(&self.inner.command(t, z).0, &self.inner.limit) {
                summary.saturated_samples += 1;
            }
        } else if !self.analytic {
            let realised = self
                .realisation
                .realise_pair(&self.sampled_reference, &self.filter);
            self.inner.held = realised.0;
            self.inner.t_held = t;
        }
        log_now.then(|| (self.inner.command(t, z).0, self.reference.sample(t)))
    }

    fn advance(&mut self, t: f64, z: &SVector<f64, 10>, dt: f64) -> SVector<f64, 10> {
        let next = self.integrator.step(&self.inner, t, z, dt);
        if !self.analytic {
            self.filter =
                advance_realisation(&self.realisation, &self.sampled_reference, &self.filter, dt);
        }
        next
    }
}

/// One RK4 step of length `h` of the realisation states in `w`, fed the constant `input`.
fn advance_realisation(
    realisation: &MotorReference,
    input: &Pair,
    w: &CascadeState,
    h: f64,
) -> CascadeState {
    let rate = |x: &CascadeState| realisation.realise_pair(input, x).1;
    let k1 = rate(w);
    let k2 = rate(&(w + k1 * (0.5 * h)));
    let k3 = rate(&(w + k2 * (0.5 * h)));
    let k4 = rate(&(w + k3 * h));
    w + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}
