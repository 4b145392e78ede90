//! An n-joint rigid serial arm, paper 002 eq. (1)-(2) and (4):
//!
//! ```text
//! M(q) q'' + C(q, q') q' + G(q) = tau + J^T F_h                               (1)
//! x = psi(q)                                                                   (4)
//! ```
//!
//! One revolute joint per link, each a [`JointFrame`]: modified (Craig) Denavit-Hartenberg
//! parameters, the frame of link `i` reached from that of link `i - 1` by `Rot_x(alpha_i)
//! Trans_x(a_i) Rot_z(q_i + offset_i) Trans_z(d_i)`, or a fixed placement and a unit axis (a
//! URDF's joints, [`super::urdf`], or a standard-DH table converted by
//! [`SerialArmParams::from_dh`]). Each link carries a mass, a centre of mass and an inertia
//! tensor about its centre of mass, both expressed in the link frame (the frame right after
//! its joint's rotation). The dynamics follow Featherstone, *Rigid Body Dynamics Algorithms*
//! (Springer, 2008), over fixed-size 3-vectors and 3x3 matrices written out component by
//! component (nalgebra's generic products are not always inlined):
//!
//! - inverse dynamics by the recursive Newton-Euler algorithm (RNEA, ch. 5, Table 5.1, in
//!   the link-frame 3-vector form of Craig's eq. (6.45)-(6.53)): `G(q) = RNEA(q, 0, 0, g)`,
//!   `C(q, q') q' = RNEA(q, q', 0, 0)`;
//! - `M(q)` by the composite-rigid-body algorithm (CRBA, ch. 6, Table 6.2), one pass: the
//!   composite inertias of the subtrees, tip to base, then each joint's column from the force
//!   its composite body needs to turn about the joint at unit acceleration, carried to the
//!   joints below it; `M` is symmetric by construction;
//! - forward dynamics `q'' = M^-1 (tau - C q' - G)` (sec. 6.1-6.2) by a fixed-size Cholesky
//!   factorisation of the positive-definite `M` ([`crate::math::Cholesky`]), the joint
//!   transforms computed once for both the CRBA and the RNEA bias pass.
//!
//! Nothing allocates and nothing panics on finite input. State ordering: `x = [q (N), q' (N)]`.
//! The input is the total joint torque; a human torque `tau_h = J^T F_h` of eq. (1)/(2) enters
//! additively, so a caller with a human in the loop passes `tau + tau_h`.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::error::{ensure_finite, ensure_non_negative, ExoError, Result};
use crate::math::Cholesky;

/// Standard gravity, m/s^2.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Where a link's joint sits in the previous link's frame, and about which axis it turns.
///
/// Two forms, one kernel: `transform(q)` gives the rotation and origin of the link frame in
/// the previous one at joint angle `q`, and `axis()` the joint axis in the link frame.
/// The modified DH form is kept as its own variant (not converted to a placement) so that the
/// presets' numbers keep their bits (`Rot_x(alpha) Rot_z(theta)` written out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointFrame {
    /// Modified (Craig) Denavit-Hartenberg: `Rot_x(alpha) Trans_x(a) Rot_z(q + offset)
    /// Trans_z(d)`; the joint turns about the link frame's z.
    ModifiedDh {
        /// `a_i` (along the previous frame's x), m.
        a: f64,
        /// `alpha_i` (about the previous frame's x), rad.
        alpha: f64,
        /// `d_i` (along the new z), m.
        d: f64,
        /// Constant joint-angle offset, rad (joint angle = `q_i + offset`).
        offset: f64,
    },
    /// A fixed placement (URDF's joint `origin`; standard DH converted, see
    /// [`SerialArmParams::from_dh`]) followed by a rotation by `q` about the unit
    /// `axis` (expressed in the link frame, which is the placed frame turned by `q`).
    Placed {
        /// Rotation of the placed frame in the previous link frame.
        rotation: Matrix3<f64>,
        /// Origin of the placed frame in the previous link frame, m.
        translation: Vector3<f64>,
        /// The joint axis, a unit vector.
        axis: Vector3<f64>,
    },
}

impl JointFrame {
    /// Rotation (link frame in the previous one) and origin of the link frame at angle `q`.
    #[inline]
    fn transform(&self, q: f64) -> (Matrix3<f64>, Vector3<f64>) {
        match *self {
            JointFrame::ModifiedDh {
                a,
                alpha,
                d,
                offset,
            } => {
                let (sa, ca) = alpha.sin_cos();
                let (st, ct) = (q + offset).sin_cos();
                // Rot_x(alpha) Rot_z(theta)
                let r = Matrix3::new(ct, -st, 0.0, ca * st, ca * ct, -sa, sa * st, sa * ct, ca);
                // Trans_x(a) then Rot_x(alpha) applied to Trans_z(d)
                let p = Vector3::new(a, -sa * d, ca * d);
                (r, p)
            }
            JointFrame::Placed {
                rotation,
                translation,
                axis,
            } => (mat_mul(&rotation, &rodrigues(&axis, q)), translation),
        }
    }

    /// `(a, alpha, d, offset)` of a modified-DH joint; `None` for a placed one.
    pub fn modified_dh(&self) -> Option<(f64, f64, f64, f64)> {
        match *self {
            JointFrame::ModifiedDh {
                a,
                alpha,
                d,
                offset,
            } => Some((a, alpha, d, offset)),
            JointFrame::Placed { .. } => None,
        }
    }

