//! Conversions between Python objects and core values, with the boundary's checks.
//!
//! Every function names the argument it checks, so that a `ValueError`/`TypeError` tells the
//! caller which argument was wrong. Array-likes are accepted (lists, tuples, numpy arrays of
//! any numeric dtype and any strides); nothing here can panic on a bad shape.
//!
//! The pieces every wing's bindings share: one conversion per value kind (`scalar`, `real`,
//! `exact`/`broadcast` for fixed sizes, `vector`, `matrix`, `flag`, `text`, counts, `given`
//! and `optional` for omitted ones), one way out ([`ToPython`]), [`Keyword`] tables written by
//! the one `keywords!` macro (a settings struct's keywords written once, for its setter and
//! for its `params()` dict: [`set_keywords`], [`take_keywords`], [`set_entries`],
//! [`keywords_dict`]), `getters!` (properties), `repr_of!`, `array_methods!` (methods that
//! convert fixed-size array arguments and return a fixed-size result), `result_class!`,
//! `named_enum!` and `add_to_module!`.

use exo_core::ExoError;
use nalgebra::SVector;
use numpy::{
    AllowTypeChange, Ix1, PyArray, PyArray1, PyArrayLike1, PyArrayLike2, PyArrayMethods,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyDictMethods};

pub use crate::errors::InvalidArgumentError;
use crate::errors::{NonFiniteError, OutOfRangeError, ShapeError};

/// A Python argument (any object; the conversions below check it and name it).
pub type Arg<'a, 'py> = &'a Bound<'py, PyAny>;
/// An optional Python argument (`None` when omitted or `None`).
pub type OptArg<'a, 'py> = Option<&'a Bound<'py, PyAny>>;

/// Maps a core error to its Python exception ([`crate::errors::to_pyerr`], the one mapping).
pub fn core_err(e: ExoError) -> PyErr {
    crate::errors::to_pyerr(e)
}

/// An integer argument (a Python `int` or numpy integer, not a bool), as `i128` so that any
/// value a caller can pass is compared, never wrapped: out-of-range values are the caller's
/// range checks' business, and they raise `ValueError` naming `name` (not `OverflowError`).
pub fn int_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<i128> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_err(name, "an integer, got bool"));
    }
    let index = obj
        .call_method0("__index__")
        .map_err(|_| type_err(name, "an integer"))?;
    index.extract::<i128>().map_err(|_| {
        range_err(
            name,
            "is out of range (far larger than any admissible value)",
        )
    })
}

/// A count argument in `[min, max]`, `ValueError` naming `name` otherwise.
pub fn count_arg(name: &str, obj: &Bound<'_, PyAny>, min: i128, max: i128) -> PyResult<usize> {
    let v = int_arg(name, obj)?;
    if v < min || v > max {
        return Err(range_err(
            name,
            format!("must be an integer in [{min}, {max}], got {v}"),
        ));
    }
    usize::try_from(v).map_err(|_| value_err(name, "does not fit this machine's word size"))
}

/// `ValueError` naming `name`.
pub fn value_err(name: &str, reason: impl std::fmt::Display) -> PyErr {
    InvalidArgumentError::new_err(format!("{name}: {reason}"))
}

/// `TypeError` naming `name`: "`name`: expected `what`".
pub fn type_err(name: &str, what: impl std::fmt::Display) -> PyErr {
    PyTypeError::new_err(format!("{name}: expected {what}"))
}

/// `OutOfRangeError` (a `ValueError`) naming `name`: a number outside its interval.
pub fn range_err(name: &str, reason: impl std::fmt::Display) -> PyErr {
    OutOfRangeError::new_err(format!("{name}: {reason}"))
}

/// `ShapeError` (a `ValueError`) naming `name`: an array of the wrong shape.
pub fn shape_err(name: &str, reason: impl std::fmt::Display) -> PyErr {
    ShapeError::new_err(format!("{name}: {reason}"))
}

/// `NonFiniteError` naming `name` unless every value is finite.
pub fn check_finite(name: &str, values: &[f64]) -> PyResult<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(NonFiniteError::new_err(format!(
            "{name}: must be finite (no NaN or infinity)"
        )))
    }
}

