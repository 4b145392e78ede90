//! One closed-loop run of paper 001's leg: the run spec (every default and every run-mode
//! rule, checked by [`RunSpec::validate`]) and its execution on the sampled, continuous-time
//! or two-rate engine. The bindings fill a spec from keyword arguments and call
//! [`RunSpec::execute`]; nothing else checks the rules.

use nalgebra::{SVector, Vector2};

use super::laws::{Law, LawKind};
use super::two_rate::simulate_multirate;
use crate::control::cascade::{ByRealisation, KnownRealisation};
use crate::error::{ensure_finite, ExoError, Result};
use crate::feedback::sampled;
use crate::model::SeaLeg;
use crate::reference::JointTrajectory;
use crate::reference::{JointReference, ReferenceSignal};
use crate::sim::{
    simulate_continuous_recorded, simulate_recorded, EncoderSensor, IdentitySensor, Recorder, Rk4,
    Ros2, RunChecks, RunStatus, RunSummary, Sensor, SimConfig, TrajectoryLog,
};

/// The integrator of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integration {
    /// Explicit RK4.
    Rk4,
    /// L-stable Rosenbrock W-method, the Jacobian recomputed every `refresh_every` steps.
    Ros2 {
        /// At least 1.
        refresh_every: usize,
    },
}

impl Integration {
    /// The default integrator of a run: ROS2 (L-stable) when a cascaded law's motor loop is
    /// integrated with the plant (`continuous`, or `two_rate`: poles near -2.5e5 rad/s with
    /// Table 4's gains), RK4 otherwise.
    pub fn default_for(
        law: LawKind,
        continuous: bool,
        two_rate: bool,
        refresh_every: usize,
    ) -> Self {
        if law.is_cascade() && (continuous || two_rate) {
            Self::Ros2 { refresh_every }
        } else {
            Self::Rk4
        }
    }

    /// The integrator named `"rk4"` or `"ros2"` (ROS2's Jacobian refreshed every
    /// `refresh_every` steps).
    pub fn from_name(name: &str, refresh_every: usize) -> Result<Self> {
        match name {
            "rk4" => Ok(Self::Rk4),
            "ros2" => Ok(Self::Ros2 { refresh_every }),
            _ => Err(ExoError::invalid(
                "integrator",
                "unknown integrator; expected 'rk4' or 'ros2'",
            )),
        }
    }

    /// `"rk4"` or `"ros2"`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rk4 => "rk4",
            Self::Ros2 { .. } => "ros2",
        }
    }
}

/// `inner_loop`'s modes: `"continuous"` (a cascade's motor loop in continuous time, `true`)
/// or `"sampled"` (`false`).
pub fn inner_loop_from_name(mode: &str) -> Result<bool> {
    match mode {
        "sampled" => Ok(false),
        "continuous" => Ok(true),
        _ => Err(ExoError::invalid(
            "inner_loop",
            "unknown mode; expected 'sampled' or 'continuous'",
        )),
    }
}

/// The name of an `inner_loop` mode (see [`inner_loop_from_name`]).
pub const fn inner_loop_name(continuous: bool) -> &'static str {
    if continuous {
        "continuous"
    } else {
        "sampled"
    }
}

/// Seeded encoders on the four joint angles (velocities differenced from the counts);
/// [`EncoderSettings::default`] holds the defaults (`counts_per_rev` has none: 0 is refused).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderSettings {
    /// Counts per joint revolution (required).
    pub counts_per_rev: f64,
    /// Angle noise, rad.
    pub angle_noise_std: f64,
    /// Noise seed (42).
    pub seed: u64,
}

impl Default for EncoderSettings {
    fn default() -> Self {
        Self {
            counts_per_rev: 0.0,
            angle_noise_std: 0.0,
            seed: 42,
        }
    }
}