    /// The joint axis in the link frame.
    #[inline]
    fn axis(&self) -> Vector3<f64> {
        match self {
            JointFrame::ModifiedDh { .. } => Vector3::z(),
            JointFrame::Placed { axis, .. } => *axis,
        }
    }

    fn validate(&self) -> Result<()> {
        match self {
            JointFrame::ModifiedDh {
                a,
                alpha,
                d,
                offset,
            } => {
                ensure_finite("link.a", &[*a])?;
                ensure_finite("link.alpha", &[*alpha])?;
                ensure_finite("link.d", &[*d])?;
                ensure_finite("link.offset", &[*offset])
            }
            JointFrame::Placed {
                rotation,
                translation,
                axis,
            } => {
                ensure_finite("link.rotation", rotation.as_slice())?;
                ensure_finite("link.translation", translation.as_slice())?;
                ensure_finite("link.axis", axis.as_slice())?;
                if (rotation.transpose() * rotation - Matrix3::identity())
                    .abs()
                    .max()
                    > 1e-9
                    || rotation.determinant() <= 0.0
                {
                    return Err(ExoError::invalid(
                        "link.rotation",
                        "must be a rotation matrix",
                    ));
                }
                if (axis.norm() - 1.0).abs() > 1e-9 {
                    return Err(ExoError::invalid("link.axis", "must be a unit vector"));
                }
                Ok(())
            }
        }
    }
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues).
#[inline]
fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = axis.cross_matrix();
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// [`axis_rotation`] written out, `c I + s [a]x + (1 - c) a a^T` (the same rotation to
/// rounding, as the joint transforms use it).
#[inline(always)]
fn rodrigues(a: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (a.x, a.y, a.z);
    let (tx, ty, tz) = (t * x, t * y, t * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    Matrix3::new(
        tx * x + c,
        tx * y - sz,
        tx * z + sy,
        tx * y + sz,
        ty * y + c,
        ty * z - sx,
        tx * z - sy,
        ty * z + sx,
        tz * z + c,
    )
}

// The 3-vector and 3x3 kernels of the dynamics, written out: in the `fast` and release
// profiles nalgebra's generic `Matrix3 * Vector3` went through a non-inlined gemv
// (`array_axcpy`), a quarter of the RNEA's instructions (callgrind, docs/assumptions.md M).

/// `r v`.
#[inline(always)]
fn mul(r: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        r.m11 * v.x + r.m12 * v.y + r.m13 * v.z,
        r.m21 * v.x + r.m22 * v.y + r.m23 * v.z,
        r.m31 * v.x + r.m32 * v.y + r.m33 * v.z,
    )
}

/// `r^T v`.
#[inline(always)]
fn tmul(r: &Matrix3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        r.m11 * v.x + r.m21 * v.y + r.m31 * v.z,
        r.m12 * v.x + r.m22 * v.y + r.m32 * v.z,
        r.m13 * v.x + r.m23 * v.y + r.m33 * v.z,
    )
}