/// A float, complex numbers refused (what [`scalar`] and [`real`] share).
fn real_number(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    refuse_complex(name, obj)?;
    obj.extract().map_err(|_| type_err(name, "a real number"))
}

/// A finite float.
pub fn scalar(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let v = real_number(name, obj)?;
    check_finite(name, &[v])?;
    Ok(v)
}

/// A finite, strictly positive float.
pub fn positive(name: &str, v: f64) -> PyResult<f64> {
    check_finite(name, &[v])?;
    if v <= 0.0 {
        return Err(range_err(name, "must be strictly positive"));
    }
    Ok(v)
}

/// `TypeError` naming `name` when `obj` holds complex numbers: converting them to float would
/// silently drop the imaginary part.
pub fn refuse_complex(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<()> {
    // A float (numpy's float64 is one) or an int is real: answered without the attribute
    // lookups below, whose failure on a float (no `dtype`) costs an exception.
    if obj.is_instance_of::<pyo3::types::PyFloat>() || obj.is_instance_of::<pyo3::types::PyInt>() {
        return Ok(());
    }
    let complex = if obj.is_instance_of::<pyo3::types::PyComplex>() {
        true
    } else if let Ok(kind) = obj.getattr("dtype").and_then(|d| d.getattr("kind")) {
        kind.extract::<String>().is_ok_and(|k| k == "c")
    } else if obj.is_instance_of::<pyo3::types::PyList>()
        || obj.is_instance_of::<pyo3::types::PyTuple>()
    {
        let py = obj.py();
        let np = py.import("numpy")?;
        np.call_method1("iscomplexobj", (obj,))
            .and_then(|v| v.extract::<bool>())
            .unwrap_or(false)
    } else {
        false
    };
    if complex {
        return Err(type_err(
            name,
            "real numbers, got complex (pass the real part explicitly)",
        ));
    }
    Ok(())
}

/// A finite 1-D array-like of any length, copied into a `Vec`.
pub fn vector(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    refuse_complex(name, obj)?;
    let arr: PyArrayLike1<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|_| type_err(name, "a 1-D array of real numbers"))?;
    let v: Vec<f64> = arr.as_array().iter().copied().collect();
    check_finite(name, &v)?;
    Ok(v)
}

/// The values of `obj` in row-major order and its shape, read in place, when it is a
/// C-contiguous, aligned numpy array of float64 with `D`'s number of dimensions; `None` for
/// any other object (the general conversions then take it, with their checks and errors).
/// The device loop's fast path: no copy into a temporary, no borrow bookkeeping.
pub fn f64_array<'a, D: numpy::ndarray::Dimension + 'static>(
    obj: &'a Bound<'_, PyAny>,
) -> Option<(&'a [f64], &'a [usize])> {
    let arr = obj.cast::<PyArray<f64, D>>().ok()?;
    if !arr.is_c_contiguous() {
        return None;
    }
    // SAFETY: `as_slice` checks alignment and contiguity. Nothing aliases the data mutably
    // while the slice lives: the GIL is held (the module does not declare itself free of it),
    // no Python code runs until the callers have copied the values out, and this crate keeps
    // no Rust borrow of a caller's array between calls (a write to `out` comes after the
    // inputs are copied). Python may change the array between calls, as with any borrow.
    let values = unsafe { arr.as_slice() }.ok()?;
    Some((values, arr.shape()))
}

/// A finite vector of exactly `N` entries; a scalar is broadcast when `broadcast` is set.
pub fn fixed<const N: usize>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    broadcast: bool,
) -> PyResult<SVector<f64, N>> {
    // An array of exactly N float64 values is read in place, broadcast or not.
    if let Some((values, _)) = f64_array::<Ix1>(obj).filter(|(v, _)| v.len() == N) {
        check_finite(name, values)?;
        return Ok(SVector::<f64, N>::from_column_slice(values));
    }
    refuse_complex(name, obj)?;
    if broadcast {
        if let Ok(v) = obj.extract::<f64>() {
            check_finite(name, &[v])?;
            return Ok(SVector::<f64, N>::repeat(v));
        }
    }
    let v = vector(name, obj)?;
    if v.len() != N {
        return Err(shape_err(
            name,
            format!("expected shape ({N},), got ({},)", v.len()),
        ));
    }
    Ok(SVector::<f64, N>::from_column_slice(&v))
}

