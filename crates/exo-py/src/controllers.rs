//! `exoctl.controllers`: the five laws of paper 001, one pyclass each, written once by
//! [`law_class!`] (struct, constructor, gains, `paper()`, `step`, `reset`, ...). A constructor's
//! keywords go into the core's `papers::p001::LawSettings` (its defaults) through one table per
//! law (its gains) and the [`shared`] table, and `BuildLaw::build` applies the rules. The
//! classes are registered with the core's registry names (`papers::p001::LawKind`) as
//! `_core.LAWS`, which `controllers.ALL` reads. Users' docs: `_core.pyi`.

use exo_core::control::{
    sampled, BacksteppingSuperTwisting, BacksteppingSuperTwistingGains, Controller, CtSmc,
    CtSmcGains, CtSuperTwisting, CtSuperTwistingGains, MotorReference, PdGravity, PdGravityGains,
    Pid, PidGains, Sampled, CASCADE_STATES,
};
use exo_core::papers::p001::{
    feedforward_from_name, realisation_label, realisation_settings, BuildLaw, Law, LawKind,
    LawSettings,
};
use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    core_err, fixed, getters, int_arg, keyword, keyword_pair, keyword_set, keywords_dict, optional,
    real, scalar, set_keywords, svector_to_numpy, text, value_err, Arg, Keyword,
};
use crate::reference::joint_sample;
use crate::sea_leg::PySeaLeg;

type Table<G> = [Keyword<LawSettings<G>>];

/// The settings the laws share, in the constructors' order: PID takes the first, PD+G the
/// first two, CT-SMC the first six, the super-twisting laws all eight.
fn shared<G>() -> [Keyword<LawSettings<G>>; 8] {
    [
        keyword!("tau_max": tau_max = scalar),
        keyword_set!("model": model = model_arg),
        keyword_set!("motor_reference": motor_reference = |n, v| optional(n, v, text)),
        keyword!("reference_order": reference_order = |n, v| optional(n, v, order_arg)),
        keyword!("bandwidth": bandwidth = |n, v| optional(n, v, real)),
        keyword!("lipschitz": lipschitz = |n, v| optional(n, v, real)),
        keyword_set!("discretisation": discretisation = text),
        keyword!("period": period = |n, v| optional(n, v, real)),
    ]
}

fn model_arg(name: &str, v: Arg<'_, '_>) -> PyResult<exo_core::model::SeaLeg> {
    let model = v.extract::<PySeaLeg>().map(|m| m.inner);
    model.map_err(|_| PyTypeError::new_err(format!("{name}: expected an exoctl.SeaLeg")))
}

/// An order: any integer (below 1 the core refuses it, naming the argument).
fn order_arg(name: &str, v: Arg<'_, '_>) -> PyResult<i64> {
    int_arg(name, v).map(|i| i.clamp(-1, 1 << 40) as i64)
}

/// CT-SMC's boundary layer: one for both joints, shown as a pair like every gain (so a pair of
/// equal values is accepted too: `gains` round-trips into the constructor).
const PHI: Keyword<LawSettings<CtSmcGains>> = Keyword {
    name: "phi",
    get: |s, py| Ok(svector_to_numpy(py, &Vector2::repeat(s.gains.phi)).into_any()),
    set: |s, n, v| {
        let phi = fixed::<2>(n, v, true)?;
        if phi[0] != phi[1] {
            return Err(value_err(
                n,
                "one boundary layer for both joints (equal values)",
            ));
        }
        s.gains.phi = phi[0];
        Ok(())
    },
};

/// CT-STSMC's settings beside its gains (not shown in `gains`).
const ST_EXTRA: [Keyword<LawSettings<CtSuperTwistingGains>>; 2] = [
    keyword!("sqrt_floor": gains.sqrt_floor = scalar),
    keyword_set!("feedforward": gains.feedforward = |n, v| {
        feedforward_from_name(&text(n, v)?).map_err(core_err)
    }),
];

/// How a cascaded law realises ``q_m^des'`` and ``q_m^des''`` (docs: `_core.pyi`).
#[pyclass(name = "MotorReference", module = "exoctl._core", frozen, get_all, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMotorReference {
    kind: &'static str,
    order: Option<usize>,
    bandwidth: Option<f64>,
    lipschitz: Option<f64>,
}

