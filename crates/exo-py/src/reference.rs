//! `exoctl.GaitReference` (periodic joint references) and `PiecewiseReference` (splines and
//! recorded trajectories of 1 to 7 joints), both with analytic derivatives (the user docs are
//! in `_core.pyi`); the conversion of a reference sample's rows and of a run's `reference`
//! argument.

use exo_core::reference::{
    piecewise, Extrapolation, FourierReference, GaitReference, JointReference, JointTrajectory,
    PiecewisePolynomial, PolynomialPieces,
};
use nalgebra::SVector;
use numpy::{AllowTypeChange, Ix2, PyArrayLike3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    broadcast, check_finite, core_err, exact, f64_array, getters, keywords, matrix, name_of, named,
    refuse_complex, scalar, set_entries, shape_err, to_numpy1, to_numpy2, type_err, value_err,
    vector, Arg, Keyword,
};
use crate::errors::BindResult;
use pyo3::exceptions::PyTypeError;

/// Names of the rows of a reference sample, in order.
pub const DERIVATIVE_NAMES: [&str; 5] = ["q", "qd", "qdd", "qddd", "qdddd"];

/// A reference sample of `N` joints from the array-like argument `reference` of 1 to 5 rows
/// (q, qd, qdd, qddd, qdddd); missing derivatives are zero.
pub fn joint_rows<const N: usize>(obj: Arg) -> PyResult<JointTrajectory<N>> {
    // A C-contiguous float64 array of 1 to 5 rows is read in place (the device loop's path);
    // anything else is converted and checked by `matrix`, with the same errors.
    if let Some((data, shape)) = f64_array::<Ix2>(obj) {
        if shape[1] == N && (1..=5).contains(&shape[0]) {
            check_finite("reference", data)?;
            return Ok(trajectory_of_rows(data));
        }
    }
    let (rows, data) = matrix("reference", obj, N)?;
    if rows == 0 || rows > 5 {
        let reason = format!("expected 1 to 5 rows (q, qd, qdd, qddd, qdddd), got {rows}");
        return Err(value_err("reference", reason));
    }
    Ok(trajectory_of_rows(&data))
}

/// The sample whose rows `q, qd, ...` are `data` (row-major, at most 5 rows of `N`); the
/// missing derivatives are zero.
fn trajectory_of_rows<const N: usize>(data: &[f64]) -> JointTrajectory<N> {
    let mut s = JointTrajectory::hold(SVector::<f64, N>::zeros());
    let slots = [&mut s.q, &mut s.qd, &mut s.qdd, &mut s.qddd, &mut s.qdddd];
    for (slot, row) in slots.into_iter().zip(data.chunks_exact(N)) {
        *slot = SVector::<f64, N>::from_column_slice(row);
    }
    s
}

/// A periodic hip/knee reference: a Fourier series with analytic derivatives up to the fourth.
#[pyclass(
    name = "GaitReference",
    module = "exoctl._core",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyGaitReference {
    pub inner: FourierReference<2>,
    description: String,
}

impl PyGaitReference {
    fn of(spec: GaitReference) -> BindResult<Self> {
        let GaitReference {
            period,
            harmonics,
            amplitude_scale,
            convention,
        } = spec;
        let convention = format!("{convention:?}").to_lowercase();
        Ok(Self {
            inner: spec.build()?,
            description: format!(
                "GaitReference(period={period}, harmonics={harmonics}, \
                 amplitude_scale={amplitude_scale}, convention={convention:?})"
            ),
        })
    }
}

getters!(PyGaitReference |r| {
    /// Cycle period, s.
    period: r.period(),
    /// Number of harmonics.
    harmonics: r.harmonics(),
    /// Constant term, shape (2,).
    offset: *r.offset(),
    /// Cosine coefficients, shape (H, 2).
    cos: r.cos_coefficients().to_vec(),
    /// Sine coefficients, shape (H, 2).
    sin: r.sin_coefficients().to_vec(),
});

#[pymethods]
impl PyGaitReference {
    #[new]
    #[pyo3(signature = (period = 6.2, harmonics = 6, amplitude_scale = 1.0, convention = "horizontal"))]
    fn new(
        period: f64,
        harmonics: i64,
        amplitude_scale: f64,
        convention: &str,
    ) -> BindResult<Self> {
        if !(1..=24).contains(&harmonics) {
            return Err(value_err("harmonics", "must be between 1 and 24").into());
        }
        let convention = convention.parse()?;
        let harmonics = harmonics as usize;
        Self::of(GaitReference {
            period,
            harmonics,
            amplitude_scale,
            convention,
        })
    }