/// A finite 2-D array-like with `cols` columns; returns the row count and row-major data.
pub fn matrix(name: &str, obj: &Bound<'_, PyAny>, cols: usize) -> PyResult<(usize, Vec<f64>)> {
    refuse_complex(name, obj)?;
    let arr: PyArrayLike2<'_, f64, AllowTypeChange> = obj
        .extract()
        .map_err(|_| type_err(name, "a 2-D array of real numbers"))?;
    let view = arr.as_array();
    let (rows, c) = view.dim();
    if c != cols {
        return Err(shape_err(
            name,
            format!("expected shape (n, {cols}), got ({rows}, {c})"),
        ));
    }
    let data: Vec<f64> = view.iter().copied().collect();
    check_finite(name, &data)?;
    Ok((rows, data))
}

/// A numpy array `(n,)` from a vector, without copying.
pub fn to_numpy1(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// A numpy array `(rows, cols)` from row-major data, without copying.
pub fn to_numpy2(py: Python<'_>, v: Vec<f64>, cols: usize) -> PyResult<Bound<'_, PyAny>> {
    let rows = v.len().checked_div(cols).unwrap_or(0);
    Ok(PyArray1::from_vec(py, v).reshape([rows, cols])?.into_any())
}

/// A numpy array from a fixed-size vector.
pub fn svector_to_numpy<'py, const N: usize>(
    py: Python<'py>,
    v: &SVector<f64, N>,
) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// The caller's array `out` for a step's result of `N` values, checked before the step runs
/// (a refused call changes no state): `None` when omitted or `None`, else a writeable,
/// C-contiguous, aligned numpy array of float64 of shape `(N,)` (`TypeError`/`ValueError`
/// naming `out` otherwise).
pub fn out_arg<'a, 'py, const N: usize>(
    out: OptArg<'a, 'py>,
) -> PyResult<Option<&'a Bound<'py, PyArray1<f64>>>> {
    let Some(out) = out.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let arr = out
        .cast::<PyArray1<f64>>()
        .map_err(|_| type_err("out", format!("a numpy array of float64 of shape ({N},)")))?;
    if arr.len() != N {
        let reason = format!("expected shape ({N},), got ({},)", arr.len());
        return Err(shape_err("out", reason));
    }
    // SAFETY: `arr` is a live numpy array (the cast checked it); this reads its flags.
    let flags = unsafe { (*numpy::npyffi::_PyArray_GET_ITEM_DATA(arr.as_array_ptr())).flags };
    if flags & numpy::npyffi::NPY_ARRAY_WRITEABLE == 0 {
        return Err(value_err("out", "must be writeable"));
    }
    if !(arr.is_c_contiguous() && arr.is_aligned()) {
        return Err(value_err("out", "must be contiguous and aligned"));
    }
    Ok(Some(arr))
}

/// A step's result `v`: written into the caller's `out` (checked by [`out_arg`]) and
/// returned, or a new array when there is none.
pub fn vector_out<'py, const N: usize>(
    py: Python<'py>,
    v: &SVector<f64, N>,
    out: Option<&Bound<'py, PyArray1<f64>>>,
) -> PyArr<'py> {
    let Some(arr) = out else {
        return Ok(svector_to_numpy(py, v));
    };
    // SAFETY: `as_slice_mut` checks alignment and contiguity, and `out_arg` that numpy lets
    // the array be written. Nothing else refers to the data while the slice lives: the GIL is
    // held, no Python code runs before the copy ends, the step's inputs were copied out before
    // (so `out` may even be a view of `y`), and this crate keeps no Rust borrow of a caller's
    // array between calls (see `f64_array`).
    let slot = unsafe { arr.as_slice_mut() }
        .map_err(|_| value_err("out", "must be contiguous and aligned"))?;
    slot.copy_from_slice(v.as_slice());
    Ok(arr.clone())
}

/// A core value as Python sees it: a fixed-size vector or matrix as a numpy array (`(N,)` for
/// a vector, `(R, C)` otherwise), a number as a float.
pub trait ToPython {
    /// The numpy copy.
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
}

