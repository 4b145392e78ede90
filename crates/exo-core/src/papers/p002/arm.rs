//! Paper 002's arm and the paper's values of its laws (section IV.A): the Panda-4 preset
//! (`docs/assumptions.md` D1), M1's gains, M2/M3's performance functions and backstepping
//! gains, the RBF network, and [`PpcSpec`], the builder of M2/M3 for the 4-joint arm with
//! every default in one place.

use nalgebra::{SVector, Vector3};

use crate::control::{ArmPdGravity, OnBound, PerformanceForm, PpcGains, PpcNodes, PpcSettings};
use crate::error::{ExoError, Result};
use crate::model::serial_arm::merge_point_mass;
use crate::model::{SerialArm, SerialArmParams};
use crate::nn::RbfNetwork;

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
/// over the 16 inputs): the general [`PpcNodes`] at paper 002's size.
pub type ArmPpc = PpcNodes<4, 16>;

/// `$body` with `$c` bound to the controller of every size of an [`ArmPpc`].
pub(crate) use crate::control::ppc::each_ppc_nodes as each_arm_ppc;

/// Everything that builds M2/M3 on the 4-joint arm; [`PpcSpec::default`] holds the paper's
/// values (M3, section IV.A) and is the one home of each default.
pub type PpcSpec = PpcSettings<4>;

impl Default for PpcSettings<4> {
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

/// The performance function called `name`: `"predefined"` (M3) or `"shifted"` (M2), with the
/// paper's values.
pub fn form_of(name: &str) -> Result<PerformanceForm> {
    match name {
        "predefined" => Ok(m3_form()),
        "shifted" => Ok(m2_form()),
        _ => Err(ExoError::invalid(
            "form",
            "unknown form; expected 'predefined' (M3) or 'shifted' (M2)",
        )),
    }
}

/// M2/M3's gains on an `N`-joint arm: section IV.A's ([`ppc_gains`]) for `N = 4`; for any
/// other `N` (the paper's values are per joint of its 4-joint arm) every joint takes the
/// paper's values of its joints 1 and 4, which agree: `k1 = 10`, `k2 = 30`, `r1 = r2 = 12`,
/// `h1 = h2 = 0.01`, `Q = 1` (`docs/assumptions.md` A1).
pub fn ppc_gains_for<const N: usize>() -> PpcGains<N> {
    let paper = ppc_gains();
    let pick = |v: &V4| SVector::<f64, N>::from_fn(|i, _| if N == 4 { v[i] } else { v[0] });
    PpcGains {
        k1: pick(&paper.k1),
        k2: pick(&paper.k2),
        r1: pick(&paper.r1),
        r2: pick(&paper.r2),
        h1: pick(&paper.h1),
        h2: pick(&paper.h2),
        gamma: pick(&paper.gamma),
        p: paper.p,
        delta: paper.delta,
        lambda_max: paper.lambda_max,
    }
}

/// M2 (`"shifted"`) or M3 (`"predefined"`) on an `N`-joint arm with the paper's values of
/// that form and [`ppc_gains_for`]; for `N = 4`, [`PpcSpec::of_form`].
pub fn ppc_settings<const N: usize>(form: &str) -> Result<PpcSettings<N>> {
    Ok(PpcSettings {
        form: form_of(form)?,
        gains: ppc_gains_for::<N>(),
        nodes: 7,
        centre_range: CENTRE_RANGE,
        width: WIDTH,
        use_network: true,
        tau_max: TAU_MAX,
        on_bound: OnBound::Continue,
    })
}

/// The policy called `name` on an `N`-joint arm: `"continue"` (the paper's law), or
/// `"fallback"` to PD + G0 with gains `kp`, `kd` (M1's, section IV.A, on every joint, unless
/// given).
pub fn on_bound_for<const N: usize>(
    name: &str,
    kp: Option<SVector<f64, N>>,
    kd: Option<SVector<f64, N>>,
) -> Result<OnBound<N>> {
    match name {
        "continue" => Ok(OnBound::Continue),
        "fallback" => Ok(OnBound::Fallback {
            kp: kp.unwrap_or(SVector::repeat(PD_KP)),
            kd: kd.unwrap_or(SVector::repeat(PD_KD)),
        }),
        _ => Err(ExoError::invalid(
            "on_bound",
            "unknown policy; expected 'continue' or 'fallback'",
        )),
    }
}

impl PpcSettings<4> {
    /// M2 (`"shifted"`) or M3 (`"predefined"`) with the paper's values of that form.
    pub fn of_form(name: &str) -> Result<Self> {
        Ok(Self {
            form: form_of(name)?,
            ..Self::default()
        })
    }

    /// The policy called `name`: `"continue"` (the paper's law), or `"fallback"` to PD + G0
    /// with gains `kp`, `kd` (M1's, section IV.A, unless given).
    pub fn on_bound_of(name: &str, kp: Option<V4>, kd: Option<V4>) -> Result<OnBound<4>> {
        on_bound_for::<4>(name, kp, kd)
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
