//! `exoctl.SerialArm`: a rigid arm of 1 to 7 revolute joints, from paper 002's Panda-4 preset
//! (`exo_core::papers::p002::panda4`), a DH table (`SerialArmParams::from_dh`) or a URDF chain
//! (`model::urdf::UrdfChain`), and its typed parameters. The joint count is a type parameter
//! in the core; [`AnyArm`] holds one of the seven sizes and `with_arm!` dispatches on it. The
//! user docs are in `_core.pyi`.

use exo_core::model::serial_arm::{DhConvention, DhLink, Link, STANDARD_GRAVITY};
use exo_core::model::{JointLimits, Plant, SerialArm, SerialArmParams, UrdfChain};
use exo_core::papers::p002;
use nalgebra::{Matrix3, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyUntypedArrayMethods, ToPyArray};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySequence};

use crate::convert::{
    core_err, exact, getters, keywords, named, scalar, set_entries, type_err, value_err, Arg,
    Keyword, OptArg, ToPython,
};
use crate::errors::BindResult;

/// A [`SerialArm`] of 1 to 7 joints. Held by value: there is one per Python arm object, and a
/// box would add an indirection to every call.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnyArm {
    /// One joint.
    J1(SerialArm<1>),
    /// Two joints.
    J2(SerialArm<2>),
    /// Three joints.
    J3(SerialArm<3>),
    /// Four joints (paper 002's).
    J4(SerialArm<4>),
    /// Five joints.
    J5(SerialArm<5>),
    /// Six joints.
    J6(SerialArm<6>),
    /// Seven joints.
    J7(SerialArm<7>),
}

/// `with_arm!(arm, a, N, NX => body)`: `body` with `a` the arm of its size, `N` its joint
/// count and `NX` its state size (`2 N`) as constants.
macro_rules! with_arm {
    ($arm:expr, $a:ident, $n:ident, $nx:ident => $body:expr) => {
        match $arm {
            AnyArm::J1($a) => with_arm!(@ 1, 2, $n, $nx, $body),
            AnyArm::J2($a) => with_arm!(@ 2, 4, $n, $nx, $body),
            AnyArm::J3($a) => with_arm!(@ 3, 6, $n, $nx, $body),
            AnyArm::J4($a) => with_arm!(@ 4, 8, $n, $nx, $body),
            AnyArm::J5($a) => with_arm!(@ 5, 10, $n, $nx, $body),
            AnyArm::J6($a) => with_arm!(@ 6, 12, $n, $nx, $body),
            AnyArm::J7($a) => with_arm!(@ 7, 14, $n, $nx, $body),
        }
    };
    (@ $v:literal, $vx:literal, $n:ident, $nx:ident, $body:expr) => {{
        #[allow(dead_code)]
        const $n: usize = $v;
        #[allow(dead_code)]
        const $nx: usize = $vx;
        $body
    }};
}

/// `with_sized!(value, Enum, c, N, NX, L => body)`: `body` with `c` the content of the variant
/// of `value`, an enum of the seven arm sizes `J1` to `J7` (an arm, a law of one), and `N`
/// its joint count, `NX = 2 N` its state size and `L = 4 N` (the input count of M2/M3's
/// network) as constants.
macro_rules! with_sized {
    ($value:expr, $enum:ident, $c:ident, $n:ident, $nx:ident, $l:ident => $body:expr) => {
        match $value {
            $enum::J1($c) => $crate::arm::with_sized!(@ 1, 2, 4, $n, $nx, $l, $body),
            $enum::J2($c) => $crate::arm::with_sized!(@ 2, 4, 8, $n, $nx, $l, $body),
            $enum::J3($c) => $crate::arm::with_sized!(@ 3, 6, 12, $n, $nx, $l, $body),
            $enum::J4($c) => $crate::arm::with_sized!(@ 4, 8, 16, $n, $nx, $l, $body),
            $enum::J5($c) => $crate::arm::with_sized!(@ 5, 10, 20, $n, $nx, $l, $body),
            $enum::J6($c) => $crate::arm::with_sized!(@ 6, 12, 24, $n, $nx, $l, $body),
            $enum::J7($c) => $crate::arm::with_sized!(@ 7, 14, 28, $n, $nx, $l, $body),
        }
    };
    (@ $v:literal, $vx:literal, $vl:literal, $n:ident, $nx:ident, $l:ident, $body:expr) => {{
        #[allow(dead_code)]
        const $n: usize = $v;
        #[allow(dead_code)]
        const $nx: usize = $vx;
        #[allow(dead_code)]
        const $l: usize = $vl;
        $body
    }};
}
pub(crate) use with_sized;

