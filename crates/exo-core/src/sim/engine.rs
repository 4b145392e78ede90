//! The closed-loop engine, one generic loop for every (plant, controller, reference) triple.
//!
//! Every engine's loop is `run_loop` (logging, interrupt checks, divergence, step counts)
//! around a `LoopBody` (what happens at a grid point and over a step) after one pre-run
//! check, `check_run`: the sampled engine here, the continuous one
//! ([`super::simulate_continuous`]) and a wing's own (paper 001's two-rate loop).
//!
//! Timing: the plant is integrated at `dt`; the controller is sampled every `control_period`
//! (an integer multiple of `dt`) and its command held in between (zero-order hold), after
//! saturation to the actuator limits. Row `k` of the log holds `t_k`, the true state `x(t_k)`,
//! the reference at `t_k` and the command applied from `t_k` on.
//!
//! Monomorphised over all its parameters: no dynamic dispatch and no allocation in the loop;
//! the log's buffers are allocated once by [`TrajectoryLog::new`].

use nalgebra::SVector;

use super::integrator::{HeldInput, Integrator};
use crate::error::{ensure_finite, ensure_positive, ExoError, Result};
use crate::feedback::{saturate, Controller};
use crate::limits::{self, Limit};
use crate::model::{JointLimits, Plant};
use crate::reference::{LogRow, ReferenceSignal};

/// Maps the true state to what the controller measures (noise, quantisation, partial state).
pub trait Sensor<const NX: usize, const NY: usize> {
    /// The measurement at `t`.
    fn measure(&mut self, t: f64, x: &SVector<f64, NX>) -> SVector<f64, NY>;
    /// Restores the initial state (for example the noise generator's seed).
    fn reset(&mut self) {}
}

/// The perfect full-state sensor.
#[derive(Debug, Clone, Copy, Default)]
pub struct IdentitySensor;

impl<const NX: usize> Sensor<NX, NX> for IdentitySensor {
    #[inline]
    fn measure(&mut self, _t: f64, x: &SVector<f64, NX>) -> SVector<f64, NX> {
        *x
    }
}

/// A perfect sensor of the first `NY` state components: the joint angles and velocities of a
/// plant whose remaining states cannot be measured (the muscle activation and fatigue of
/// paper 000's hybrid exoskeleton).
#[derive(Debug, Clone, Copy, Default)]
pub struct LeadingStateSensor;

impl<const NX: usize, const NY: usize> Sensor<NX, NY> for LeadingStateSensor {
    #[inline]
    fn measure(&mut self, _t: f64, x: &SVector<f64, NX>) -> SVector<f64, NY> {
        const { assert!(NY <= NX, "cannot measure more states than the plant has") };
        SVector::<f64, NY>::from_fn(|i, _| x[i])
    }
}

/// Timing of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Start time, s.
    pub t0: f64,
    /// Duration, s (> 0).
    pub duration: f64,
    /// Integration step, s (> 0).
    pub dt: f64,
    /// Controller sampling period, s: an integer multiple of `dt`.
    pub control_period: f64,
    /// Log every this many integration steps (>= 1).
    pub log_every: usize,
}

/// Step counts derived from a validated [`SimConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepCounts {
    /// Integration steps.
    pub steps: usize,
    /// Integration steps per control period.
    pub steps_per_control: usize,
    /// Rows the log needs.
    pub rows: usize,
}

/// Relative tolerance for "is an integer multiple of".
const MULTIPLE_TOL: f64 = 1e-9;

pub(crate) fn integer_ratio(name: &'static str, num: f64, den: f64) -> Result<usize> {
    let r = num / den;
    let n = r.round();
    if n < 1.0 || (r - n).abs() > MULTIPLE_TOL * n.max(1.0) {
        return Err(ExoError::invalid(
            name,
            "must be a positive integer multiple of dt",
        ));
    }
    if n > (usize::MAX / 2) as f64 {
        return Err(ExoError::invalid(name, "is too many steps of dt"));
    }
    Ok(n as usize)
}

impl SimConfig {
    /// A run of `duration` at step `dt` with the controller sampled every step.
    pub fn new(duration: f64, dt: f64) -> Self {
        Self {
            t0: 0.0,
            duration,
            dt,
            control_period: dt,
            log_every: 1,
        }
    }