/// `a x b`.
#[inline(always)]
fn cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// `a . b`.
#[inline(always)]
fn dot(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// `a b`.
#[inline(always)]
fn mat_mul(a: &Matrix3<f64>, b: &Matrix3<f64>) -> Matrix3<f64> {
    let col = |j: usize| mul(a, &Vector3::new(b[(0, j)], b[(1, j)], b[(2, j)]));
    let (c0, c1, c2) = (col(0), col(1), col(2));
    Matrix3::new(c0.x, c1.x, c2.x, c0.y, c1.y, c2.y, c0.z, c1.z, c2.z)
}

/// `r s r^T` for a symmetric `s` (the result is symmetric; its upper triangle is computed
/// and mirrored).
#[inline(always)]
fn congruence(r: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    let a = mat_mul(r, s);
    let row = |i: usize| Vector3::new(r[(i, 0)], r[(i, 1)], r[(i, 2)]);
    let (r0, r1, r2) = (row(0), row(1), row(2));
    let ar = |i: usize, rj: &Vector3<f64>| a[(i, 0)] * rj.x + a[(i, 1)] * rj.y + a[(i, 2)] * rj.z;
    let (m00, m01, m02) = (ar(0, &r0), ar(0, &r1), ar(0, &r2));
    let (m11, m12, m22) = (ar(1, &r1), ar(1, &r2), ar(2, &r2));
    Matrix3::new(m00, m01, m02, m01, m11, m12, m02, m12, m22)
}

/// A rigid body as the CRBA composes them, in one link frame: mass, first moment `h = m c`
/// and rotational inertia about the frame's origin `I_o = I_c - m [c]x [c]x` (Featherstone
/// eq. (2.63), the spatial inertia's three blocks).
#[derive(Debug, Clone, Copy)]
struct Body {
    mass: f64,
    h: Vector3<f64>,
    inertia: Matrix3<f64>,
}

impl Body {
    /// A link's body in its own frame.
    #[inline(always)]
    fn of(link: &Link) -> Self {
        let (m, c) = (link.mass, link.com);
        Self {
            mass: m,
            h: c * m,
            inertia: link.inertia + parallel_axis(&c, m),
        }
    }

    /// Adds `child`, whose frame sits at `p` with rotation `r` in this body's frame
    /// (Featherstone eq. (2.66), `I_parent += X^* I_child X` written out for 3-vectors): the
    /// child's inertia about its origin turned into this frame, `r I r^T`, and moved to this
    /// origin, `+ 2 (p . h') 1 - p h'^T - h' p^T + m (|p|^2 1 - p p^T)` with `h' = r h`.
    #[inline(always)]
    fn add(&mut self, child: &Body, r: &Matrix3<f64>, p: &Vector3<f64>) {
        let hr = mul(r, &child.h);
        let turned = congruence(r, &child.inertia);
        let ph = dot(p, &hr);
        let mut shift = parallel_axis(p, child.mass);
        for i in 0..3 {
            shift[(i, i)] += 2.0 * ph;
            for j in 0..3 {
                shift[(i, j)] -= p[i] * hr[j] + hr[i] * p[j];
            }
        }
        self.inertia += turned + shift;
        self.h += hr + p * child.mass;
        self.mass += child.mass;
    }
}

/// `m (|c|^2 1 - c c^T)`: the inertia of a point mass `m` at `c` about the origin.
#[inline(always)]
fn parallel_axis(c: &Vector3<f64>, m: f64) -> Matrix3<f64> {
    let (x, y, z) = (c.x, c.y, c.z);
    let (xx, yy, zz) = (m * x * x, m * y * y, m * z * z);
    let (xy, xz, yz) = (m * x * y, m * x * z, m * y * z);
    Matrix3::new(yy + zz, -xy, -xz, -xy, xx + zz, -yz, -xz, -yz, xx + yy)
}

/// One link: its joint's frame and its rigid-body inertial parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The joint: where it sits in the previous link's frame and its axis.
    pub joint: JointFrame,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl Link {
    /// Inertia tensor from its six entries `(Ixx, Ixy, Ixz, Iyy, Iyz, Izz)`.
    pub fn inertia_from(v: [f64; 6]) -> Matrix3<f64> {
        Matrix3::new(v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5])
    }

    /// A link on a modified-DH joint (Craig's convention).
    pub fn modified_dh(a: f64, alpha: f64, d: f64, offset: f64) -> Self {
        Self {
            joint: JointFrame::ModifiedDh {
                a,
                alpha,
                d,
                offset,
            },
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// This link with mass `mass`, centre of mass `com` and inertia `inertia` about it.
    pub fn with_inertia(self, mass: f64, com: Vector3<f64>, inertia: Matrix3<f64>) -> Self {
        Self {
            mass,
            com,
            inertia,
            ..self
        }
    }

    fn validate(&self) -> Result<()> {
        self.joint.validate()?;
        ensure_non_negative("link.mass", self.mass)?;
        ensure_finite("link.com", self.com.as_slice())?;
        ensure_finite("link.inertia", self.inertia.as_slice())?;
        if (self.inertia - self.inertia.transpose()).abs().max() > 1e-12 {
            return Err(ExoError::invalid("link.inertia", "must be symmetric"));
        }
        // Physical consistency: positive semi-definite, and the triangle inequalities.
        let (ixx, iyy, izz) = (
            self.inertia[(0, 0)],
            self.inertia[(1, 1)],
            self.inertia[(2, 2)],
        );
        let tol = 1e-12;
        if ixx < 0.0
            || iyy < 0.0
            || izz < 0.0
            || ixx + iyy + tol < izz
            || iyy + izz + tol < ixx
            || izz + ixx + tol < iyy
        {
            return Err(ExoError::invalid(
                "link.inertia",
                "must satisfy the triangle inequalities of a rigid body",
            ));
        }
        Ok(())
    }

    /// Rotation (link frame in the previous one) and origin of the link frame at joint angle `q`.
    #[inline]
    fn transform(&self, q: f64) -> (Matrix3<f64>, Vector3<f64>) {
        self.joint.transform(q)
    }
}

/// Parameters of an `N`-joint arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialArmParams<const N: usize> {
    /// The links, base to tip.
    pub links: [Link; N],
    /// Gravity acceleration vector in the base frame, m/s^2 (`[0, 0, -9.81]`: base z up).
    pub gravity: Vector3<f64>,
    /// The task-space point (eq. (4)) in the last link's frame, m.
    pub tool: Vector3<f64>,
    /// The orientation of the task frame in the last link's frame (identity in the presets;
    /// a standard-DH table's last frame, or a URDF tip reached through rotated fixed joints).
    pub tool_rotation: Matrix3<f64>,
    /// Viscous joint friction per joint, N m s/rad (0 in the presets).
    pub viscous: SVector<f64, N>,
}

/// Gaz et al. (2019), Franka Emika Panda, supplementary Tables VIII-IX (retrieved feasible
/// parameters); DH from the Franka documentation. Rows: `(a, alpha, d, mass, com, inertia
/// (Ixx, Ixy, Ixz, Iyy, Iyz, Izz) about the centre of mass)`.
#[allow(clippy::type_complexity)]
const PANDA: [(f64, f64, f64, f64, [f64; 3], [f64; 6]); 7] = [
    (
        0.0,
        0.0,
        0.333,
        4.970684,
        [3.875e-03, 2.081e-03, 0.0],
        [
            7.0337e-01,
            -1.3900e-04,
            6.7720e-03,
            7.0661e-01,
            1.9169e-02,
            9.1170e-03,
        ],
    ),
    (
        0.0,
        -core::f64::consts::FRAC_PI_2,
        0.0,
        0.646926,
        [-3.141e-03, -2.872e-02, 3.495e-03],
        [
            7.9620e-03,
            -3.9250e-03,
            1.0254e-02,
            2.8110e-02,
            7.0400e-04,
            2.5995e-02,
        ],
    ),
    (
        0.0,
        core::f64::consts::FRAC_PI_2,
        0.316,
        3.228604,
        [2.7518e-02, 3.9252e-02, -6.6502e-02],
        [
            3.7242e-02,
            -4.7610e-03,
            -1.1396e-02,
            3.6155e-02,
            -1.2805e-02,
            1.0830e-02,
        ],
    ),
    (
        0.0825,
        core::f64::consts::FRAC_PI_2,
        0.0,
        3.587895,
        [-5.317e-02, 1.04419e-01, 2.7454e-02],
        [
            2.5853e-02,
            7.7960e-03,
            -1.3320e-03,
            1.9552e-02,
            8.6410e-03,
            2.8323e-02,
        ],
    ),
    (
        -0.0825,
        -core::f64::consts::FRAC_PI_2,
        0.384,
        1.225946,
        [-1.1953e-02, 4.1065e-02, -3.8437e-02],
        [
            3.5549e-02,
            -2.1170e-03,
            -4.0370e-03,
            2.9474e-02,
            2.2900e-04,
            8.6270e-03,
        ],
    ),
    (
        0.0,
        core::f64::consts::FRAC_PI_2,
        0.0,
        1.666555,
        [6.0149e-02, -1.4117e-02, -1.0517e-02],
        [
            1.9640e-03,
            1.0900e-04,
            -1.1580e-03,
            4.3540e-03,
            3.4100e-04,
            5.4330e-03,
        ],
    ),
    (
        0.088,
        core::f64::consts::FRAC_PI_2,
        0.0,
        7.35522e-01,
        [1.0517e-02, -4.252e-03, 6.1597e-02],
        [
            1.2516e-02,
            -4.2800e-04,
            -1.1960e-03,
            1.0027e-02,
            -7.4100e-04,
            4.8150e-03,
        ],
    ),
];

fn panda_link(i: usize) -> Link {
    let (a, alpha, d, mass, com, inertia) = PANDA[i];
    Link::modified_dh(a, alpha, d, 0.0).with_inertia(
        mass,
        Vector3::from(com),
        Link::inertia_from(inertia),
    )
}

impl SerialArmParams<7> {
    /// The full 7-joint Franka Emika Panda (Gaz et al. 2019); task point at the flange
    /// (`d = 0.107` m along the last z).
    pub fn panda7() -> Self {
        Self {
            links: core::array::from_fn(panda_link),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            tool: Vector3::new(0.0, 0.0, 0.107),
            tool_rotation: Matrix3::identity(),
            viscous: SVector::zeros(),
        }
    }
}

/// A link with a point mass `m` at `p` (link frame) added: new mass, centre of mass, and
/// inertia about the new centre of mass (parallel-axis theorem).
pub fn merge_point_mass(link: &Link, m: f64, p: &Vector3<f64>) -> Link {
    merge_body(link, m, p, &Matrix3::zeros())
}

/// A link with a rigid body added: mass `m`, centre of mass `p` and inertia `inertia` about
/// it, both in the link frame (a URDF's fixed or locked links, `model::urdf`). New mass,
/// centre of mass, and inertia about the new centre of mass (parallel-axis theorem).
pub fn merge_body(link: &Link, m: f64, p: &Vector3<f64>, inertia: &Matrix3<f64>) -> Link {
    let total = link.mass + m;
    if total <= 0.0 {
        return *link;
    }
    let c = (link.com * link.mass + p * m) / total;
    let steiner =
        |r: Vector3<f64>, mass: f64| (Matrix3::identity() * r.dot(&r) - r * r.transpose()) * mass;
    Link {
        mass: total,
        com: c,
        inertia: link.inertia + steiner(link.com - c, link.mass) + steiner(p - c, m) + inertia,
        ..*link
    }
}

impl<const N: usize> SerialArmParams<N> {
    /// The same arm with every mass and inertia tensor multiplied by `scale` (centres of mass
    /// unchanged): the nominal model `M0, C0, G0` of eq. (2) when the true arm is `self`.
    pub fn scaled(&self, scale: f64) -> Self {
        let mut p = *self;
        for l in p.links.iter_mut() {
            l.mass *= scale;
            l.inertia *= scale;
        }
        p
    }

    fn validate(&self) -> Result<()> {
        for l in self.links.iter() {
            l.validate()?;
        }
        ensure_finite("gravity", self.gravity.as_slice())?;
        ensure_finite("tool", self.tool.as_slice())?;
        ensure_finite("tool_rotation", self.tool_rotation.as_slice())?;
        for v in self.viscous.iter() {
            ensure_non_negative("viscous", *v)?;
        }
        Ok(())
    }
}

/// The two Denavit-Hartenberg conventions [`SerialArmParams::from_dh`] reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DhConvention {
    /// Craig's: link `i`'s frame is `Rot_x(alpha_i) Trans_x(a_i) Rot_z(q_i + offset_i)
    /// Trans_z(d_i)` from link `i - 1`'s; joint `i` turns about link `i`'s z.
    Modified,
    /// Denavit and Hartenberg's: link `i`'s frame is `Rot_z(q_i + offset_i) Trans_z(d_i)
    /// Trans_x(a_i) Rot_x(alpha_i)` from link `i - 1`'s; joint `i` turns about link `i - 1`'s
    /// z.
    Standard,
}