/// One run of a paper-001 law on the SEA leg; [`RunSpec::new`] holds the defaults.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// The plant (the condition's).
    pub plant: SeaLeg,
    /// The law.
    pub law: Law,
    /// The reference: the gait (a Fourier series), or a spline or recorded trajectory.
    pub reference: JointReference<2>,
    /// Simulated time, s.
    pub duration: f64,
    /// Integration step, s.
    pub dt: f64,
    /// Controller period, s (`None`: every step; must be `None` when `continuous`).
    pub control_period: Option<f64>,
    /// Start time, s (0).
    pub t0: f64,
    /// Log every this many steps (1).
    pub log_every: usize,
    /// Initial state (`None`: on the reference, springs deflected against gravity, a
    /// cascade's motors on its virtual reference).
    pub x0: Option<SVector<f64, 8>>,
    /// Actuator limit per joint, N m (`None`: the plant's `tau_rated`).
    pub u_limit: Option<Vector2<f64>>,
    /// Integrate the law's states with the plant's (false).
    pub continuous: bool,
    /// The integrator by name, `"rk4"` or `"ros2"` (`None`: [`Integration::default_for`]).
    pub integrator: Option<String>,
    /// A cascade's motor loop in continuous time, its link stage sampled (false).
    pub two_rate: bool,
    /// Encoders (`None`: perfect measurement).
    pub sensor: Option<EncoderSettings>,
    /// The run checks beyond divergence (their defaults).
    pub checks: RunChecks,
    /// With ROS2, recompute its Jacobian every this many steps (1).
    pub jacobian_every: usize,
}

impl RunSpec {
    /// A sampled RK4 run with every default.
    pub fn new(
        plant: SeaLeg,
        law: Law,
        reference: impl Into<JointReference<2>>,
        duration: f64,
        dt: f64,
    ) -> Self {
        Self {
            plant,
            law,
            reference: reference.into(),
            duration,
            dt,
            control_period: None,
            t0: 0.0,
            log_every: 1,
            x0: None,
            u_limit: None,
            integrator: None,
            jacobian_every: 1,
            continuous: false,
            two_rate: false,
            sensor: None,
            checks: RunChecks::default(),
        }
    }

    /// The run-mode rules: a two-rate loop needs a sampled run of a cascaded law; a
    /// continuous-time run has neither a sampled sensor nor a control period; the counts, the
    /// limit and the initial state are valid.
    pub fn validate(&self) -> Result<()> {
        self.checks.validate()?;
        self.integration()?;
        if self.two_rate && (self.continuous || !self.law.kind().is_cascade()) {
            return Err(ExoError::invalid(
                "inner_loop",
                "'continuous' applies to a sampled run of a cascaded law (CtSmc, \
                 CtSuperTwisting, BacksteppingSuperTwisting)",
            ));
        }
        if self.continuous && self.sensor.is_some() {
            return Err(ExoError::invalid(
                "sensor",
                "a continuous-time run measures the state exactly (no sampled sensor)",
            ));
        }
        if self.log_every < 1 {
            return Err(ExoError::invalid("log_every", "must be at least 1"));
        }
        if self.continuous && self.control_period.is_some() {
            return Err(ExoError::invalid(
                "control_period",
                "a continuous-time run has no control period (pass None)",
            ));
        }
        self.config().counts()?;
        if let Some(limit) = &self.u_limit {
            ensure_finite("u_limit", limit.as_slice())?;
            if limit.iter().any(|v| *v <= 0.0) {
                return Err(ExoError::invalid("u_limit", "must be strictly positive"));
            }
        }
        if let Some(x0) = &self.x0 {
            ensure_finite("x0", x0.as_slice())?;
        }
        Ok(())
    }

    /// The integrator the run uses.
    pub fn integration(&self) -> Result<Integration> {
        if self.jacobian_every < 1 {
            return Err(ExoError::invalid("jacobian_every", "must be at least 1"));
        }
        match &self.integrator {
            Some(name) => Integration::from_name(name, self.jacobian_every),
            None => Ok(Integration::default_for(
                self.law.kind(),
                self.continuous,
                self.two_rate,
                self.jacobian_every,
            )),
        }
    }

    /// The engine's timing.
    pub fn config(&self) -> SimConfig {
        SimConfig {
            t0: self.t0,
            duration: self.duration,
            dt: self.dt,
            control_period: self.control_period.unwrap_or(self.dt),
            log_every: self.log_every,
        }
    }

    /// Internal law states logged beside the plant's (continuous: the law's; two-rate: the
    /// inner stage's two; sampled: none).
    pub fn logged_states(&self) -> usize {
        if self.continuous {
            self.law.states()
        } else if self.two_rate {
            2
        } else {
            0
        }
    }

    /// The actuator limit the run applies.
    pub fn limit(&self) -> Vector2<f64> {
        self.u_limit
            .unwrap_or_else(|| Vector2::repeat(self.plant.params().tau_rated))
    }

    /// The initial state the run starts from.
    pub fn start(&self) -> SVector<f64, 8> {
        self.x0.unwrap_or_else(|| {
            let r0 = self.reference.sample(self.t0);
            self.law
                .consistent_start(self.t0, &self.plant.state_on(&r0.q, &r0.qd), &r0)
        })
    }

