//! The 2-DOF exoskeleton leg with series elastic actuators of paper 001, eq. (1)-(4).
//!
//! ```text
//! M(q_e) q_e'' + C(q_e, q_e') q_e' + g(q_e) = K (q_m - q_e) = tau_SEA        (1), link side
//! J q_m'' + B q_m' + K (q_m - q_e) = tau                                     (1), motor side
//! ```
//!
//! State ordering (hip first in every pair): `x = [q_e (2), q_e' (2), q_m (2), q_m' (2)]`.
//!
//! Angles follow the paper's convention: its gravity vector (4) uses `cos(q_e1)` and
//! `cos(q_e1 + q_e2)`, so `q_e1` is the thigh's angle from the horizontal and `q_e2` the knee's
//! relative angle (see `docs/assumptions.md` for how clinical gait angles are mapped onto it).

use nalgebra::{Matrix2, SVector, Vector2};

use super::sea_chain::{ChainLinks, SeaActuators, SeaChain};
use super::JointDynamics;
use crate::error::{ensure_non_negative, ensure_positive, named, ExoError, Result};
use crate::math::Real;

/// Standard gravity used by the paper, m/s^2 (text after eq. (4)).
pub const GRAVITY: f64 = 9.81;

/// Human lower-limb segments carried by the exoskeleton links (paper 001, Table 3).
///
/// Table 3 gives only masses. Centres of mass and radii of gyration are De Leva (1996)
/// (adjusted Zatsiorsky-Seluyanov), female values, as fractions of the segment length; the
/// segment lengths are taken equal to the exoskeleton link lengths the limb is strapped to, and
/// the foot is lumped as a point mass at the end of link 2 (the ankle). See
/// `docs/assumptions.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanSegments {
    /// Thigh mass, kg (Table 3: 8.13).
    pub thigh_mass: f64,
    /// Shank mass, kg (Table 3: 2.65).
    pub shank_mass: f64,
    /// Foot mass, kg (Table 3: 0.71).
    pub foot_mass: f64,
    /// Thigh centre of mass from the hip, fraction of `l1` (De Leva female: 0.3612).
    pub thigh_com_fraction: f64,
    /// Thigh sagittal radius of gyration, fraction of `l1` (De Leva female: 0.369).
    pub thigh_gyration_fraction: f64,
    /// Shank centre of mass from the knee, fraction of `l2` (De Leva female: 0.4416).
    pub shank_com_fraction: f64,
    /// Shank sagittal radius of gyration, fraction of `l2` (De Leva female: 0.271).
    pub shank_gyration_fraction: f64,
    /// Factor applied to all three masses (1.0 nominal; the non-ideal condition of
    /// section 3.1 uses 1.2 in the plant only).
    pub mass_scale: f64,
}

impl HumanSegments {
    /// Table 3 masses with De Leva (1996) female geometry.
    pub const fn paper() -> Self {
        Self {
            thigh_mass: 8.13,
            shank_mass: 2.65,
            foot_mass: 0.71,
            thigh_com_fraction: 0.3612,
            thigh_gyration_fraction: 0.369,
            shank_com_fraction: 0.4416,
            shank_gyration_fraction: 0.271,
            mass_scale: 1.0,
        }
    }

    fn validate(&self) -> Result<()> {
        for (name, v) in named!(self =>
            thigh_mass,
            shank_mass,
            foot_mass,
            thigh_com_fraction,
            thigh_gyration_fraction,
            shank_com_fraction,
            shank_gyration_fraction,
            mass_scale,
        ) {
            ensure_non_negative(name, v)?;
        }
        Ok(())
    }
}

/// Physical parameters of the SEA leg; every field overridable. Defaults: paper 001, Table 2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaLegParams {
    /// Link 1 (thigh) mass `m1`, kg.
    pub m1: f64,
    /// Link 2 (shank) mass `m2`, kg.
    pub m2: f64,
    /// Link 1 centre of mass from the hip `l_c1`, m.
    pub lc1: f64,
    /// Link 2 centre of mass from the knee `l_c2`, m.
    pub lc2: f64,
    /// Link 1 length `l1`, m.
    pub l1: f64,
    /// Link 2 length `l2`, m.
    pub l2: f64,
    /// Link 1 moment of inertia about its centre of mass `I1`, kg m^2.
    pub i1: f64,
    /// Link 2 moment of inertia about its centre of mass `I2`, kg m^2.
    pub i2: f64,
    /// Reflected motor inertias `J = diag(J1, J2)`, kg m^2.
    pub j: Vector2<f64>,
    /// Motor viscous damping `B = diag(b1, b2)`, N m s/rad.
    pub b: Vector2<f64>,
    /// Spring stiffness `K = diag(k1, k2)`, N m/rad.
    pub k: Vector2<f64>,
    /// Gravitational acceleration, m/s^2.
    pub gravity: f64,
    /// Viscous resistance acting on each link, `-D q_e'` (0 in Table 2; the non-ideal
    /// condition of section 3.1 adds one, with no value given in the paper).
    pub link_damping: Vector2<f64>,
    /// Rated actuator torque `tau_r`, N m (the actuator limit).
    pub tau_rated: f64,
    /// Human segments carried by the links, if any (Table 3).
    pub human: Option<HumanSegments>,
}

