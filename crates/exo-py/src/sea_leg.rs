//! `exoctl.SeaLeg`: paper 001's leg with series elastic actuators.

use exo_core::model::sea_leg::SeaLegState;
use exo_core::model::{HumanSegments, Plant, SeaLeg, SeaLegParams};
use nalgebra::{Matrix2, Vector2};
use numpy::PyArray2;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods, PyList};

use crate::convert::{core_err, fixed, scalar, svector_to_numpy, value_err};

/// A parameter's type: how it reads from a keyword and shows in Python.
trait Param: Sized {
    type Py;
    fn parse(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self>;
    fn to_py(&self) -> Self::Py;
    fn from_py(v: Self::Py) -> Self;
}

impl Param for f64 {
    type Py = f64;
    fn parse(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        scalar(name, v)
    }
    fn to_py(&self) -> f64 {
        *self
    }
    fn from_py(v: f64) -> Self {
        v
    }
}

/// A scalar (both joints) or a pair, hip first; shown as a `(hip, knee)` tuple.
impl Param for Vector2<f64> {
    type Py = (f64, f64);
    fn parse(name: &str, v: &Bound<'_, PyAny>) -> PyResult<Self> {
        fixed::<2>(name, v, true)
    }
    fn to_py(&self) -> (f64, f64) {
        (self[0], self[1])
    }
    fn from_py(v: (f64, f64)) -> Self {
        Vector2::new(v.0, v.1)
    }
}

/// A frozen parameter class over core struct `$core`, from ONE table of its fields: the
/// attributes (`get_all`), the mapping protocol (`keys`, `[name]`, `**params`) and the keyword
/// setter the constructor's overrides use. `+ $extra` is an optional nested set.
macro_rules! param_class {
    ($(#[$doc:meta])* $py:ident($name:tt) for $core:ident { $($field:ident: $ty:ty),* $(,)? }
     $(+ $extra:ident: $xty:ty)?) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "exoctl._core", frozen, get_all)]
        #[derive(Clone)]
        pub struct $py { $($field: <$ty as Param>::Py,)* $($extra: Option<$xty>,)? }

        impl From<&$core> for $py {
            fn from(p: &$core) -> Self {
                Self { $($field: p.$field.to_py(),)* $($extra: p.$extra.as_ref().map(Into::into),)? }
            }
        }

        impl $py {
            const KEYS: &'static [&'static str] = &[$(stringify!($field),)* $(stringify!($extra))?];

            /// The core value (read back for a nested set passed as a keyword).
            #[allow(dead_code)]
            fn to_core(&self) -> $core {
                $core {
                    $($field: Param::from_py(self.$field),)*
                    $($extra: self.$extra.as_ref().map(|x| x.to_core()),)?
                }
            }

            /// Sets the table field `name` of `p` from `v` (errors name `label`); `false` when
            /// there is no such field.
            fn set(p: &mut $core, name: &str, label: &str, v: &Bound<'_, PyAny>) -> PyResult<bool> {
                match name {
                    $(stringify!($field) => p.$field = Param::parse(label, v)?,)*
                    _ => return Ok(false),
                }
                Ok(true)
            }
        }

        #[pymethods]
        impl $py {
            /// The parameter names (the keyword arguments that rebuild this set).
            fn keys(&self) -> Vec<&'static str> {
                Self::KEYS.to_vec()
            }

            fn values<'py>(slf: &Bound<'py, Self>) -> PyResult<Vec<Bound<'py, PyAny>>> {
                Self::KEYS.iter().map(|k| slf.getattr(*k)).collect()
            }

            fn items<'py>(slf: &Bound<'py, Self>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
                Self::KEYS.iter().map(|k| Ok((*k, slf.getattr(*k)?))).collect()
            }

            fn __getitem__<'py>(slf: &Bound<'py, Self>, key: &str) -> PyResult<Bound<'py, PyAny>> {
                if !Self::KEYS.contains(&key) {
                    return Err(PyKeyError::new_err(key.to_string()));
                }
                slf.getattr(key)
            }

            fn __contains__(&self, key: &Bound<'_, PyAny>) -> bool {
                key.extract::<String>().is_ok_and(|k| Self::KEYS.contains(&k.as_str()))
            }

            fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                PyList::new(py, Self::KEYS)?.try_iter().map(Bound::into_any)
            }

            fn __len__(&self) -> usize {
                Self::KEYS.len()
            }

            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                let items: PyResult<Vec<String>> = Self::KEYS
                    .iter()
                    .map(|k| Ok(format!("{k}={}", slf.getattr(*k)?.repr()?)))
                    .collect();
                Ok(format!("{}({})", $name, items?.join(", ")))
            }
        }
    };
}