impl DhConvention {
    /// The conventions by name, as `from_dh(convention=...)` takes them.
    pub const NAMES: [(&'static str, DhConvention); 2] = [
        ("modified", DhConvention::Modified),
        ("standard", DhConvention::Standard),
    ];
}

/// One row of a DH table with the link's mass properties (in that link's DH frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DhLink {
    /// `a_i`, m.
    pub a: f64,
    /// `alpha_i`, rad.
    pub alpha: f64,
    /// `d_i`, m.
    pub d: f64,
    /// Constant joint-angle offset, rad.
    pub offset: f64,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the link's DH frame, m.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in the link's DH frame, kg m^2.
    pub inertia: Matrix3<f64>,
}

/// `Trans_z(d) Trans_x(a) Rot_x(alpha)`: the fixed part of a standard-DH link, as (rotation,
/// translation).
fn standard_dh_tail(row: &DhLink) -> (Matrix3<f64>, Vector3<f64>) {
    let (s, c) = row.alpha.sin_cos();
    let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
    (r, Vector3::new(row.a, 0.0, row.d))
}

/// Rotation by `angle` about z.
fn rot_z(angle: f64) -> Matrix3<f64> {
    axis_rotation(&Vector3::z(), angle)
}

impl<const N: usize> SerialArmParams<N> {
    /// An arm from a DH table (`links`, base to tip) in either convention, `gravity` in the
    /// base frame and the task point `tool` in the last DH frame. Not validated: pass it to
    /// [`SerialArm::new`].
    ///
    /// A modified table maps one to one onto [`JointFrame::ModifiedDh`]. A standard one is
    /// re-expressed in the frames the kernel uses (the frame right after each joint's
    /// rotation): joint `i` is placed by link `i - 1`'s fixed part `Trans_z(d) Trans_x(a)
    /// Rot_x(alpha)` and its offset; link `i`'s centre of mass and inertia, and the tool, are
    /// moved through link `i`'s fixed part. The two describe the same arm: M, C qd, G and the
    /// kinematics agree to rounding (`tests/serial_arm.rs`).
    pub fn from_dh(
        links: &[DhLink; N],
        convention: DhConvention,
        gravity: Vector3<f64>,
        tool: Vector3<f64>,
    ) -> Self {
        let mut out = [Link::modified_dh(0.0, 0.0, 0.0, 0.0); N];
        let (mut tool_in_link, mut tool_rotation) = (tool, Matrix3::identity());
        match convention {
            DhConvention::Modified => {
                for (link, row) in out.iter_mut().zip(links) {
                    *link = Link::modified_dh(row.a, row.alpha, row.d, row.offset).with_inertia(
                        row.mass,
                        row.com,
                        row.inertia,
                    );
                }
            }
            DhConvention::Standard => {
                let mut before = (Matrix3::identity(), Vector3::zeros());
                for (link, row) in out.iter_mut().zip(links) {
                    let (r, p) = standard_dh_tail(row);
                    *link = Link {
                        joint: JointFrame::Placed {
                            rotation: before.0 * rot_z(row.offset),
                            translation: before.1,
                            axis: Vector3::z(),
                        },
                        mass: row.mass,
                        com: r * row.com + p,
                        inertia: r * row.inertia * r.transpose(),
                    };
                    before = (r, p);
                }
                tool_in_link = before.0 * tool + before.1;
                tool_rotation = before.0;
            }
        }
        Self {
            links: out,
            gravity,
            tool: tool_in_link,
            tool_rotation,
            viscous: SVector::zeros(),
        }
    }
}