impl SeaLegParams {
    /// Table 2 of paper 001 (exoskeleton only, no human segments).
    pub fn paper() -> Self {
        Self {
            m1: 1.509,
            m2: 1.500,
            lc1: 0.0983,
            lc2: 0.0229,
            l1: 0.364,
            l2: 0.26,
            i1: 0.1213,
            i2: 0.0116,
            j: Vector2::new(0.01, 0.01),
            b: Vector2::new(0.015, 0.015),
            k: Vector2::new(138.65, 138.65),
            gravity: GRAVITY,
            link_damping: Vector2::zeros(),
            tau_rated: 50.0,
            human: None,
        }
    }

    /// Table 2 plus the Table 3 human segments.
    pub fn paper_with_human() -> Self {
        Self {
            human: Some(HumanSegments::paper()),
            ..Self::paper()
        }
    }

    /// Checks every parameter and that the inertia matrix is positive definite for all `q_e2`.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in named!(self => m1, m2, lc1, lc2, i1, i2) {
            ensure_non_negative(name, v)?;
        }
        ensure_positive("l1", self.l1)?;
        ensure_positive("l2", self.l2)?;
        for i in 0..2 {
            for (name, v) in named!(self => j, k) {
                ensure_positive(name, v[i])?;
            }
            for (name, v) in named!(self => b, link_damping) {
                ensure_non_negative(name, v[i])?;
            }
        }
        ensure_non_negative("gravity", self.gravity)?;
        ensure_positive("tau_rated", self.tau_rated)?;
        if let Some(h) = &self.human {
            h.validate()?;
        }
        let c = InertialConstants::from_params(self);
        // det M(q2) = a1 a3 - a3^2 - a2^2 cos^2 q2 is smallest at cos q2 = +-1.
        let det_min = c.a1 * c.a3 - c.a3 * c.a3 - c.a2 * c.a2;
        if c.a3 <= 0.0 || det_min <= 0.0 {
            return Err(ExoError::invalid(
                "i1",
                "the link inertia matrix M(q) is not positive definite for every knee angle",
            ));
        }
        Ok(())
    }
}

impl Default for SeaLegParams {
    fn default() -> Self {
        Self::paper()
    }
}

/// The lumped constants of eq. (2)-(4), computed once at construction.
///
/// `m11 = a1 + 2 a2 cos q2`, `m12 = a3 + a2 cos q2`, `m22 = a3`, `h = a2 sin q2`,
/// `g1 = (b1 cos q1 + b2 cos(q1 + q2)) g`, `g2 = b2 g cos(q1 + q2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct InertialConstants {
    a1: f64,
    a2: f64,
    a3: f64,
    b1: f64,
    b2: f64,
}

impl InertialConstants {
    fn from_params(p: &SeaLegParams) -> Self {
        // Per link: total mass, first moment about its proximal joint, inertia about that joint.
        let mut mass1 = p.m1;
        let mut moment1 = p.m1 * p.lc1;
        let mut inertia1 = p.i1 + p.m1 * p.lc1 * p.lc1;
        let mut mass2 = p.m2;
        let mut moment2 = p.m2 * p.lc2;
        let mut inertia2 = p.i2 + p.m2 * p.lc2 * p.lc2;
        if let Some(h) = &p.human {
            let thigh = h.thigh_mass * h.mass_scale;
            let shank = h.shank_mass * h.mass_scale;
            let foot = h.foot_mass * h.mass_scale;
            let c_thigh = h.thigh_com_fraction * p.l1;
            let r_thigh = h.thigh_gyration_fraction * p.l1;
            let c_shank = h.shank_com_fraction * p.l2;
            let r_shank = h.shank_gyration_fraction * p.l2;
            mass1 += thigh;
            moment1 += thigh * c_thigh;
            inertia1 += thigh * (r_thigh * r_thigh + c_thigh * c_thigh);
            mass2 += shank + foot;
            moment2 += shank * c_shank + foot * p.l2;
            inertia2 += shank * (r_shank * r_shank + c_shank * c_shank) + foot * p.l2 * p.l2;
        }
        let _ = mass1; // link 1's mass enters only through its first moment and inertia
        Self {
            a1: inertia1 + inertia2 + mass2 * p.l1 * p.l1,
            a2: p.l1 * moment2,
            a3: inertia2,
            b1: moment1 + mass2 * p.l1,
            b2: moment2,
        }
    }
}

