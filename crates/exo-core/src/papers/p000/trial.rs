//! One sit-to-stand trial of paper 000's hybrid exoskeleton (rise, stand, sit back down) under
//! the computed-torque baseline with the MPC allocation, or under the NN-ILC: the trial spec
//! (every default and every rule, checked once by [`TrialSpec::validate`]), its runners and
//! the seated rest between trials. Shared by the Python API, the studies and the tests.

use nalgebra::{SMatrix, SVector, Vector2};

use super::nn_ilc::{NnIlc, NnIlcParams};
use super::preset::sit_stand_trial;
pub use super::preset::{HipCoefficients, DEFAULT_HIP};
use crate::allocation::{AllocationRecord, AllocationSettings, FesMotorSplit};
use crate::control::hybrid::{HybridComputedTorque, HybridGains};
use crate::error::{ensure_finite, ensure_positive, ExoError, Result};
use crate::model::hybrid::{activation_index, fatigue_index};
use crate::model::{PlanarChain, SitToStandExo};
use crate::reference::ConstrainedMotion;
use crate::sim::{
    simulate, LeadingStateSensor, Rk4, RunChecks, RunSummary, SimConfig, TrajectoryLog,
};

/// The baseline controller of a trial: computed torque on the sit-to-stand outputs with the
/// MPC's FES / motor split.
pub type SitToStandController = HybridComputedTorque<2, 6, PlanarChain<2>, FesMotorSplit<2>>;

/// Everything a trial is built from.
#[derive(Debug, Clone, Copy)]
pub struct TrialSpec {
    /// The simulated plant.
    pub plant: SitToStandExo,
    /// The controller's nominal model (equal to `plant` unless a mismatch is studied).
    pub nominal: SitToStandExo,
    /// Hip Bezier coefficients; `hip[0]` must be the seat-off hip angle for a start at rest.
    pub hip: HipCoefficients,
    /// Start of the rise (s), rise duration, standing time, descent duration.
    pub timing: [f64; 4],
    /// Output-space PD gains.
    pub gains: HybridGains<2>,
    /// The allocation (`None`: motor only, no stimulation); each joint's allocator is built
    /// from these settings with its own muscles and motor limit.
    pub allocation: Option<AllocationSettings>,
    /// Which joints get FES (`[knee, hip]`).
    pub allocate: [bool; 2],
    /// Initial activation and fatigue per muscle (knee extensor, knee flexor, hip extensor,
    /// hip flexor); the controller's estimate starts at the same values.
    pub activation: [f64; 4],
    /// See `activation`.
    pub fatigue: [f64; 4],
    /// Integration step (s).
    pub dt: f64,
    /// Control period (s), a multiple of `dt`.
    pub control_period: f64,
    /// Log every this many steps.
    pub log_every: usize,
    /// Time after the descent that the run goes on (s).
    pub settle: f64,
}

impl TrialSpec {
    /// The natural frequency (rad/s) of the default output loop.
    pub const DEFAULT_OMEGA: f64 = 10.0;

    /// The default trial: rise at 0.5 s over 3 s, stand 2 s, sit over 3 s, 0.5 s to settle;
    /// gains of natural frequency 10 rad/s; the default SQP allocation at both joints; fresh,
    /// resting muscles; RK4 at 1 ms, control at 1 kHz.
    pub fn new(plant: SitToStandExo) -> Self {
        Self {
            plant,
            nominal: plant,
            hip: DEFAULT_HIP,
            timing: [0.5, 3.0, 2.0, 3.0],
            gains: HybridGains::critically_damped(Self::DEFAULT_OMEGA),
            allocation: Some(AllocationSettings::default()),
            allocate: [true, true],
            activation: [0.0; 4],
            fatigue: [1.0; 4],
            dt: 1e-3,
            control_period: 1e-3,
            log_every: 1,
            settle: 0.5,
        }
    }

    /// Sets the integration step and the control period with it (one control step per
    /// integration step; a control period set after it refines that).
    pub fn set_dt(&mut self, dt: f64) {
        self.dt = dt;
        self.control_period = dt;
    }