/// Limits of one joint: position range, speed and torque (infinite where there is none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest and highest angle, rad.
    pub position: (f64, f64),
    /// Largest speed, rad/s.
    pub velocity: f64,
    /// Largest torque, N m.
    pub effort: f64,
}

impl JointLimits {
    /// No limit at all.
    pub const NONE: Self = Self {
        position: (f64::NEG_INFINITY, f64::INFINITY),
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };

    /// The limits a URDF's numbers mean: exporters write `lower = upper = 0` and `velocity =
    /// effort = 0` for "not given" (`docs/assumptions.md` U3), so an empty position range and a
    /// zero speed or torque are read as no limit; anything else is kept.
    pub fn as_given(&self) -> Self {
        let (lo, hi) = self.position;
        Self {
            position: if lo < hi {
                (lo, hi)
            } else {
                Self::NONE.position
            },
            velocity: if self.velocity > 0.0 {
                self.velocity
            } else {
                f64::INFINITY
            },
            effort: if self.effort > 0.0 {
                self.effort
            } else {
                f64::INFINITY
            },
        }
    }

    /// Checks the limits: no NaN, `lower < upper`, speed and torque strictly positive
    /// (infinite for none).
    pub fn validate(&self) -> Result<()> {
        let (lo, hi) = self.position;
        if lo.is_nan() || hi.is_nan() || lo >= hi {
            return Err(ExoError::invalid(
                "limits.position",
                "must be a range lower < upper (infinite for none)",
            ));
        }
        for (name, v) in [
            ("limits.velocity", self.velocity),
            ("limits.effort", self.effort),
        ] {
            if v.is_nan() || v <= 0.0 {
                return Err(ExoError::invalid(
                    name,
                    "must be strictly positive (inf for none)",
                ));
            }
        }
        Ok(())
    }

    /// True when `q` or `qd` lies outside the limits.
    #[inline]
    pub fn exceeded(&self, q: f64, qd: f64) -> bool {
        q < self.position.0 || q > self.position.1 || qd.abs() > self.velocity
    }
}

/// The arm: validated parameters and each joint's limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SerialArm<const N: usize> {
    params: SerialArmParams<N>,
    limits: [JointLimits; N],
}

impl SerialArm<7> {
    /// [`SerialArmParams::panda7`].
    pub fn panda7() -> Self {
        Self::trusted(SerialArmParams::panda7())
    }
}

