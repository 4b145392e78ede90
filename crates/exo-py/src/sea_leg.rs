//! `exoctl.SeaLeg`: paper 001's leg with series elastic actuators, and its parameter sets
//! (`SeaLegParams`, `HumanSegments`) as keyword tables on the core's structs. Users' docs:
//! `_core.pyi`.

use exo_core::model::{HumanSegments, Plant, SeaLeg, SeaLegParams};
use exo_core::papers::p001::plant::{check_plausible, describe, preset};
use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::convert::{
    array_methods, broadcast, core_err, exact, getters, given, keywords, keywords_into, scalar,
    set_keywords, svector_to_numpy, value_err, Arg, Keyword,
};

/// A `[hip, knee]` pair shown as a `(hip, knee)` tuple.
fn pair(v: Vector2<f64>) -> (f64, f64) {
    (v[0], v[1])
}

/// A frozen parameter class over core struct `$core`, from ONE [`keywords!`] table of its
/// fields (`TABLE`, in runs): the attributes, the mapping protocol (`keys`, `[name]`,
/// `**params`) and the keyword overrides of the constructor.
macro_rules! param_class {
    ($(#[$doc:meta])* $py:ident($name:tt) for $core:ident {
        $([$($f:ident),+] = $conv:expr $(, shown $shown:expr)?;)+
    }) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "exoctl._core", frozen)]
        #[derive(Clone)]
        pub struct $py {
            inner: $core,
        }

        impl $py {
            const TABLE: &'static [Keyword<$core>] =
                &keywords![$([$($f),+] = $conv $(, shown $shown)?;)+];
        }

        #[pymethods]
        impl $py {
            $($(#[getter]
            fn $f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                self.__getitem__(py, stringify!($f))
            })+)+

            fn keys(&self) -> Vec<&'static str> {
                Self::TABLE.iter().map(|k| k.name).collect()
            }

            fn values<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyAny>>> {
                Self::TABLE.iter().map(|k| (k.get)(&self.inner, py)).collect()
            }

            fn items<'py>(&self, py: Python<'py>) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
                Self::TABLE.iter().map(|k| Ok((k.name, (k.get)(&self.inner, py)?))).collect()
            }

            fn __getitem__<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
                let k = Self::TABLE.iter().find(|k| k.name == key);
                let k = k.ok_or_else(|| PyKeyError::new_err(key.to_string()))?;
                (k.get)(&self.inner, py)
            }

            fn __contains__(&self, key: Arg<'_, '_>) -> bool {
                let key = key.extract::<String>();
                key.is_ok_and(|key| Self::TABLE.iter().any(|k| k.name == key))
            }

            fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                PyList::new(py, self.keys())?.try_iter().map(Bound::into_any)
            }

            fn __len__(&self) -> usize {
                Self::TABLE.len()
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let items: PyResult<Vec<String>> = Self::TABLE
                    .iter()
                    .map(|k| Ok(format!("{}={}", k.name, (k.get)(&self.inner, py)?.repr()?)))
                    .collect();
                Ok(format!("{}({})", $name, items?.join(", ")))
            }
        }
    };
}

param_class! {
    /// The human's segment parameters of `SeaLeg(human=...)` (Table 3, De Leva geometry).
    PyHumanSegments("HumanSegments") for HumanSegments {
        [thigh_mass, shank_mass, foot_mass, thigh_com_fraction, thigh_gyration_fraction,
         shank_com_fraction, shank_gyration_fraction, mass_scale] = scalar;
    }
}

param_class! {
    /// `SeaLeg.params`: Table 2's parameters (a mapping that `SeaLeg(**params)` accepts).
    PySeaLegParams("SeaLegParams") for SeaLegParams {
        [m1, m2, lc1, lc2, l1, l2, i1, i2] = scalar;
        [j, b, k] = broadcast::<2>, shown pair;
        [gravity] = scalar;
        [link_damping] = broadcast::<2>, shown pair;
        [tau_rated] = scalar;
        [human] = human_from, shown |h: Option<HumanSegments>| h.map(|inner| PyHumanSegments { inner });
    }
}
crate::convert::pyclass_to_python!(PyHumanSegments);