impl<const R: usize, const C: usize> ToPython for nalgebra::SMatrix<f64, R, C> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        if C == 1 {
            return Ok(PyArray1::from_slice(py, self.as_slice()).into_any());
        }
        let rows: Vec<Vec<f64>> = (0..R)
            .map(|i| (0..C).map(|j| self[(i, j)]).collect())
            .collect();
        Ok(numpy::PyArray2::from_vec2(py, &rows)?.into_any())
    }
}

/// [`ToPython`] for values PyO3 converts as they are (numbers, flags, strings).
macro_rules! to_python_as_is {
    ($($ty:ty),*) => {$(
        impl ToPython for $ty {
            fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                pyo3::IntoPyObjectExt::into_bound_py_any(self.clone(), py)
            }
        }
    )*};
}
to_python_as_is!(f64, usize, u32, u64, i64, bool, String, &'static str);

/// A list of the values (as PyO3 converts a Rust array).
impl<T: ToPython, const N: usize> ToPython for [T; N] {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let items = self.iter().map(|v| v.to_python(py));
        Ok(pyo3::types::PyList::new(py, items.collect::<PyResult<Vec<_>>>()?)?.into_any())
    }
}

/// A `(n,)` array.
impl ToPython for Vec<f64> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyArray1::from_slice(py, self).into_any())
    }
}

/// The Python object itself (a dict, an array built by hand).
impl<T> ToPython for Bound<'_, T> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.as_any().clone().unbind().into_bound(py))
    }
}