    /// Validates the timing and returns the step counts.
    pub fn counts(&self) -> Result<StepCounts> {
        ensure_finite("t0", &[self.t0])?;
        ensure_positive("duration", self.duration)?;
        ensure_positive("dt", self.dt)?;
        ensure_positive("control_period", self.control_period)?;
        if self.dt > self.duration {
            return Err(ExoError::invalid("dt", "must not exceed duration"));
        }
        if self.log_every == 0 {
            return Err(ExoError::invalid("log_every", "must be at least 1"));
        }
        let steps = integer_ratio("duration", self.duration, self.dt)?;
        let steps_per_control = integer_ratio("control_period", self.control_period, self.dt)?;
        Limit::MaxSteps.check(
            "duration",
            limits::product(&[steps]),
            "integration steps",
            "shorten duration or lengthen dt, or raise exoctl.set_limits(max_steps=...)",
        )?;
        Ok(StepCounts {
            steps,
            steps_per_control,
            rows: steps / self.log_every + 1,
        })
    }
}

/// Preallocated, row-major buffers of one run.
///
/// The buffers are reserved once by [`TrajectoryLog::new`] and filled by appending, so a run
/// neither allocates nor pays for zero-filling memory it then overwrites.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryLog {
    nx: usize,
    nu: usize,
    nr: usize,
    capacity: usize,
    /// Time of each row, s.
    pub t: Vec<f64>,
    /// State, `rows x nx`.
    pub x: Vec<f64>,
    /// Applied (saturated) command, `rows x nu`.
    pub u: Vec<f64>,
    /// Reference sample, `rows x nr` (empty when the log was built with `nr = 0`).
    pub r: Vec<f64>,
}

impl TrajectoryLog {
    /// Buffers for `capacity` rows of the given widths, their size checked against
    /// [`Limit::MaxBytes`] and reserved fallibly: a log too large for the limit or the machine
    /// is an [`ExoError::TooLarge`] on `log_every` (log fewer rows), never an abort.
    pub fn try_new(capacity: usize, nx: usize, nu: usize, nr: usize) -> Result<Self> {
        const HINT: &str = "log fewer rows (a larger log_every or dt, a shorter duration), \
                            or raise exoctl.set_limits(max_bytes=...)";
        let width = 1 + nx + nu + nr;
        let bytes = limits::product(&[capacity, width, core::mem::size_of::<f64>()]);
        Limit::MaxBytes.check("log_every", bytes, "bytes of log", HINT)?;
        Ok(Self {
            nx,
            nu,
            nr,
            capacity,
            t: limits::try_with_capacity("log_every", capacity, HINT)?,
            x: limits::try_with_capacity("log_every", capacity * nx, HINT)?,
            u: limits::try_with_capacity("log_every", capacity * nu, HINT)?,
            r: limits::try_with_capacity("log_every", capacity * nr, HINT)?,
        })
    }

