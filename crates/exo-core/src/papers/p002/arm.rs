//! Paper 002's arm and the paper's values of its laws (section IV.A): the Panda-4 preset
//! (`docs/assumptions.md` D1), M1's gains, M2/M3's performance functions and backstepping
//! gains, the RBF network, and [`PpcSpec`], the builder of M2/M3 for the 4-joint arm with
//! every default in one place.

use nalgebra::{SVector, Vector3};

use crate::control::{
    ArmPdGravity, HumanInput, OnBound, PerformanceForm, PpcGains, PpcStatus, PrescribedPerformance,
};
use crate::error::{ExoError, Result};
use crate::model::serial_arm::merge_point_mass;
use crate::model::{SerialArm, SerialArmParams};
use crate::nn::RbfNetwork;
use crate::reference::JointTrajectory;

type V4 = SVector<f64, 4>;

/// The torque limit of every joint, N m (section IV.A).
pub const TAU_MAX: f64 = 85.0;
/// M1's proportional gain on every joint, N m/rad (section IV.A).
pub const PD_KP: f64 = 135.0;
/// M1's derivative gain on every joint, N m s/rad (section IV.A).
pub const PD_KD: f64 = 62.0;

/// The 4-joint arm of the tracking experiment: joints and links 1-4 of a Franka Emika Panda
/// (Gaz et al. 2019, [`SerialArmParams::panda7`]), with links 5-7 lumped as a point mass
/// (1.225946 + 1.666555 + 0.735522 kg) at the wrist centre (the origin of frame 5,
/// `[-0.0825, 0.384, 0]` in frame 4) and merged into link 4 by the parallel-axis theorem.
/// The task-space point is the wrist centre. See `docs/assumptions.md`, D1.
pub fn panda4_params() -> SerialArmParams<4> {
    let full = SerialArmParams::panda7();
    let mut links: [crate::model::Link; 4] = core::array::from_fn(|i| full.links[i]);
    let wrist = Vector3::new(-0.0825, 0.384, 0.0);
    let distal = full.links[4].mass + full.links[5].mass + full.links[6].mass;
    links[3] = merge_point_mass(&links[3], distal, &wrist);
    SerialArmParams {
        links,
        gravity: full.gravity,
        tool: wrist,
        tool_rotation: nalgebra::Matrix3::identity(),
        viscous: SVector::zeros(),
    }
}

/// [`panda4_params`] as an arm (the true plant of section IV.A).
pub fn panda4() -> SerialArm<4> {
    // The preset passes every check of `SerialArm::new` (tests/serial_arm.rs).
    SerialArm::trusted(panda4_params())
}

/// M1 with the paper's gains, `k_p = 135`, `k_d = 62` on every joint, nominal `model` and the
/// 85 N m limit.
pub fn m1(model: SerialArm<4>) -> ArmPdGravity<4> {
    ArmPdGravity::trusted(V4::repeat(PD_KP), V4::repeat(PD_KD), model, TAU_MAX)
}

/// M3's performance function with the paper's values: `T = 3`, `phi = 3`, `rho_inf = 0.02`.
pub const fn m3_form() -> PerformanceForm {
    PerformanceForm::PredefinedTime {
        t_conv: 3.0,
        phi: 3.0,
        rho_inf: 0.02,
    }
}

/// M2 with M3's values where they exist (the paper: "the control gains of M2 are the same
/// as those of M3"): `rho_0 = rho_M3(0) = 1`, `phi = 3`, `rho_inf = 0.02`, `T_s = T = 3`.
pub const fn m2_form() -> PerformanceForm {
    PerformanceForm::Shifted {
        rho0: 1.0,
        rho_inf: 0.02,
        phi: 3.0,
        t_shift: 3.0,
    }
}

/// Section IV.A: `k1 = [10, 20, 15, 10]`, `k2 = [30, 45, 35, 30]`, `r1 = r2 = [12, 12, 15,
/// 12]`, `h1 = h2 = 0.01`, `Q = 1`, `p = 1`; `delta = 1e-3`, `lambda_max = 1 - 1e-6` (ours).
pub fn ppc_gains() -> PpcGains<4> {
    PpcGains {
        k1: V4::from([10.0, 20.0, 15.0, 10.0]),
        k2: V4::from([30.0, 45.0, 35.0, 30.0]),
        r1: V4::from([12.0, 12.0, 15.0, 12.0]),
        r2: V4::from([12.0, 12.0, 15.0, 12.0]),
        h1: SVector::repeat(0.01),
        h2: SVector::repeat(0.01),
        gamma: SVector::repeat(1.0),
        p: 1.0,
        delta: 1e-3,
        lambda_max: 1.0 - 1e-6,
    }
}