    /// Checks the spec and reserves its log: everything that can fail before a run starts
    /// (a log too large for the limit or the machine names `log_every`).
    pub fn prepare(self) -> Result<PreparedRun> {
        self.validate()?;
        let counts = self.config().counts()?;
        let log = TrajectoryLog::try_new(counts.rows, 8 + self.logged_states(), 2, 0)?;
        let sensor = match self.sensor {
            None => AnySensor::Identity,
            Some(s) => AnySensor::Encoder(Box::new(EncoderSensor::<8>::sea_leg(
                s.counts_per_rev,
                s.angle_noise_std,
                s.seed,
            )?)),
        };
        let (x0, limit, integration) = (self.start(), self.limit(), self.integration()?);
        Ok(PreparedRun {
            integration,
            steps: counts.steps,
            spec: self,
            sensor,
            log,
            x0,
            limit,
        })
    }

    /// Prepares and runs.
    pub fn execute(self) -> Result<(RunSummary, TrajectoryLog)> {
        self.prepare()?.execute()
    }
}

macro_rules! sampled_run {
    ($law:expr, $nc:tt, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        // The perfect sensor gets its own monomorphised loop: dispatching on the sensor at
        // every sample costs about 20 % of a PD+G step.
        match $sensor {
            AnySensor::Identity => {
                sampled_run!(@with $law, $nc, $plant, $reference, &mut IdentitySensor, $method, $x0, $limit, $config, $log)
            }
            AnySensor::Encoder(encoder) => {
                sampled_run!(@with $law, $nc, $plant, $reference, encoder.as_mut(), $method, $x0, $limit, $config, $log)
            }
        }
    }};
    (@with $law:expr, $nc:tt, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        let mut controller = sampled::<_, 8, 2, $nc>($law);
        match $method {
            Integration::Rk4 => simulate_recorded(
                $plant, &mut controller, $reference, $sensor, &mut Rk4, $x0, $limit, $config,
                $log,
            ),
            Integration::Ros2 { refresh_every } => simulate_recorded(
                $plant,
                &mut controller,
                $reference,
                $sensor,
                &mut Ros2::<8>::with_refresh(refresh_every),
                $x0,
                $limit,
                $config,
                $log,
            ),
        }
    }};
}

macro_rules! two_rate_run {
    ($law:expr, $plant:expr, $reference:expr, $sensor:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        match $method {
            Integration::Rk4 => simulate_multirate(
                $plant, &$law, $reference, $sensor, &mut Rk4, $x0, $limit, $config, $log,
            ),
            Integration::Ros2 { refresh_every } => simulate_multirate(
                $plant,
                &$law,
                $reference,
                $sensor,
                &mut Ros2::<10>::with_refresh(refresh_every),
                $x0,
                $limit,
                $config,
                $log,
            ),
        }
    }};
}

macro_rules! continuous_run {
    ($law:expr, $nc:tt, $na:tt, $plant:expr, $reference:expr, $method:expr, $x0:expr, $limit:expr, $config:expr, $log:expr) => {{
        match $method {
            Integration::Rk4 => simulate_continuous_recorded::<_, _, _, _, _, 8, $nc, 2, $na>(
                $plant, &$law, $reference, &mut Rk4, $x0, $limit, $config, $log,
            ),
            Integration::Ros2 { refresh_every } => {
                simulate_continuous_recorded::<_, _, _, _, _, 8, $nc, 2, $na>(
                    $plant,
                    &$law,
                    $reference,
                    &mut Ros2::<$na>::with_refresh(refresh_every),
                    $x0,
                    $limit,
                    $config,
                    $log,
                )
            }
        }
    }};
}

/// A cascade in continuous time through [`KnownRealisation`] (the same numbers; no test of the
/// realisation in the right-hand side, so the law and the plant share their `sin`/`cos`).
macro_rules! cascade_run {
    ($law:expr, $nc:tt, $($rest:expr),+) => {{
        match KnownRealisation::of(&$law) {
            ByRealisation::Analytic(law) => continuous_run!(law, $nc, { 8 + $nc }, $($rest),+),
            ByRealisation::Realised(law) => continuous_run!(law, $nc, { 8 + $nc }, $($rest),+),
        }
    }};
}

/// The plant's angle and velocity columns of a SEA-leg log row (`[q_e, q_e', q_m, q_m']`
/// first, the law's states after).
const ANGLES: [usize; 4] = [0, 1, 4, 5];
const VELOCITIES: [usize; 4] = [2, 3, 6, 7];

