//! `exoctl.GaitReference`: periodic joint references with analytic derivatives (the user docs
//! are in `_core.pyi`), and the conversion of a reference sample's rows.

use exo_core::reference::{FourierReference, GaitReference, JointTrajectory};
use nalgebra::SVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{exact, getters, matrix, to_numpy2, value_err, vector, Arg};
use crate::errors::BindResult;

/// Names of the rows of a reference sample, in order.
pub const DERIVATIVE_NAMES: [&str; 5] = ["q", "qd", "qdd", "qddd", "qdddd"];

/// A reference sample of `N` joints from the array-like argument `reference` of 1 to 5 rows
/// (q, qd, qdd, qddd, qdddd); missing derivatives are zero.
pub fn joint_rows<const N: usize>(obj: Arg) -> PyResult<JointTrajectory<N>> {
    let (rows, data) = matrix("reference", obj, N)?;
    if rows == 0 || rows > 5 {
        let reason = format!("expected 1 to 5 rows (q, qd, qdd, qddd, qdddd), got {rows}");
        return Err(value_err("reference", reason));
    }
    let mut s = JointTrajectory::hold(SVector::<f64, N>::zeros());
    let slots = [&mut s.q, &mut s.qd, &mut s.qdd, &mut s.qddd, &mut s.qdddd];
    for (slot, row) in slots.into_iter().zip(data.chunks_exact(N)) {
        *slot = SVector::<f64, N>::from_column_slice(row);
    }
    Ok(s)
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
        let scalar_t = t.extract::<f64>().ok();
        let times = scalar_t.map_or_else(|| vector("t", t), |v| Ok(vec![v]))?;
        if times.iter().any(|v| !v.is_finite()) {
            return Err(value_err("t", "must be finite (no NaN or infinity)"));
        }
        let mut columns: [Vec<f64>; 5] = Default::default();
        for s in times.iter().map(|&ti| self.inner.evaluate(ti)) {
            for (c, v) in columns.iter_mut().zip([s.q, s.qd, s.qdd, s.qddd, s.qdddd]) {
                c.extend_from_slice(v.as_slice());
            }
        }
        let out = PyDict::new(py);
        for (name, c) in DERIVATIVE_NAMES.iter().zip(columns) {
            let arr = to_numpy2(py, c, 2)?;
            match scalar_t {
                Some(_) => out.set_item(name, arr.call_method1("reshape", (2,))?)?,
                None => out.set_item(name, arr)?,
            }
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}

/// Registers the reference class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::convert::add_to_module!(m; PyGaitReference;)
}