/// The link side of paper 001's leg: eq. (2)-(4) in closed form, from [`SeaLegParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLinks {
    params: SeaLegParams,
    c: InertialConstants,
}

impl LegLinks {
    #[inline]
    fn mass_matrix_from_cos(&self, c2: f64) -> Matrix2<f64> {
        let m11 = self.c.a1 + 2.0 * self.c.a2 * c2;
        let m12 = self.c.a3 + self.c.a2 * c2;
        Matrix2::new(m11, m12, m12, self.c.a3)
    }

    #[inline]
    fn coriolis_from_sin(&self, s2: f64, qd: &Vector2<f64>) -> Matrix2<f64> {
        let h = self.c.a2 * s2;
        Matrix2::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0)
    }

    #[inline]
    fn gravity_from_trig(&self, s1: f64, c1: f64, s2: f64, c2: f64) -> Vector2<f64> {
        let c12 = c1 * c2 - s1 * s2;
        let g = self.params.gravity;
        let g2 = self.c.b2 * g * c12;
        Vector2::new(self.c.b1 * g * c1 + g2, g2)
    }

    /// `M(q) a + C(q, qd) v + g(q)` (eq. (2)-(4)) on any scalar type: the link torque that
    /// produces acceleration `a` when the Coriolis matrix acts on `v`.
    #[inline(always)]
    pub fn rigid_torque_of<T: Real>(&self, q: [T; 2], qd: [T; 2], v: [T; 2], a: [T; 2]) -> [T; 2] {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let c = &self.c;
        let m11 = c2 * (2.0 * c.a2) + c.a1;
        let m12 = c2 * c.a2 + c.a3;
        let h = s2 * c.a2;
        let g = self.params.gravity;
        let c12 = c1 * c2 - s1 * s2;
        let g2 = c12 * (c.b2 * g);
        let g1 = c1 * (c.b1 * g) + g2;
        [
            m11 * a[0] + m12 * a[1] - h * qd[1] * v[0] - h * (qd[0] + qd[1]) * v[1] + g1,
            m12 * a[0] + a[1] * c.a3 + h * qd[0] * v[0] + g2,
        ]
    }
}

impl JointDynamics<2> for LegLinks {
    /// Eq. (2).
    #[inline]
    fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.mass_matrix_from_cos(q[1].cos())
    }

    /// Eq. (3) times `q_e'`.
    #[inline]
    fn coriolis(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        self.coriolis_from_sin(q[1].sin(), qd) * qd
    }

    /// Eq. (4).
    #[inline]
    fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        self.gravity_from_trig(s1, c1, s2, c2)
    }

    /// `U(q_e)` with `g(q_e) = dU/dq_e`.
    fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        let g = self.params.gravity;
        g * (self.c.b1 * q[0].sin() + self.c.b2 * (q[0] + q[1]).sin())
    }
}

impl ChainLinks<2> for LegLinks {
    /// The link half of eq. (1), solved by Cramer's rule.
    #[inline(always)]
    fn link_acceleration(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        spring_torque: &Vector2<f64>,
        link_damping: &Vector2<f64>,
    ) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let m = self.mass_matrix_from_cos(c2);
        let rhs = spring_torque
            - self.coriolis_from_sin(s2, qd) * qd
            - self.gravity_from_trig(s1, c1, s2, c2)
            - link_damping.component_mul(qd);
        solve2(&m, &rhs)
    }

    #[inline]
    fn rigid_torque(
        &self,
        q: &Vector2<f64>,
        qd: &Vector2<f64>,
        v: &Vector2<f64>,
        a: &Vector2<f64>,
    ) -> Vector2<f64> {
        let [h, k] = self.rigid_torque_of([q[0], q[1]], [qd[0], qd[1]], [v[0], v[1]], [a[0], a[1]]);
        Vector2::new(h, k)
    }
}

/// The SEA leg plant of paper 001, `Plant<8, 2>`: its preset of the general
/// [`SeaChain`], with the closed-form link side [`LegLinks`]
/// and Table 2's actuators. The input is the motor torque `tau` (2).
pub type SeaLeg = SeaChain<2, LegLinks>;

/// Link positions `q_e`, link velocities `q_e'`, motor positions `q_m`, motor velocities `q_m'`.
pub type SeaLegState = SVector<f64, 8>;

impl SeaChain<2, LegLinks> {
    /// Builds the plant after validating `params`.
    pub fn new(params: SeaLegParams) -> Result<Self> {
        params.validate()?;
        Ok(Self::from_valid(params))
    }