/// `From` each size's content into an enum of the seven sizes, and `TryFrom` back (the enum
/// itself when it holds another size): `sized_from!(Enum: J1 => Type1, ...)`.
macro_rules! sized_from {
    ($enum:ident: $($variant:ident => $ty:ty),+ $(,)?) => {$(
        impl From<$ty> for $enum {
            fn from(v: $ty) -> Self {
                $enum::$variant(v)
            }
        }
        impl TryFrom<$enum> for $ty {
            type Error = $enum;
            fn try_from(v: $enum) -> Result<Self, $enum> {
                match v {
                    $enum::$variant(x) => Ok(x),
                    other => Err(other),
                }
            }
        }
    )+};
}
pub(crate) use sized_from;

/// `by_joints!(n, "arg", N => body)`: `body` (a `Result` of a `SerialArm<N>`) with `N` the
/// constant `n`, as an [`AnyArm`]; a `ValueError` naming `arg` for a count outside 1-7.
macro_rules! by_joints {
    ($n:expr, $arg:literal, $size:ident => $body:expr) => {
        match $n {
            1 => by_joints!(@ 1, $size, $body),
            2 => by_joints!(@ 2, $size, $body),
            3 => by_joints!(@ 3, $size, $body),
            4 => by_joints!(@ 4, $size, $body),
            5 => by_joints!(@ 5, $size, $body),
            6 => by_joints!(@ 6, $size, $body),
            7 => by_joints!(@ 7, $size, $body),
            n => Err(value_err($arg, format!("an arm has 1 to 7 joints, not {n}"))),
        }
    };
    (@ $v:literal, $size:ident, $body:expr) => {{
        const $size: usize = $v;
        $body.map(AnyArm::from)
    }};
}

sized_from!(AnyArm:
    J1 => SerialArm<1>, J2 => SerialArm<2>, J3 => SerialArm<3>, J4 => SerialArm<4>,
    J5 => SerialArm<5>, J6 => SerialArm<6>, J7 => SerialArm<7>);

impl AnyArm {
    /// Number of joints.
    pub fn dof(&self) -> usize {
        with_arm!(self, _a, N, _NX => N)
    }
}

/// `[q, qd]` of an `N`-joint arm (`qd` zero if not given).
fn arm_state<'py, const N: usize, const NX: usize>(
    py: Python<'py>,
    _arm: &SerialArm<N>,
    q: Arg,
    qd: OptArg,
) -> PyResult<Bound<'py, PyAny>> {
    let q = exact::<N>("q", q)?;
    let qd = qd.map_or(Ok(nalgebra::SVector::zeros()), |v| exact::<N>("qd", v))?;
    exo_core::model::serial_arm::join_state::<N, NX>(&q, &qd).to_python(py)
}

/// A rigid arm of 1 to 7 joints, eq. (1) and (4) of paper 002.
#[pyclass(name = "SerialArm", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySerialArm {
    pub inner: AnyArm,
    /// Each joint's limits and name, for an arm read from a URDF.
    urdf: Option<(Vec<JointLimits>, Vec<String>)>,
}

impl PySerialArm {
    fn of(inner: AnyArm) -> Self {
        Self { inner, urdf: None }
    }

    /// The arm as the 4-joint arm paper 002's laws and tracking run take (`arg` names it).
    pub fn four(&self, arg: &str) -> PyResult<SerialArm<4>> {
        match self.inner {
            AnyArm::J4(arm) => Ok(arm),
            _ => {
                let n = self.dof();
                Err(value_err(
                    arg,
                    format!("paper 002's arm has 4 joints, this one {n}"),
                ))
            }
        }
    }

    fn links(&self) -> Vec<Link> {
        with_arm!(&self.inner, a, _N, _NX => a.params().links.to_vec())
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        with_arm!(&self.inner, a, _N, _NX => a.params().links.len())
    }
}

/// One link: its joint (modified DH parameters, or ``None`` for a placed joint) and its mass
/// properties.
#[pyclass(name = "ArmLink", module = "exoctl._core", frozen)]
pub struct PyArmLink {
    inner: Link,
}

/// The arm's parameters: its links, gravity and the task point.
#[pyclass(name = "SerialArmParams", module = "exoctl._core", frozen)]
pub struct PySerialArmParams {
    links: Vec<Link>,
    gravity: Vector3<f64>,
    tool: Vector3<f64>,
}