/// The range of the network's centres on each input (section IV.A: `[-3, 3]`).
pub const CENTRE_RANGE: (f64, f64) = (-3.0, 3.0);
/// The width of every node (section IV.A: 10).
pub const WIDTH: f64 = 10.0;

/// The paper's network: `D` centres on the diagonal of `[-3, 3]^L`, width 10 (section IV.A).
pub fn network<const L: usize, const D: usize>() -> Result<RbfNetwork<L, D>> {
    RbfNetwork::diagonal(CENTRE_RANGE.0, CENTRE_RANGE.1, WIDTH)
}

/// M2/M3 on the 4-joint arm with the network sizes the library compiles (3, 7 or 15 nodes
/// over the 16 inputs; a size is a type parameter). The size difference is a few kB, copied
/// once per run: not worth boxing.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum ArmPpc {
    /// 3 nodes.
    N3(PrescribedPerformance<4, 16, 3>),
    /// 7 nodes (the paper's choice in this library, docs/assumptions.md D2).
    N7(PrescribedPerformance<4, 16, 7>),
    /// 15 nodes.
    N15(PrescribedPerformance<4, 16, 15>),
}

/// `$body` with `$c` bound to the controller of every size of an [`ArmPpc`].
macro_rules! each_arm_ppc {
    ($self:expr, $c:ident => $body:expr) => {
        match $self {
            $crate::papers::p002::arm::ArmPpc::N3($c) => $body,
            $crate::papers::p002::arm::ArmPpc::N7($c) => $body,
            $crate::papers::p002::arm::ArmPpc::N15($c) => $body,
        }
    };
}
pub(crate) use each_arm_ppc;

impl ArmPpc {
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
        each_arm_ppc!(self, c => *c.status())
    }
    /// The performance function.
    pub fn form(&self) -> PerformanceForm {
        each_arm_ppc!(self, c => *c.form())
    }
    /// The gains.
    pub fn gains(&self) -> PpcGains<4> {
        each_arm_ppc!(self, c => *c.gains())
    }
    /// The policy at a bound.
    pub fn on_bound(&self) -> OnBound<4> {
        each_arm_ppc!(self, c => *c.on_bound())
    }
    /// Whether the network term is used.
    pub fn uses_network(&self) -> bool {
        each_arm_ppc!(self, c => c.uses_network())
    }
    /// `e(0)` of the current run.
    pub fn initial_error(&self) -> V4 {
        each_arm_ppc!(self, c => *c.initial_error())
    }
    /// One sample (see [`PrescribedPerformance`]'s `Controller::step`).
    pub fn step(&mut self, t: f64, y: &SVector<f64, 8>, r: &JointTrajectory<4>) -> V4 {
        each_arm_ppc!(self, c => crate::control::Controller::step(c, t, y, r))
    }
    /// Restores the state after construction.
    pub fn reset(&mut self) {
        each_arm_ppc!(self, c => PrescribedPerformance::reset(c))
    }
    /// Sets the human side of (36) for the next samples.
    pub fn set_human(&mut self, human: HumanInput<4>) -> Result<()> {
        each_arm_ppc!(self, c => c.set_human(human))
    }
}

/// Everything that builds M2/M3 on the 4-joint arm; [`PpcSpec::default`] holds the paper's
/// values (M3, section IV.A) and is the one home of each default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpcSpec {
    /// The performance function (M3: predefined time; M2: shifted).
    pub form: PerformanceForm,
    /// The backstepping gains.
    pub gains: PpcGains<4>,
    /// Network size: 3, 7 or 15.
    pub nodes: usize,
    /// Range of the centres on each input.
    pub centre_range: (f64, f64),
    /// Node width.
    pub width: f64,
    /// Whether the network term is used (false: the ablation).
    pub use_network: bool,
    /// Torque limit, N m.
    pub tau_max: f64,
    /// What to do once an error reaches its bound.
    pub on_bound: OnBound<4>,
}

impl Default for PpcSpec {
    fn default() -> Self {
        Self {
            form: m3_form(),
            gains: ppc_gains(),
            nodes: 7,
            centre_range: CENTRE_RANGE,
            width: WIDTH,
            use_network: true,
            tau_max: TAU_MAX,
            on_bound: OnBound::Continue,
        }
    }
}