/// A `#[pymethods]` block whose first methods each convert their array arguments (every one
/// by `fixed::<N>` under its own name, no broadcast) and return a fixed-size result as numpy (or a float):
/// `fn gravity(q: 4) = |arm| arm.gravity(&q);` binds `arm` to `&self.inner` (`fn f(x: 8; t =
/// 0.0)` adds a float argument with its default, converted by PyO3). The methods after
/// the `;;` are written out as usual.
macro_rules! array_methods {
    ($ty:ty {
        $($(#[$m:meta])* fn $name:ident($($arg:ident: $n:literal),* $(; $s:ident = $d:tt)?)
            = |$inner:ident| $body:expr;)*
        ;; $($rest:tt)*
    }) => {
        #[pymethods]
        impl $ty {
            $(
                $(#[$m])*
                #[pyo3(signature = ($($arg,)* $($s = $d)?))]
                fn $name<'py>(
                    &self,
                    py: Python<'py>,
                    $($arg: &Bound<'py, PyAny>,)*
                    $($s: f64)?
                ) -> PyResult<Bound<'py, PyAny>> {
                    $(let $arg = $crate::convert::fixed::<$n>(stringify!($arg), $arg, false)?;)*
                    let $inner = &self.inner;
                    let value = $body;
                    $crate::convert::ToPython::to_python(&value, py)
                }
            )*
            $($rest)*
        }
    };
}
pub(crate) use array_methods;

/// `Name(a=..., b=...)` from the attributes `fields` of `obj` (each by its Python `repr`).
pub fn repr_fields(obj: &Bound<'_, PyAny>, name: &str, fields: &[&str]) -> PyResult<String> {
    let items = fields
        .iter()
        .map(|f| Ok(format!("{f}={}", obj.getattr(*f)?.repr()?)));
    Ok(format!(
        "{name}({})",
        items.collect::<PyResult<Vec<_>>>()?.join(", ")
    ))
}

/// `__repr__` of a pyclass from its properties: `repr_of!(PyPpcStatus "PpcStatus" [a, b])`.
macro_rules! repr_of {
    ($ty:ty, $name:literal, [$($f:ident),+ $(,)?]) => {
        #[pymethods]
        impl $ty {
            fn __repr__(slf: &Bound<'_, Self>) -> PyResult<String> {
                $crate::convert::repr_fields(slf.as_any(), $name, &[$(stringify!($f)),+])
            }
        }
    };
}
pub(crate) use repr_of;

/// Adds classes, then functions, to module `m`: `add_to_module!(m; A, B; f, g)`.
macro_rules! add_to_module {
    ($m:ident; $($class:ty),* ; $($f:path),* $(,)?) => {{
        $($m.add_class::<$class>()?;)*
        $($m.add_function(pyo3::wrap_pyfunction!($f, $m)?)?;)*
        Ok(())
    }};
}
pub(crate) use add_to_module;

/// Reads a keyword's value out of `T`, as Python sees it.
pub type Getter<T> = for<'py> fn(&T, Python<'py>) -> PyResult<Bound<'py, PyAny>>;
/// Writes a keyword's value (named in its errors) into `T`.
pub type Setter<T> = fn(&mut T, &str, &Bound<'_, PyAny>) -> PyResult<()>;

/// One keyword argument of a settings struct `T`: the one place its name, its reading and its
/// writing are written, so that a setter and a `params()` dict cannot drift apart.
pub struct Keyword<T> {
    /// The keyword.
    pub name: &'static str,
    /// Its current value.
    pub get: Getter<T>,
    /// Its conversion and assignment.
    pub set: Setter<T>,
}

// By hand: a derive would ask `T: Copy`, but a keyword holds only a name and two functions.
impl<T> Clone for Keyword<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Keyword<T> {}

/// A [`Keyword`] table of a struct `T`, every entry ended by `;`, in the order written. A
/// value is read out through [`ToPython`] and written as `conv(name, value)?`:
/// - `"name": field.path = conv;` the field `t.field.path`;
/// - `"name": field.path = conv, write_only;` read back as `None` (no `params()` shows it);
/// - `"name": field.path = conv, shown f;` read back as `f(t.field.path)` (e.g. a flag by name);
/// - `"name": field in TABLE, "what";` a value named by a `(name, value)` table ([`named`]);
/// - `[a, b, c] = conv;` a run of fields named as their keywords (`, shown f` as above);
/// - `use KEYWORD;` a [`Keyword`] written out.
macro_rules! keywords {
    (@ [$($k:expr,)*]) => { [$($k),*] };
    (@ [$($k:expr,)*] $name:literal: $($f:tt).+ = $conv:expr, write_only; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $crate::convert::keywords!(@one $name,
            |_, py| Ok(py.None().into_bound(py)), $($f).+ = $conv),] $($rest)*)
    };
    (@ [$($k:expr,)*] $name:literal: $($f:tt).+ = $conv:expr, shown $shown:expr; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $crate::convert::keywords!(@one $name,
            |t, py| $crate::convert::ToPython::to_python(&$shown(t.$($f).+), py),
            $($f).+ = $conv),] $($rest)*)
    };
    (@ [$($k:expr,)*] $name:literal: $($f:tt).+ = $conv:expr; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $crate::convert::keywords!(@one $name,
            |t, py| $crate::convert::ToPython::to_python(&t.$($f).+, py), $($f).+ = $conv),]
            $($rest)*)
    };
    (@ [$($k:expr,)*] $name:literal: $f:ident in $table:expr, $what:literal; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)*] $name: $f = |n, v| {
            $crate::convert::named(n, $what, &$crate::convert::text(n, v)?, &$table)
        }, shown |v| $crate::convert::name_of(&v, &$table); $($rest)*)
    };
    (@ [$($k:expr,)*] [$($f:ident),+ $(,)?] = $conv:expr; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $($crate::convert::keywords!(@one stringify!($f),
            |t, py| $crate::convert::ToPython::to_python(&t.$f, py), $f = $conv),)+] $($rest)*)
    };
    (@ [$($k:expr,)*] [$($f:ident),+ $(,)?] = $conv:expr, shown $shown:expr; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $($crate::convert::keywords!(@one stringify!($f),
            |t, py| $crate::convert::ToPython::to_python(&$shown(t.$f), py), $f = $conv),)+]
            $($rest)*)
    };
    (@ [$($k:expr,)*] use $e:expr; $($rest:tt)*) => {
        $crate::convert::keywords!(@ [$($k,)* $e,] $($rest)*)
    };
    (@one $name:expr, $get:expr, $($f:tt).+ = $conv:expr) => {
        $crate::convert::Keyword {
            name: $name,
            get: $get,
            set: |t, n, v| {
                t.$($f).+ = $conv(n, v)?;
                Ok(())
            },
        }
    };
    ($($entries:tt)*) => { $crate::convert::keywords!(@ [] $($entries)*) };
}
pub(crate) use keywords;

/// The error for a keyword `name` that `known` does not hold: an `UnknownKeywordError`
/// (both an `InvalidArgumentError` and a `TypeError`) naming it and listing the known ones.
pub fn unknown_keyword<'a>(
    py: Python<'_>,
    name: &str,
    what: &str,
    known: impl Iterator<Item = &'a str>,
) -> PyErr {
    let known: Vec<&str> = known.collect();
    let message = format!("{name}: unknown {what}; known: {}", known.join(", "));
    crate::errors::unknown_keyword(py, message)
}