crate::results::fields_by_name!(PyArmLink, PySerialArmParams);

getters!(PyArmLink |l| {
    a: l.joint.modified_dh().map(|j| j.0),
    alpha: l.joint.modified_dh().map(|j| j.1),
    d: l.joint.modified_dh().map(|j| j.2),
    offset: l.joint.modified_dh().map(|j| j.3),
    mass: l.mass,
    com: l.com,
    inertia: l.inertia,
});

#[pymethods]
impl PySerialArmParams {
    #[getter]
    fn links(&self) -> Vec<PyArmLink> {
        self.links
            .iter()
            .map(|&inner| PyArmLink { inner })
            .collect()
    }

    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.gravity.to_python(py)
    }

    #[getter]
    fn tool<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.tool.to_python(py)
    }
}

/// An inertia tensor: a `(3, 3)` array-like, or its six entries `(Ixx, Ixy, Ixz, Iyy, Iyz,
/// Izz)`.
fn inertia_arg(name: &str, v: Arg) -> PyResult<Matrix3<f64>> {
    match exact::<6>(name, v) {
        Ok(six) => Ok(Link::inertia_from(six.into())),
        Err(_) => {
            let (rows, data) = crate::convert::matrix(name, v, 3)?;
            match rows {
                3 => Ok(Matrix3::from_row_slice(&data)),
                _ => Err(value_err(name, "expected a (3, 3) tensor or its 6 entries")),
            }
        }
    }
}

/// One row of a DH table by keyword (``from_dh``'s ``links``).
const DH_LINK: [Keyword<DhLink>; 7] = keywords![
    [a, alpha, d, offset, mass] = scalar;
    "com": com = exact::<3>;
    "inertia": inertia = inertia_arg;
];

/// The keys every row of a DH table must give (``offset`` defaults to 0).
const DH_REQUIRED: [&str; 6] = ["a", "alpha", "d", "mass", "com", "inertia"];

fn dh_rows(links: Arg) -> PyResult<Vec<DhLink>> {
    let seq = links
        .cast::<PySequence>()
        .map_err(|_| type_err("links", "a sequence of dicts, one per link"))?;
    let n = seq.len()?;
    if !(1..=7).contains(&n) {
        return Err(value_err(
            "links",
            format!("an arm has 1 to 7 links, not {n}"),
        ));
    }
    (0..n)
        .map(|i| {
            let arg = format!("links[{i}]");
            let item = seq.get_item(i)?;
            let d = item
                .cast::<PyDict>()
                .map_err(|_| type_err(&arg, "a dict of a, alpha, d, mass, com, inertia"))?;
            if let Some(missing) = DH_REQUIRED
                .iter()
                .find(|k| !d.contains(**k).unwrap_or(false))
            {
                return Err(value_err(&arg, format!("missing '{missing}'")));
            }
            let mut row = DhLink::default();
            set_entries(&mut row, &arg, d.as_any(), &DH_LINK, false)?;
            Ok(row)
        })
        .collect()
}

fn urdf_err(e: exo_core::model::UrdfError) -> PyErr {
    value_err(e.argument, e.reason)
}

fn joint_limits<'py>(py: Python<'py>, limits: &[JointLimits]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let position: Vec<f64> = limits
        .iter()
        .flat_map(|l| [l.position.0, l.position.1])
        .collect();
    d.set_item("position", crate::convert::to_numpy2(py, position, 2)?)?;
    let velocity: Vec<f64> = limits.iter().map(|l| l.velocity).collect();
    d.set_item("velocity", velocity.to_python(py)?)?;
    let effort: Vec<f64> = limits.iter().map(|l| l.effort).collect();
    d.set_item("effort", effort.to_python(py)?)?;
    Ok(d)
}

type Any<'py> = PyResult<Bound<'py, PyAny>>;

/// A matrix as a C-ordered `(R, C)` array even when `C` is 1 (a 1-joint arm's `M` is
/// `(1, 1)`, its Jacobian `(6, 1)`; [`ToPython`] makes a column a vector): one NumPy
/// allocation and a copy of the transpose's storage (which is `m` row by row).
fn matrix_out<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Any<'py> {
    let rows = m.transpose();
    let view = numpy::ndarray::ArrayView2::from_shape((R, C), rows.as_slice())
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(view.to_pyarray(py).into_any())
}

