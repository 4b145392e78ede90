//! Paper 002's interaction loop (Fig. 1, Algorithm 1) and the C1/C2/C3 experiment of
//! section IV.B: the strategies, their parameters, the start pose, single and parallel runs.
//!
//! Per control sample (period `dt`, every integration step):
//!
//! 1. sense the handle force `F_h` and one 8-channel sEMG sample;
//! 2. C3 only: the envelope (40)-(41) and stiffness (42)-(43) give `K_x`; the intention
//!    estimate (38), in the task plane, `x_hat_d' = rho F_h` (F5);
//! 3. the admittance (3): C1 `M x_c'' + B x_c' = F_h` (zero stiffness, no intention);
//!    C2 the same with the force-adapted damping ([`Damping::ForceAdaptive`]); C3
//!    `M (x_c'' - 0) + B (x_c' - x_hat_d') + K_x (x_c - x_hat_d) = F_h`;
//! 4. the CLIK (5) turns `x_c` (height held) into `q_c, q_c'`;
//! 5. the inner loop, part 1's M3 ([`PrescribedPerformance`]), tracks `q_c` with the human
//!    torque `tau_h = J^T F_h` fed to (36) (F2).
//!
//! The plant is the true arm with the human in it ([`HumanArm`]), integrated by explicit RK4
//! with the torque held over the step. [`HriLoop::step`] allocates nothing; [`run`] allocates
//! its log once; [`run_batch`] runs independent configurations in parallel (rayon), each
//! bit-identical to its serial run.

use nalgebra::{SVector, Vector2, Vector3};
use rayon::prelude::*;

use super::arm::{m3_form, network, panda4, ppc_gains, TAU_MAX};
use crate::control::{HumanInput, PrescribedPerformance};
use crate::error::{ensure_finite, ensure_non_negative, ensure_positive, named, ExoError, Result};
use crate::interaction::{
    Admittance, Clik, Damping, EmgProcessor, EmgSettings, EmgSynth, Human, HumanArm, HumanParams,
    StiffnessMap, CHANNELS,
};
use crate::model::serial_arm::{join_state, split_state};
use crate::model::SerialArm;
use crate::reference::{JointTrajectory, LogRow};
use crate::sim::{HeldInput, Integrator, Rk4};

type V4 = SVector<f64, 4>;

/// The study's start pose (at rest), rad: its task point is the figure eight's centre.
pub const START_POSE: [f64; 4] = [0.0, 0.2, 0.0, -2.0];

/// The inner loop: M3 on the 4-joint arm with the 7-node network of part 1.
pub type InnerLoop = PrescribedPerformance<4, 16, 7>;

/// The three interaction controllers of section IV.B.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// Admittance with zero stiffness and constant damping, no intention estimate.
    C1,
    /// Force-based variable admittance (ref. \[21\], our form): damping adapted to `|F_h|`.
    C2,
    /// The proposed controller: intention estimate (38), sEMG stiffness (42)-(43).
    C3,
}

impl core::str::FromStr for Strategy {
    type Err = ExoError;

    /// `"C1"`, `"C2"` or `"C3"` (either case).
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "C1" | "c1" => Ok(Self::C1),
            "C2" | "c2" => Ok(Self::C2),
            "C3" | "c3" => Ok(Self::C3),
            _ => Err(ExoError::invalid(
                "strategy",
                "unknown controller; expected 'C1', 'C2' or 'C3'",
            )),
        }
    }
}

/// A nominal subject centred at `centre`: the paper's figure eight (8 cm amplitudes), a
/// 20 s period, `k_h0 = 300 N/m`, `k_gain = 2`, co-contraction 0.15-0.6, 0.3 N RMS tremor
/// (section IV.B; our values where the paper gives none, `docs/assumptions.md` F1).
pub fn nominal_subject(centre: Vector2<f64>, seed: u64) -> HumanParams {
    HumanParams {
        centre,
        amplitude: Vector2::new(0.08, 0.08),
        period: 20.0,
        k_h0: 300.0,
        k_gain: 2.0,
        c_lo: 0.15,
        c_hi: 0.6,
        tremor_rms: 0.3,
        seed,
    }
}