    /// Sets the output loop's gains to the critically damped ones of natural frequency
    /// `omega` (rad/s; `kp = omega^2`, `kd = 2 omega`), which must be positive.
    pub fn set_omega(&mut self, omega: f64) -> Result<()> {
        ensure_positive("omega", omega)?;
        self.gains = HybridGains::critically_damped(omega);
        Ok(())
    }

    /// The natural frequency of critically damped gains (`kd / 2` of the knee's output).
    pub fn omega(&self) -> f64 {
        self.gains.kd[0] / 2.0
    }

    /// The duration of the run.
    pub fn duration(&self) -> f64 {
        self.timing.iter().sum::<f64>() + self.settle
    }

    /// Checks every field: the one home of a trial's rules (the bindings do not re-check).
    pub fn validate(&self) -> Result<()> {
        self.plant.validate()?;
        self.nominal.validate()?;
        ensure_finite("hip", &self.hip)?;
        ensure_finite("timing", &self.timing)?;
        const RULES: [(bool, &str); 4] = [
            (false, "start must be non-negative"),
            (true, "rise must be positive"),
            (false, "stand must be non-negative"),
            (true, "descend must be positive"),
        ];
        for (v, (duration, rule)) in self.timing.iter().zip(RULES) {
            if (duration && *v <= 0.0) || *v < 0.0 {
                return Err(ExoError::out_of_range("timing", rule));
            }
        }
        ensure_finite("settle", &[self.settle])?;
        if self.settle < 0.0 {
            return Err(ExoError::out_of_range("settle", "must not be negative"));
        }
        ensure_positive("dt", self.dt)?;
        ensure_positive("control_period", self.control_period)?;
        if self.log_every == 0 {
            return Err(ExoError::out_of_range(
                "log_every",
                "must be a positive integer",
            ));
        }
        if let Some(settings) = &self.allocation {
            for i in 0..2 {
                settings.config(self.nominal.muscles[i], self.nominal.motor_limit[i])?;
            }
        }
        check_muscle_state(&self.plant, &self.activation, &self.fatigue)
    }

    /// The desired motion of the trial: the hip's virtual constraint traversed on the
    /// rise-stand-descend schedule.
    pub fn motion(&self) -> Result<ConstrainedMotion<2, 6>> {
        ensure_finite("hip", &self.hip)?;
        ensure_finite("timing", &self.timing)?;
        let [start, rise, stand, descend] = self.timing;
        if start < 0.0 {
            return Err(ExoError::invalid(
                "timing",
                "the start must not be negative",
            ));
        }
        let schedule = sit_stand_trial(
            start,
            rise,
            stand,
            descend,
            -core::f64::consts::FRAC_PI_2,
            0.0,
        )
        .map_err(|_| ExoError::invalid("timing", "durations must be positive"))?;
        ConstrainedMotion::sit_to_stand(self.hip, schedule)
    }

    /// An NN-ILC for this spec's trials: its nominal model, motion, control period and
    /// duration, the spec's allocation (or the default one) for the FES shares.
    pub fn nn_ilc(&self, params: NnIlcParams) -> Result<NnIlc> {
        self.validate()?;
        let settings = self.allocation.unwrap_or_default();
        NnIlc::new(
            self.nominal,
            self.motion()?,
            params,
            &settings,
            self.control_period,
            self.duration(),
        )
    }
}

/// What a trial produced.
#[derive(Debug)]
pub struct TrialRun {
    /// The engine's summary.
    pub summary: RunSummary,
    /// States, commands and the desired motion.
    pub log: TrajectoryLog,
    /// Every allocation made.
    pub allocations: Vec<AllocationRecord>,
    /// Per joint `(allocations, fallbacks)`.
    pub counters: [(u64, u64); 2],
    /// Allocations rejected for invalid input.
    pub rejected: u64,
}

impl TrialRun {
    /// The engine's summary with the trial's checks applied: joint angles and velocities
    /// inside the envelope and tracking within bounds ([`RunChecks::default`]). The muscle
    /// states are bounded by construction, and the stimulation sitting at 1 is the
    /// allocation's design, not a fault: no saturation check.
    pub fn checked_summary(&self) -> RunSummary {
        let mut summary = self.summary;
        let log = &self.log;
        let checks = RunChecks {
            saturation_share: 1.0,
            ..RunChecks::default()
        };
        summary.check_log(log, &[0, 1], &[2, 3], &[], &checks);
        summary.check_tracking(
            log,
            |i| {
                (0..2)
                    .map(|j| (log.r[i * 6 + j] - log.x[i * 12 + j]).abs())
                    .fold(0.0, f64::max)
            },
            &checks,
        );
        summary
    }

