//! `exoctl.GaitReference`: periodic joint references with analytic derivatives.

use exo_core::reference::{AngleConvention, FourierReference, GaitReference, JointTrajectory};
use nalgebra::SVector;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{core_err, fixed, matrix, to_numpy2, value_err, vector};

/// Names of the rows of a reference sample, in order.
pub const DERIVATIVE_NAMES: [&str; 5] = ["q", "qd", "qdd", "qddd", "qdddd"];

/// Rows of (hip, knee) pairs as an (n, 2) array.
fn rows_to_numpy<'py>(py: Python<'py>, rows: &[SVector<f64, 2>]) -> PyResult<Bound<'py, PyAny>> {
    to_numpy2(py, rows.iter().flat_map(|c| [c[0], c[1]]).collect(), 2)
}

fn convention_from(name: &str) -> PyResult<AngleConvention> {
    match name {
        "horizontal" => Ok(AngleConvention::Horizontal),
        "clinical" => Ok(AngleConvention::Clinical),
        _ => Err(value_err(
            "convention",
            format!("unknown convention {name:?}; expected 'horizontal' or 'clinical'"),
        )),
    }
}

/// A periodic hip/knee reference: a Fourier series with analytic derivatives up to the fourth.
///
/// ``GaitReference()`` is paper 001's preset: Winter's normative gait fitted with 6 harmonics,
/// a 6.2 s cycle, mapped into the model's angle convention (``"horizontal"``: hip angle from
/// the horizontal, knee flexion negative; ``"clinical"``: flexion angles unchanged).
/// ``GaitReference.fourier(...)`` builds any series.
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

#[pymethods]
impl PyGaitReference {
    #[new]
    #[pyo3(signature = (period = 6.2, harmonics = 6, amplitude_scale = 1.0, convention = "horizontal"))]
    fn new(period: f64, harmonics: i64, amplitude_scale: f64, convention: &str) -> PyResult<Self> {
        if !(1..=24).contains(&harmonics) {
            return Err(value_err("harmonics", "must be between 1 and 24"));
        }
        let spec = GaitReference {
            period,
            harmonics: harmonics as usize,
            amplitude_scale,
            convention: convention_from(convention)?,
        };
        Ok(Self {
            inner: spec.build().map_err(core_err)?,
            description: format!(
                "GaitReference(period={period}, harmonics={harmonics}, \
                 amplitude_scale={amplitude_scale}, convention={convention:?})"
            ),
        })
    }

    /// Paper 001's preset (6.2 s, 6 harmonics, Winter amplitudes).
    #[staticmethod]
    #[pyo3(signature = (convention = "horizontal"))]
    fn paper(convention: &str) -> PyResult<Self> {
        Self::new(6.2, 6, 1.0, convention)
    }

    /// Any Fourier series: ``q(t) = offset + sum_k cos[k-1] cos(k w t) + sin[k-1] sin(k w t)``
    /// with ``w = 2 pi / period``; ``offset`` shape (2,), ``cos`` and ``sin`` shape (H, 2).
    #[staticmethod]
    fn fourier(
        period: f64,
        offset: &Bound<'_, PyAny>,
        cos: &Bound<'_, PyAny>,
        sin: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let offset = fixed::<2>("offset", offset, false)?;
        let (hc, c) = matrix("cos", cos, 2)?;
        let (hs, s) = matrix("sin", sin, 2)?;
        if hc != hs {
            return Err(value_err(
                "sin",
                format!("must have as many rows as cos ({hc}), got {hs}"),
            ));
        }
        let rows = |d: &[f64]| -> Vec<SVector<f64, 2>> {
            d.chunks_exact(2)
                .map(|r| SVector::<f64, 2>::new(r[0], r[1]))
                .collect()
        };
        Ok(Self {
            inner: FourierReference::new(period, offset, rows(&c), rows(&s)).map_err(core_err)?,
            description: format!("GaitReference.fourier(period={period}, harmonics={hc})"),
        })
    }

    /// Cycle period, s.
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period()
    }

    /// Number of harmonics.
    #[getter]
    fn harmonics(&self) -> usize {
        self.inner.harmonics()
    }

    /// Constant term, shape (2,).
    #[getter]
    fn offset<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        crate::convert::svector_to_numpy(py, self.inner.offset())
    }

    /// Cosine coefficients, shape (H, 2).
    #[getter]
    fn cos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows_to_numpy(py, self.inner.cos_coefficients())
    }

    /// Sine coefficients, shape (H, 2).
    #[getter]
    fn sin<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows_to_numpy(py, self.inner.sin_coefficients())
    }

    /// Position and derivatives at times ``t`` (scalar or 1-D): a dict with keys
    /// q, qd, qdd, qddd, qdddd, each of shape (n, 2) (or (2,) for a scalar ``t``).
    fn sample<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let scalar_t = t.extract::<f64>().ok();
        let times = match scalar_t {
            Some(v) => vec![v],
            None => vector("t", t)?,
        };
        if times.iter().any(|v| !v.is_finite()) {
            return Err(value_err("t", "must be finite (no NaN or infinity)"));
        }
        let mut columns: [Vec<f64>; 5] = Default::default();
        for c in columns.iter_mut() {
            c.reserve(2 * times.len());
        }
        for &ti in &times {
            let s: JointTrajectory<2> = self.inner.evaluate(ti);
            for (c, v) in columns.iter_mut().zip([s.q, s.qd, s.qdd, s.qddd, s.qdddd]) {
                c.extend_from_slice(v.as_slice());
            }
        }
        let out = PyDict::new(py);
        for (name, c) in DERIVATIVE_NAMES.iter().zip(columns) {
            let arr = to_numpy2(py, c, 2)?;
            if scalar_t.is_some() {
                out.set_item(name, arr.call_method1("reshape", (2,))?)?;
            } else {
                out.set_item(name, arr)?;
            }
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        self.description.clone()
    }
}

/// Converts an array-like of 1 to 5 rows (q, qd, qdd, qddd, qdddd), each of 2 joints, into a
/// reference sample; missing derivatives are zero.
pub fn joint_sample(obj: &Bound<'_, PyAny>) -> PyResult<JointTrajectory<2>> {
    let (rows, data) = matrix("reference", obj, 2)?;
    if rows == 0 || rows > 5 {
        return Err(value_err(
            "reference",
            format!("expected 1 to 5 rows (q, qd, qdd, qddd, qdddd), got {rows}"),
        ));
    }
    let mut s = JointTrajectory::hold(SVector::<f64, 2>::zeros());
    let slots = [&mut s.q, &mut s.qd, &mut s.qdd, &mut s.qddd, &mut s.qdddd];
    for (slot, row) in slots.into_iter().zip(data.chunks_exact(2)) {
        *slot = SVector::<f64, 2>::new(row[0], row[1]);
    }
    Ok(s)
}