impl<const N: usize> SerialArm<N> {
    /// Builds an arm after checking every parameter (finite, masses non-negative, inertia
    /// tensors symmetric and physically consistent).
    pub fn new(params: SerialArmParams<N>) -> Result<Self> {
        params.validate()?;
        Ok(Self::trusted(params))
    }

    /// An arm from a preset its tests check with [`SerialArm::new`] (for infallible presets).
    pub(crate) const fn trusted(params: SerialArmParams<N>) -> Self {
        Self {
            params,
            limits: [JointLimits::NONE; N],
        }
    }

    /// This arm with joint limits (checked); an arm has none unless given them (or read from a
    /// URDF that gives them). The engines that take limits clip the torque to `effort` and
    /// report a run whose state leaves the position or speed limits.
    pub fn with_limits(mut self, limits: [JointLimits; N]) -> Result<Self> {
        for l in limits.iter() {
            l.validate()?;
        }
        self.limits = limits;
        Ok(self)
    }

    /// Each joint's limits.
    pub fn limits(&self) -> &[JointLimits; N] {
        &self.limits
    }

    /// The parameters.
    pub fn params(&self) -> &SerialArmParams<N> {
        &self.params
    }

    /// This arm with masses and inertias scaled by `scale` (> 0): a nominal model.
    pub fn scaled(&self, scale: f64) -> Result<Self> {
        crate::error::ensure_positive("scale", scale)?;
        Self::new(self.params.scaled(scale))?.with_limits(self.limits)
    }

    /// Each link frame's rotation in its parent's frame and its origin there, at `q`.
    #[inline]
    fn link_transforms(&self, q: &SVector<f64, N>) -> ([Matrix3<f64>; N], [Vector3<f64>; N]) {
        let mut rot = [Matrix3::<f64>::identity(); N];
        let mut pos = [Vector3::<f64>::zeros(); N];
        for i in 0..N {
            (rot[i], pos[i]) = self.params.links[i].transform(q[i]);
        }
        (rot, pos)
    }

    /// Recursive Newton-Euler: `M(q) qdd + C(q, qd) qd + g_scale * G(q)` (no friction).
    pub fn rnea(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        gravity_scale: f64,
    ) -> SVector<f64, N> {
        let (rot, pos) = self.link_transforms(q);
        self.rnea_at(&rot, &pos, qd, qdd, gravity_scale)
    }

    /// [`Self::rnea`] on given joint transforms (Featherstone Table 5.1; Craig eq.
    /// (6.45)-(6.53) in each link's frame): outward, each link's angular velocity `w`,
    /// angular acceleration `w'` and origin acceleration `v'` (the base accelerating against
    /// gravity) and the force `f = m a_c` and moment `n = I_c w' + w x I_c w` they need at
    /// the centre of mass; inward, the force and moment each joint transmits, and its torque
    /// about the axis.
    #[inline]
    fn rnea_at(
        &self,
        rot: &[Matrix3<f64>; N],
        pos: &[Vector3<f64>; N],
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        gravity_scale: f64,
    ) -> SVector<f64, N> {
        let mut force = [Vector3::<f64>::zeros(); N];
        let mut moment = [Vector3::<f64>::zeros(); N];
        let mut w = Vector3::zeros();
        let mut wd = Vector3::zeros();
        let mut vd = -self.params.gravity * gravity_scale;
        for i in 0..N {
            let link = &self.params.links[i];
            let z = link.joint.axis();
            let (r, p) = (&rot[i], &pos[i]);
            let vd_new = tmul(r, &(cross(&wd, p) + cross(&w, &cross(&w, p)) + vd));
            let w_prev = tmul(r, &w);
            let zqd = z * qd[i];
            let w_new = w_prev + zqd;
            let wd_new = tmul(r, &wd) + cross(&w_prev, &zqd) + z * qdd[i];
            let c = &link.com;
            let vdc = cross(&wd_new, c) + cross(&w_new, &cross(&w_new, c)) + vd_new;
            force[i] = vdc * link.mass;
            moment[i] = mul(&link.inertia, &wd_new)
                + cross(&w_new, &mul(&link.inertia, &w_new))
                + cross(c, &force[i]);
            w = w_new;
            wd = wd_new;
            vd = vd_new;
        }
        // Inward: `f`, `n` are what link `i + 1` needs from joint `i + 1`, in its frame.
        let mut tau = SVector::<f64, N>::zeros();
        let mut f = Vector3::zeros();
        let mut n = Vector3::zeros();
        for i in (0..N).rev() {
            if i + 1 < N {
                let r = &rot[i + 1];
                let fc = mul(r, &f);
                n = mul(r, &n) + cross(&pos[i + 1], &fc);
                f = fc;
            }
            f += force[i];
            n += moment[i];
            tau[i] = dot(&n, &self.params.links[i].joint.axis());
        }
        tau
    }