impl PpcSpec {
    /// M2 (`"shifted"`) or M3 (`"predefined"`) with the paper's values of that form.
    pub fn of_form(name: &str) -> Result<Self> {
        let form = match name {
            "predefined" => m3_form(),
            "shifted" => m2_form(),
            _ => {
                return Err(ExoError::invalid(
                    "form",
                    "unknown form; expected 'predefined' (M3) or 'shifted' (M2)",
                ))
            }
        };
        Ok(Self {
            form,
            ..Self::default()
        })
    }

    /// The policy called `name`: `"continue"` (the paper's law), or `"fallback"` to PD + G0
    /// with gains `kp`, `kd` (M1's, section IV.A, unless given).
    pub fn on_bound_of(name: &str, kp: Option<V4>, kd: Option<V4>) -> Result<OnBound<4>> {
        match name {
            "continue" => Ok(OnBound::Continue),
            "fallback" => Ok(OnBound::Fallback {
                kp: kp.unwrap_or(V4::repeat(PD_KP)),
                kd: kd.unwrap_or(V4::repeat(PD_KD)),
            }),
            _ => Err(ExoError::invalid(
                "on_bound",
                "unknown policy; expected 'continue' or 'fallback'",
            )),
        }
    }

    /// Checks the spec (the law's own checks run in [`PpcSpec::build`]).
    pub fn validate(&self) -> Result<()> {
        match self.nodes {
            3 | 7 | 15 => Ok(()),
            _ => Err(ExoError::invalid(
                "nodes",
                "must be one of 3, 7, 15 (the compiled network sizes)",
            )),
        }
    }

    /// The controller, with `model` as the nominal arm `M0, C0, G0`.
    pub fn build(&self, model: SerialArm<4>) -> Result<ArmPpc> {
        self.validate()?;
        let (lo, hi) = self.centre_range;
        macro_rules! make {
            ($d:literal, $v:ident) => {
                ArmPpc::$v(
                    PrescribedPerformance::<4, 16, $d>::new(
                        self.form,
                        self.gains,
                        model,
                        RbfNetwork::diagonal(lo, hi, self.width)?,
                        self.use_network,
                        self.tau_max,
                    )?
                    .with_on_bound(self.on_bound)?,
                )
            };
        }
        Ok(match self.nodes {
            3 => make!(3, N3),
            15 => make!(15, N15),
            _ => make!(7, N7),
        })
    }
}

/// The names the bindings give M2/M3's settings (the inverses of [`PpcSpec::of_form`] and
/// [`PpcSpec::on_bound_of`]), and the scalar keywords of the builder.
impl PpcSpec {
    /// The scalar keywords [`PpcSpec::set_scalar`] takes.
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
    pub const fn on_bound_name(on_bound: &OnBound<4>) -> &'static str {
        match on_bound {
            OnBound::Continue => "continue",
            OnBound::Fallback { .. } => "fallback",
        }
    }

    /// Sets the scalar keyword `name` (one of [`PpcSpec::SCALARS`]); a parameter of the other
    /// form (`t_conv` for M2; `rho0`, `t_shift` for M3) is accepted and unused, as the Python
    /// signature always allowed. `false` when `name` is not a scalar keyword.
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

#[cfg(test)]
mod keyword_tests {
    use super::*;

    #[test]
    fn scalar_keywords_reach_their_form_or_are_ignored() {
        let mut m3 = PpcSpec::default();
        for name in PpcSpec::SCALARS {
            assert!(m3.set_scalar(name, 0.5), "{name}");
        }
        assert!(!m3.set_scalar("k1", 1.0));
        assert_eq!((m3.width, m3.tau_max), (0.5, 0.5));
        let PerformanceForm::PredefinedTime {
            t_conv,
            phi,
            rho_inf,
        } = m3.form
        else {
            unreachable!("M3 is the default")
        };
        assert_eq!((t_conv, phi, rho_inf), (0.5, 0.5, 0.5));
        let mut m2 = PpcSpec {
            form: m2_form(),
            ..PpcSpec::default()
        };
        assert!(m2.set_scalar("t_conv", 9.0) && m2.form == m2_form());
        assert_eq!(PpcSpec::form_name(&m2.form), "shifted");
        assert_eq!(PpcSpec::on_bound_name(&m2.on_bound), "continue");
    }
}