/// `human=`: None, a bool (Table 3's segments or none), a `HumanSegments` or a dict of them.
fn human_from(name: &str, obj: Arg<'_, '_>) -> PyResult<Option<HumanSegments>> {
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(flag) = obj.extract::<bool>() {
        return Ok(flag.then(HumanSegments::paper));
    }
    if let Ok(h) = obj.cast::<PyHumanSegments>() {
        return Ok(Some(h.get().inner));
    }
    if !obj.is_instance_of::<PyDict>() {
        let reason = format!("{name}: expected None, a bool, a HumanSegments or a dict of them");
        return Err(PyTypeError::new_err(reason));
    }
    keywords_into(
        name,
        obj,
        HumanSegments::paper(),
        PyHumanSegments::TABLE,
        false,
    )
    .map(Some)
}

/// The 2-DOF exoskeleton leg with series elastic actuators of paper 001, eq. (1)-(4).
#[pyclass(name = "SeaLeg", module = "exoctl._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PySeaLeg {
    pub inner: SeaLeg,
}
crate::convert::pyclass_to_python!(PySeaLeg, PySeaLegParams);

getters!(PySeaLeg |leg| {
    params: PySeaLegParams { inner: *leg.params() },
    state_dim: 8_usize,
    input_dim: 2_usize,
});

array_methods! { PySeaLeg {
    /// The inertia matrix M(q_e), eq. (2), shape (2, 2).
    fn mass_matrix(q: 2) = |leg| leg.mass_matrix(&q);
    /// The Coriolis and centrifugal matrix C(q_e, q_e'), eq. (3), shape (2, 2).
    fn coriolis_matrix(q: 2, qd: 2) = |leg| leg.coriolis_matrix(&q, &qd);
    /// The gravity vector g(q_e), eq. (4), shape (2,).
    fn gravity(q: 2) = |leg| leg.gravity(&q);
    /// Total mechanical energy of a state (link and motor kinetic, spring, gravity).
    fn energy(x: 8) = |leg| leg.energy(&x);
    /// Spring torque K (q_m - q_e) for a state, shape (2,).
    fn spring_torque(x: 8) = |leg| leg.spring_torque(&x);
    /// The state derivative f(t, x, tau), eq. (1), shape (8,).
    fn derivative(x: 8, tau: 2; t = 0.0) = |leg| leg.checked_derivative(t, &x, &tau).map_err(core_err)?;
    ;;
    #[new]
    #[pyo3(signature = (unchecked = false, **overrides))]
    fn new(unchecked: bool, overrides: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut params = SeaLegParams::paper();
        let table = PySeaLegParams::TABLE;
        set_keywords(&mut params, overrides, table, "SeaLeg parameter", false)?;
        if !unchecked {
            check_plausible(&params).map_err(|(name, reason)| value_err(name, reason))?;
        }
        Ok(Self {
            inner: SeaLeg::new(params).map_err(core_err)?,
        })
    }

    #[staticmethod]
    #[pyo3(signature = (human = false))]
    fn paper(human: bool) -> Self {
        Self {
            inner: preset(human),
        }
    }

    /// A state with links at (q, qd) and the springs deflected to hold them against gravity.
    #[pyo3(signature = (q, qd = None))]
    fn state_on<'py>(
        &self,
        py: Python<'py>,
        q: Arg<'_, 'py>,
        qd: Option<Arg<'_, 'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = exact::<2>("q", q)?;
        let qd = given("qd", qd, exact::<2>)?.unwrap_or_default();
        Ok(svector_to_numpy(py, &self.inner.state_on(&q, &qd)))
    }

    fn __repr__(&self) -> String {
        describe(self.inner.params())
    }
}}