/// Parameters of the interaction controllers (section IV.B; our values where the text is
/// garbled, `docs/assumptions.md` F4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HriParams {
    /// `M_x`, kg (the paper: 1).
    pub mass: f64,
    /// C1's constant damping, N s/m.
    pub c1_damping: f64,
    /// C2's damping at large force, N s/m.
    pub c2_b_min: f64,
    /// C2's damping at zero force, N s/m.
    pub c2_b_max: f64,
    /// C2's force scale, N.
    pub c2_f_ref: f64,
    /// C3's constant damping, N s/m.
    pub c3_damping: f64,
    /// `rho` of (38), m/(N s) (the paper: 0.02).
    pub rho: f64,
    /// `varphi, K_min, K_max` of (42)-(43).
    pub stiffness: StiffnessMap,
    /// CLIK gain `K_c` of (5).
    pub clik_gain: f64,
    /// Weight of (36)'s Moore-Penrose term (1: the paper's law).
    pub mp_weight: f64,
    /// sEMG resting level (added to the co-contraction).
    pub emg_rest: f64,
    /// sEMG additive sensor noise (standard deviation).
    pub emg_noise: f64,
    /// Moving-average window `D` of (41), s.
    pub emg_window: f64,
    /// Cut-off of the envelope filter, Hz (the paper: 2.5).
    pub emg_cutoff: f64,
    /// `mu_max` of (42) (the envelope at maximal contraction); 0: calibrate on the simulated
    /// subject ([`HriController::new`]).
    pub emg_mu_max: f64,
}

impl HriParams {
    /// The values used by the study (F4).
    pub fn paper() -> Self {
        Self {
            mass: 1.0,
            c1_damping: 80.0,
            c2_b_min: 30.0,
            c2_b_max: 80.0,
            c2_f_ref: 2.0,
            c3_damping: 80.0,
            rho: 0.02,
            stiffness: StiffnessMap {
                varphi: 3.0,
                k_min: 200.0,
                k_max: 600.0,
            },
            clik_gain: 400.0,
            mp_weight: 0.0,
            emg_rest: 0.05,
            emg_noise: 0.01,
            emg_window: 0.1,
            emg_cutoff: 2.5,
            emg_mu_max: 0.0,
        }
    }

