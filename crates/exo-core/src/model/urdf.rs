//! A serial chain between two links of a URDF, as the links of a [`SerialArm`].
//!
//! Parsed with the `urdf-rs` crate. The chain is the path of joints from `base` down to `tip`
//! (the URDF is a tree: every link but the root has one parent joint). On that path:
//!
//! - a `revolute` or `continuous` joint becomes a joint of the arm ([`JointFrame::Placed`]:
//!   the joint's `origin` composed with any fixed joints before it, and its unit `axis`);
//! - a `fixed` joint is folded: its child link's inertia joins the body it is fixed to, and
//!   its origin is carried into the next joint's placement (or into the tool point);
//! - any other type (`prismatic`, `floating`, `planar`, `spherical`) is refused, naming the
//!   joint.
//!
//! Links that hang off the path below a chain body (a hand, a sensor, fingers) are folded into
//! that body with their joints at zero, as Pinocchio's `buildReducedModel` does for locked
//! joints; what hangs off the base (or off a link before the first movable joint) is fixed to
//! the ground and plays no part. The tool point is the origin of `tip`'s frame. Joint limits
//! are read as given (`continuous` joints have no position limit).
//!
//! Everything here runs once, at construction; nothing in a step touches it.

use nalgebra::{Matrix3, Vector3};

pub use super::serial_arm::JointLimits;
use super::serial_arm::{
    merge_body, JointFrame, Link, SerialArm, SerialArmParams, STANDARD_GRAVITY,
};
use crate::error::ExoError;

/// Why a URDF chain was refused: the argument at fault (`"urdf"`, `"base"` or `"tip"`) and a
/// message that names the joint or link (a `String`, unlike [`ExoError`]'s static texts).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UrdfError {
    /// The argument at fault.
    pub argument: &'static str,
    /// What is wrong, naming the joint or link.
    pub reason: String,
}

impl std::fmt::Display for UrdfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.argument, self.reason)
    }
}

impl std::error::Error for UrdfError {}

/// A link's parameters refused by the arm's own checks: the URDF is at fault, and the core's
/// message (which names the parameter) is the reason.
impl From<ExoError> for UrdfError {
    fn from(e: ExoError) -> Self {
        Self {
            argument: "urdf",
            reason: e.to_string(),
        }
    }
}

fn refuse(argument: &'static str, reason: impl Into<String>) -> UrdfError {
    UrdfError {
        argument,
        reason: reason.into(),
    }
}

type Result<T> = std::result::Result<T, UrdfError>;

/// The most joints a chain may have (the bindings' arms have 1 to 7).
pub const MAX_JOINTS: usize = 7;

/// A chain read from a URDF: its links, tool point, limits and joint names, before the joint
/// count is fixed by [`UrdfChain::arm`].
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfChain {
    /// The arm's links, base to tip.
    pub links: Vec<Link>,
    /// The origin of the tip link's frame in the last body's frame, m.
    pub tool: Vector3<f64>,
    /// The orientation of the tip link's frame in the last body's frame.
    pub tool_rotation: Matrix3<f64>,
    /// Each joint's limits, as the URDF writes them (infinite where it gives none; the arm
    /// applies them through [`JointLimits::as_given`]).
    pub limits: Vec<JointLimits>,
    /// Each joint's name in the URDF.
    pub joint_names: Vec<String>,
}

/// A rigid transform: rotation and translation.
type Pose = (Matrix3<f64>, Vector3<f64>);

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    let [x, y, z] = p.xyz.0;
    let [roll, pitch, yaw] = p.rpy.0;
    // URDF's rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
    let r = nalgebra::Rotation3::from_euler_angles(roll, pitch, yaw).into_inner();
    (r, Vector3::new(x, y, z))
}

fn compose(a: &Pose, b: &Pose) -> Pose {
    (a.0 * b.0, a.0 * b.1 + a.1)
}