    /// Paper 001's preset (6.2 s, 6 harmonics, Winter amplitudes).
    #[staticmethod]
    #[pyo3(signature = (convention = "horizontal"))]
    fn paper(convention: &str) -> BindResult<Self> {
        Self::of(GaitReference {
            convention: convention.parse()?,
            ..GaitReference::paper()
        })
    }

    /// Any Fourier series (offset (2,), cos and sin (H, 2)).
    #[staticmethod]
    fn fourier(period: f64, offset: Arg, cos: Arg, sin: Arg) -> BindResult<Self> {
        let offset = exact::<2>("offset", offset)?;
        let ((hc, c), (hs, s)) = (matrix("cos", cos, 2)?, matrix("sin", sin, 2)?);
        if hc != hs {
            let reason = format!("must have as many rows as cos ({hc}), got {hs}");
            return Err(value_err("sin", reason).into());
        }
        let rows = |d: &[f64]| d.chunks_exact(2).map(SVector::from_column_slice).collect();
        let inner = FourierReference::new(period, offset, rows(&c), rows(&s))?;
        let description = format!("GaitReference.fourier(period={period}, harmonics={hc})");
        Ok(Self { inner, description })
    }

    /// Position and derivatives at times ``t``: a dict of (n, 2) arrays ((2,) for a scalar).
    fn sample<'py>(&self, py: Python<'py>, t: Arg<'_, 'py>) -> PyResult<Bound<'py, PyDict>> {
        sample_dict(py, t, 2, |ti, columns| {
            let s = self.inner.evaluate(ti);
            for (c, v) in columns.iter_mut().zip([s.q, s.qd, s.qdd, s.qddd, s.qdddd]) {
                c.extend_from_slice(v.as_slice());
            }
        })
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}

/// The samples of a reference of `joints` columns at the times `t` (a scalar or a 1-D
/// array-like): `push(t_i, columns)` appends sample `i`'s `joints` values to each of the five
/// rows (q to qdddd). A dict of (n, joints) arrays, (joints,) for a scalar `t`.
fn sample_dict<'py>(
    py: Python<'py>,
    t: Arg<'_, 'py>,
    joints: usize,
    mut push: impl FnMut(f64, &mut [Vec<f64>; 5]),
) -> PyResult<Bound<'py, PyDict>> {
    let scalar_t = t.extract::<f64>().ok();
    let times = scalar_t.map_or_else(|| vector("t", t), |v| Ok(vec![v]))?;
    if times.iter().any(|v| !v.is_finite()) {
        return Err(value_err("t", "must be finite (no NaN or infinity)"));
    }
    let mut columns: [Vec<f64>; 5] = Default::default();
    for &ti in times.iter() {
        push(ti, &mut columns);
    }
    let out = PyDict::new(py);
    for (name, c) in DERIVATIVE_NAMES.iter().zip(columns) {
        let arr = to_numpy2(py, c, joints)?;
        match scalar_t {
            Some(_) => out.set_item(name, arr.call_method1("reshape", (joints,))?)?,
            None => out.set_item(name, arr)?,
        }
    }
    Ok(out)
}

/// The joints of a [`PyPiecewiseReference`] with its extrapolation (the joint count is
/// dynamic here, fixed when a run takes it: [`PyPiecewiseReference::fixed`]).
#[derive(Clone)]
pub struct Pieces {
    joints: Vec<PolynomialPieces>,
    extrapolation: Extrapolation,
}

impl Pieces {
    fn range(&self) -> (f64, f64) {
        piecewise::span(&self.joints)
    }

    fn degree(&self) -> usize {
        piecewise::max_degree(&self.joints)
    }
}

/// A piecewise-polynomial reference of 1 to 7 joints (a spline or a recorded trajectory).
#[pyclass(
    name = "PiecewiseReference",
    module = "exoctl._core",
    frozen,
    from_py_object
)]
#[derive(Clone)]
pub struct PyPiecewiseReference {
    pub inner: Pieces,
}

/// The most joints a reference may have (the arms' limit).
const MAX_JOINTS: usize = 7;

impl PyPiecewiseReference {
    /// The reference as a core reference of `N` joints (`ValueError` naming `name` for
    /// another joint count).
    pub fn fixed<const N: usize>(&self, name: &str) -> PyResult<PiecewisePolynomial<N>> {
        let got = self.inner.joints.len();
        if got != N {
            let reason = format!("expected a reference of {N} joints, got {got}");
            return Err(shape_err(name, reason));
        }
        PiecewisePolynomial::new(self.inner.joints.clone(), self.inner.extrapolation)
            .map_err(core_err)
    }
}

