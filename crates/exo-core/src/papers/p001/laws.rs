//! Paper 001's five-law registry: one enum, used by simulation, tuning and the bindings.
//!
//! [`LawKind`] names a law as the paper's tables do (`pd_gravity`, `pid`, `ct_smc`,
//! `ct_stsmc`, `bs_stsmc`); [`Law`] holds a built law of that kind. Dispatch happens once per
//! run, outside the loop: every arm calls the same generic body.

use nalgebra::{SVector, Vector2};

use super::objective::TunableLaw;
use crate::control::{
    BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, CtSmc, CtSmcGains, CtSuperTwisting,
    CtSuperTwistingGains, Discretisation, MotorReference, PdGravity, PdGravityGains, Pid, PidGains,
    RealisationSpec, SwitchingFeedforward,
};
use crate::error::{ExoError, Result};
use crate::feedback::{sampled, ContinuousController};
use crate::model::SeaLeg;
use crate::reference::{FourierReference, JointTrajectory, ReferenceSignal};
use crate::sim::{
    simulate_continuous_recorded, simulate_recorded, IdentitySensor, Recorder, Rk4, Ros2,
    RunStatus, SimConfig,
};

/// The five laws of paper 001, by the names its tables use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LawKind {
    /// PD with gravity compensation, eq. (5).
    PdGravity,
    /// PID, eq. (11)-(12).
    Pid,
    /// Computed-torque sliding mode, eq. (17)-(26).
    CtSmc,
    /// Computed-torque super-twisting sliding mode, eq. (27)-(33).
    CtSuperTwisting,
    /// Backstepping with a super-twisting motor loop, eq. (34)-(49).
    Backstepping,
}

impl LawKind {
    /// Every kind, in the order of the paper's tables.
    pub const ALL: [Self; 5] = [
        Self::PdGravity,
        Self::Pid,
        Self::CtSmc,
        Self::CtSuperTwisting,
        Self::Backstepping,
    ];

    /// The table name (`pd_gravity`, `pid`, `ct_smc`, `ct_stsmc`, `bs_stsmc`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::PdGravity => "pd_gravity",
            Self::Pid => "pid",
            Self::CtSmc => "ct_smc",
            Self::CtSuperTwisting => "ct_stsmc",
            Self::Backstepping => "bs_stsmc",
        }
    }

    /// The kind of a table name.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or(ExoError::invalid(
                "controller",
                "unknown controller; known: pd_gravity, pid, ct_smc, ct_stsmc, bs_stsmc",
            ))
    }

    /// The tunable gains, as Table 4 and the Python constructors spell them (each a
    /// `[hip, knee]` pair).
    pub const fn gain_names(self) -> &'static [&'static str] {
        match self {
            Self::PdGravity => PdGravity::NAMES,
            Self::Pid => Pid::NAMES,
            Self::CtSmc => CtSmc::NAMES,
            Self::CtSuperTwisting => CtSuperTwisting::NAMES,
            Self::Backstepping => BacksteppingSuperTwisting::NAMES,
        }
    }

    /// A particle's coordinate names: each gain's `[hip]` and `[knee]`.
    pub fn coordinate_names(self) -> Vec<String> {
        let names = self.gain_names().iter();
        names
            .flat_map(|n| [format!("{n}[hip]"), format!("{n}[knee]")])
            .collect()
    }

    /// True for the cascaded laws (an outer link stage and an inner motor loop).
    pub const fn is_cascade(self) -> bool {
        matches!(
            self,
            Self::CtSmc | Self::CtSuperTwisting | Self::Backstepping
        )
    }

    /// The law's internal states (`ContinuousController`'s `NC`).
    pub const fn states(self) -> usize {
        match self {
            Self::PdGravity => 0,
            Self::Pid => 2,
            _ => crate::control::CASCADE_STATES,
        }
    }
}