/// The link's inertial parameters in its own frame: mass, centre of mass, inertia about it.
fn inertial_of(link: &urdf_rs::Link) -> Result<(f64, Vector3<f64>, Matrix3<f64>)> {
    let i = &link.inertial;
    let (r, com) = pose_of(&i.origin);
    let t = &i.inertia;
    let inertia = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let values = [i.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let name = &link.name;
    if values.iter().chain(com.iter()).any(|v| !v.is_finite()) {
        let why = format!("link '{name}': inertial values must be finite");
        return Err(refuse("urdf", why));
    }
    if i.mass.value < 0.0 {
        return Err(refuse("urdf", format!("link '{name}': negative mass")));
    }
    // Positive semi-definite to rounding (a point mass has a zero tensor).
    let smallest = inertia.symmetric_eigenvalues().min();
    if smallest < -1e-12 * inertia.abs().max() {
        let why = format!(
            "link '{name}': inertia tensor not positive semi-definite (eigenvalue {smallest:e})"
        );
        return Err(refuse("urdf", why));
    }
    Ok((i.mass.value, com, r * inertia * r.transpose()))
}

/// Folds `link` (placed at `at` in `body`'s frame) and every link below it, except through
/// the joint `skip` (the chain's next one), into `body`; joints off the path at zero.
fn fold_subtree(
    robot: &urdf_rs::Robot,
    link: &str,
    at: &Pose,
    skip: Option<&str>,
    body: &mut Link,
    depth: usize,
) -> Result<()> {
    if depth > robot.links.len() {
        return Err(refuse("urdf", "the joints form a loop"));
    }
    let l = find_link(robot, link)?;
    let (m, com, inertia) = inertial_of(l)?;
    let placed = (at.0 * com + at.1, at.0 * inertia * at.0.transpose());
    *body = merge_body(body, m, &placed.0, &placed.1);
    for j in robot.joints.iter().filter(|j| j.parent.link == link) {
        if Some(j.name.as_str()) == skip {
            continue;
        }
        let below = compose(at, &pose_of(&j.origin));
        fold_subtree(robot, &j.child.link, &below, None, body, depth + 1)?;
    }
    Ok(())
}

fn find_link<'a>(robot: &'a urdf_rs::Robot, name: &str) -> Result<&'a urdf_rs::Link> {
    robot
        .links
        .iter()
        .find(|l| l.name == name)
        .ok_or_else(|| refuse("urdf", format!("no link named '{name}'")))
}

/// The joints from `base` down to `tip`, base first.
fn path<'a>(robot: &'a urdf_rs::Robot, base: &str, tip: &str) -> Result<Vec<&'a urdf_rs::Joint>> {
    find_link(robot, base).map_err(|_| refuse("base", format!("no link named '{base}'")))?;
    find_link(robot, tip).map_err(|_| refuse("tip", format!("no link named '{tip}'")))?;
    let mut joints = Vec::new();
    let mut at = tip;
    while at != base {
        let mut parents = robot.joints.iter().filter(|j| j.child.link == at);
        let joint = parents
            .next()
            .ok_or_else(|| refuse("base", format!("'{base}' is not above '{tip}' in the tree")))?;
        if let Some(second) = parents.next() {
            let (a, b) = (&joint.name, &second.name);
            return Err(refuse(
                "urdf",
                format!("link '{at}' has two parent joints, '{a}' and '{b}' (a loop)"),
            ));
        }
        if joints.len() > robot.joints.len() {
            return Err(refuse("urdf", "the joints form a loop"));
        }
        joints.push(joint);
        at = &joint.parent.link;
    }
    joints.reverse();
    Ok(joints)
}

impl UrdfChain {
    /// The chain from link `base` to link `tip` of the URDF text `urdf`.
    pub fn parse(urdf: &str, base: &str, tip: &str) -> Result<Self> {
        let robot = urdf_rs::read_from_string(urdf)
            .map_err(|e| refuse("urdf", format!("not a readable URDF document ({e})")))?;
        Self::from_robot(&robot, base, tip)
    }