param_class! {
    /// The human's segment parameters of `SeaLeg(human=...)` (Table 3, De Leva geometry).
    PyHumanSegments("HumanSegments") for HumanSegments {
        thigh_mass: f64, shank_mass: f64, foot_mass: f64, thigh_com_fraction: f64,
        thigh_gyration_fraction: f64, shank_com_fraction: f64, shank_gyration_fraction: f64,
        mass_scale: f64,
    }
}

param_class! {
    /// `SeaLeg.params`: Table 2's parameters (a mapping that `SeaLeg(**params)` accepts).
    PySeaLegParams("SeaLegParams") for SeaLegParams {
        m1: f64, m2: f64, lc1: f64, lc2: f64, l1: f64, l2: f64, i1: f64, i2: f64,
        j: Vector2<f64>, b: Vector2<f64>, k: Vector2<f64>, gravity: f64,
        link_damping: Vector2<f64>, tau_rated: f64,
    } + human: PyHumanSegments
}

fn human_from(obj: &Bound<'_, PyAny>) -> PyResult<Option<HumanSegments>> {
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(flag) = obj.extract::<bool>() {
        return Ok(flag.then(HumanSegments::paper));
    }
    if let Ok(h) = obj.cast::<PyHumanSegments>() {
        return Ok(Some(h.get().to_core()));
    }
    let dict = obj.cast::<PyDict>().map_err(|_| {
        PyTypeError::new_err("human: expected None, a bool, a HumanSegments or a dict of them")
    })?;
    let mut h = HumanSegments::paper();
    for (key, value) in dict.iter() {
        let name: String = key.extract()?;
        if !PyHumanSegments::set(&mut h, &name, &format!("human.{name}"), &value)? {
            return Err(value_err(
                "human",
                format!(
                    "unknown segment parameter {name:?}; known: {}",
                    PyHumanSegments::KEYS.join(", ")
                ),
            ));
        }
    }
    Ok(Some(h))
}