getters!(PyPiecewiseReference |r| {
    /// Number of joints.
    joints: r.joints.len(),
    /// Highest polynomial degree.
    degree: r.degree(),
    /// First and last breakpoint, s.
    t_range: (r.range().0, r.range().1),
    /// Length of the range, s (the period when periodic).
    period: r.range().1 - r.range().0,
    /// ``"hold"`` or ``"periodic"``.
    extrapolate: name_of(&r.extrapolation, &Extrapolation::NAMES).to_string(),
});

#[pymethods]
impl PyPiecewiseReference {
    #[new]
    #[pyo3(signature = (breakpoints, coefficients, extrapolate = "hold"))]
    fn new(breakpoints: Arg, coefficients: Arg, extrapolate: &str) -> PyResult<Self> {
        let extrapolation = named(
            "extrapolate",
            "extrapolation",
            extrapolate,
            &Extrapolation::NAMES,
        )?;
        let breaks = vector("breakpoints", breakpoints)?;
        refuse_complex("coefficients", coefficients)?;
        let arr: PyArrayLike3<'_, f64, AllowTypeChange> = coefficients
            .extract()
            .map_err(|_| type_err("coefficients", "a 3-D array (interval, power, joint)"))?;
        let view = arr.as_array();
        let (m, width, joints) = view.dim();
        if !(1..=MAX_JOINTS).contains(&joints) {
            let reason = format!("needs 1 to {MAX_JOINTS} joints (last axis), got {joints}");
            return Err(shape_err("coefficients", reason));
        }
        if !(1..=piecewise::MAX_DEGREE + 1).contains(&width) {
            let reason = format!("degree + 1 (second axis) must be 1 to 8, got {width}");
            return Err(shape_err("coefficients", reason));
        }
        if breaks.len() != m + 1 {
            let reason = format!(
                "expected {} breakpoints (intervals + 1), got {}",
                m + 1,
                breaks.len()
            );
            return Err(shape_err("breakpoints", reason));
        }
        let data: Vec<f64> = view.iter().copied().collect();
        let joints = PolynomialPieces::columns(&breaks, width - 1, &data, joints);
        let joints = joints.map_err(core_err)?;
        Ok(Self {
            inner: Pieces {
                joints,
                extrapolation,
            },
        })
    }

    /// The breakpoints, (m + 1,).
    #[getter]
    fn breakpoints<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let b = self.inner.joints.first().map(|p| p.breakpoints().to_vec());
        to_numpy1(py, b.unwrap_or_default()).into_any()
    }

    /// The coefficients, (m, degree + 1, joints), powers ascending.
    #[getter]
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let joints = self.inner.joints.len();
        let first = self.inner.joints.first();
        let (m, width) = first.map_or((0, 0), |p| (p.breakpoints().len() - 1, p.degree() + 1));
        let mut data = Vec::with_capacity(m * width * joints);
        for k in 0..m * width {
            data.extend(self.inner.joints.iter().map(|p| p.coefficients()[k]));
        }
        Ok(to_numpy1(py, data).reshape([m, width, joints])?.into_any())
    }

    /// Position and derivatives at times ``t``: a dict of (n, joints) arrays ((joints,) for a
    /// scalar).
    fn sample<'py>(&self, py: Python<'py>, t: Arg<'_, 'py>) -> PyResult<Bound<'py, PyDict>> {
        let joints = &self.inner.joints;
        sample_dict(py, t, joints.len(), |ti, columns| {
            for p in joints.iter() {
                let values = p.evaluate(ti, self.inner.extrapolation);
                for (c, v) in columns.iter_mut().zip(values) {
                    c.push(v);
                }
            }
        })
    }

    fn __repr__(&self) -> String {
        let (a, b) = self.inner.range();
        let joints = self.inner.joints.len();
        let intervals = self
            .inner
            .joints
            .first()
            .map_or(0, |p| p.breakpoints().len() - 1);
        let extrapolate = name_of(&self.inner.extrapolation, &Extrapolation::NAMES);
        format!(
            "PiecewiseReference(joints={joints}, degree={}, intervals={intervals}, \
             t_range=({a}, {b}), extrapolate={extrapolate:?})",
            self.inner.degree()
        )
    }
}