    /// Every parameter by the name [`HriParams::set`] takes (the field's; `varphi`, `k_min`,
    /// `k_max` for the stiffness map).
    fn slots(&mut self) -> [(&'static str, &mut f64); 17] {
        named!(&mut self =>
            mass,
            c1_damping,
            c2_b_min,
            c2_b_max,
            c2_f_ref,
            c3_damping,
            rho,
            stiffness.varphi,
            stiffness.k_min,
            stiffness.k_max,
            clik_gain,
            mp_weight,
            emg_rest,
            emg_noise,
            emg_window,
            emg_cutoff,
            emg_mu_max,
        )
    }

    /// Every parameter with its name, in declaration order.
    pub fn named(&self) -> Vec<(&'static str, f64)> {
        let mut copy = *self;
        copy.slots().into_iter().map(|(n, v)| (n, *v)).collect()
    }

    /// Sets the parameter called `name` (see [`HriParams::named`]).
    pub fn set(&mut self, name: &str, value: f64) -> Result<()> {
        let slot = self.slots().into_iter().find(|(n, _)| *n == name);
        match slot {
            Some((_, v)) => {
                *v = value;
                Ok(())
            }
            None => Err(ExoError::invalid(
                "params",
                "unknown key (see exoctl.hri.DEFAULT_PARAMS)",
            )),
        }
    }

    fn validate(&self) -> Result<()> {
        ensure_positive("mass", self.mass)?;
        ensure_non_negative("c1_damping", self.c1_damping)?;
        ensure_non_negative("c3_damping", self.c3_damping)?;
        ensure_non_negative("rho", self.rho)?;
        ensure_positive("clik_gain", self.clik_gain)?;
        ensure_finite("mp_weight", &[self.mp_weight])?;
        ensure_positive("emg_window", self.emg_window)?;
        ensure_non_negative("emg_mu_max", self.emg_mu_max)?;
        ensure_positive("emg_cutoff", self.emg_cutoff)?;
        // The synthetic sEMG is in units of maximal contraction (rest 0.05, noise 0.01): a
        // level beyond 1e6 of them overflows the envelope's squares and is no signal.
        for (name, v) in [("emg_rest", self.emg_rest), ("emg_noise", self.emg_noise)] {
            ensure_non_negative(name, v)?;
            if v > 1e6 {
                return Err(ExoError::invalid(
                    name,
                    "must not exceed 1e6 (units of maximal contraction)",
                ));
            }
        }
        StiffnessMap::new(
            self.stiffness.varphi,
            self.stiffness.k_min,
            self.stiffness.k_max,
        )?;
        Ok(())
    }

    fn damping(&self, s: Strategy) -> Damping {
        match s {
            Strategy::C1 => Damping::Constant(Vector2::repeat(self.c1_damping)),
            Strategy::C2 => Damping::ForceAdaptive {
                b_min: self.c2_b_min,
                b_max: self.c2_b_max,
                f_ref: self.c2_f_ref,
            },
            Strategy::C3 => Damping::Constant(Vector2::repeat(self.c3_damping)),
        }
    }
}

/// One run: controller, subject, timing and the model error of the inner loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HriConfig {
    /// Which controller.
    pub strategy: Strategy,
    /// Its parameters.
    pub params: HriParams,
    /// The subject.
    pub human: HumanParams,
    /// Initial joint position (at rest); the task starts at its task point.
    pub q0: V4,
    /// Duration, s.
    pub duration: f64,
    /// Integration step and control period, s.
    pub dt: f64,
    /// Mass scale of the inner loop's nominal model (part 1: 0.8).
    pub nominal_scale: f64,
}

impl HriConfig {
    /// The study's set-up for `strategy` and subject `human`: one period of the figure eight
    /// from [`START_POSE`] at 1 ms, nominal model at 0.8 of the true masses.
    pub fn new(strategy: Strategy, human: HumanParams) -> Self {
        Self {
            strategy,
            params: HriParams::paper(),
            human,
            q0: V4::from(START_POSE),
            duration: human.period,
            dt: 1e-3,
            nominal_scale: 0.8,
        }
    }

    /// The study's set-up with the nominal subject of `seed`, centred at the start point.
    pub fn study(strategy: Strategy, seed: u64) -> Self {
        Self::new(strategy, nominal_subject(start_point(), seed))
    }

    /// The task point of `q0` in the plane (the figure eight's centre in the study).
    pub fn start_point(q0: &V4) -> Vector2<f64> {
        let (p, _) = panda4().forward_kinematics(q0);
        Vector2::new(p[0], p[1])
    }

    /// Checks the timing and the start pose (the parameters and the subject are checked when
    /// the loop is built, after the step count).
    pub fn validate(&self) -> Result<()> {
        ensure_positive("duration", self.duration)?;
        ensure_positive("dt", self.dt)?;
        ensure_positive("nominal_scale", self.nominal_scale)?;
        if self.params.emg_cutoff > 0.0 && self.dt >= 0.5 / self.params.emg_cutoff {
            // The sEMG envelope's low-pass (eq. (41)) must lie below half the sampling rate.
            return Err(ExoError::out_of_range(
                "dt",
                "must be below 1 / (2 emg_cutoff), the envelope filter's limit",
            ));
        }
        ensure_finite("q0", self.q0.as_slice())
    }
}

/// The task point of [`START_POSE`] in the plane: the figure eight's centre.
pub fn start_point() -> Vector2<f64> {
    HriConfig::start_point(&V4::from(START_POSE))
}