/// Applies keyword overrides to `params`; unknown names are a `ValueError`.
pub fn apply_overrides(
    params: &mut SeaLegParams,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let Some(overrides) = overrides else {
        return Ok(());
    };
    for (key, value) in overrides.iter() {
        let name: String = key.extract()?;
        if name == "human" {
            params.human = human_from(&value)?;
        } else if !PySeaLegParams::set(params, &name, &name, &value)? {
            return Err(value_err(
                &name,
                format!(
                    "unknown SeaLeg parameter; known: {}",
                    PySeaLegParams::KEYS.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// How far (a factor, either way) a positive parameter may sit from Table 2's (or Table 3's)
/// value before the constructor asks for `unchecked=True`.
const PLAUSIBLE_FACTOR: f64 = 1e4;

/// Refuses parameters far outside a physically plausible range: every positive mass, length,
/// inertia, stiffness and damping within a factor of 1e4 of the preset (so eight orders of
/// magnitude in all), gravity within [0, 1e3] m/s^2, the human's segment masses and
/// `mass_scale` likewise. `SeaLeg(..., unchecked=True)` skips this (not the core's sign and
/// finiteness checks) for users who know better.
fn plausible(p: &SeaLegParams) -> PyResult<()> {
    let preset = SeaLegParams::paper_with_human();
    let check = |name: &str, v: f64, reference: f64| -> PyResult<()> {
        if v > 0.0
            && reference > 0.0
            && !(reference / PLAUSIBLE_FACTOR..=reference * PLAUSIBLE_FACTOR).contains(&v)
        {
            return Err(value_err(
                name,
                format!(
                    "{v:e} is more than a factor {PLAUSIBLE_FACTOR:e} from the preset \
                     {reference:e}: physically implausible (pass unchecked=True to accept it)"
                ),
            ));
        }
        Ok(())
    };
    for (name, v, r) in [
        ("m1", p.m1, preset.m1),
        ("m2", p.m2, preset.m2),
        ("lc1", p.lc1, preset.lc1),
        ("lc2", p.lc2, preset.lc2),
        ("l1", p.l1, preset.l1),
        ("l2", p.l2, preset.l2),
        ("i1", p.i1, preset.i1),
        ("i2", p.i2, preset.i2),
        ("tau_rated", p.tau_rated, preset.tau_rated),
    ] {
        check(name, v, r)?;
    }
    for i in 0..2 {
        check("j", p.j[i], preset.j[i])?;
        check("b", p.b[i], preset.b[i])?;
        check("k", p.k[i], preset.k[i])?;
    }
    if !(0.0..=1e3).contains(&p.gravity) {
        return Err(value_err(
            "gravity",
            "must lie in [0, 1e3] m/s^2 (pass unchecked=True to accept it)",
        ));
    }
    if let (Some(h), Some(r)) = (&p.human, &preset.human) {
        for (name, v, rv) in [
            ("human.thigh_mass", h.thigh_mass, r.thigh_mass),
            ("human.shank_mass", h.shank_mass, r.shank_mass),
            ("human.foot_mass", h.foot_mass, r.foot_mass),
            ("human.mass_scale", h.mass_scale, r.mass_scale),
        ] {
            check(name, v, rv)?;
        }
    }
    Ok(())
}

fn matrix_to_numpy<'py>(py: Python<'py>, m: &Matrix2<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(PyArray2::from_vec2(
        py,
        &[vec![m[(0, 0)], m[(0, 1)]], vec![m[(1, 0)], m[(1, 1)]]],
    )?)
}

/// The 2-DOF exoskeleton leg with series elastic actuators of paper 001, eq. (1)-(4).
///
/// Keyword overrides of Table 2's parameters: m1, m2, lc1, lc2, l1, l2, i1, i2 (scalars),
/// j, b, k, link_damping (a scalar or a pair, hip first), gravity, tau_rated, and human
/// (None, True for Table 3's segments with De Leva geometry, or a dict of segment parameters).
/// State: ``[q_e (2), q_e' (2), q_m (2), q_m' (2)]``, hip first.
#[pyclass(name = "SeaLeg", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySeaLeg {
    pub inner: SeaLeg,
}

#[pymethods]
impl PySeaLeg {
    #[new]
    #[pyo3(signature = (unchecked = false, **overrides))]
    fn new(unchecked: bool, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut params = SeaLegParams::paper();
        apply_overrides(&mut params, overrides)?;
        if !unchecked {
            plausible(&params)?;
        }
        Ok(Self {
            inner: SeaLeg::new(params).map_err(core_err)?,
        })
    }

    /// Table 2's parameters (human segments optional: ``SeaLeg.paper(human=True)``).
    #[staticmethod]
    #[pyo3(signature = (human = false))]
    fn paper(human: bool) -> Self {
        let params = if human {
            SeaLegParams::paper_with_human()
        } else {
            SeaLegParams::paper()
        };
        // The presets are valid by construction; validate anyway rather than unwrap.
        Self {
            inner: SeaLeg::new(params).unwrap_or_else(|_| SeaLeg::paper()),
        }
    }

    /// The parameters (a :class:`SeaLegParams`, a mapping that ``SeaLeg(**params)`` accepts).
    #[getter]
    fn params(&self) -> PySeaLegParams {
        self.inner.params().into()
    }

    /// Number of states (8) and inputs (2).
    #[getter]
    fn state_dim(&self) -> usize {
        8
    }

    #[getter]
    fn input_dim(&self) -> usize {
        2
    }

    /// The inertia matrix M(q_e), eq. (2), shape (2, 2).
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = fixed::<2>("q", q, false)?;
        matrix_to_numpy(py, &self.inner.mass_matrix(&q))
    }

    /// The Coriolis and centrifugal matrix C(q_e, q_e'), eq. (3), shape (2, 2).
    fn coriolis_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = fixed::<2>("q", q, false)?;
        let qd = fixed::<2>("qd", qd, false)?;
        matrix_to_numpy(py, &self.inner.coriolis_matrix(&q, &qd))
    }

    /// The gravity vector g(q_e), eq. (4), shape (2,).
    fn gravity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let q = fixed::<2>("q", q, false)?;
        Ok(svector_to_numpy(py, &self.inner.gravity(&q)))
    }

    /// The state derivative f(t, x, tau), eq. (1), shape (8,).
    #[pyo3(signature = (x, tau, t = 0.0))]
    fn derivative<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let x: SeaLegState = fixed::<8>("x", x, false)?;
        let tau: Vector2<f64> = fixed::<2>("tau", tau, false)?;
        let dx = self
            .inner
            .checked_derivative(t, &x, &tau)
            .map_err(crate::errors::to_pyerr)?;
        Ok(svector_to_numpy(py, &dx))
    }

    /// Total mechanical energy of a state (link and motor kinetic, spring, gravity).
    fn energy(&self, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x: SeaLegState = fixed::<8>("x", x, false)?;
        Ok(self.inner.energy(&x))
    }

    /// A state with links at (q, qd) and the springs deflected to hold them against gravity.
    #[pyo3(signature = (q, qd = None))]
    fn state_on<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let q = fixed::<2>("q", q, false)?;
        let qd = match qd {
            Some(v) => fixed::<2>("qd", v, false)?,
            None => Vector2::zeros(),
        };
        Ok(svector_to_numpy(py, &self.inner.state_on(&q, &qd)))
    }

    /// Spring torque K (q_m - q_e) for a state, shape (2,).
    fn spring_torque<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let x: SeaLegState = fixed::<8>("x", x, false)?;
        Ok(svector_to_numpy(py, &self.inner.spring_torque(&x)))
    }

    fn __repr__(&self) -> String {
        let p = self.inner.params();
        format!(
            "SeaLeg(m1={}, m2={}, k=({}, {}), human={})",
            p.m1,
            p.m2,
            p.k[0],
            p.k[1],
            if p.human.is_some() { "True" } else { "None" }
        )
    }
}