    /// Buffers for `capacity` rows of the given widths (infallible: aborts if the memory
    /// cannot be reserved; library code uses [`TrajectoryLog::try_new`]).
    pub fn new(capacity: usize, nx: usize, nu: usize, nr: usize) -> Self {
        Self {
            nx,
            nu,
            nr,
            capacity,
            t: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity * nx),
            u: Vec::with_capacity(capacity * nu),
            r: Vec::with_capacity(capacity * nr),
        }
    }

    /// Rows the buffers can hold without reallocating.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Rows written by the last run.
    pub fn rows(&self) -> usize {
        self.t.len()
    }

    /// Column counts `(nx, nu, nr)`.
    pub fn widths(&self) -> (usize, usize, usize) {
        (self.nx, self.nu, self.nr)
    }

    pub(crate) fn clear(&mut self) {
        self.t.clear();
        self.x.clear();
        self.u.clear();
        self.r.clear();
    }

    pub(crate) fn append<const NX: usize, const NU: usize, S: LogRow>(
        &mut self,
        t: f64,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
        r: &S,
    ) {
        self.push_states(t, x, u);
        if self.nr > 0 {
            r.append_row(&mut self.r);
        }
    }

    #[inline]
    fn push_states<const NX: usize, const NU: usize>(
        &mut self,
        t: f64,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) {
        self.t.push(t);
        self.x.extend_from_slice(x.as_slice());
        self.u.extend_from_slice(u.as_slice());
    }

    /// A row without its reference sample, for a log built with `nr = 0` (debug-checked): a
    /// recorder that calls this instead of [`Recorder::record`] lets the compiler drop the
    /// arithmetic of the reference's unlogged fields (docs/assumptions.md Y).
    #[inline]
    pub(crate) fn append_states<const NX: usize, const NU: usize>(
        &mut self,
        t: f64,
        x: &SVector<f64, NX>,
        u: &SVector<f64, NU>,
    ) {
        debug_assert_eq!(
            self.nr, 0,
            "append_states on a log that records the reference"
        );
        self.push_states(t, x, u);
    }

    /// True when the log's widths fit a run (`nr` is either the reference's width or 0, for a
    /// log that does not record the reference: a deterministic reference can be re-sampled
    /// afterwards, and not logging it halves the memory a run touches).
    pub(crate) fn fits(&self, nx: usize, nu: usize, nr: usize, rows: usize) -> bool {
        self.nx == nx && self.nu == nu && (self.nr == nr || self.nr == 0) && self.capacity >= rows
    }
}

/// How a run ended: one vocabulary for every engine and every plant.
///
/// A run that did not complete keeps its log up to the end (or, when diverged, up to the
/// last finite row); the variants other than [`RunStatus::Completed`] carry the time the
/// condition first held. When several conditions hold, [`RunSummary::status`] is the most
/// severe (diverged, left envelope, lost tracking, saturated) and [`RunSummary::events`]
/// lists them all.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunStatus {
    /// The full duration was simulated and no check failed.
    Completed,
    /// The state became non-finite (NaN or infinite) after the step ending at this time; the
    /// log holds every row before it.
    Diverged {
        /// Time at which the state was first non-finite, s.
        t: f64,
    },
    /// The state left the physically plausible envelope, or the integration step lies
    /// outside the integrator's stable region for the linearised loop (then `t` is the start).
    LeftEnvelope {
        /// First time outside the envelope, s.
        t: f64,
    },
    /// The tracking error exceeded the settable bound.
    LostTracking {
        /// First time above the bound, s.
        t: f64,
    },
    /// A command channel sat at its limit for more than the settable share of the samples.
    Saturated {
        /// First logged time at the limit, s.
        t: f64,
    },
}

impl RunStatus {
    /// The name users see (`"completed"`, `"diverged"`, `"left_envelope"`,
    /// `"lost_tracking"`, `"saturated"`).
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Completed => "completed",
            Self::Diverged { .. } => "diverged",
            Self::LeftEnvelope { .. } => "left_envelope",
            Self::LostTracking { .. } => "lost_tracking",
            Self::Saturated { .. } => "saturated",
        }
    }

    /// When the condition first held (`None` for a completed run).
    pub const fn time(&self) -> Option<f64> {
        match self {
            Self::Completed => None,
            Self::Diverged { t }
            | Self::LeftEnvelope { t }
            | Self::LostTracking { t }
            | Self::Saturated { t } => Some(*t),
        }
    }

    const fn severity(&self) -> u8 {
        match self {
            Self::Completed => 0,
            Self::Saturated { .. } => 1,
            Self::LostTracking { .. } => 2,
            Self::LeftEnvelope { .. } => 3,
            Self::Diverged { .. } => 4,
        }
    }

    const fn slot(&self) -> Option<usize> {
        match self {
            Self::Completed => None,
            Self::Diverged { .. } => Some(0),
            Self::LeftEnvelope { .. } => Some(1),
            Self::LostTracking { .. } => Some(2),
            Self::Saturated { .. } => Some(3),
        }
    }
}