/// The checks beyond divergence on a SEA-leg run: the row checks' verdicts ([`RowChecks`]) and
/// the torque at its limit for at most the settable share of the control samples.
fn assess(
    summary: &mut RunSummary,
    log: &TrajectoryLog,
    limit: &Vector2<f64>,
    rows: &RowChecks,
    checks: &RunChecks,
) {
    if let Some(t) = rows.left_at {
        summary.flag(RunStatus::LeftEnvelope { t });
    }
    summary.check_saturation(log, limit.as_slice(), checks);
    if let Some(t) = rows.lost_at {
        summary.flag(RunStatus::LostTracking { t });
    }
}

/// The checks of each logged row of a SEA-leg run: the first logged time at which a link angle
/// is further than `tracking_bound` from the reference (or the error is NaN), and the first at
/// which the plant's angles or velocities leave the envelope (`RunChecks::outside_envelope`).
/// Made as the rows are recorded ([`Tracked`]; measured: the pass over the finished log cost
/// about 3 % of a PD+G run, docs/assumptions.md Y).
#[derive(Debug, Clone, Copy)]
struct RowChecks {
    checks: RunChecks,
    lost_at: Option<f64>,
    left_at: Option<f64>,
}

impl RowChecks {
    fn new(checks: RunChecks) -> Self {
        Self {
            checks,
            lost_at: None,
            left_at: None,
        }
    }

    /// The checks at one row: reference angles `q_ref`, state `z` (link angles first).
    #[inline]
    fn observe(&mut self, t: f64, q_ref: &Vector2<f64>, z: &[f64]) {
        if self.lost_at.is_none() {
            let e = (0..2).map(|j| (q_ref[j] - z[j]).abs()).fold(0.0, f64::max);
            if e.is_nan() || e > self.checks.tracking_bound {
                self.lost_at = Some(t);
            }
        }
        if self.left_at.is_none() && self.checks.outside_envelope(z, &ANGLES, &VELOCITIES) {
            self.left_at = Some(t);
        }
    }

    /// The checks over a finished log, each row's reference sampled again (the two-rate loop,
    /// whose rows [`Tracked`] does not see).
    fn replay(&mut self, log: &TrajectoryLog, reference: &JointReference<2>) {
        let width = log.widths().0;
        for (t, row) in log.t.iter().zip(log.x.chunks_exact(width)) {
            self.observe(*t, &reference.sample(*t).q, row);
        }
    }
}

/// A SEA-leg run's log (which does not record the reference) with its row checks made as the
/// rows are logged, from the reference sample the loop computed for the row (measured:
/// sampling the reference again for every row afterwards cost about a tenth of a PD+G run,
/// docs/assumptions.md V). Only `r.q` is read, so the compiler drops the arithmetic of the
/// reference's higher derivatives where the law does not read them either (Y).
struct Tracked<'a> {
    log: &'a mut TrajectoryLog,
    checks: RowChecks,
}

impl<const NZ: usize> Recorder<NZ, 2, JointTrajectory<2>> for Tracked<'_> {
    #[inline]
    fn begin(&mut self) {
        Recorder::<NZ, 2, JointTrajectory<2>>::begin(&mut *self.log);
        self.checks = RowChecks::new(self.checks.checks);
    }

    // Always inlined: called with a reference to the loop's sample, an out-of-line call makes
    // the compiler store (and so compute) fields of it that nothing reads (measured, Y).
    #[inline(always)]
    fn record(&mut self, t: f64, z: &SVector<f64, NZ>, u: &Vector2<f64>, r: &JointTrajectory<2>) {
        self.log.append_states(t, z, u);
        self.checks.observe(t, &r.q, z.as_slice());
    }
}

/// The sensors a sampled run can use (dispatch per measurement is negligible next to a step).
enum AnySensor {
    Identity,
    Encoder(Box<EncoderSensor<8>>),
}

impl Sensor<8, 8> for AnySensor {
    #[inline]
    fn measure(&mut self, t: f64, x: &SVector<f64, 8>) -> SVector<f64, 8> {
        match self {
            Self::Identity => *x,
            Self::Encoder(s) => s.measure(t, x),
        }
    }
    fn reset(&mut self) {
        if let Self::Encoder(s) = self {
            s.reset();
        }
    }
}

