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
    feedforward_from_name, one_boundary_layer, realisation_label, realisation_settings, BuildLaw,
    Law, LawKind, LawSettings,
};
use nalgebra::Vector2;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{
    broadcast, core_err, exact, getters, int_arg, keywords, keywords_dict, optional, out_arg, real,
    repr_of, scalar, set_keywords, text, vector_out, Arg, Keyword, OptArg,
};
use crate::reference::joint_rows;
use crate::sea_leg::PySeaLeg;

type Table<G> = [Keyword<LawSettings<G>>];

/// The settings the laws share, in the constructors' order: PID takes the first, PD+G the
/// first two, CT-SMC the first six, the super-twisting laws all eight.
fn shared<G>() -> [Keyword<LawSettings<G>>; 8] {
    keywords![
        "tau_max": tau_max = scalar;
        "model": model = |n, v: Arg<'_, '_>| v.extract::<PySeaLeg>().map(|m| m.inner)
            .map_err(|_| PyTypeError::new_err(format!("{n}: expected an exoctl.SeaLeg"))), write_only;
        "motor_reference": motor_reference = |n, v| optional(n, v, text), write_only;
        // Any integer (below 1 the core refuses it, naming the argument).
        "reference_order": reference_order = |n, v| optional(n, v, |n, v| {
            Ok(int_arg(n, v)?.clamp(-1, 1 << 40) as i64)
        });
        "bandwidth": bandwidth = |n, v| optional(n, v, real);
        "lipschitz": lipschitz = |n, v| optional(n, v, real);
        "discretisation": discretisation = text, write_only;
        "period": period = |n, v| optional(n, v, real);
    ]
}

/// CT-SMC's boundary layer, a pair of equal values (the core's `one_boundary_layer`).
const PHI: [Keyword<LawSettings<CtSmcGains>>; 1] = keywords![
    "phi": gains.phi = |n, v| one_boundary_layer(broadcast::<2>(n, v)?).map_err(core_err),
        shown Vector2::repeat;
];

/// CT-STSMC's settings beside its gains (not shown in `gains`).
const ST_EXTRA: [Keyword<LawSettings<CtSuperTwistingGains>>; 2] = keywords![
    "sqrt_floor": gains.sqrt_floor = scalar;
    "feedforward": gains.feedforward = |n, v| {
        feedforward_from_name(&text(n, v)?).map_err(core_err)
    }, write_only;
];

/// How a cascaded law realises ``q_m^des'`` and ``q_m^des''`` (docs: `_core.pyi`).
#[pyclass(name = "MotorReference", module = "exoctl._core", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyMotorReference {
    pub(crate) inner: MotorReference,
}
crate::convert::pyclass_to_python!(PyMotorReference);

getters!(PyMotorReference |r| {
    kind: r.kind(),
    order: realisation_settings(r).0,
    bandwidth: realisation_settings(r).1,
    lipschitz: realisation_settings(r).2,
});

repr_of!(
    PyMotorReference,
    "MotorReference",
    [kind, order, bandwidth, lipschitz]
);

/// The getters of a cascaded law's realisation (docs: `_core.pyi`).
macro_rules! realisation_methods {
    ($py:ident) => {
        getters!($py |c| {
            motor_reference: PyMotorReference { inner: c.law().realisation() },
            realisation: realisation_label(&c.law().realisation(), c.law().discretisation()),
            discretisation: c.law().discretisation().kind(),
        });
    };
}