    /// The inertia matrix `M(q)` of eq. (1), symmetric positive definite, by the
    /// composite-rigid-body algorithm (Featherstone Table 6.2).
    pub fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let (rot, pos) = self.link_transforms(q);
        self.crba_at(&rot, &pos)
    }

    /// [`Self::mass_matrix`] on given joint transforms. Composite bodies tip to base (each
    /// link with everything beyond it, in its frame); then for each joint `i` the spatial
    /// force `F = I^c_i S_i` its composite needs at a unit acceleration about the axis `s_i`
    /// (moment `I_o s_i`, force `s_i x h` at the origin), `M_ii = s_i . n`, carried joint by
    /// joint towards the base (`n <- r n + p x r f`, `f <- r f`): `M_ij = M_ji = s_j . n`.
    #[inline]
    fn crba_at(&self, rot: &[Matrix3<f64>; N], pos: &[Vector3<f64>; N]) -> SMatrix<f64, N, N> {
        let links = &self.params.links;
        let mut body: [Body; N] = core::array::from_fn(|i| Body::of(&links[i]));
        for i in (1..N).rev() {
            let child = body[i];
            body[i - 1].add(&child, &rot[i], &pos[i]);
        }
        let mut m = SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let s = links[i].joint.axis();
            let b = &body[i];
            let mut n = mul(&b.inertia, &s);
            let mut f = cross(&s, &b.h);
            m[(i, i)] = dot(&s, &n);
            for j in (0..i).rev() {
                let r = &rot[j + 1];
                let fp = mul(r, &f);
                n = mul(r, &n) + cross(&pos[j + 1], &fp);
                f = fp;
                let v = dot(&links[j].joint.axis(), &n);
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        m
    }

    /// The Coriolis and centripetal torque `C(q, qd) qd` of eq. (1).
    pub fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.rnea(q, qd, &SVector::zeros(), 0.0)
    }

    /// The gravity torque `G(q)` of eq. (1): `RNEA(q, 0, 0, g)` without its velocity and
    /// acceleration terms. With nothing moving, joint `i` holds the weight of everything
    /// beyond it: `G_i = s_i . (h_i x (-g_i))`, `h_i` the first moment (mass times centre of
    /// mass) of the composite body of links `i..N` about joint `i`'s origin and `g_i` gravity,
    /// both in link `i`'s frame (the composite first moments of the CRBA's pass, Featherstone
    /// Table 6.2; one rotation of `g` and one of `h` per link).
    pub fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let (rot, pos) = self.link_transforms(q);
        let links = &self.params.links;
        let mut g = [Vector3::<f64>::zeros(); N];
        let mut down = self.params.gravity;
        for i in 0..N {
            down = tmul(&rot[i], &down);
            g[i] = down;
        }
        let mut tau = SVector::<f64, N>::zeros();
        // `h` and `mass`: the composite body of links `i + 1..N`, then of `i..N`.
        let mut h = Vector3::zeros();
        let mut mass = 0.0;
        for i in (0..N).rev() {
            if i + 1 < N {
                h = mul(&rot[i + 1], &h) + pos[i + 1] * mass;
            }
            h += links[i].com * links[i].mass;
            mass += links[i].mass;
            tau[i] = -dot(&links[i].joint.axis(), &cross(&h, &g[i]));
        }
        tau
    }

    /// `C(q, qd) qd + G(q)` in one pass.
    pub fn bias(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.rnea(q, qd, &SVector::zeros(), 1.0)
    }

    /// `M(q)` and `C(q, qd) qd + G(q)` on one set of joint transforms: the same numbers as
    /// [`Self::mass_matrix`] and [`Self::bias`], without computing the transforms twice (for
    /// laws that need both, as paper 002's eq. (36)).
    pub fn mass_matrix_and_bias(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let (rot, pos) = self.link_transforms(q);
        let m = self.crba_at(&rot, &pos);
        (m, self.rnea_at(&rot, &pos, qd, &SVector::zeros(), 1.0))
    }

    /// Viscous friction torque `D qd` (zero in the presets).
    pub fn friction(&self, qd: &SVector<f64, N>) -> SVector<f64, N> {
        self.params.viscous.component_mul(qd)
    }

    /// Forward dynamics `q'' = M^-1 (tau - C qd - G - D qd)` (Featherstone sec. 6.1: the
    /// RNEA bias, the CRBA `M` on the same joint transforms, a Cholesky solve); `None` if `M`
    /// is not positive definite to working precision (it is, for valid parameters with
    /// inertia about every joint axis and finite `q`).
    pub fn forward_dynamics(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> Option<SVector<f64, N>> {
        let (rot, pos) = self.link_transforms(q);
        let bias = self.rnea_at(&rot, &pos, qd, &SVector::zeros(), 1.0);
        let rhs = tau - bias - self.friction(qd);
        Cholesky::new(&self.crba_at(&rot, &pos)).map(|chol| chol.solve(&rhs))
    }

    /// Frames of every link in the base frame: rotations and origins.
    fn frames(&self, q: &SVector<f64, N>) -> ([Matrix3<f64>; N], [Vector3<f64>; N]) {
        let mut rot = [Matrix3::<f64>::identity(); N];
        let mut pos = [Vector3::<f64>::zeros(); N];
        let mut r_acc = Matrix3::identity();
        let mut p_acc = Vector3::zeros();
        for i in 0..N {
            let (r, p) = self.params.links[i].transform(q[i]);
            p_acc += r_acc * p;
            r_acc *= r;
            rot[i] = r_acc;
            pos[i] = p_acc;
        }
        (rot, pos)
    }

    /// Forward kinematics, eq. (4): the tool point's position in the base frame, and the
    /// orientation of the task frame (the last link's, turned by `tool_rotation`).
    pub fn forward_kinematics(&self, q: &SVector<f64, N>) -> (Vector3<f64>, Matrix3<f64>) {
        let (rot, pos) = self.frames(q);
        match (rot.last(), pos.last()) {
            (Some(r), Some(p)) => (p + r * self.params.tool, r * self.params.tool_rotation),
            _ => (self.params.tool, self.params.tool_rotation),
        }
    }

    /// The geometric Jacobian of the tool point in the base frame, rows
    /// `[linear velocity (3); angular velocity (3)]` (Pinocchio's `LOCAL_WORLD_ALIGNED`
    /// ordering). The positional Jacobian of eq. (1)'s `J^T F_h` is its first three rows.
    pub fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        let (rot, pos) = self.frames(q);
        let (tip, _) = self.forward_kinematics(q);
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        for i in 0..N {
            let axis = rot[i] * self.params.links[i].joint.axis();
            let lin = axis.cross(&(tip - pos[i]));
            for k in 0..3 {
                jac[(k, i)] = lin[k];
                jac[(3 + k, i)] = axis[k];
            }
        }
        jac
    }

    /// Potential energy `U(q)` (zero at the base height), J; `G = dU/dq`.
    pub fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        let (rot, pos) = self.frames(q);
        let mut u = 0.0;
        for i in 0..N {
            let l = &self.params.links[i];
            let c = pos[i] + rot[i] * l.com;
            u -= l.mass * self.params.gravity.dot(&c);
        }
        u
    }

    /// Total mechanical energy `qd^T M qd / 2 + U(q)`, J.
    pub fn energy(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64 {
        0.5 * qd.dot(&(self.mass_matrix(q) * qd)) + self.potential_energy(q)
    }

    /// The state derivative as `(qd, qdd)` (the [`Plant`](super::Plant) impls join it into
    /// `[qd, qdd]`).
    /// If `M(q)` is singular to working precision (only for non-finite `q`) the accelerations
    /// are NaN, which the simulation engine reports as a divergence.
    #[inline]
    pub fn state_derivative(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let qdd = self
            .forward_dynamics(q, qd, tau)
            .unwrap_or_else(|| SVector::repeat(f64::NAN));
        (*qd, qdd)
    }

    /// Forward dynamics with a human in the loop, eq. (1)-(2):
    /// `q'' = M^-1 (tau + tau_h - C qd - G - D qd)` with `tau_h = J^T F_h` (eq. (6));
    /// `None` if `M` is singular.
    pub fn forward_dynamics_with_human(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        tau: &SVector<f64, N>,
        tau_h: &SVector<f64, N>,
    ) -> Option<SVector<f64, N>> {
        self.forward_dynamics(q, qd, &(tau + tau_h))
    }

    /// The joint torque `J_v^T F_h` of a force `F_h` (base frame, N) at the task point: the
    /// positional part of the Jacobian, eq. (1).
    pub fn human_torque(&self, q: &SVector<f64, N>, force: &Vector3<f64>) -> SVector<f64, N> {
        let jac = self.jacobian(q);
        SVector::<f64, N>::from_fn(|i, _| {
            jac[(0, i)] * force[0] + jac[(1, i)] * force[1] + jac[(2, i)] * force[2]
        })
    }
}