/// A built law of paper 001.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// PD with gravity compensation.
    PdGravity(PdGravity),
    /// PID.
    Pid(Pid),
    /// Computed-torque sliding mode.
    CtSmc(CtSmc),
    /// Computed-torque super-twisting sliding mode.
    CtSuperTwisting(CtSuperTwisting),
    /// Backstepping with a super-twisting motor loop.
    Backstepping(BacksteppingSuperTwisting),
}

/// Runs `$body` with `$l` bound to the law inside `$law` (any variant).
#[macro_export]
#[doc(hidden)]
macro_rules! with_p001_law {
    ($law:expr, $l:ident => $body:expr) => {
        match $law {
            $crate::papers::p001::Law::PdGravity($l) => $body,
            $crate::papers::p001::Law::Pid($l) => $body,
            $crate::papers::p001::Law::CtSmc($l) => $body,
            $crate::papers::p001::Law::CtSuperTwisting($l) => $body,
            $crate::papers::p001::Law::Backstepping($l) => $body,
        }
    };
}

impl Law {
    /// Its kind.
    pub fn kind(&self) -> LawKind {
        match self {
            Self::PdGravity(_) => LawKind::PdGravity,
            Self::Pid(_) => LawKind::Pid,
            Self::CtSmc(_) => LawKind::CtSmc,
            Self::CtSuperTwisting(_) => LawKind::CtSuperTwisting,
            Self::Backstepping(_) => LawKind::Backstepping,
        }
    }

    /// Number of internal law states.
    pub fn states(&self) -> usize {
        self.kind().states()
    }

    /// `y` with the states a cascade drives through its inner loop moved onto the law's
    /// command (see `ContinuousController::consistent_start`).
    pub fn consistent_start(
        &self,
        t: f64,
        y: &SVector<f64, 8>,
        r: &JointTrajectory<2>,
    ) -> SVector<f64, 8> {
        fn with<
            C: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>>,
            const NC: usize,
        >(
            law: &C,
            t: f64,
            y: &SVector<f64, 8>,
            r: &JointTrajectory<2>,
        ) -> SVector<f64, 8> {
            law.consistent_start(t, y, &law.initial_state(), r)
        }
        with_p001_law!(self, l => with(l, t, y, r))
    }

    /// The tuning run of eq. (52): from the gravity-consistent start on the reference (motors
    /// on a cascade's virtual reference), without saturation, sampled with RK4 or in
    /// continuous time with ROS2, into `log` (width `8 + states` when `continuous`, else 8).
    pub fn run_unsaturated(
        &self,
        plant: &SeaLeg,
        reference: &FourierReference<2>,
        config: &SimConfig,
        continuous: bool,
        jacobian_every: usize,
        log: &mut impl LegRecorder,
    ) -> Result<RunStatus> {
        const C: usize = crate::control::CASCADE_STATES;
        let args = (plant, reference, config, continuous, jacobian_every);
        match self {
            Self::PdGravity(l) => run_unsaturated::<_, _, 0, 8>(l, args, log),
            Self::Pid(l) => run_unsaturated::<_, _, 2, 10>(l, args, log),
            Self::CtSmc(l) => run_unsaturated::<_, _, C, { 8 + C }>(l, args, log),
            Self::CtSuperTwisting(l) => run_unsaturated::<_, _, C, { 8 + C }>(l, args, log),
            Self::Backstepping(l) => run_unsaturated::<_, _, C, { 8 + C }>(l, args, log),
        }
    }
}

type RunArgs<'a> = (
    &'a SeaLeg,
    &'a FourierReference<2>,
    &'a SimConfig,
    bool,
    usize,
);

/// Where a tuning run's rows go ([`Law::run_unsaturated`]): a [`Recorder`] of every width a
/// law of the registry logs (8 plant states sampled; with its 2 or
/// [`crate::control::CASCADE_STATES`] states in continuous time), such as a
/// [`crate::sim::TrajectoryLog`] or eq. (52) computed as the run goes.
pub trait LegRecorder:
    Recorder<8, 2, JointTrajectory<2>>
    + Recorder<10, 2, JointTrajectory<2>>
    + Recorder<{ 8 + crate::control::CASCADE_STATES }, 2, JointTrajectory<2>>
{
}