/// A checked run with its log reserved; [`PreparedRun::execute`] needs no allocation beyond
/// what it holds.
pub struct PreparedRun {
    spec: RunSpec,
    integration: Integration,
    steps: usize,
    sensor: AnySensor,
    log: TrajectoryLog,
    x0: SVector<f64, 8>,
    limit: Vector2<f64>,
}

impl PreparedRun {
    /// The spec.
    pub fn spec(&self) -> &RunSpec {
        &self.spec
    }

    /// The integrator it runs with.
    pub fn integration(&self) -> Integration {
        self.integration
    }

    /// True when every step is explicit (RK4): a step's cost is then known to within a small
    /// factor of the law's, with no Jacobian or linear solve.
    pub fn is_explicit(&self) -> bool {
        self.integration == Integration::Rk4
    }

    /// The integration steps the run makes (checked when prepared).
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Runs the simulation and applies the run checks.
    pub fn execute(self) -> Result<(RunSummary, TrajectoryLog)> {
        let (checks, limit) = (self.spec.checks, self.limit);
        let (mut summary, log, rows) = self.run()?;
        assess(&mut summary, &log, &limit, &rows, &checks);
        Ok((summary, log))
    }

    fn run(mut self) -> Result<(RunSummary, TrajectoryLog, RowChecks)> {
        let spec = &self.spec;
        let (p, r, x, l, c) = (
            &spec.plant,
            &spec.reference,
            &self.x0,
            &self.limit,
            &spec.config(),
        );
        let mut log = self.log;
        let method = self.integration;
        let se = &mut self.sensor;
        let mut check = RowChecks::new(spec.checks);
        if spec.two_rate {
            let s = match spec.law {
                Law::CtSmc(law) => two_rate_run!(law, p, r, se, method, x, l, c, &mut log),
                Law::CtSuperTwisting(law) => {
                    two_rate_run!(law, p, r, se, method, x, l, c, &mut log)
                }
                Law::Backstepping(law) => two_rate_run!(law, p, r, se, method, x, l, c, &mut log),
                Law::PdGravity(_) | Law::Pid(_) => {
                    Err(ExoError::invalid("inner_loop", "needs a cascaded law"))
                }
            };
            let s = s?;
            check.replay(&log, r);
            return Ok((s, log, check));
        }
        const C: usize = crate::control::CASCADE_STATES;
        let mut tracked = Tracked {
            log: &mut log,
            checks: check,
        };
        let s = match (spec.continuous, spec.law) {
            (false, Law::PdGravity(law)) => {
                sampled_run!(law, 0, p, r, se, method, x, l, c, &mut tracked)
            }
            (false, Law::Pid(law)) => sampled_run!(law, 2, p, r, se, method, x, l, c, &mut tracked),
            (false, Law::CtSmc(law)) => {
                sampled_run!(law, C, p, r, se, method, x, l, c, &mut tracked)
            }
            (false, Law::CtSuperTwisting(law)) => {
                sampled_run!(law, C, p, r, se, method, x, l, c, &mut tracked)
            }
            (false, Law::Backstepping(law)) => {
                sampled_run!(law, C, p, r, se, method, x, l, c, &mut tracked)
            }
            (true, Law::PdGravity(law)) => {
                continuous_run!(law, 0, 8, p, r, method, x, l, c, &mut tracked)
            }
            (true, Law::Pid(law)) => {
                continuous_run!(law, 2, 10, p, r, method, x, l, c, &mut tracked)
            }
            (true, Law::CtSmc(law)) => {
                cascade_run!(law, C, p, r, method, x, l, c, &mut tracked)
            }
            (true, Law::CtSuperTwisting(law)) => {
                cascade_run!(law, C, p, r, method, x, l, c, &mut tracked)
            }
            (true, Law::Backstepping(law)) => {
                cascade_run!(law, C, p, r, method, x, l, c, &mut tracked)
            }
        };
        let rows = tracked.checks;
        s.map(|s| (s, log, rows))
    }
}

/// A logged state row `[plant (8), law (nc)]` split into the plant's states and the law's,
/// each row-major (the law's empty when `nc` is 0).
pub fn split_states(x: Vec<f64>, nc: usize) -> (Vec<f64>, Vec<f64>) {
    if nc == 0 {
        return (x, Vec::new());
    }
    let rows = x.len() / (8 + nc);
    let mut px = Vec::with_capacity(rows * 8);
    let mut lx = Vec::with_capacity(rows * nc);
    for row in x.chunks_exact(8 + nc) {
        px.extend_from_slice(&row[..8]);
        lx.extend_from_slice(&row[8..]);
    }
    (px, lx)
}
