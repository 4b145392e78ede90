//! Paper 000's presets: the documented 2-DOF sit-to-stand exoskeleton, its postures, the
//! trial's phase schedule and sit-to-stand manifold, and the default hip profile.

use nalgebra::{SMatrix, SVector};

use crate::error::{ensure_finite, ExoError, Result};
use crate::model::muscle::{MuscleParams, PassiveJoint};
use crate::model::planar_chain::{PlanarChain, PlanarLink};
use crate::model::SitToStandExo;
use crate::reference::{ConstrainedMotion, PhaseMove, PhaseSchedule, VirtualConstraints};

/// Postures of the sit-to-stand model (rad): `[knee, hip]`.
pub mod posture {
    use nalgebra::Vector2;
    /// Trunk flexion from the vertical at seat-off (rad, 40 deg): the motion starts at
    /// seat-off, after the trunk has leaned forward on the chair (docs/assumptions.md, E3).
    pub const SEAT_OFF_TRUNK_LEAN: f64 = 0.698_131_700_797_731_8;
    /// Sitting: thigh horizontal (knee flexed 90 deg), trunk upright (hip flexed 90 deg).
    pub fn sitting() -> Vector2<f64> {
        Vector2::new(-core::f64::consts::FRAC_PI_2, core::f64::consts::FRAC_PI_2)
    }
    /// Seat-off: thigh horizontal, trunk leaned forward by [`SEAT_OFF_TRUNK_LEAN`].
    pub fn seat_off() -> Vector2<f64> {
        Vector2::new(
            -core::f64::consts::FRAC_PI_2,
            core::f64::consts::FRAC_PI_2 + SEAT_OFF_TRUNK_LEAN,
        )
    }
    /// Standing: thigh and trunk vertical.
    pub fn standing() -> Vector2<f64> {
        Vector2::zeros()
    }
}

/// Bezier coefficients of the hip (degree 5) used in a trial.
pub type HipCoefficients = [f64; 6];

/// A hip profile that leans the trunk forward early and straightens it late: the default
/// before the effort optimisation (docs/assumptions.md, E4).
pub const DEFAULT_HIP: HipCoefficients = [
    core::f64::consts::FRAC_PI_2 + posture::SEAT_OFF_TRUNK_LEAN,
    core::f64::consts::FRAC_PI_2 + posture::SEAT_OFF_TRUNK_LEAN,
    1.8,
    1.0,
    0.2,
    0.0,
];

impl SitToStandExo {
    /// The documented sit-to-stand model (docs/assumptions.md, E1-E3): segment data of
    /// Narvaez-Aroche et al. (2017) for both legs lumped, muscle parameters of the cocofest /
    /// Riener sources, lumped motor limits of 150 N m.
    pub fn sit_to_stand() -> Self {
        let chain = PlanarChain {
            links: [
                // Thigh: knee to hip.
                PlanarLink {
                    mass: 12.59,
                    inertia: 0.519,
                    length: 0.406,
                    com: 0.203,
                },
                // Head-arms-trunk: hip upwards.
                PlanarLink {
                    mass: 44.57,
                    inertia: 2.557,
                    length: 0.52,
                    com: 0.26,
                },
            ],
            base_angle: 0.0,
            gravity: 9.81,
        };
        let muscle = |peak_torque: f64, optimal_angle: f64, direction: f64| MuscleParams {
            t_activation: 0.1,
            t_fatigue: 30.0,
            t_recovery: 50.0,
            mu_min: 0.2,
            peak_torque,
            optimal_angle,
            angle_width: 1.2,
            max_speed: 10.0,
            direction,
        };
        let passive = |lower: f64, upper: f64| PassiveJoint {
            damping: 1.0,
            lower: (lower, 10.0),
            upper: (upper, 10.0),
            scale: 0.05,
        };
        Self {
            dynamics: chain,
            muscles: [
                // Knee: quadriceps (extends, theta_1 up), hamstrings (flexes).
                [muscle(100.0, -1.05, 1.0), muscle(40.0, -0.5, -1.0)],
                // Hip: gluteus / hamstrings (extends, theta_2 down), iliopsoas (flexes).
                [muscle(120.0, 1.2, -1.0), muscle(60.0, 0.5, 1.0)],
            ],
            passive: [passive(-2.1, 0.1), passive(-0.3, 2.5)],
            motor_limit: SVector::<f64, 2>::new(150.0, 150.0),
            disturbance_amplitude: SVector::zeros(),
            disturbance_frequency: SVector::zeros(),
        }
    }
}

/// Phase schedule of one sit-to-stand trial: rise over `rise` s from `sitting` to `standing`
/// (starting at `start`), stand for `stand` s, sit down over `descend` s.
pub fn sit_stand_trial(
    start: f64,
    rise: f64,
    stand: f64,
    descend: f64,
    sitting: f64,
    standing: f64,
) -> Result<PhaseSchedule> {
    ensure_finite("stand", &[stand])?;
    if stand < 0.0 {
        return Err(ExoError::invalid("stand", "must not be negative"));
    }
    PhaseSchedule::new(&[
        PhaseMove {
            start,
            duration: rise,
            from: sitting,
            to: standing,
        },
        PhaseMove {
            start: start + rise + stand,
            duration: descend,
            from: standing,
            to: sitting,
        },
    ])
}

impl<const K: usize> ConstrainedMotion<2, K> {
    /// The sit-to-stand manifold of the 2-DOF model (`[knee, hip]`): the knee angle is the
    /// phase (`zeta = [1, 0]`, monotone over sit-to-stand, `rho^- = -pi/2` sitting,
    /// `rho^+ = 0` standing) and the hip follows the Bezier polynomial `hip`.
    pub fn sit_to_stand(hip: [f64; K], schedule: PhaseSchedule) -> Result<Self> {
        let mut coefficients = SMatrix::<f64, 2, K>::zeros();
        for (k, v) in hip.iter().enumerate() {
            coefficients[(1, k)] = *v;
        }
        let constraints = VirtualConstraints::new(
            SVector::<f64, 2>::new(1.0, 0.0),
            (-core::f64::consts::FRAC_PI_2, 0.0),
            0,
            coefficients,
        )?;
        Ok(Self {
            constraints,
            schedule,
        })
    }
}