/// The robot side: sEMG processing, intention estimate, admittance, CLIK and the inner loop.
#[derive(Debug, Clone, PartialEq)]
pub struct HriController {
    strategy: Strategy,
    params: HriParams,
    kinematics: SerialArm<4>,
    admittance: Admittance,
    clik: Clik<4>,
    height: f64,
    x_hat: Vector2<f64>,
    v_hat: Vector2<f64>,
    emg: EmgProcessor,
    map: StiffnessMap,
    k_x: f64,
    mu_bar: f64,
    inner: InnerLoop,
}

/// `mu_max` of (42) by a calibration trial, as "prior experimentation" would: 3 s of maximal
/// co-contraction (`c = 1`) from a synthesiser with the subject's channel gains, the envelope's
/// mean over the last 2 s.
fn calibrate(settings: EmgSettings, rest: f64, noise: f64, seed: u64) -> Result<f64> {
    let mut synth = EmgSynth::new(rest, noise, seed)?;
    let mut probe = EmgProcessor::new(EmgSettings {
        mu_max: 1.0,
        ..settings
    })?;
    let n = (3.0 * settings.rate).round() as usize;
    let tail = (2.0 * settings.rate).round() as usize;
    let mut acc = 0.0;
    for k in 0..n {
        let y = probe.push(&synth.sample(1.0));
        if k >= n - tail {
            acc += y;
        }
    }
    Ok(acc / tail as f64)
}

impl HriController {
    /// Builds the robot side of `config` (`mu_max` calibrated on the subject's seeded sEMG
    /// unless `params.emg_mu_max > 0`; nothing else depends on the human).
    pub fn new(config: &HriConfig) -> Result<Self> {
        let p = config.params;
        p.validate()?;
        ensure_positive("dt", config.dt)?;
        ensure_finite("q0", config.q0.as_slice())?;
        let kinematics = panda4();
        let nominal = kinematics.scaled(config.nominal_scale)?;
        let inner = InnerLoop::new(m3_form(), ppc_gains(), nominal, network()?, true, TAU_MAX)?;
        let (p0, _) = kinematics.forward_kinematics(&config.q0);
        let x0 = Vector2::new(p0[0], p0[1]);
        let rate = 1.0 / config.dt;
        let window = ((p.emg_window * rate).round() as usize).max(1);
        let mut settings = EmgSettings {
            rate,
            window,
            cutoff: p.emg_cutoff,
            mu_max: 1.0,
        };
        settings.mu_max = if p.emg_mu_max > 0.0 {
            p.emg_mu_max
        } else {
            calibrate(settings, p.emg_rest, p.emg_noise, config.human.seed)?
        };
        Ok(Self {
            strategy: config.strategy,
            params: p,
            kinematics,
            admittance: Admittance::new(Vector2::repeat(p.mass), p.damping(config.strategy), x0)?,
            clik: Clik::new(p.clik_gain, config.q0)?,
            height: p0[2],
            x_hat: x0,
            v_hat: Vector2::zeros(),
            emg: EmgProcessor::new(settings)?,
            map: StiffnessMap::new(p.stiffness.varphi, p.stiffness.k_min, p.stiffness.k_max)?,
            k_x: 0.0,
            mu_bar: 0.0,
            inner,
        })
    }

    /// The admittance.
    pub fn admittance(&self) -> &Admittance {
        &self.admittance
    }
    /// The CLIK.
    pub fn clik(&self) -> &Clik<4> {
        &self.clik
    }
    /// The intention estimate `(x_hat_d, x_hat_d')` (C3; the start point otherwise).
    pub fn intention_estimate(&self) -> (Vector2<f64>, Vector2<f64>) {
        (self.x_hat, self.v_hat)
    }
    /// The stiffness `K_x` of the last sample (0 for C1, C2).
    pub fn stiffness(&self) -> f64 {
        self.k_x
    }
    /// The normalised sEMG envelope of the last sample.
    pub fn envelope(&self) -> f64 {
        self.mu_bar
    }
    /// The inner loop.
    pub fn inner(&self) -> &InnerLoop {
        &self.inner
    }