impl From<MotorReference> for PyMotorReference {
    fn from(r: MotorReference) -> Self {
        let (order, bandwidth, lipschitz) = realisation_settings(&r);
        let kind = r.kind();
        Self {
            kind,
            order,
            bandwidth,
            lipschitz,
        }
    }
}

#[pymethods]
impl PyMotorReference {
    fn __repr__(&self) -> String {
        format!(
            "MotorReference(kind={:?}, order={:?}, bandwidth={:?}, lipschitz={:?})",
            self.kind, self.order, self.bandwidth, self.lipschitz
        )
    }
}

/// The getters of a cascaded law's realisation (docs: `_core.pyi`).
macro_rules! realisation_methods {
    ($py:ident) => {
        getters!($py {
            motor_reference = |c, _py| PyMotorReference::from(c.law().realisation());
            realisation = |c, _py| realisation_label(&c.law().realisation(), c.law().discretisation());
            discretisation = |c, _py| c.law().discretisation().kind();
        });
    };
}

/// One law's pyclass: `$py` wraps `Sampled<$law, $nc>` as Python's `$name`, built from
/// `LawSettings::new($base)`; its positional arguments `$req` (the first gains), its `gains`
/// table (the `gains` getter and `repr`), then `extra` keywords and the first `$shared` of
/// [`shared`]. Docs: `_core.pyi`.
macro_rules! law_class {
    ($(#[$doc:meta])* $py:ident($name:tt, $law:ty, $nc:expr, $base:expr, ($($req:ident),*))
     gains [$($gain:expr),* $(,)?] extra $extra:expr, shared $shared:literal) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "exoctl._core", from_py_object)]
        #[derive(Clone)]
        pub struct $py {
            pub inner: Sampled<$law, $nc>,
        }

        impl $py {
            const GAINS: &'static Table<<$law as BuildLaw>::Gains> = &[$($gain),*];

            fn settings(&self) -> LawSettings<<$law as BuildLaw>::Gains> {
                LawSettings::new(*self.inner.law().gains())
            }
        }

        #[pymethods]
        impl $py {
            #[new]
            #[pyo3(signature = ($($req,)* **kwargs))]
            fn new($($req: Arg<'_, '_>,)* kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                let mut s = LawSettings::new($base);
                let req: &[Arg<'_, '_>] = &[$($req),*];
                for (k, v) in Self::GAINS.iter().zip(req) {
                    (k.set)(&mut s, k.name, v)?;
                }
                let extra: &Table<<$law as BuildLaw>::Gains> = &$extra;
                let table: Vec<_> = Self::GAINS.iter().chain(extra)
                    .chain(shared()[..$shared].iter())
                    .map(|k| Keyword { name: k.name, get: k.get, set: k.set })
                    .collect();
                set_keywords(&mut s, kwargs, &table, concat!($name, " argument"), true)?;
                let law = <$law as BuildLaw>::build(&s).map_err(core_err)?;
                Ok(Self { inner: sampled(law) })
            }

            #[staticmethod]
            fn paper() -> Self {
                Self { inner: sampled(<$law>::paper()) }
            }


            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: f64,
                y: Arg<'_, 'py>,
                reference: Arg<'_, 'py>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                if !t.is_finite() {
                    return Err(value_err("t", "must be finite"));
                }
                let y = fixed::<8>("y", y, false)?;
                let r = joint_sample(reference)?;
                Ok(svector_to_numpy(py, &self.inner.step(t, &y, &r)))
            }

            fn reset(&mut self) {
                self.inner.reset();
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let s = self.settings();
                let body = Self::GAINS.iter().map(|k| {
                    let v: Vec<f64> = (k.get)(&s, py)?.extract()?;
                    Ok(format!("{}=[{}, {}]", k.name, v[0], v[1]))
                });
                Ok(format!("{}({})", $name, body.collect::<PyResult<Vec<_>>>()?.join(", ")))
            }
        }

        getters!($py {
            gains = |c, py| keywords_dict(py, &LawSettings::new(*c.law().gains()), Self::GAINS)?;
            tau_max = |c, py| svector_to_numpy(py, c.law().tau_max());
            state = |c, py| PyArray1::from_slice(py, c.state().as_slice());
            step_status = |c, _py| if c.last_step_held() { "held" } else { "ok" };
            held_steps = |c, _py| c.held_steps();
        });
    };
}

