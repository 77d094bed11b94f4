//! The native module `tetraspec._tetraspec` behind the Python package `tetraspec`.
//!
//! Every figure comes from the Rust library: this crate only turns Python arguments into the
//! library's types (names, options, arrays of colours and spectra), runs the library's calls
//! over the rows of an array with the GIL released and the rows spread over rayon's threads,
//! and turns the results and errors back into numpy arrays and Python exceptions. The Python
//! layer (`python/tetraspec/__init__.py`) reshapes arrays of any leading shape into the
//! row-major `(n, 3)` and `(n, 81)` blocks taken here, and converts colour-science objects.

mod batch;
mod colorimetry;
mod config;
mod table;

use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

/// A library error as the Python exception it is: a file that cannot be read or written is an
/// `OSError` (`FileNotFoundError` when it does not exist), anything else is bad input, a
/// `ValueError`.
pub(crate) fn to_py(e: tetraspec::Error) -> PyErr {
    match &e {
        tetraspec::Error::Io { .. } => PyOSError::new_err(e.to_string()),
        // A file refused before it is read because it is not there at all.
        tetraspec::Error::Input { path, .. } if !path.exists() => PyFileNotFoundError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A `ValueError` with `message`.
pub(crate) fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Names row `flat` of an array whose leading shape is `shape`, as numpy indexes it: `row 7`
/// for a one-dimensional batch, `row (1, 3)` for more dimensions.
pub(crate) fn row_name(flat: usize, shape: &[usize]) -> String {
    if shape.len() <= 1 {
        return format!("row {flat}");
    }
    let mut index = vec![0; shape.len()];
    let mut rest = flat;
    for (i, &n) in shape.iter().enumerate().rev() {
        let n = n.max(1);
        index[i] = rest % n;
        rest /= n;
    }
    let parts: Vec<String> = index.iter().map(usize::to_string).collect();
    format!("row ({})", parts.join(", "))
}

#[pymodule]
fn _tetraspec(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<batch::NativeMethod>()?;
    m.add_class::<table::NativeTable>()?;
    m.add_function(wrap_pyfunction!(colorimetry::wavelengths, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::xyz, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::lab, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::delta_e2000, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::illuminant_names, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::read_spectra, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::rgb_spaces, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::method_names, m)?)?;
    m.add_function(wrap_pyfunction!(colorimetry::current_threads, m)?)?;
    Ok(())
}