/// One law's pyclass: `$py` wraps `Sampled<$law, $nc>` as Python's `$name`, built from
/// `LawSettings::new($base)`; its positional arguments `$req` (the first gains), its `gains`
/// table (the `gains` getter and `repr`), then `extra` keywords and the first `$shared` of
/// [`shared`]. Docs: `_core.pyi`.
macro_rules! law_class {
    ($(#[$doc:meta])* $py:ident($name:tt, $law:ty, $nc:expr, $base:expr, ($($req:ident),*))
     gains [$($g:literal: $($gf:ident).+),+ $(, use $k:expr)? $(,)?] extra $extra:expr, shared $shared:literal) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "exoctl._core", from_py_object)]
        #[derive(Clone)]
        pub struct $py {
            pub inner: Sampled<$law, $nc>,
        }

        impl $py {
            const GAINS: &'static Table<<$law as BuildLaw>::Gains> = &keywords![
            $($g: $($gf).+ = broadcast::<2>;)+ $(use $k;)?
        ];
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
                    .copied()
                    .collect();
                set_keywords(&mut s, kwargs, &table, concat!($name, " argument"), true)?;
                let law = <$law as BuildLaw>::build(&s).map_err(core_err)?;
                Ok(Self { inner: sampled(law) })
            }

            #[staticmethod]
            fn paper() -> Self {
                Self { inner: sampled(<$law>::paper()) }
            }


            #[pyo3(signature = (t, y, reference, *, out = None))]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                t: Arg<'_, 'py>,
                y: Arg<'_, 'py>,
                reference: Arg<'_, 'py>,
                out: OptArg<'_, 'py>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let t = scalar("t", t)?;
                let y = exact::<8>("y", y)?;
                let r = joint_rows::<2>(reference)?;
                let out = out_arg::<2>(out)?;
                vector_out(py, &self.inner.step(t, &y, &r), out)
            }

            fn reset(&mut self) {
                self.inner.reset();
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let s = LawSettings::new(*self.inner.law().gains());
                let body = Self::GAINS.iter().map(|k| {
                    let v: Vec<f64> = (k.get)(&s, py)?.extract()?;
                    Ok(format!("{}=[{}, {}]", k.name, v[0], v[1]))
                });
                Ok(format!("{}({})", $name, body.collect::<PyResult<Vec<_>>>()?.join(", ")))
            }
        }

        getters!($py |c, py| {
            gains: keywords_dict(py, &LawSettings::new(*c.law().gains()), Self::GAINS)?,
            tau_max: *c.law().tau_max(),
            state: c.state().as_slice().to_vec(),
            step_status: if c.last_step_held() { "held" } else { "ok" },
            held_steps: c.held_steps(),
        });
    };
}

law_class! {
    /// PD with gravity compensation, paper 001 eq. (5).
    PyPdGravity("PdGravity", PdGravity, 0, PdGravityGains {
        kp: Vector2::zeros(), kd: Vector2::zeros(), motor_damping: Vector2::zeros()
    }, (kp, kd))
    gains [
        "kp": gains.kp, "kd": gains.kd,
        "motor_damping": gains.motor_damping,
    ] extra [], shared 2
}
getters!(PyPdGravity |c| {
    kp: c.law().gains().kp,
    kd: c.law().gains().kd,
    motor_damping: c.law().gains().motor_damping,
    model: PySeaLeg { inner: *c.law().model() },
});

law_class! {
    /// PID, paper 001 eq. (11)-(12), conditional-integration anti-windup.
    PyPid("Pid", Pid, 2, PidGains {
        kp: Vector2::zeros(), ki: Vector2::zeros(), kd: Vector2::zeros()
    }, (kp, ki, kd))
    gains ["kp": gains.kp, "ki": gains.ki, "kd": gains.kd]
    extra [], shared 1
}

law_class! {
    /// Computed-torque sliding mode control, paper 001 eq. (17)-(26).
    PyCtSmc("CtSmc", CtSmc, CASCADE_STATES, CtSmcGains::paper(), ())
    gains [
        "k": gains.k, "lambda_": gains.lambda,
        "kp_motor": gains.motor.kp, "kv_motor": gains.motor.kv, use PHI[0],
    ] extra [], shared 6
}
realisation_methods!(PyCtSmc);

law_class! {
    /// Computed-torque super-twisting sliding mode control, paper 001 eq. (27)-(33).
    PyCtSuperTwisting("CtSuperTwisting", CtSuperTwisting, CASCADE_STATES,
        CtSuperTwistingGains::paper(), ())
    gains [
        "k1": gains.k1, "k2": gains.k2,
        "lambda_": gains.lambda, "kp_motor": gains.motor.kp,
        "kv_motor": gains.motor.kv,
    ] extra ST_EXTRA, shared 8
}
realisation_methods!(PyCtSuperTwisting);

law_class! {
    /// Backstepping with a super-twisting motor loop, paper 001 eq. (34)-(49).
    PyBacksteppingSuperTwisting("BacksteppingSuperTwisting", BacksteppingSuperTwisting,
        CASCADE_STATES, BacksteppingSuperTwistingGains::paper(), ())
    gains [
        "kd": gains.kd, "lambda_": gains.lambda,
        "k1": gains.k1, "k2": gains.k2,
    ] extra [], shared 8
}
realisation_methods!(PyBacksteppingSuperTwisting);

/// The registry: `law_of` (one dispatch per run, outside the loop) and `register` (the classes,
/// `LAWS`: `(registry name, class)` in `LawKind::ALL`'s order, and `CASCADE_LAWS`).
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