impl<T> LegRecorder for T where
    T: Recorder<8, 2, JointTrajectory<2>>
        + Recorder<10, 2, JointTrajectory<2>>
        + Recorder<{ 8 + crate::control::CASCADE_STATES }, 2, JointTrajectory<2>>
{
}

/// The one body of [`Law::run_unsaturated`].
fn run_unsaturated<L, R, const NC: usize, const NA: usize>(
    law: &L,
    (plant, reference, config, continuous, jacobian_every): RunArgs<'_>,
    log: &mut R,
) -> Result<RunStatus>
where
    L: ContinuousController<8, 2, NC, Reference = JointTrajectory<2>> + Copy,
    R: Recorder<8, 2, JointTrajectory<2>> + Recorder<NA, 2, JointTrajectory<2>>,
{
    let r0 = reference.sample(config.t0);
    let x0 = law.consistent_start(
        config.t0,
        &plant.state_on(&r0.q, &r0.qd),
        &law.initial_state(),
        &r0,
    );
    let limit = Vector2::repeat(f64::MAX);
    let summary = if continuous {
        let mut integrator = Ros2::<NA>::with_refresh(jacobian_every);
        simulate_continuous_recorded::<_, _, _, _, _, 8, NC, 2, NA>(
            plant,
            law,
            reference,
            &mut integrator,
            &x0,
            &limit,
            config,
            log,
        )?
    } else {
        let mut c = sampled::<_, 8, 2, NC>(*law);
        simulate_recorded::<_, _, _, _, _, _, 8, 8, 2>(
            plant,
            &mut c,
            reference,
            &mut IdentitySensor,
            &mut Rk4,
            &x0,
            &limit,
            config,
            log,
        )?
    };
    Ok(summary.status)
}

/// A law's constructor settings, as `exoctl.controllers` takes them by keyword: its gains
/// (starting from the caller's base, e.g. Table 4's) and the settings the laws share;
/// [`LawSettings::new`] holds their defaults and [`BuildLaw::build`] applies the rules.
#[derive(Debug, Clone, PartialEq)]
pub struct LawSettings<G> {
    /// The gains.
    pub gains: G,
    /// A cascade's realisation of `q_m^des'`, `q_m^des''` by name (`None`: the law's default).
    pub motor_reference: Option<String>,
    /// The controller's model of the leg (Table 2's; PD+G and the cascades).
    pub model: SeaLeg,
    /// Its filter's or differentiator's order (`None`: the kind's default).
    pub reference_order: Option<i64>,
    /// Output limit per joint, N m (50).
    pub tau_max: f64,
    /// Its filter's bandwidth, rad/s (`None`: the default).
    pub bandwidth: Option<f64>,
    /// The super-twisting terms' discretisation, `"explicit"` or `"implicit"`.
    pub discretisation: String,
    /// Its differentiator's Lipschitz constant (`None`: the default).
    pub lipschitz: Option<f64>,
    /// The implicit discretisation's sample period, s.
    pub period: Option<f64>,
}

impl<G> LawSettings<G> {
    /// Every default, on `gains`.
    pub fn new(gains: G) -> Self {
        Self {
            gains,
            model: SeaLeg::paper(),
            tau_max: 50.0,
            motor_reference: None,
            reference_order: None,
            bandwidth: None,
            lipschitz: None,
            discretisation: "explicit".to_string(),
            period: None,
        }
    }