    /// One control sample at `t` (period `dt`): joint state, sensed force, one sEMG sample.
    /// Returns the (saturated) joint torque.
    pub fn step(
        &mut self,
        t: f64,
        dt: f64,
        q: &V4,
        qd: &V4,
        force: &Vector2<f64>,
        emg: &SVector<f64, CHANNELS>,
    ) -> V4 {
        let mu_f = self.emg.push(emg);
        self.mu_bar = self.emg.normalise(mu_f);
        let force = if force.iter().all(|v| v.is_finite()) {
            *force
        } else {
            Vector2::zeros()
        };
        let (x_d, v_d, k) = match self.strategy {
            Strategy::C1 | Strategy::C2 => {
                self.k_x = 0.0;
                (
                    *self.admittance.position(),
                    Vector2::zeros(),
                    Vector2::zeros(),
                )
            }
            Strategy::C3 => {
                // (42)-(43)
                self.k_x = self.map.stiffness(self.mu_bar);
                // (38) in the task plane, forward Euler.
                self.v_hat = force * self.params.rho;
                self.x_hat += self.v_hat * dt;
                (self.x_hat, self.v_hat, Vector2::repeat(self.k_x))
            }
        };
        // (3)
        self.admittance.step(dt, &force, &x_d, &v_d, &k);
        let xc = self.admittance.position();
        // (5)
        let target = Vector3::new(xc[0], xc[1], self.height);
        let (q_c, qd_c) = self.clik.step(&self.kinematics, &target, dt);
        // (36) with tau_h = J^T F_h and the intention in joint space (F2).
        let f3 = Vector3::new(force[0], force[1], 0.0);
        let tau_h = self.kinematics.human_torque(q, &f3);
        let (q_hmi, qd_hmi) = if self.params.mp_weight != 0.0 {
            self.joint_intention(q, &x_d, &v_d)
        } else {
            (*q, V4::zeros())
        };
        let _ = self.inner.set_human(HumanInput {
            tau_h,
            q_hmi,
            qd_hmi,
            mp_weight: self.params.mp_weight,
        });
        let r = JointTrajectory {
            q: q_c,
            qd: qd_c,
            ..JointTrajectory::hold(q_c)
        };
        self.inner.command(t, q, qd, &r)
    }

    /// The intention in joint space for (36): `q_d = q + J^+ (x_d - x)`, `q_d' = J^+ x_d'`
    /// with the plane rows of the Jacobian and `J^+ = J^T (J J^T)^-1` (F2); `(q, 0)` if
    /// `J J^T` is singular.
    fn joint_intention(&self, q: &V4, x_d: &Vector2<f64>, v_d: &Vector2<f64>) -> (V4, V4) {
        let (p, _) = self.kinematics.forward_kinematics(q);
        let jac = self.kinematics.jacobian(q);
        let j = nalgebra::SMatrix::<f64, 2, 4>::from_fn(|r, c| jac[(r, c)]);
        match (j * j.transpose()).try_inverse() {
            Some(inv) => {
                let pinv = j.transpose() * inv;
                let dx = x_d - Vector2::new(p[0], p[1]);
                (q + pinv * dx, pinv * v_d)
            }
            None => (*q, V4::zeros()),
        }
    }
}