/// The dynamics methods' vector argument: [`exact`] with a fast path for what a device loop
/// or a batch passes, a 1-D float64 NumPy array of `N` finite entries, read entry by entry
/// (no borrow bookkeeping, no dtype probe, no intermediate `Vec`). Anything else (lists,
/// other dtypes, other shapes, non-finite entries) goes through [`exact`], which converts it
/// or raises its error naming `name`, as before.
#[inline]
fn vector_arg<const N: usize>(name: &str, obj: Arg) -> PyResult<nalgebra::SVector<f64, N>> {
    if let Ok(arr) = obj.cast::<PyArray1<f64>>() {
        if PyUntypedArrayMethods::len(arr) == N {
            let mut v = nalgebra::SVector::<f64, N>::zeros();
            let read = (0..N).all(|i| match arr.get_owned([i]) {
                Some(x) if x.is_finite() => {
                    v[i] = x;
                    true
                }
                _ => false,
            });
            if read {
                return Ok(v);
            }
        }
    }
    exact::<N>(name, obj)
}

#[pymethods]
impl PySerialArm {
    #[new]
    #[pyo3(signature = (mass_scale = 1.0))]
    fn new(mass_scale: f64) -> BindResult<Self> {
        exo_core::error::ensure_positive("mass_scale", mass_scale)?;
        let arm = SerialArm::new(p002::panda4_params().scaled(mass_scale))?;
        Ok(Self::of(AnyArm::J4(arm)))
    }

    /// The preset arm (``mass_scale = 1``).
    #[staticmethod]
    fn panda4() -> Self {
        Self::of(AnyArm::J4(p002::panda4()))
    }

    /// An arm from a DH table (one dict per link).
    #[staticmethod]
    #[pyo3(signature = (links, *, convention = "modified", gravity = None, tool = None))]
    fn from_dh(links: Arg, convention: &str, gravity: OptArg, tool: OptArg) -> BindResult<Self> {
        let convention = named("convention", "convention", convention, &DhConvention::NAMES)?;
        let gravity = match gravity {
            Some(g) => exact::<3>("gravity", g)?,
            None => Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
        };
        let tool = tool.map_or(Ok(Vector3::zeros()), |t| exact::<3>("tool", t))?;
        let rows = dh_rows(links)?;
        let inner = by_joints!(rows.len(), "links", N => {
            let table: [DhLink; N] = std::array::from_fn(|i| rows[i]);
            let params = SerialArmParams::from_dh(&table, convention, gravity, tool);
            SerialArm::new(params).map_err(core_err)
        })?;
        Ok(Self::of(inner))
    }

    /// The chain from link ``base`` to link ``tip`` of the URDF file ``path``.
    #[staticmethod]
    #[pyo3(signature = (path, *, base, tip))]
    fn from_urdf(path: Arg, base: &str, tip: &str) -> BindResult<Self> {
        let path: std::path::PathBuf = path
            .extract()
            .map_err(|_| type_err("path", "a path (str or os.PathLike)"))?;
        let urdf = std::fs::read_to_string(&path)
            .map_err(|e| value_err("path", format!("cannot read {}: {e}", path.display())))?;
        let chain = UrdfChain::parse(&urdf, base, tip).map_err(urdf_err)?;
        let inner = by_joints!(chain.links.len(), "tip", N => chain.arm::<N>().map_err(urdf_err))?;
        let urdf = Some((chain.limits, chain.joint_names));
        Ok(Self { inner, urdf })
    }

    /// This arm with masses and inertias multiplied by ``scale``.
    fn scaled(&self, scale: f64) -> BindResult<Self> {
        let inner = with_arm!(&self.inner, a, _N, _NX => a.scaled(scale).map(AnyArm::from))?;
        Ok(Self {
            inner,
            urdf: self.urdf.clone(),
        })
    }

    /// The parameters: links, gravity, tool.
    #[getter]
    fn params(&self) -> PySerialArmParams {
        let (gravity, tool) =
            with_arm!(&self.inner, a, _N, _NX => (a.params().gravity, a.params().tool));
        PySerialArmParams {
            links: self.links(),
            gravity,
            tool,
        }
    }

    /// Number of joints.
    #[getter(dof)]
    fn dof_py(&self) -> usize {
        self.dof()
    }

    /// Number of states (``2 dof``).
    #[getter]
    fn state_dim(&self) -> usize {
        2 * self.dof()
    }

    /// The URDF's joint names (``None`` for an arm not read from a URDF).
    #[getter]
    fn joint_names(&self) -> Option<Vec<String>> {
        self.urdf.as_ref().map(|(_, names)| names.clone())
    }