    /// The realisation these settings name for a law whose default is `default`, and the
    /// discretisation ([`RealisationSpec::resolve`], [`Discretisation::from_name`]).
    pub fn realisation(&self, default: MotorReference) -> Result<(MotorReference, Discretisation)> {
        let spec = RealisationSpec {
            kind: self.motor_reference.as_deref(),
            order: self.reference_order,
            bandwidth: self.bandwidth,
            lipschitz: self.lipschitz,
        };
        let d = Discretisation::from_name(&self.discretisation, self.period)?;
        Ok((spec.resolve(default)?, d))
    }
}

/// A law built from its [`LawSettings`] (checked by the law's constructor).
pub trait BuildLaw: Sized {
    /// Its gains.
    type Gains;
    /// The law.
    fn build(settings: &LawSettings<Self::Gains>) -> Result<Self>;
}

impl BuildLaw for PdGravity {
    type Gains = PdGravityGains;
    fn build(s: &LawSettings<PdGravityGains>) -> Result<Self> {
        Self::new(s.gains, s.model, s.tau_max)
    }
}

impl BuildLaw for Pid {
    type Gains = PidGains;
    fn build(s: &LawSettings<PidGains>) -> Result<Self> {
        Self::new(s.gains, s.tau_max)
    }
}

macro_rules! build_cascade {
    ($($law:ident($gains:ident)),*) => {$(
        impl BuildLaw for $law {
            type Gains = $gains;
            fn build(s: &LawSettings<$gains>) -> Result<Self> {
                let (realisation, discretisation) = s.realisation(Self::DEFAULT_REALISATION)?;
                Self::new(s.gains, s.model, s.tau_max)?
                    .with_realisation(realisation)?
                    .with_discretisation(discretisation)
            }
        }
    )*};
}

build_cascade!(
    CtSmc(CtSmcGains),
    CtSuperTwisting(CtSuperTwistingGains),
    BacksteppingSuperTwisting(BacksteppingSuperTwistingGains)
);

/// CT-SMC's boundary layer `phi` from a `[hip, knee]` pair: one for both joints (shown as a
/// pair like every gain, so a pair of equal values round-trips into the constructor).
pub fn one_boundary_layer(phi: Vector2<f64>) -> Result<f64> {
    if phi[0] != phi[1] {
        return Err(ExoError::invalid(
            "phi",
            "one boundary layer for both joints (equal values)",
        ));
    }
    Ok(phi[0])
}

/// `feedforward`'s modes: `"full"` or `"value"` ([`SwitchingFeedforward`]).
pub fn feedforward_from_name(name: &str) -> Result<SwitchingFeedforward> {
    match name {
        "full" => Ok(SwitchingFeedforward::Full),
        "value" => Ok(SwitchingFeedforward::ValueOnly),
        _ => Err(ExoError::invalid(
            "feedforward",
            "unknown mode; expected 'full' or 'value'",
        )),
    }
}

/// A realisation's settings `(order, bandwidth, lipschitz)`, `None` where its kind has none.
pub fn realisation_settings(r: &MotorReference) -> (Option<usize>, Option<f64>, Option<f64>) {
    match *r {
        MotorReference::Analytic => (None, None, None),
        MotorReference::CommandFilter { order, bandwidth } => (Some(order), Some(bandwidth), None),
        MotorReference::Levant {
            order, lipschitz, ..
        } => (Some(order), None, Some(lipschitz)),
    }
}

/// A short label of a realisation for tables and titles (with the discretisation when it is
/// implicit).
pub fn realisation_label(r: &MotorReference, d: Discretisation) -> String {
    let label = match *r {
        MotorReference::Analytic => "analytic q_m^des derivatives".to_string(),
        MotorReference::CommandFilter { order, bandwidth } => {
            format!("order-{order} command filter at {bandwidth} rad/s")
        }
        MotorReference::Levant {
            order, lipschitz, ..
        } => {
            format!("order-{order} Levant differentiator, L={lipschitz:e}")
        }
    };
    match d {
        Discretisation::Explicit => label,
        Discretisation::Implicit { period } => {
            format!("{label}, implicit super-twisting at h={period} s")
        }
    }
}