/// [`HriSample`] and [`HriLog`] from one field list: each sample field `name: Type` is the
/// log's column `name` (rows of `Type`'s [`LogRow::WIDTH`] floats), with the column's doc.
macro_rules! hri_record {
    ($($(#[$doc:meta])* $name:ident: $ty:ty => $column:literal,)*) => {
        /// Everything logged at one sample.
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct HriSample {
            $($(#[$doc])* pub $name: $ty,)*
        }

        /// The log of one run, one row per sample (row-major arrays).
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct HriLog {
            $(#[doc = $column] pub $name: Vec<f64>,)*
            /// `None` if the run completed, else the time at which the state became non-finite.
            pub diverged_at: Option<f64>,
            /// Samples at which the inner loop's error reached its bound.
            pub bound_samples: usize,
        }

        impl HriLog {
            /// Floats per logged row (every column of every field).
            const WIDTH: usize = 0 $(+ <$ty as LogRow>::WIDTH)*;

            fn try_with_capacity(rows: usize) -> Result<Self> {
                const HINT: &str = "log fewer rows (a larger log_every or dt, a shorter \
                                    duration), or raise exoctl.set_limits(max_bytes=...)";
                let bytes =
                    crate::limits::product(&[rows, Self::WIDTH, core::mem::size_of::<f64>()]);
                crate::limits::Limit::MaxBytes.check("log_every", bytes, "bytes of log", HINT)?;
                let v = |k: usize| crate::limits::try_with_capacity("log_every", rows * k, HINT);
                Ok(Self {
                    $($name: v(<$ty as LogRow>::WIDTH)?,)*
                    diverged_at: None,
                    bound_samples: 0,
                })
            }

            fn push(&mut self, s: &HriSample) {
                $(s.$name.append_row(&mut self.$name);)*
            }
        }
    };
}

hri_record! {
    /// Time, s.
    t: f64 => "Times, s.",
    /// Hand (task point) position in the plane, m.
    x: Vector2<f64> => "Hand position, rows of 2.",
    /// Hand velocity, m/s (the synergy velocity `v_s` of (45)).
    v: Vector2<f64> => "Hand velocity, rows of 2.",
    /// The human's intention `x_d`, m.
    x_d: Vector2<f64> => "Intention, rows of 2.",
    /// The admittance output `x_c`, m.
    x_c: Vector2<f64> => "Admittance output, rows of 2.",
    /// The intention estimate `x_hat_d` (C3), m.
    x_hat: Vector2<f64> => "Intention estimate, rows of 2.",
    /// The interaction force `F_h`, N.
    force: Vector2<f64> => "Force, rows of 2.",
    /// `K_x` (C3; 0 otherwise), N/m.
    k_x: f64 => "`K_x`.",
    /// The human's true hand stiffness `K_h`, N/m.
    k_h: f64 => "`K_h`.",
    /// Normalised sEMG envelope.
    mu_bar: f64 => "Normalised envelope.",
    /// Damping used, N s/m.
    damping: Vector2<f64> => "Damping, rows of 2.",
    /// Joint torque, N m.
    tau: V4 => "Torque, rows of 4.",
    /// Joint position, rad.
    q: V4 => "Joint position, rows of 4.",
    /// Joint velocity, rad/s.
    qd: V4 => "Joint velocity, rows of 4.",
    /// Joint command `q_c`, rad.
    q_c: V4 => "Joint command, rows of 4.",
}

/// The closed loop: plant with the human, the robot side, the sEMG source.
#[derive(Debug, Clone, PartialEq)]
pub struct HriLoop {
    plant: HumanArm<4>,
    controller: HriController,
    synth: EmgSynth,
    x: SVector<f64, 8>,
    t: f64,
    dt: f64,
    k: usize,
}

impl HriLoop {
    /// Builds the loop of `config` at rest at `q0`.
    pub fn new(config: &HriConfig) -> Result<Self> {
        ensure_positive("duration", config.duration)?;
        let human = Human::new(config.human)?;
        let controller = HriController::new(config)?;
        let p = config.params;
        Ok(Self {
            plant: HumanArm {
                arm: panda4(),
                human,
            },
            controller,
            synth: EmgSynth::new(p.emg_rest, p.emg_noise, config.human.seed)?,
            x: join_state(&config.q0, &V4::zeros()),
            t: 0.0,
            dt: config.dt,
            k: 0,
        })
    }

    /// The robot side.
    pub fn controller(&self) -> &HriController {
        &self.controller
    }

    /// The plant state `[q, q']`.
    pub fn state(&self) -> &SVector<f64, 8> {
        &self.x
    }

    /// One control sample and one RK4 step; returns what was logged at the sample (before
    /// the step). Allocation-free.
    pub fn step(&mut self) -> HriSample {
        let t = self.t;
        let (q, qd) = split_state::<4, 8>(&self.x);
        let (hand, vel) = self.plant.hand(&q, &qd);
        let force = self.plant.human.force(t, &hand);
        let c = self.plant.human.cocontraction(t);
        let emg = self.synth.sample(c);
        let tau = self.controller.step(t, self.dt, &q, &qd, &force, &emg);
        let (x_d, _) = self.plant.human.intention(t);
        let (x_hat, _) = self.controller.intention_estimate();
        let sample = HriSample {
            t,
            x: hand,
            v: vel,
            x_d,
            x_c: *self.controller.admittance().position(),
            x_hat,
            force,
            k_x: self.controller.stiffness(),
            k_h: self.plant.human.stiffness(t),
            mu_bar: self.controller.envelope(),
            damping: *self.controller.admittance().last_damping(),
            tau,
            q,
            qd,
            q_c: *self.controller.clik().position(),
        };
        let sys = HeldInput {
            plant: &self.plant,
            u: tau,
        };
        self.x = Rk4.step(&sys, t, &self.x, self.dt);
        self.k += 1;
        self.t = self.k as f64 * self.dt;
        sample
    }
}

impl HriLog {
    /// Rows logged.
    pub fn rows(&self) -> usize {
        self.t.len()
    }
}

/// Runs `config` to its end (or until the state is not finite), logging every `log_every`
/// samples.
pub fn run(config: &HriConfig, log_every: usize) -> Result<HriLog> {
    // One timing rule with the SEA-leg engine: duration a positive integer multiple of dt,
    // within the step limit, log_every at least 1.
    let steps = crate::sim::SimConfig {
        log_every,
        ..crate::sim::SimConfig::new(config.duration, config.dt)
    }
    .counts()?
    .steps;
    let every = log_every;
    let mut lp = HriLoop::new(config)?;
    let mut log = HriLog::try_with_capacity(steps / every + 1)?;
    for k in 0..steps {
        if k % crate::limits::CHECK_EVERY == 0 {
            crate::limits::check_interrupt()?;
        }
        let s = lp.step();
        if k % every == 0 {
            log.push(&s);
        }
        if !lp.state().iter().all(|v| v.is_finite()) {
            log.diverged_at = Some(s.t + config.dt);
            break;
        }
    }
    log.bound_samples = lp.controller().inner().status().bound_samples;
    Ok(log)
}

/// Runs every configuration in parallel (rayon's pool); results in input order, each equal to
/// its serial [`run`] (the runs share nothing).
pub fn run_batch(configs: &[HriConfig], log_every: usize) -> Vec<Result<HriLog>> {
    configs.par_iter().map(|c| run(c, log_every)).collect()
}

/// Wall seconds for `steps` control samples of the robot side of `strategy` (sEMG envelope,
/// intention estimate, admittance (3), CLIK (5) and M3's (36)) at the start pose with a
/// slowly varying force: the cost of one sample without the plant, for benchmarks.
pub fn time_controller(strategy: Strategy, steps: usize) -> Result<f64> {
    let cfg = HriConfig::study(strategy, 1);
    let mut c = HriController::new(&cfg)?;
    let mut synth = EmgSynth::new(0.05, 0.01, 1)?;
    let emg: Vec<SVector<f64, CHANNELS>> = (0..steps).map(|_| synth.sample(0.3)).collect();
    let q0 = cfg.q0;
    let qd = V4::zeros();
    let start = std::time::Instant::now();
    let mut acc = 0.0;
    for (k, e) in emg.iter().enumerate() {
        let t = k as f64 * 1e-3;
        let f = Vector2::new((3.0 * t).sin(), (2.0 * t).cos());
        acc += c.step(t, 1e-3, &q0, &qd, &f, e)[0];
    }
    std::hint::black_box(acc);
    Ok(start.elapsed().as_secs_f64())
}