/// Writes each entry of `kwargs` into `target` through `table` (`what` names the struct in
/// the error for an unknown keyword; `None` values keep the default when `skip_none`).
pub fn set_keywords<T>(
    target: &mut T,
    kwargs: Option<&Bound<'_, PyDict>>,
    table: &[Keyword<T>],
    what: &str,
    skip_none: bool,
) -> PyResult<()> {
    for (key, value) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let name: String = key.extract()?;
        if skip_none && value.is_none() {
            continue;
        }
        let Some(k) = table.iter().find(|k| k.name == name) else {
            let known = table.iter().map(|k| k.name);
            return Err(unknown_keyword(key.py(), &name, what, known));
        };
        (k.set)(target, &name, &value)?;
    }
    Ok(())
}

/// Every keyword of `table` with its value in `target`, in the table's order.
pub fn keywords_dict<'py, T>(
    py: Python<'py>,
    target: &T,
    table: &[Keyword<T>],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for k in table {
        d.set_item(k.name, (k.get)(target, py)?)?;
    }
    Ok(d)
}

/// A real number (not a bool), NaN and infinities included (the range rules are the core's).
pub fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(type_err(name, "a real number, got bool"));
    }
    real_number(name, obj)
}

/// A string argument.
pub fn text(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    obj.extract().map_err(|_| type_err(name, "a string"))
}

/// A bool argument.
pub fn flag(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    obj.extract().map_err(|_| type_err(name, "a bool"))
}