    /// The URDF's joint limits: ``position`` (dof, 2), ``velocity`` and ``effort`` (dof,).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.urdf
            .as_ref()
            .map(|(limits, _)| joint_limits(py, limits))
            .transpose()
    }

    /// The inertia matrix M(q), shape (dof, dof).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => matrix_out(py, &a.mass_matrix(&vector_arg("q", q)?)))
    }

    /// The Coriolis and centripetal torque C(q, qd) qd, shape (dof,).
    fn coriolis<'py>(&self, py: Python<'py>, q: Arg, qd: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => {
            a.coriolis(&vector_arg("q", q)?, &vector_arg("qd", qd)?).to_python(py)
        })
    }

    /// The gravity torque G(q), shape (dof,).
    fn gravity<'py>(&self, py: Python<'py>, q: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => a.gravity(&vector_arg("q", q)?).to_python(py))
    }

    /// Inverse dynamics M qdd + C qd + G, shape (dof,).
    fn inverse_dynamics<'py>(&self, py: Python<'py>, q: Arg, qd: Arg, qdd: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => {
            let (q, qd, qdd) = (vector_arg("q", q)?, vector_arg("qd", qd)?, vector_arg("qdd", qdd)?);
            a.rnea(&q, &qd, &qdd, 1.0).to_python(py)
        })
    }

    /// The geometric Jacobian of the task point, shape (6, dof).
    fn jacobian<'py>(&self, py: Python<'py>, q: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => matrix_out(py, &a.jacobian(&exact("q", q)?)))
    }

    /// The joint torque ``J_v^T F_h`` of a force ``force`` (3,) at the task point, N m.
    fn human_torque<'py>(&self, py: Python<'py>, q: Arg, force: Arg) -> Any<'py> {
        let force = exact::<3>("force", force)?;
        with_arm!(&self.inner, a, _N, _NX => {
            a.human_torque(&exact("q", q)?, &force).to_python(py)
        })
    }

    /// Forward kinematics, eq. (4): ``(position (3,), rotation (3, 3))``.
    fn forward_kinematics<'py>(&self, py: Python<'py>, q: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => {
            a.forward_kinematics(&exact("q", q)?).to_python(py)
        })
    }

    /// Total mechanical energy qd^T M qd / 2 + U(q), J.
    fn energy<'py>(&self, py: Python<'py>, q: Arg, qd: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => {
            a.energy(&exact("q", q)?, &exact("qd", qd)?).to_python(py)
        })
    }

    /// Forward dynamics qdd = M^-1 (tau - C qd - G), shape (dof,).
    fn forward_dynamics<'py>(&self, py: Python<'py>, q: Arg, qd: Arg, tau: Arg) -> Any<'py> {
        with_arm!(&self.inner, a, _N, _NX => {
            let (q, qd, tau) = (vector_arg("q", q)?, vector_arg("qd", qd)?, vector_arg("tau", tau)?);
            let qdd = a.forward_dynamics(&q, &qd, &tau);
            let qdd = qdd.ok_or_else(|| value_err("q", "the inertia matrix is singular here"))?;
            qdd.to_python(py)
        })
    }

    /// The state derivative f(t, x, tau + tau_h), shape (2 dof,) (eq. (2), (6)).
    #[pyo3(signature = (x, tau, t = 0.0, tau_h = None))]
    fn derivative<'py>(&self, x: Arg<'_, 'py>, tau: Arg, t: f64, tau_h: OptArg) -> Any<'py> {
        let py = x.py();
        with_arm!(&self.inner, a, N, NX => {
            let x = exact::<NX>("x", x)?;
            let mut tau = exact::<N>("tau", tau)?;
            if let Some(h) = tau_h {
                tau += exact::<N>("tau_h", h)?;
            }
            a.checked_derivative(t, &x, &tau).map_err(core_err)?.to_python(py)
        })
    }

    /// The state ``[q, qd]`` (``qd`` defaults to zero), shape (2 dof,).
    #[pyo3(signature = (q, qd = None))]
    fn state<'py>(&self, py: Python<'py>, q: Arg, qd: OptArg) -> Any<'py> {
        with_arm!(&self.inner, a, N, NX => arm_state::<N, NX>(py, a, q, qd))
    }

    fn __repr__(&self) -> String {
        let m: f64 = self.links().iter().map(|l| l.mass).sum();
        let n = self.dof();
        format!("SerialArm({n} joints, total_mass={m:.4} kg)")
    }
}

/// Registers the arm's classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PySerialArm, PySerialArmParams, PyArmLink;)
}