/// Settings of the checks that decide a run's [`RunStatus`] beyond divergence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunChecks {
    /// A run is `saturated` when more than this share of its control samples had a channel
    /// at its limit (default 0.25).
    pub saturation_share: f64,
    /// A run has `lost_tracking` when the tracking error exceeds this bound (default 0.5,
    /// in the plant's angle unit, rad).
    pub tracking_bound: f64,
    /// A run has `left_envelope` when an angle exceeds this magnitude (default 10 rad, more
    /// than a turn and a half of any human joint).
    pub max_angle: f64,
    /// ... or a velocity this magnitude (default 200 rad/s).
    pub max_velocity: f64,
}

impl Default for RunChecks {
    fn default() -> Self {
        Self {
            saturation_share: 0.25,
            tracking_bound: 0.5,
            max_angle: 10.0,
            max_velocity: 200.0,
        }
    }
}

impl RunChecks {
    /// True when a logged state row is outside the envelope: an `angles` column beyond
    /// `max_angle` or a `velocities` column beyond `max_velocity` in magnitude (NaN is not
    /// beyond: a non-finite state is divergence). The one envelope rule, for a finished log
    /// ([`RunSummary::check_log`]) and for rows checked as they are recorded.
    #[inline]
    pub fn outside_envelope(&self, row: &[f64], angles: &[usize], velocities: &[usize]) -> bool {
        let beyond = |cols: &[usize], bound: f64| {
            cols.iter()
                .any(|c| row.get(*c).is_some_and(|v| v.abs() > bound))
        };
        beyond(angles, self.max_angle) || beyond(velocities, self.max_velocity)
    }

    /// Checks the settings: the share in `[0, 1]`, the bounds positive (infinity disables a
    /// check).
    pub fn validate(&self) -> Result<()> {
        if !(0.0..=1.0).contains(&self.saturation_share) {
            return Err(ExoError::invalid(
                "checks.saturation_share",
                "must lie in [0, 1]",
            ));
        }
        for (name, v) in [
            ("checks.tracking_bound", self.tracking_bound),
            ("checks.max_angle", self.max_angle),
            ("checks.max_velocity", self.max_velocity),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(ExoError::invalid(
                    name,
                    "must be strictly positive (inf disables the check)",
                ));
            }
        }
        Ok(())
    }
}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// How the run ended (the most severe of [`RunSummary::events`]).
    pub status: RunStatus,
    /// Integration steps taken.
    pub steps: usize,
    /// Rows written to the log.
    pub rows: usize,
    /// Control samples at which at least one channel hit its limit.
    pub saturated_samples: usize,
    /// Control samples computed.
    pub control_samples: usize,
    flags: [Option<f64>; 4],
}

impl RunSummary {
    /// The summary of a run that has not taken a step yet.
    pub(crate) fn started() -> Self {
        Self {
            status: RunStatus::Completed,
            steps: 0,
            rows: 0,
            saturated_samples: 0,
            control_samples: 0,
            flags: [None; 4],
        }
    }

    /// Records that `status` held (the first time of each kind is kept); the run's
    /// [`RunSummary::status`] becomes the most severe recorded.
    pub fn flag(&mut self, status: RunStatus) {
        let (Some(slot), Some(t)) = (status.slot(), status.time()) else {
            return;
        };
        if self.flags[slot].is_none() {
            self.flags[slot] = Some(t);
        }
        if status.severity() > self.status.severity() {
            self.status = status;
        }
    }

    /// Every condition that held, most severe first, with the time it first held (`None`
    /// slots for the conditions that did not hold).
    pub fn events(&self) -> [Option<RunStatus>; 4] {
        let mut flags = self.flags;
        if let RunStatus::Diverged { t } = self.status {
            flags[0] = flags[0].or(Some(t));
        }
        [
            flags[0].map(|t| RunStatus::Diverged { t }),
            flags[1].map(|t| RunStatus::LeftEnvelope { t }),
            flags[2].map(|t| RunStatus::LostTracking { t }),
            flags[3].map(|t| RunStatus::Saturated { t }),
        ]
    }

