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

use nalgebra::{SMatrix, SVector, Vector2};

use crate::control::cascade::{extrapolate, Pair, J3};
use crate::control::realisation::{CascadeState, MotorReference};
use crate::control::CascadeLaw;
use crate::error::Result;
use crate::feedback::saturate;
use crate::model::{forward_difference_jacobian, Plant};
use crate::reference::{JointTrajectory, LogRow, ReferenceSignal};
use crate::sim::engine::{
    at_limit, check_run, RunStatus, RunSummary, Sensor, SimConfig, TrajectoryLog,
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
        forward_difference_jacobian(|zp| self.rhs(t, zp), z, &self.rhs(t, z))
    }
}

/// Runs the two-rate loop: outer stage every `config.control_period` from the `sensor`'s
/// measurement (its states advanced by forward Euler), inner stage and plant integrated at
/// `config.dt`. The log's state rows are `[x (8), inner states (2)]`; command rows the
/// applied torque.
#[allow(clippy::too_many_arguments)]
pub fn simulate_multirate<P, L, R, S, I>(
    plant: &P,
    law: &L,
    reference: &R,
    sensor: &mut S,
    integrator: &mut I,
    x0: &SVector<f64, 8>,
    u_limit: &Vector2<f64>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary>
where
    P: Plant<8, 2>,
    L: CascadeLaw,
    R: ReferenceSignal<Sample = JointTrajectory<2>>,
    S: Sensor<8, 8>,
    I: Integrator<10>,
{
    let counts = config.counts()?;
    check_run(
        &counts,
        x0.as_slice(),
        u_limit.as_slice(),
        log,
        (10, 2, JointTrajectory::<2>::WIDTH),
    )?;
    sensor.reset();
    integrator.reset();
    log.clear();
    let limit = u_limit.zip_map(&law.output_limit(), f64::min);
    let mut inner = InnerLoop {
        plant,
        law,
        held: [J3::new([0.0; 3]); 2],
        t_held: config.t0,
        limit,
    };
    let realisation = law.realisation();
    let analytic = matches!(realisation, MotorReference::Analytic);
    // Realisation states (slots 2.. of a cascade's state vector) and the value they are fed.
    let mut filter = CascadeState::zeros();
    let mut sampled_reference = inner.held;
    let mut z = SVector::<f64, 10>::from_fn(|i, _| if i < 8 { x0[i] } else { 0.0 });
    let mut outer_state = Vector2::zeros();
    let mut outer_rate = Vector2::zeros();
    let mut summary = RunSummary::started();
    let dt = config.dt;
    for k in 0..=counts.steps {
        let t = config.t0 + k as f64 * dt;
        if k % counts.steps_per_control == 0 {
            if k > 0 {
                outer_state += outer_rate * config.control_period;
            }
            let x = SVector::<f64, 8>::from_fn(|i, _| z[i]);
            let y = sensor.measure(t, &x);
            let (held, rate) = law.outer(&y, &outer_state, &reference.sample(t));
            if k == 0 {
                filter = realisation.start_pair(&held, &filter);
            }
            sampled_reference = held;
            inner.held = if analytic {
                held
            } else {
                realisation.realise_pair(&held, &filter).0
            };
            inner.t_held = t;
            outer_rate = if rate.iter().all(|v| v.is_finite()) {
                rate
            } else {
                Vector2::zeros()
            };
            summary.control_samples += 1;
            // Counted at the outer samples, so that saturated / control samples is a share.
            if at_limit(&inner.command(t, &z).0, &limit) {
                summary.saturated_samples += 1;
            }
        }
        if !analytic && k % counts.steps_per_control != 0 {
            inner.held = realisation.realise_pair(&sampled_reference, &filter).0;
            inner.t_held = t;
        }
        if k % config.log_every == 0 {
            let (u, _) = inner.command(t, &z);
            log.append(t, &z, &u, &reference.sample(t));
        }
        if k == counts.steps {
            break;
        }
        if k % crate::limits::CHECK_EVERY == 0 {
            crate::limits::check_interrupt()?;
        }
        z = integrator.step(&inner, t, &z, dt);
        if !analytic {
            filter = advance_realisation(&realisation, &sampled_reference, &filter, dt);
        }
        summary.steps += 1;
        if !z.iter().all(|v| v.is_finite()) {
            summary.status = RunStatus::Diverged { t: t + dt };
            break;
        }
    }
    summary.rows = log.rows();
    Ok(summary)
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