/// A run's `reference` argument of paper 001's leg: an `exoctl.GaitReference` or a 2-joint
/// `PiecewiseReference` (`TypeError`/`ValueError` naming `reference` otherwise).
pub fn leg_reference(obj: Arg) -> PyResult<JointReference<2>> {
    if let Ok(g) = obj.extract::<PyGaitReference>() {
        return Ok(g.inner.into());
    }
    match obj.extract::<PyPiecewiseReference>() {
        Ok(p) => Ok(p.fixed::<2>("reference")?.into()),
        Err(_) => Err(type_err(
            "reference",
            "an exoctl.GaitReference or a 2-joint exoctl.PiecewiseReference",
        )),
    }
}

/// The most harmonics a Fourier reference of joint run takes.
const MAX_HARMONICS: usize = 64;

/// A Fourier series of `N` joints by key (``reference=`` of a joint run): `cos`, `sin` one row per harmonic.
#[derive(Debug, Clone, PartialEq)]
struct Fourier<const N: usize> {
    period: f64,
    offset: SVector<f64, N>,
    cos: Vec<SVector<f64, N>>,
    sin: Vec<SVector<f64, N>>,
}

/// One harmonic (a scalar or `N` values) or `(harmonics, N)` coefficients.
fn harmonics<const N: usize>(name: &str, v: Arg) -> PyResult<Vec<SVector<f64, N>>> {
    let one = match broadcast::<N>(name, v) {
        Ok(row) => return Ok(vec![row]),
        Err(e) => e,
    };
    let (rows, data) = match matrix(name, v, N) {
        Ok(m) => m,
        // Not 2-D: the vector's error says what is wrong.
        Err(e) if e.is_instance_of::<PyTypeError>(v.py()) => return Err(one),
        Err(e) => return Err(e),
    };
    if !(1..=MAX_HARMONICS).contains(&rows) {
        let reason = format!("expected 1 to {MAX_HARMONICS} harmonics (rows), got {rows}");
        return Err(value_err(name, reason));
    }
    Ok(data
        .chunks_exact(N)
        .map(SVector::from_column_slice)
        .collect())
}

fn fourier_keys<const N: usize>() -> [Keyword<Fourier<N>>; 4] {
    keywords![
        [period] = scalar;
        [offset] = broadcast::<N>;
        [cos, sin] = harmonics::<N>;
    ]
}

/// The reference argument of a joint run of `N` joints (an arm's, a chain's): a
/// ``PiecewiseReference`` of `N` joints (a spline or a recording), a dict of a Fourier series
/// (``period``, default `2 pi`; ``offset``; ``cos`` and ``sin``, one harmonic or one row per
/// harmonic), or a ``GaitReference`` (2 joints).
pub fn joint_reference<const N: usize>(name: &str, v: Arg) -> PyResult<JointReference<N>> {
    if let Ok(p) = v.extract::<PyPiecewiseReference>() {
        return Ok(p.fixed::<N>(name)?.into());
    }
    fourier_arg::<N>(name, v).map(JointReference::from)
}

fn fourier_arg<const N: usize>(name: &str, v: Arg) -> PyResult<FourierReference<N>> {
    if let Ok(gait) = v.extract::<PyGaitReference>() {
        if N != 2 {
            let reason = format!("a GaitReference has 2 joints, the run {N}");
            return Err(value_err(name, reason));
        }
        let g = &gait.inner;
        let rows = |r: &[SVector<f64, 2>]| {
            r.iter()
                .map(|c| SVector::<f64, N>::from_fn(|i, _| c[i]))
                .collect()
        };
        let offset = SVector::<f64, N>::from_fn(|i, _| g.offset()[i]);
        let (cos, sin) = (rows(g.cos_coefficients()), rows(g.sin_coefficients()));
        return FourierReference::new(g.period(), offset, cos, sin).map_err(core_err);
    }
    let mut f = Fourier::<N> {
        period: std::f64::consts::TAU,
        offset: SVector::zeros(),
        cos: Vec::new(),
        sin: Vec::new(),
    };
    set_entries(&mut f, name, v, &fourier_keys::<N>(), false)?;
    // One of `cos`, `sin` alone: the other is zero on as many harmonics.
    match (f.cos.len(), f.sin.len()) {
        (0, h) => f.cos = vec![SVector::zeros(); h],
        (h, 0) => f.sin = vec![SVector::zeros(); h],
        _ => {}
    }
    FourierReference::new(f.period, f.offset, f.cos, f.sin).map_err(core_err)
}

/// Registers the reference classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PyGaitReference, PyPiecewiseReference;)
}