/// What `conv` makes of the argument, if given (`None` when omitted).
pub fn given<T>(
    name: &str,
    obj: OptArg,
    conv: fn(&str, &Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<Option<T>> {
    obj.map(|v| conv(name, v)).transpose()
}

/// `None`, or what `conv` makes of the argument.
pub fn optional<T>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    conv: fn(&str, &Bound<'_, PyAny>) -> PyResult<T>,
) -> PyResult<Option<T>> {
    (!obj.is_none()).then(|| conv(name, obj)).transpose()
}

/// A count of at least one (any size a machine word holds: the core's limits decide what is
/// too large, naming the argument).
pub fn at_least_one(name: &str, v: &Bound<'_, PyAny>) -> PyResult<usize> {
    count_arg(name, v, 1, i128::from(i64::MAX))
}

/// A seed: an integer in `[0, 2**64 - 1]`.
pub fn seed_arg(name: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
    count_arg(name, v, 0, i128::from(u64::MAX)).map(|s| s as u64)
}

/// [`set_entries`] into `target`, returned (for a setting built from its default).
pub fn keywords_into<T>(
    name: &str,
    obj: &Bound<'_, PyAny>,
    mut target: T,
    table: &[Keyword<T>],
    skip_none: bool,
) -> PyResult<T> {
    set_entries(&mut target, name, obj, table, skip_none)?;
    Ok(target)
}

/// A `#[pymethods]` block of read-only properties (docs: `_core.pyi`), each value going to
/// Python through [`ToPython`]: `getters!(PyArmLink |l| { a: l.a, mass: l.mass })` binds `l`
/// to `&self.inner` (`|l, py|` names the interpreter too); a doc comment may precede each.
macro_rules! getters {
    ($ty:ty |$inner:ident| { $($body:tt)* }) => {
        $crate::convert::getters!($ty |$inner, _py| { $($body)* });
    };
    ($ty:ty |$inner:ident, $py:ident| { $($(#[$m:meta])* $name:ident: $body:expr),* $(,)? }) => {
        #[pymethods]
        impl $ty {
            $(
                $(#[$m])*
                #[getter]
                fn $name<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                    #[allow(unused_variables)]
                    let ($inner, $py) = (&self.inner, py);
                    let value = $body;
                    $crate::convert::ToPython::to_python(&value, py)
                }
            )*
        }
    };
}
pub(crate) use getters;

/// Writes the entries of `kwargs` that `tables` know into `target` in the tables' order, not
/// the caller's (a later keyword refines an earlier one's effect: `control_period` after
/// `dt`), skipping `None` values. The entries they do not know are returned, or, when `what`
/// names the call, are an error naming the first of them (as [`set_keywords`] words it).
pub fn take_keywords<'py, T>(
    target: &mut T,
    kwargs: Option<&Bound<'py, PyDict>>,
    tables: &[&[Keyword<T>]],
    what: Option<&str>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(rest) = kwargs.map(|d| d.copy()).transpose()? else {
        return Ok(None);
    };
    let known = || tables.iter().flat_map(|t| t.iter());
    for k in known() {
        if let Some(v) = rest.get_item(k.name)? {
            rest.del_item(k.name)?;
            if !v.is_none() {
                (k.set)(target, k.name, &v)?;
            }
        }
    }
    match (what, rest.iter().next()) {
        (Some(what), Some((key, _))) => {
            let name: String = key.extract()?;
            Err(unknown_keyword(
                key.py(),
                &name,
                what,
                known().map(|k| k.name),
            ))
        }
        _ => Ok(Some(rest)),
    }
}

/// A frozen pyclass enum mirroring the core enum `$core` variant by variant, equal to its
/// name as a string and hashing like it (`AllocationStatus.SOLVED == "solved"`):
/// `named_enum!(Py = "PyName" from Core { Variant "UPPER" "name", ... })`.
macro_rules! named_enum {
    ($(#[$m:meta])* $ty:ident = $py:tt from $core:ident {
        $($(#[$vm:meta])* $v:ident $upper:tt $name:tt),+ $(,)?
    }) => {
        $(#[$m])*
        #[pyclass(module = "exoctl._core", name = $py, frozen)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $ty {
            $($(#[$vm])* #[pyo3(name = $upper)] $v),+
        }

        impl From<$core> for $ty {
            fn from(s: $core) -> Self {
                match s {
                    $($core::$v { .. } => Self::$v),+
                }
            }
        }

        impl $ty {
            /// Its name.
            pub const fn name(self) -> &'static str {
                match self {
                    $(Self::$v => $name),+
                }
            }
        }

        impl std::fmt::Display for $ty {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        #[pymethods]
        impl $ty {
            /// Its name (the string it equals).
            #[getter]
            fn value(&self) -> &'static str {
                self.name()
            }

            /// Equal to the same member, or to its name as a string.
            fn __richcmp__(
                &self,
                other: &Bound<'_, PyAny>,
                op: pyo3::basic::CompareOp,
            ) -> Py<PyAny> {
                $crate::results::eq_by_name(self, self.name(), other, op)
            }

            /// Hashes like its name.
            fn __hash__(&self, py: Python<'_>) -> PyResult<isize> {
                pyo3::types::PyString::new(py, self.name()).hash()
            }

            fn __str__(&self) -> &'static str {
                self.name()
            }
        }
    };
}
pub(crate) use named_enum;

/// A name from a `(name, value)` table, `InvalidArgumentError` naming `arg` otherwise.
pub fn named<T: Copy>(arg: &str, what: &str, value: &str, table: &[(&str, T)]) -> PyResult<T> {
    if let Some((_, v)) = table.iter().find(|(n, _)| *n == value) {
        return Ok(*v);
    }
    let known: Vec<String> = table.iter().map(|(n, _)| format!("'{n}'")).collect();
    Err(value_err(
        arg,
        format!("unknown {what} {value:?}; known: {}", known.join(", ")),
    ))
}

/// The name of `value` in a `(name, value)` table.
pub fn name_of<T: PartialEq>(value: &T, table: &[(&'static str, T)]) -> &'static str {
    table
        .iter()
        .find(|(_, v)| v == value)
        .map_or("", |(n, _)| n)
}

/// A frozen result pyclass (`get_all`) whose fields are each written once, with the
/// expression that fills it from the core value: `result_class!(Ty = "Name", fn new(py, arg:
/// Core) { field: Type = expr, ... })` defines the struct and `Ty::new(py, arg)` (`with { let
/// ...; }` before the fields binds what several fields share).
macro_rules! result_class {
    ($(#[$m:meta])* $ty:ident = $name:tt, fn new($py:ident, $arg:ident: $argty:ty)
        $(with { $(let $p:pat = $pe:expr;)* })? {
        $($(#[$fm:meta])* $f:ident: $fty:ty = $e:expr),+ $(,)?
    }) => {
        $(#[$m])*
        #[pyclass(module = "exoctl._core", name = $name, frozen, get_all)]
        pub struct $ty {
            $($(#[$fm])* $f: $fty),+
        }

        impl $ty {
            /// The result of a core value.
            pub fn new($py: Python<'_>, $arg: $argty) -> PyResult<Self> {
                $($(let $p = $pe;)*)?
                Ok(Self { $($f: $e),+ })
            }
        }
    };
}
pub(crate) use result_class;

/// `None`, or the value.
impl<T: ToPython> ToPython for Option<T> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self {
            Some(v) => v.to_python(py),
            None => Ok(py.None().into_bound(py)),
        }
    }
}

/// A tuple of the two values.
impl<A: ToPython, B: ToPython> ToPython for (A, B) {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let items = [self.0.to_python(py)?, self.1.to_python(py)?];
        Ok(pyo3::types::PyTuple::new(py, items)?.into_any())
    }
}

/// Rows of `N` values as an `(n, N)` array.
impl<const N: usize> ToPython for Vec<SVector<f64, N>> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_numpy2(py, self.iter().flat_map(|r| r.iter().copied()).collect(), N)
    }
}

/// Calls `f(key, "arg.key", value)` for each entry of the dict argument `arg`.
pub fn for_entries<'py>(
    arg: &str,
    d: Arg<'_, 'py>,
    mut f: impl FnMut(&str, &str, &Bound<'py, PyAny>) -> PyResult<()>,
) -> PyResult<()> {
    for (key, value) in dict_arg(arg, d)?.iter() {
        let key: String = key.extract()?;
        f(&key, &format!("{arg}.{key}"), &value)?;
    }
    Ok(())
}

/// Writes the entries of the dict argument `arg` into `target` through `table` (`None`
/// values keep the default when `skip_none`): a value's errors name `arg.key`, and an unknown
/// key is an `UnknownKeywordError` naming `arg.key` and listing the known ones.
pub fn set_entries<T>(
    target: &mut T,
    arg: &str,
    d: &Bound<'_, PyAny>,
    table: &[Keyword<T>],
    skip_none: bool,
) -> PyResult<()> {
    for_entries(arg, d, |key, name, value| {
        let Some(k) = table.iter().find(|k| k.name == key) else {
            let known = table.iter().map(|k| k.name);
            let what = format!("{arg} setting");
            return Err(unknown_keyword(d.py(), name, &what, known));
        };
        match skip_none && value.is_none() {
            true => Ok(()),
            false => (k.set)(target, name, value),
        }
    })
}

/// Positional `fixed::<N>` without broadcast, as a keyword converter.
pub fn exact<const N: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    fixed::<N>(name, obj, false)
}

/// `fixed::<N>` with a scalar broadcast, as a keyword converter.
pub fn broadcast<const N: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<SVector<f64, N>> {
    fixed::<N>(name, obj, true)
}

/// The dict argument `arg` (`TypeError` naming it otherwise).
pub fn dict_arg<'a, 'py>(arg: &str, d: Arg<'a, 'py>) -> PyResult<&'a Bound<'py, PyDict>> {
    d.cast::<PyDict>().map_err(|_| type_err(arg, "a dict"))
}

/// A 1-D numpy array of floats.
pub type Arr<'py> = Bound<'py, PyArray1<f64>>;
/// A 1-D numpy array of floats, or the error.
pub type PyArr<'py> = PyResult<Arr<'py>>;

/// Logged columns: row-major data with `.1` columns, as `(n,)` for one column, `(n, c)` else.
pub struct Columns<'a>(pub &'a [f64], pub usize);

impl ToPython for Columns<'_> {
    fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        match self.1 {
            1 => Ok(PyArray1::from_slice(py, self.0).into_any()),
            cols => to_numpy2(py, self.0.to_vec(), cols),
        }
    }
}

/// [`ToPython`] for pyclasses (a copy of the value).
macro_rules! pyclass_to_python {
    ($($ty:ty),* $(,)?) => {$(
        impl $crate::convert::ToPython for $ty {
            fn to_python<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                pyo3::IntoPyObjectExt::into_bound_py_any(self.clone(), py)
            }
        }
    )*};
}
pub(crate) use pyclass_to_python;
