//! The library's colorimetry over rows: XYZ of spectra, CIELAB, CIEDE2000; and the names the
//! library knows.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use tetraspec::cie::Illuminant;
use tetraspec::color::{Lab, RgbSpace, Xyz};
use tetraspec::methods::MethodKind;

use crate::batch::rows;
use crate::config;
use crate::{row_name, value_error};

/// The canonical wavelengths, nm.
#[pyfunction]
pub fn wavelengths<'py>(py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, tetraspec::spectrum::wavelengths().to_vec())
}

/// XYZ (white Y = 1) of `(n, m)` reflectances on `wavelengths` under the options' illuminant
/// and observer, `(n, 3)`.
#[pyfunction]
pub fn xyz<'py>(
    py: Python<'py>,
    wavelengths: Vec<f64>,
    spectra: PyReadonlyArray2<'py, f64>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let colorimeter = config::colorimeter(options)?;
    let n = spectra.shape()[0];
    let values = spectra.as_slice().map_err(|_| value_error("spectra: the array is not contiguous"))?;
    let spectra = config::spectra_from("spectra", &wavelengths, values, n)?;
    let out: Vec<f64> =
        py.detach(|| spectra.par_iter().flat_map_iter(|s| colorimeter.xyz(s).to_array()).collect());
    Ok(PyArray1::from_vec(py, out).reshape([n, 3])?.into_any())
}

/// CIELAB of `(n, 3)` XYZ relative to the white of the options' illuminant and observer.
#[pyfunction]
pub fn lab<'py>(
    py: Python<'py>,
    xyz: PyReadonlyArray2<'py, f64>,
    shape: Vec<usize>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let colorimeter = config::colorimeter(options)?;
    let v = rows(&xyz, 3, "xyz")?;
    check_finite(v, "XYZ", &shape)?;
    let out: Vec<f64> = py.detach(|| {
        v.par_chunks(3)
            .flat_map_iter(|p| {
                let l = colorimeter.lab(Xyz::new(p[0], p[1], p[2]));
                [l.l, l.a, l.b]
            })
            .collect()
    });
    Ok(PyArray1::from_vec(py, out).reshape([v.len() / 3, 3])?.into_any())
}

/// CIEDE2000 between rows of two `(n, 3)` CIELAB arrays, `(n,)`.
#[pyfunction]
pub fn delta_e2000<'py>(
    py: Python<'py>,
    lab1: PyReadonlyArray2<'py, f64>,
    lab2: PyReadonlyArray2<'py, f64>,
    shape: Vec<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = rows(&lab1, 3, "lab1")?;
    let b = rows(&lab2, 3, "lab2")?;
    if a.len() != b.len() {
        return Err(value_error(format!("lab1 has {} rows, lab2 {}", a.len() / 3, b.len() / 3)));
    }
    check_finite(a, "Lab", &shape)?;
    check_finite(b, "Lab", &shape)?;
    let out: Vec<f64> = py.detach(|| {
        a.par_chunks(3)
            .zip(b.par_chunks(3))
            .map(|(p, q)| {
                tetraspec::color::delta_e2000(Lab::new(p[0], p[1], p[2]), Lab::new(q[0], q[1], q[2]))
            })
            .collect()
    });
    Ok(PyArray1::from_vec(py, out).into_any())
}

fn check_finite(v: &[f64], what: &str, shape: &[usize]) -> PyResult<()> {
    match v.chunks_exact(3).position(|p| p.iter().any(|x| !x.is_finite())) {
        Some(row) => Err(value_error(format!(
            "{}: invalid colour: {what} {:?} has a non-finite component",
            row_name(row, shape),
            &v[3 * row..3 * row + 3]
        ))),
        None => Ok(()),
    }
}

/// The spectra of a CSV file (either layout the library reads), resampled onto the canonical
/// grid: `(names, (n, 81) values)`.
#[pyfunction]
pub fn read_spectra<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
) -> PyResult<(Vec<String>, Bound<'py, PyAny>)> {
    let table = py.detach(|| tetraspec::spectrum::read_spectra_csv(&path)).map_err(crate::to_py)?;
    let n = table.len();
    let flat: Vec<f64> = table.spectra.iter().flat_map(|s| *s.values()).collect();
    Ok((table.names, PyArray1::from_vec(py, flat).reshape([n, tetraspec::spectrum::SAMPLES])?.into_any()))
}

/// The built-in illuminants' names.
#[pyfunction]
pub fn illuminant_names() -> Vec<&'static str> {
    Illuminant::builtin_names()
}

/// The RGB working spaces' names.
#[pyfunction]
pub fn rgb_spaces() -> Vec<&'static str> {
    RgbSpace::ALL.iter().map(|s| s.name()).collect()
}

/// The methods' names.
#[pyfunction]
pub fn method_names() -> Vec<&'static str> {
    MethodKind::ALL.iter().map(|k| k.name()).collect()
}

/// The number of threads batches are spread over (rayon's pool; `RAYON_NUM_THREADS` sets it
/// before the first batch).
#[pyfunction]
pub fn current_threads() -> usize {
    rayon::current_num_threads()
}