    /// Applies the envelope and saturation checks to a finished run's log: `angles` and
    /// `velocities` are the state columns holding angles and velocities, `limit` the command
    /// limit per channel. Rows are checked as logged (every `log_every` steps).
    pub fn check_log(
        &mut self,
        log: &TrajectoryLog,
        angles: &[usize],
        velocities: &[usize],
        limit: &[f64],
        checks: &RunChecks,
    ) {
        let (nx, _, _) = log.widths();
        if nx > 0 {
            let outside = log
                .x
                .chunks_exact(nx)
                .zip(&log.t)
                .find(|(row, _)| checks.outside_envelope(row, angles, velocities));
            if let Some((_, t)) = outside {
                self.flag(RunStatus::LeftEnvelope { t: *t });
            }
        }
        self.check_saturation(log, limit, checks);
    }

    /// The saturation check of [`Self::check_log`] alone (for a run whose envelope was checked
    /// as its rows were recorded): torque at its limit in more than `saturation_share` of the
    /// control samples flags `saturated` at the first logged row at the limit.
    pub fn check_saturation(&mut self, log: &TrajectoryLog, limit: &[f64], checks: &RunChecks) {
        let (_, nu, _) = log.widths();
        let share = self.saturated_samples as f64 / self.control_samples.max(1) as f64;
        if nu > 0 && share > checks.saturation_share {
            let first = log
                .u
                .chunks_exact(nu)
                .zip(&log.t)
                .find(|(row, _)| row.iter().zip(limit).any(|(v, l)| v.abs() >= *l));
            let t = first.map_or_else(|| log.t.first().copied().unwrap_or(0.0), |(_, t)| *t);
            self.flag(RunStatus::Saturated { t });
        }
    }

    /// Applies a plant's joint limits to a finished run's log: the first row at which joint
    /// `i`'s angle (state column `angles[i]`) or speed (column `velocities[i]`) leaves
    /// `limits[i]` flags `left_envelope` at its time (rows as logged, every `log_every` steps).
    pub fn check_joint_limits(
        &mut self,
        log: &TrajectoryLog,
        angles: &[usize],
        velocities: &[usize],
        limits: &[JointLimits],
    ) {
        let (nx, _, _) = log.widths();
        if nx == 0 {
            return;
        }
        let outside = log.x.chunks_exact(nx).zip(&log.t).find(|(row, _)| {
            limits
                .iter()
                .zip(angles.iter().zip(velocities))
                .any(|(l, (a, v))| {
                    let (q, qd) = (row.get(*a).copied(), row.get(*v).copied());
                    q.zip(qd).is_some_and(|(q, qd)| l.exceeded(q, qd))
                })
        });
        if let Some((_, t)) = outside {
            self.flag(RunStatus::LeftEnvelope { t: *t });
        }
    }

    /// Applies the tracking check: `error(i)` is the largest tracking error magnitude at log
    /// row `i`.
    pub fn check_tracking(
        &mut self,
        log: &TrajectoryLog,
        mut error: impl FnMut(usize) -> f64,
        checks: &RunChecks,
    ) {
        if let Some(i) = (0..log.rows()).find(|i| {
            let e = error(*i);
            e.is_nan() || e > checks.tracking_bound
        }) {
            self.flag(RunStatus::LostTracking { t: log.t[i] });
        }
    }
}

/// The checks every engine makes before it runs (one rule for all): the timing of `config`
/// (returning its step counts), `x0` finite, `u_limit` by [`check_u_limit`], and `log`
/// reserved for the run's rows of widths `(state, command, reference)`.
pub(crate) fn check_run<const NX: usize, const NU: usize>(
    config: &SimConfig,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    log: &TrajectoryLog,
    (nz, nr): (usize, usize),
) -> Result<StepCounts> {
    let counts = check_start(config, x0, u_limit)?;
    if !log.fits(nz, NU, nr, counts.rows) {
        return Err(ExoError::ShapeMismatch {
            name: "log",
            expected: counts.rows,
            got: log.capacity(),
        });
    }
    Ok(counts)
}

/// [`check_run`] without a log (a run into a [`Recorder`] that is not one): the timing of
/// `config` (returning its step counts), `x0` finite, `u_limit` by [`check_u_limit`].
pub(crate) fn check_start<const NX: usize, const NU: usize>(
    config: &SimConfig,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
) -> Result<StepCounts> {
    let counts = config.counts()?;
    ensure_finite("x0", x0.as_slice())?;
    check_u_limit(u_limit.as_slice())?;
    Ok(counts)
}