    fn from_valid(params: SeaLegParams) -> Self {
        Self {
            links: LegLinks {
                c: InertialConstants::from_params(&params),
                params,
            },
            actuators: SeaActuators {
                stiffness: params.k,
                motor_inertia: params.j,
                motor_damping: params.b,
                link_damping: params.link_damping,
                torque_limit: Vector2::repeat(params.tau_rated),
            },
        }
    }

    /// The plant with Table 2's parameters.
    pub fn paper() -> Self {
        Self::from_valid(SeaLegParams::paper())
    }

    /// The parameters the plant was built from.
    pub fn params(&self) -> &SeaLegParams {
        &self.links.params
    }

    /// Inertia matrix `M(q_e)`, eq. (2).
    #[inline]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.links.mass_matrix(q)
    }

    /// Coriolis and centrifugal matrix `C(q_e, q_e')`, eq. (3) (Christoffel form, so that
    /// `M' - 2C` is skew-symmetric).
    #[inline]
    pub fn coriolis_matrix(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        self.links.coriolis_from_sin(q[1].sin(), qd)
    }

    /// Gravity vector `g(q_e)`, eq. (4).
    #[inline]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.links.gravity(q)
    }

    /// Potential energy of gravity, `U(q_e)` with `g(q_e) = dU/dq_e`.
    pub fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        self.links.potential_energy(q)
    }
}

/// Eq. (1)-(4) generic over the scalar type, so that controllers can evaluate them on
/// [`crate::math::Jet`]s and obtain exact time derivatives (see `docs/assumptions.md`, B2).
/// Pairs are `[hip, knee]`.
impl SeaChain<2, LegLinks> {
    /// `M(q) a + C(q, qd) v + g(q)`: the link torque that produces acceleration `a` when the
    /// Coriolis matrix acts on `v` (`v = qd` for computed torque, the backstepping reference
    /// velocity in eq. (35)). Always inlined, as the `rigid_torque_of` it forwards to: out of
    /// line (BS-ST-SMC's call was), its `sin`/`cos` of the link angles are computed again
    /// instead of shared with the rest of the right-hand side.
    #[inline(always)]
    pub fn rigid_torque<T: Real>(&self, q: [T; 2], qd: [T; 2], v: [T; 2], a: [T; 2]) -> [T; 2] {
        self.links.rigid_torque_of(q, qd, v, a)
    }

    /// Link accelerations `q_e''` from the link half of eq. (1), including the link damping.
    #[inline(always)]
    pub fn link_acceleration_of<T: Real>(&self, q: [T; 2], qd: [T; 2], qm: [T; 2]) -> [T; 2] {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let c = &self.links.c;
        let p = &self.links.params;
        let m11 = c2 * (2.0 * c.a2) + c.a1;
        let m12 = c2 * c.a2 + c.a3;
        let m22 = T::constant(c.a3);
        let h = s2 * c.a2;
        let g = p.gravity;
        let c12 = c1 * c2 - s1 * s2;
        let g2 = c12 * (c.b2 * g);
        let g1 = c1 * (c.b1 * g) + g2;
        let r0 = (qm[0] - q[0]) * p.k[0] + h * qd[1] * qd[0] + h * (qd[0] + qd[1]) * qd[1]
            - g1
            - qd[0] * p.link_damping[0];
        let r1 = (qm[1] - q[1]) * p.k[1] - h * qd[0] * qd[0] - g2 - qd[1] * p.link_damping[1];
        let det = m11 * m22 - m12 * m12;
        [(m22 * r0 - m12 * r1) / det, (m11 * r1 - m12 * r0) / det]
    }
}

/// Solves the 2x2 system `m x = rhs` by Cramer's rule (M is positive definite by construction).
#[inline]
pub(crate) fn solve2(m: &Matrix2<f64>, rhs: &Vector2<f64>) -> Vector2<f64> {
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    Vector2::new(
        (m[(1, 1)] * rhs[0] - m[(0, 1)] * rhs[1]) / det,
        (m[(0, 0)] * rhs[1] - m[(1, 0)] * rhs[0]) / det,
    )
}

/// Splits an SEA-leg state into `(q_e, q_e', q_m, q_m')`.
#[inline]
pub fn split(x: &SeaLegState) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>, Vector2<f64>) {
    (
        Vector2::new(x[0], x[1]),
        Vector2::new(x[2], x[3]),
        Vector2::new(x[4], x[5]),
        Vector2::new(x[6], x[7]),
    )
}

/// Joins `(q_e, q_e', q_m, q_m')` into an SEA-leg state.
#[inline]
pub fn join(
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
    qm: &Vector2<f64>,
    qdm: &Vector2<f64>,
) -> SeaLegState {
    SeaLegState::from([q[0], q[1], qd[0], qd[1], qm[0], qm[1], qdm[0], qdm[1]])
}