law_class! {
    /// PD with gravity compensation, paper 001 eq. (5).
    PyPdGravity("PdGravity", PdGravity, 0, PdGravityGains {
        kp: Vector2::zeros(), kd: Vector2::zeros(), motor_damping: Vector2::zeros()
    }, (kp, kd))
    gains [
        keyword_pair!("kp": gains.kp), keyword_pair!("kd": gains.kd),
        keyword_pair!("motor_damping": gains.motor_damping),
    ] extra [], shared 2
}
getters!(PyPdGravity {
    kp = |c, py| svector_to_numpy(py, &c.law().gains().kp);
    kd = |c, py| svector_to_numpy(py, &c.law().gains().kd);
    motor_damping = |c, py| svector_to_numpy(py, &c.law().gains().motor_damping);
    model = |c, _py| PySeaLeg { inner: *c.law().model() };
});

law_class! {
    /// PID, paper 001 eq. (11)-(12), conditional-integration anti-windup.
    PyPid("Pid", Pid, 2, PidGains {
        kp: Vector2::zeros(), ki: Vector2::zeros(), kd: Vector2::zeros()
    }, (kp, ki, kd))
    gains [keyword_pair!("kp": gains.kp), keyword_pair!("ki": gains.ki), keyword_pair!("kd": gains.kd)]
    extra [], shared 1
}

law_class! {
    /// Computed-torque sliding mode control, paper 001 eq. (17)-(26).
    PyCtSmc("CtSmc", CtSmc, CASCADE_STATES, CtSmcGains::paper(), ())
    gains [
        keyword_pair!("k": gains.k), keyword_pair!("lambda_": gains.lambda),
        keyword_pair!("kp_motor": gains.motor.kp), keyword_pair!("kv_motor": gains.motor.kv), PHI,
    ] extra [], shared 6
}
realisation_methods!(PyCtSmc);

law_class! {
    /// Computed-torque super-twisting sliding mode control, paper 001 eq. (27)-(33).
    PyCtSuperTwisting("CtSuperTwisting", CtSuperTwisting, CASCADE_STATES,
        CtSuperTwistingGains::paper(), ())
    gains [
        keyword_pair!("k1": gains.k1), keyword_pair!("k2": gains.k2),
        keyword_pair!("lambda_": gains.lambda), keyword_pair!("kp_motor": gains.motor.kp),
        keyword_pair!("kv_motor": gains.motor.kv),
    ] extra ST_EXTRA, shared 8
}
realisation_methods!(PyCtSuperTwisting);

law_class! {
    /// Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49).
    PyBacksteppingSuperTwisting("BacksteppingSuperTwisting", BacksteppingSuperTwisting,
        CASCADE_STATES, BacksteppingSuperTwistingGains::paper(), ())
    gains [
        keyword_pair!("kd": gains.kd), keyword_pair!("lambda_": gains.lambda),
        keyword_pair!("k1": gains.k1), keyword_pair!("k2": gains.k2),
    ] extra [], shared 8
}
realisation_methods!(PyBacksteppingSuperTwisting);

/// The registry: the law of a controller object (one dispatch per run, outside the loop),
/// and `register`, which adds the five classes, `MotorReference`, `LAWS` (the
/// `(registry name, class)` pairs in the order of `LawKind::ALL`) and `CASCADE_LAWS`.
macro_rules! registry {
    ($($kind:ident => $py:ident),* $(,)?) => {
        /// The registry law of a controller object.
        pub fn law_of(obj: &Bound<'_, PyAny>) -> PyResult<Law> {
            $(if let Ok(c) = obj.extract::<$py>() {
                return Ok(Law::$kind(*c.inner.law()));
            })*
            Err(PyTypeError::new_err("controller: expected a controller from exoctl.controllers"))
        }

        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            m.add_class::<PyMotorReference>()?;
            $(m.add_class::<$py>()?;)*
            let class = |kind: LawKind| match kind {
                $(LawKind::$kind => m.py().get_type::<$py>(),)*
            };
            let laws: Vec<_> = LawKind::ALL.into_iter().map(|k| (k.name(), class(k))).collect();
            m.add("LAWS", laws)?;
            let cascades = LawKind::ALL.into_iter().filter(|k| k.is_cascade()).map(class);
            m.add("CASCADE_LAWS", cascades.collect::<Vec<_>>())
        }
    };
}

registry! {
    PdGravity => PyPdGravity,
    Pid => PyPid,
    CtSmc => PyCtSmc,
    CtSuperTwisting => PyCtSuperTwisting,
    Backstepping => PyBacksteppingSuperTwisting,
}