/// Where a run's rows go: a [`TrajectoryLog`], or a reduction computed as the run goes (paper
/// 001's tuning objective, eq. (52), scores a run without storing it). `run_loop` calls
/// [`Recorder::begin`] once, then [`Recorder::record`] for every row it would log, in order.
/// Must not allocate.
pub trait Recorder<const NZ: usize, const NU: usize, R> {
    /// Forgets the rows of a previous run.
    fn begin(&mut self);
    /// One row: time, state, the command applied from `t` on, the reference sample at `t`.
    fn record(&mut self, t: f64, z: &SVector<f64, NZ>, u: &SVector<f64, NU>, r: &R);
}

impl<const NZ: usize, const NU: usize, R: LogRow> Recorder<NZ, NU, R> for TrajectoryLog {
    #[inline]
    fn begin(&mut self) {
        self.clear();
    }
    #[inline]
    fn record(&mut self, t: f64, z: &SVector<f64, NZ>, u: &SVector<f64, NU>, r: &R) {
        self.append(t, z, u, r);
    }
}

/// The one rule for an actuator limit, in every engine and every linearisation: finite and
/// not negative (an unbounded actuator is a large finite limit, `f64::MAX`).
pub(crate) fn check_u_limit(u_limit: &[f64]) -> Result<()> {
    ensure_finite("u_limit", u_limit)?;
    if u_limit.iter().any(|v| *v < 0.0) {
        return Err(ExoError::invalid("u_limit", "must not be negative"));
    }
    Ok(())
}

/// True when any channel of the applied command sits at its limit (the law saturates its own
/// output, so comparing before and after the engine's clip would miss it).
#[inline]
pub(crate) fn at_limit<const NU: usize>(u: &SVector<f64, NU>, limit: &SVector<f64, NU>) -> bool {
    u.iter().zip(limit.iter()).any(|(v, l)| v.abs() >= *l)
}

/// What an engine does on the time grid `t_k = t0 + k dt`; [`run_loop`] is the one loop
/// around it (logging, interrupt checks, divergence, step counts), shared by the sampled and
/// continuous engines here and by a wing's own engines (paper 001's two-rate loop).
pub(crate) trait LoopBody<const NZ: usize, const NU: usize> {
    /// The reference sample logged with a row.
    type Row: LogRow;

    /// The work at grid point `k` (time `t`, state `z`) before its row is logged: sampling the
    /// controller, counting control samples and saturated ones in `summary`. Returns the
    /// applied command and reference sample to log when `log_now` (otherwise `None`).
    fn at(
        &mut self,
        k: usize,
        t: f64,
        z: &SVector<f64, NZ>,
        log_now: bool,
        summary: &mut RunSummary,
    ) -> Option<(SVector<f64, NU>, Self::Row)>;

    /// One integration step of length `dt` from `(t, z)`.
    fn advance(&mut self, t: f64, z: &SVector<f64, NZ>, dt: f64) -> SVector<f64, NZ>;
}

/// The loop every engine runs after its pre-run check ([`check_run`]) and resets: from `z0`
/// over `counts.steps` steps of `config.dt`, a log row every `config.log_every` steps, an
/// interrupt check every [`limits::CHECK_EVERY`] steps, and a stop at the first non-finite
/// state ([`RunStatus::Diverged`] at the end of that step; the log keeps every row before).
pub(crate) fn run_loop<B, L, const NZ: usize, const NU: usize>(
    body: &mut B,
    z0: SVector<f64, NZ>,
    counts: &StepCounts,
    config: &SimConfig,
    log: &mut L,
) -> Result<RunSummary>
where
    B: LoopBody<NZ, NU>,
    L: Recorder<NZ, NU, B::Row>,
{
    log.begin();
    let dt = config.dt;
    let mut z = z0;
    let mut summary = RunSummary::started();
    // `k % log_every == 0` as a countdown: an integer division per step is a measurable
    // share of a PD+G step (docs/assumptions.md V).
    let mut until_log = 0;
    for k in 0..=counts.steps {
        // Time from the step index, not by accumulation, so that long runs do not drift.
        let t = config.t0 + k as f64 * dt;
        let log_now = until_log == 0;
        until_log = if log_now {
            config.log_every - 1
        } else {
            until_log - 1
        };
        if let Some((u, r)) = body.at(k, t, &z, log_now, &mut summary) {
            log.record(t, &z, &u, &r);
            summary.rows += 1;
        }
        if k == counts.steps {
            break;
        }
        if k % limits::CHECK_EVERY == 0 {
            limits::check_interrupt()?;
        }
        z = body.advance(t, &z, dt);
        summary.steps += 1;
        if !z.iter().all(|v| v.is_finite()) {
            summary.status = RunStatus::Diverged { t: t + dt };
            break;
        }
    }
    Ok(summary)
}

