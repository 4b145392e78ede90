//! The one mapping from core errors to Python exceptions.
//!
//! Every [`ExoError`] variant has its own exception class, so that a caller can catch exactly
//! what it can handle. The argument errors derive from `InvalidArgumentError` (itself a
//! `ValueError`); a solver failure is a `RuntimeError`; an interrupted run re-raises
//! `KeyboardInterrupt`. A keyword no table knows raises `UnknownKeywordError`, which is both an
//! `InvalidArgumentError` and a `TypeError` (Python's own class for an unexpected keyword
//! argument), so that either `except` catches it. Bindings return [`BindResult`], so `?` works on core results and on
//! PyO3 results alike, and the mapping below is the only place an `ExoError` becomes a `PyErr`.

use exo_core::ExoError;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    _core,
    InvalidArgumentError,
    PyValueError,
    "An argument has a value the library cannot accept (names the argument)."
);
pyo3::create_exception!(
    _core,
    ShapeError,
    InvalidArgumentError,
    "An array argument has the wrong length or shape."
);
pyo3::create_exception!(
    _core,
    NonFiniteError,
    InvalidArgumentError,
    "A numeric argument holds NaN or an infinity."
);
pyo3::create_exception!(
    _core,
    OutOfRangeError,
    InvalidArgumentError,
    "A number lies outside its admissible interval."
);
pyo3::create_exception!(
    _core,
    TooLargeError,
    OutOfRangeError,
    "A call would allocate or loop over more than the limits allow (see exoctl.set_limits)."
);
pyo3::create_exception!(
    _core,
    SolverError,
    PyRuntimeError,
    "A numerical solver refused or failed a problem that passed the argument checks."
);

/// `UnknownKeywordError(InvalidArgumentError, TypeError)`, made once per interpreter
/// (`create_exception!` takes one base class; this one has two).
fn unknown_keyword_type(py: Python<'_>) -> PyResult<&Bound<'_, PyType>> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    TYPE.get_or_try_init(py, || {
        let bases = [
            py.get_type::<InvalidArgumentError>(),
            py.get_type::<PyTypeError>(),
        ];
        let namespace = PyDict::new(py);
        namespace.set_item("__module__", "exoctl._core")?;
        namespace.set_item(
            "__doc__",
            "A keyword argument or setting name that the call does not know (names it and \
             lists the known ones); both an InvalidArgumentError and a TypeError.",
        )?;
        let args = ("UnknownKeywordError", PyTuple::new(py, bases)?, namespace);
        let t = py.get_type::<PyType>().call1(args)?.cast_into::<PyType>()?;
        Ok(t.unbind())
    })
    .map(|t| t.bind(py))
}

/// An `UnknownKeywordError` with `message`.
pub fn unknown_keyword(py: Python<'_>, message: String) -> PyErr {
    match unknown_keyword_type(py) {
        Ok(t) => PyErr::from_type(t.clone(), message),
        Err(e) => e,
    }
}

/// Core argument names that Python spells otherwise (`lambda` is a Python keyword: the
/// bindings take `lambda_`), so that an error names the argument the caller passed.
const PYTHON_SPELLING: [(&str, &str); 1] = [("lambda:", "lambda_:")];

/// The Python exception of a core error.
pub fn to_pyerr(e: ExoError) -> PyErr {
    let mut message = e.to_string();
    for (core, python) in PYTHON_SPELLING {
        if let Some(rest) = message.strip_prefix(core) {
            message = format!("{python}{rest}");
        }
    }
    match e {
        ExoError::InvalidArgument { .. } => InvalidArgumentError::new_err(message),
        ExoError::ShapeMismatch { .. } => ShapeError::new_err(message),
        ExoError::NonFinite { .. } => NonFiniteError::new_err(message),
        ExoError::OutOfRange { .. } => OutOfRangeError::new_err(message),
        ExoError::TooLarge { .. } => TooLargeError::new_err(message),
        ExoError::SolverFailed { .. } => SolverError::new_err(message),
        ExoError::Interrupted => PyKeyboardInterrupt::new_err(message),
    }
}

/// An error on its way to Python: a core error (mapped by [`to_pyerr`]) or one PyO3 raised.
#[derive(Debug)]
pub enum BindError {
    /// A core operation failed.
    Core(ExoError),
    /// A conversion or a Python call failed.
    Py(PyErr),
}

impl From<ExoError> for BindError {
    fn from(e: ExoError) -> Self {
        Self::Core(e)
    }
}

impl From<PyErr> for BindError {
    fn from(e: PyErr) -> Self {
        Self::Py(e)
    }
}

impl From<BindError> for PyErr {
    fn from(e: BindError) -> Self {
        match e {
            BindError::Core(e) => to_pyerr(e),
            BindError::Py(e) => e,
        }
    }
}

/// What a binding returns: `?` converts core and PyO3 errors alike.
pub type BindResult<T> = Result<T, BindError>;

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    macro_rules! add {
        ($($e:ident),*) => {$(m.add(stringify!($e), py.get_type::<$e>())?;)*};
    }
    add!(
        InvalidArgumentError,
        ShapeError,
        NonFiniteError,
        OutOfRangeError,
        TooLargeError,
        SolverError
    );
    m.add("UnknownKeywordError", unknown_keyword_type(py)?)
}