/// Splits an arm state `[q, qd]` of length `NX = 2 N`.
#[inline]
pub fn split_state<const N: usize, const NX: usize>(
    x: &SVector<f64, NX>,
) -> (SVector<f64, N>, SVector<f64, N>) {
    (
        SVector::<f64, N>::from_fn(|i, _| x[i]),
        SVector::<f64, N>::from_fn(|i, _| x[N + i]),
    )
}

/// Joins `[q, qd]` into an arm state of length `NX = 2 N`.
#[inline]
pub fn join_state<const N: usize, const NX: usize>(
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SVector<f64, NX> {
    SVector::<f64, NX>::from_fn(|i, _| if i < N { q[i] } else { qd[i - N] })
}

/// `Plant<2N, N>` for an arm type at each size `(N, 2N)` (stable Rust cannot write `2 N` as a
/// type): the state split into `(q, q')`, `(q', q'')` from `|arm, t, q, qd, u| ...`, joined.
macro_rules! arm_plant {
    (
        $arm:ident: [$(($n:literal, $nx:literal)),+],
        |$this:ident, $t:pat_param, $q:ident, $qd:ident, $u:ident| $rates:expr
    ) => {
        $(
            impl $crate::model::Plant<$nx, $n> for $arm<$n> {
                #[inline]
                fn derivative(
                    &self,
                    $t: f64,
                    x: &SVector<f64, $nx>,
                    $u: &SVector<f64, $n>,
                ) -> SVector<f64, $nx> {
                    let ($q, $qd) = $crate::model::serial_arm::split_state::<$n, $nx>(x);
                    let $this = self;
                    let (v, a) = $rates;
                    $crate::model::serial_arm::join_state::<$n, $nx>(&v, &a)
                }
            }
        )+
    };
}
pub(crate) use arm_plant;

arm_plant!(
    SerialArm: [(1, 2), (2, 4), (3, 6), (4, 8), (5, 10), (6, 12), (7, 14)],
    |arm, _t, q, qd, u| arm.state_derivative(&q, &qd, u)
);

/// The arm as generic joint-space dynamics (the trait the hybrid exoskeleton is generic over),
/// so that an `N`-joint arm can carry paper 000's FES / motor actuation too.
impl<const N: usize> super::JointDynamics<N> for SerialArm<N> {
    fn mass_matrix(&self, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        SerialArm::mass_matrix(self, q)
    }
    fn coriolis(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        SerialArm::coriolis(self, q, qd)
    }
    fn gravity(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        SerialArm::gravity(self, q)
    }
    fn potential_energy(&self, q: &SVector<f64, N>) -> f64 {
        SerialArm::potential_energy(self, q)
    }
}