/// The sampled loop's body: the controller sampled every `steps_per_control` steps from the
/// sensor's measurement, its saturated command held in between.
///
/// `EVERY_STEP`: the controller is sampled at every step (`steps_per_control == 1`, the
/// default), known to the compiler. The law's sample then dominates the first integration
/// stage at the same state, so the compiler can compute once what both take of it: a PD+G
/// step's `sin`/`cos` of the joint angles, 2 of its 11 calls (docs/assumptions.md Y).
struct Sampled<'a, P, C, R, S, I, const NY: usize, const NU: usize, const EVERY_STEP: bool> {
    plant: &'a P,
    controller: &'a mut C,
    reference: &'a R,
    sensor: &'a mut S,
    integrator: &'a mut I,
    u_limit: &'a SVector<f64, NU>,
    steps_per_control: usize,
    /// Steps to the next control sample (`k % steps_per_control` as a countdown; `at` is
    /// called for every `k` in order).
    until_control: usize,
    u: SVector<f64, NU>,
}

impl<P, C, R, S, I, const NX: usize, const NY: usize, const NU: usize, const EVERY_STEP: bool>
    LoopBody<NX, NU> for Sampled<'_, P, C, R, S, I, NY, NU, EVERY_STEP>
where
    P: Plant<NX, NU>,
    C: Controller<NY, NU, Reference = R::Sample>,
    R: ReferenceSignal,
    S: Sensor<NX, NY>,
    I: Integrator<NX>,
{
    type Row = R::Sample;

    #[inline]
    fn at(
        &mut self,
        k: usize,
        t: f64,
        x: &SVector<f64, NX>,
        log_now: bool,
        summary: &mut RunSummary,
    ) -> Option<(SVector<f64, NU>, R::Sample)> {
        debug_assert_eq!(self.until_control == 0, k % self.steps_per_control == 0);
        debug_assert!(!EVERY_STEP || self.steps_per_control == 1);
        let control_now = EVERY_STEP || self.until_control == 0;
        self.until_control = if control_now {
            self.steps_per_control - 1
        } else {
            self.until_control - 1
        };
        if !(control_now || log_now) {
            return None;
        }
        let r = self.reference.sample(t);
        if control_now {
            let y = self.sensor.measure(t, x);
            let command = self.controller.step(t, &y, &r);
            self.u = saturate(&command, self.u_limit);
            summary.control_samples += 1;
            if at_limit(&self.u, self.u_limit) {
                summary.saturated_samples += 1;
            }
        }
        log_now.then_some((self.u, r))
    }

    #[inline]
    fn advance(&mut self, t: f64, x: &SVector<f64, NX>, dt: f64) -> SVector<f64, NX> {
        let held = HeldInput {
            plant: self.plant,
            u: self.u,
        };
        self.integrator.step(&held, t, x, dt)
    }
}