    /// Activation and fatigue of the four muscles at the end of the trial, clipped to
    /// `[0, 1]` (the start of the next trial after a [`rest`]).
    pub fn final_muscle_state(&self) -> ([f64; 4], [f64; 4]) {
        let last = self.log.rows().saturating_sub(1) * 12;
        let at = |i: usize| {
            self.log
                .x
                .get(last + i)
                .copied()
                .unwrap_or(0.0)
                .clamp(0.0, 1.0)
        };
        (
            core::array::from_fn(|m| at(activation_index(2, m))),
            core::array::from_fn(|m| at(fatigue_index(2, m))),
        )
    }
}

fn muscle_matrix(v: &[f64; 4]) -> SMatrix<f64, 2, 2> {
    SMatrix::<f64, 2, 2>::new(v[0], v[1], v[2], v[3])
}

/// Everything a run needs besides the controller.
struct Prepared {
    motion: ConstrainedMotion<2, 6>,
    settings: AllocationSettings,
    allocate: [bool; 2],
    sim: SimConfig,
    rows: usize,
    x0: SVector<f64, 12>,
    limit: SVector<f64, 6>,
}

fn prepare(spec: &TrialSpec) -> Result<Prepared> {
    spec.validate()?;
    let motion = spec.motion()?;
    let (settings, allocate) = match spec.allocation {
        Some(s) => (s, spec.allocate),
        None => (AllocationSettings::default(), [false, false]),
    };
    let mut sim = SimConfig::new(spec.duration(), spec.dt);
    sim.control_period = spec.control_period;
    sim.log_every = spec.log_every;
    let counts = sim.counts()?;
    let start_posture = {
        use crate::reference::ReferenceSignal;
        motion.sample(0.0)
    };
    let mut x0: SVector<f64, 12> = spec
        .plant
        .state(&start_posture.q, &Vector2::zeros(), 0.0, 1.0);
    for m in 0..4 {
        x0[activation_index(2, m)] = spec.activation[m];
        x0[fatigue_index(2, m)] = spec.fatigue[m];
    }
    let limit = SVector::<f64, 6>::from([
        1.0,
        1.0,
        1.0,
        1.0,
        spec.plant.motor_limit[0],
        spec.plant.motor_limit[1],
    ]);
    Ok(Prepared {
        motion,
        settings,
        allocate,
        sim,
        rows: counts.rows,
        x0,
        limit,
    })
}

fn simulate_trial<C>(
    spec: &TrialSpec,
    prepared: &Prepared,
    controller: &mut C,
) -> Result<(RunSummary, TrajectoryLog)>
where
    C: crate::control::Controller<4, 6, Reference = crate::reference::ManifoldSample<2>>,
{
    let mut log = TrajectoryLog::try_new(prepared.rows, 12, 6, 6)?;
    let summary = simulate::<_, _, _, _, _, 12, 4, 6>(
        &spec.plant,
        controller,
        &prepared.motion,
        &mut LeadingStateSensor,
        &mut Rk4,
        &prepared.x0,
        &prepared.limit,
        &prepared.sim,
        &mut log,
    )?;
    Ok((summary, log))
}

/// Runs one trial under the computed-torque baseline with the MPC allocation.
pub fn run_trial(spec: &TrialSpec) -> Result<TrialRun> {
    let prepared = prepare(spec)?;
    let mut split = FesMotorSplit::new(
        spec.nominal.muscles,
        spec.nominal.motor_limit,
        prepared.allocate,
        &prepared.settings,
    )?;
    split.set_initial_muscle_state(
        muscle_matrix(&spec.activation),
        muscle_matrix(&spec.fatigue),
    )?;
    let expected = (spec.duration() / prepared.settings.step).ceil() as usize + 2;
    split.record_allocations(2 * expected);
    let mut controller: SitToStandController =
        HybridComputedTorque::new(spec.nominal, prepared.motion, spec.gains, split)?;
    let (summary, log) = simulate_trial(spec, &prepared, &mut controller)?;
    let (counters, rejected) = controller.split().counters();
    Ok(TrialRun {
        summary,
        log,
        allocations: controller.split().records().to_vec(),
        counters,
        rejected,
    })
}