    /// The chain from link `base` to link `tip` of a parsed URDF.
    pub fn from_robot(robot: &urdf_rs::Robot, base: &str, tip: &str) -> Result<Self> {
        let joints = path(robot, base, tip)?;
        let mut links: Vec<Link> = Vec::new();
        let mut limits = Vec::new();
        let mut joint_names = Vec::new();
        // The fixed transform from the current body (or the base) to the current path link.
        let mut carried: Pose = (Matrix3::identity(), Vector3::zeros());
        for (k, joint) in joints.iter().enumerate() {
            let next = joints.get(k + 1).map(|j| j.name.as_str());
            use urdf_rs::JointType as T;
            match joint.joint_type {
                T::Fixed => {
                    carried = compose(&carried, &pose_of(&joint.origin));
                    if let Some(body) = links.last_mut() {
                        fold_subtree(robot, &joint.child.link, &carried, next, body, 0)?;
                    }
                }
                T::Revolute | T::Continuous => {
                    if links.len() == MAX_JOINTS {
                        let name = &joint.name;
                        let why = format!(
                            "more than {MAX_JOINTS} movable joints between base and tip (at \
                             joint '{name}')"
                        );
                        return Err(refuse("tip", why));
                    }
                    let axis = Vector3::from(joint.axis.xyz.0);
                    let norm = axis.norm();
                    if !(norm.is_finite() && norm > 0.0) {
                        let name = &joint.name;
                        return Err(refuse(
                            "urdf",
                            format!("joint '{name}': the axis must be a finite, non-zero vector"),
                        ));
                    }
                    let (rotation, translation) = compose(&carried, &pose_of(&joint.origin));
                    let mut body = Link {
                        joint: JointFrame::Placed {
                            rotation,
                            translation,
                            axis: axis / norm,
                        },
                        mass: 0.0,
                        com: Vector3::zeros(),
                        inertia: Matrix3::zeros(),
                    };
                    let here = (Matrix3::identity(), Vector3::zeros());
                    fold_subtree(robot, &joint.child.link, &here, next, &mut body, 0)?;
                    links.push(body);
                    let l = &joint.limit;
                    limits.push(JointLimits {
                        position: match joint.joint_type {
                            T::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                            _ => (l.lower, l.upper),
                        },
                        velocity: l.velocity,
                        effort: l.effort,
                    });
                    joint_names.push(joint.name.clone());
                    carried = here;
                }
                _ => {
                    let (name, kind) = (&joint.name, &joint.joint_type);
                    let why = format!(
                        "joint '{name}' is {kind:?}: a chain takes revolute, continuous and \
                         fixed joints only"
                    );
                    return Err(refuse("urdf", why));
                }
            }
        }
        if links.is_empty() {
            return Err(refuse(
                "tip",
                format!("no movable joint between '{base}' and '{tip}'"),
            ));
        }
        Ok(Self {
            links,
            tool: carried.1,
            tool_rotation: carried.0,
            limits,
            joint_names,
        })
    }

    /// The chain as an `N`-joint arm under standard gravity along the base's -z (validated).
    pub fn arm<const N: usize>(&self) -> Result<SerialArm<N>> {
        let links: [Link; N] = self.links.as_slice().try_into().map_err(|_| {
            refuse(
                "tip",
                format!("the chain has {} joints, not {N}", self.links.len()),
            )
        })?;
        let arm = SerialArm::new(SerialArmParams {
            links,
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            tool: self.tool,
            tool_rotation: self.tool_rotation,
            viscous: nalgebra::SVector::zeros(),
        })?;
        let limits: [JointLimits; N] = std::array::from_fn(|i| self.limits[i].as_given());
        let arm = arm.with_limits(limits)?;
        // M(q) must be positive definite; massless bodies are fine as long as what they carry
        // makes it so. Sylvester's criterion at q = 0 names the first joint whose leading
        // minor is not positive (a joint that moves nothing with mass or inertia).
        let m = arm.mass_matrix(&nalgebra::SVector::zeros());
        let scale = m.diagonal().amax().max(f64::MIN_POSITIVE);
        for k in 1..=N {
            let minor = m.view((0, 0), (k, k)).clone_owned().determinant();
            if minor.is_nan() || minor <= 1e-12 * scale.powi(k as i32) {
                let name = &self.joint_names[k - 1];
                let why = format!(
                    "joint '{name}' moves no mass or inertia: M(q) is singular (a zero or \
                     degenerate inertia beyond it)"
                );
                return Err(refuse("urdf", why));
            }
        }
        Ok(arm)
    }
}