/// Runs the closed loop from `x0` and writes it into `log`.
///
/// `u_limit` is the actuator limit per channel (symmetric). The controller is reset first, so
/// a run depends only on its arguments.
#[allow(clippy::too_many_arguments)]
pub fn simulate<P, C, R, S, I, const NX: usize, const NY: usize, const NU: usize>(
    plant: &P,
    controller: &mut C,
    reference: &R,
    sensor: &mut S,
    integrator: &mut I,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    config: &SimConfig,
    log: &mut TrajectoryLog,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: Controller<NY, NU, Reference = R::Sample>,
    R: ReferenceSignal,
    S: Sensor<NX, NY>,
    I: Integrator<NX>,
{
    let counts = check_run(config, x0, u_limit, log, (NX, R::Sample::WIDTH))?;
    run_sampled(
        (plant, controller, reference, sensor, integrator),
        x0,
        u_limit,
        (config, &counts),
        log,
    )
}

/// [`simulate`] into any [`Recorder`] (rows computed exactly as `simulate` logs them): a run
/// scored as it goes, without a log.
#[allow(clippy::too_many_arguments)]
pub fn simulate_recorded<P, C, R, S, I, L, const NX: usize, const NY: usize, const NU: usize>(
    plant: &P,
    controller: &mut C,
    reference: &R,
    sensor: &mut S,
    integrator: &mut I,
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    config: &SimConfig,
    recorder: &mut L,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: Controller<NY, NU, Reference = R::Sample>,
    R: ReferenceSignal,
    S: Sensor<NX, NY>,
    I: Integrator<NX>,
    L: Recorder<NX, NU, R::Sample>,
{
    let counts = check_start(config, x0, u_limit)?;
    run_sampled(
        (plant, controller, reference, sensor, integrator),
        x0,
        u_limit,
        (config, &counts),
        recorder,
    )
}

/// The sampled run after its checks: resets, then [`run_loop`] around [`Sampled`].
fn run_sampled<P, C, R, S, I, L, const NX: usize, const NY: usize, const NU: usize>(
    (plant, controller, reference, sensor, integrator): (&P, &mut C, &R, &mut S, &mut I),
    x0: &SVector<f64, NX>,
    u_limit: &SVector<f64, NU>,
    (config, counts): (&SimConfig, &StepCounts),
    log: &mut L,
) -> Result<RunSummary>
where
    P: Plant<NX, NU>,
    C: Controller<NY, NU, Reference = R::Sample>,
    R: ReferenceSignal,
    S: Sensor<NX, NY>,
    I: Integrator<NX>,
    L: Recorder<NX, NU, R::Sample>,
{
    controller.reset();
    sensor.reset();
    integrator.reset();
    macro_rules! run_with {
        ($every:literal) => {{
            let mut body = Sampled::<P, C, R, S, I, NY, NU, $every> {
                plant,
                controller,
                reference,
                sensor,
                integrator,
                u_limit,
                steps_per_control: counts.steps_per_control,
                until_control: 0,
                u: SVector::<f64, NU>::zeros(),
            };
            run_loop(&mut body, *x0, counts, config, log)
        }};
    }
    if counts.steps_per_control == 1 {
        run_with!(true)
    } else {
        run_with!(false)
    }
}

#[cfg(test)]
mod joint_limit_tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// A log of one joint (columns q, qd) that leaves [-0.5, 0.5] at its third row, then its
    /// speed limit: the first time is reported as `left_envelope`; within limits nothing is.
    #[test]
    fn a_log_outside_the_joint_limits_is_reported_at_its_first_row() {
        let limits = [JointLimits {
            position: (-0.5, 0.5),
            velocity: 3.0,
            ..JointLimits::NONE
        }];
        let mut log = TrajectoryLog::try_new(5, 2, 1, 0).unwrap();
        for (k, (q, qd)) in [(0.1, 0.0), (0.4, 1.0), (0.6, 1.0), (0.2, 4.0), (0.0, 0.0)]
            .into_iter()
            .enumerate()
        {
            log.t.push(k as f64 * 0.1);
            log.x.extend([q, qd]);
            log.u.push(0.0);
        }
        let mut summary = RunSummary::started();
        summary.check_joint_limits(&log, &[0], &[1], &limits);
        assert_eq!(summary.status, RunStatus::LeftEnvelope { t: 0.2 });
        let mut within = RunSummary::started();
        within.check_joint_limits(&log, &[0], &[1], &[JointLimits::NONE]);
        assert_eq!(within.status, RunStatus::Completed);
        let speed_only = [JointLimits {
            velocity: 3.0,
            ..JointLimits::NONE
        }];
        let mut fast = RunSummary::started();
        fast.check_joint_limits(&log, &[0], &[1], &speed_only);
        assert!(matches!(fast.status, RunStatus::LeftEnvelope { t } if (t - 0.3).abs() < 1e-12));
    }
}