/// Runs one trial of the NN-ILC `controller` (its motion must be the spec's: the hip and the
/// timing). The controller's muscle estimate starts at the spec's muscle state (a pre-trial
/// measurement, docs/assumptions.md G3); call [`NnIlc::reset_trial`] between trials.
pub fn run_ilc_trial(spec: &TrialSpec, controller: &mut NnIlc) -> Result<TrialRun> {
    let prepared = prepare(spec)?;
    if prepared.motion != *controller.motion() {
        return Err(ExoError::invalid(
            "controller",
            "its motion (hip, timing) differs from the trial's",
        ));
    }
    let split = controller.split_mut();
    split.set_initial_muscle_state(
        muscle_matrix(&spec.activation),
        muscle_matrix(&spec.fatigue),
    )?;
    split.reset();
    let (summary, log) = simulate_trial(spec, &prepared, controller)?;
    let (counters, rejected) = controller.split().counters();
    Ok(TrialRun {
        summary,
        log,
        allocations: Vec::new(),
        counters,
        rejected,
    })
}

/// Activation and fatigue in `[0, 1]`, and no fatigue below its floor `mu_min` (the fatigue
/// model's fixed point under full activation): a start below it is refused rather than run.
fn check_muscle_state(
    plant: &SitToStandExo,
    activation: &[f64; 4],
    fatigue: &[f64; 4],
) -> Result<()> {
    for (name, v) in [("activation", activation), ("fatigue", fatigue)] {
        ensure_finite(name, v)?;
        if v.iter().any(|x| !(0.0..=1.0).contains(x)) {
            return Err(ExoError::invalid(name, "must lie in [0, 1]"));
        }
    }
    if (0..4).any(|m| fatigue[m] < plant.muscle(m).mu_min) {
        return Err(ExoError::invalid(
            "fatigue",
            "must not lie below the muscle's mu_min (the fatigue floor)",
        ));
    }
    Ok(())
}

/// The muscle states after resting `duration` s with no stimulation (seated between trials):
/// activation and fatigue of the four muscles, by the plant's exact steps.
pub fn rest(
    plant: &SitToStandExo,
    activation: [f64; 4],
    fatigue: [f64; 4],
    duration: f64,
) -> Result<([f64; 4], [f64; 4])> {
    ensure_finite("duration", &[duration])?;
    if duration < 0.0 {
        return Err(ExoError::invalid("duration", "must not be negative"));
    }
    check_muscle_state(plant, &activation, &fatigue)?;
    let (mut a, mut mu) = (activation, fatigue);
    // Activation decays as exp(-t / T_a) while fatigue recovers over T_rec. While the
    // activation is still appreciable, 1 ms steps of the exact held-activation fatigue step
    // are accurate far below the model's own uncertainty; after REST_DECAY time constants
    // (a below e^-40 of its start) the activation is held at its value and one exact step
    // covers the rest, so a rest of any length costs a bounded number of steps.
    const REST_DECAY: f64 = 40.0;
    const MAX_FINE_STEPS: f64 = 100_000.0;
    let t_a = (0..4)
        .map(|m| plant.muscle(m).t_activation)
        .fold(0.0_f64, f64::max);
    let fine = duration.min(REST_DECAY * t_a);
    if fine > 0.0 {
        let steps = (fine / 1e-3).ceil().clamp(1.0, MAX_FINE_STEPS) as usize;
        let h = fine / steps as f64;
        for _ in 0..steps {
            for m in 0..4 {
                let muscle = plant.muscle(m);
                mu[m] = muscle.fatigue_step(mu[m], a[m], h).0;
                a[m] = muscle.activation_step(a[m], 0.0, h);
            }
        }
    }
    let coarse = duration - fine;
    if coarse > 0.0 {
        for m in 0..4 {
            let muscle = plant.muscle(m);
            mu[m] = muscle.fatigue_step(mu[m], a[m], coarse).0;
            a[m] = muscle.activation_step(a[m], 0.0, coarse);
        }
    }
    Ok((a, mu))
}
