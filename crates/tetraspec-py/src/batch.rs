//! A method and its batches: spectra for rows of XYZ, linear or encoded RGB and hex colours,
//! with the answers' provenance on request, and the evaluation against reference spectra.

use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use tetraspec::color::{RgbSpace, Xyz, hex_to_linear_srgb, srgb_decode};
use tetraspec::eval::{Ramps, evaluate, in_cube, smoothness};
use tetraspec::methods::{Answer, Method, Status};
use tetraspec::spectrum::{SAMPLES, Spectrum};
use tetraspec::tables::{self, Expected};

use crate::config::{self, Setup, get};
use crate::table::NativeTable;
use crate::{row_name, to_py, value_error};

/// Rows one worker answers in a go: enough to amortise the scheduling, few enough that two
/// threads share a batch evenly.
const CHUNK: usize = 256;

/// The statuses, by the code [`RowInfo::status`] holds.
const STATUSES: [Status; 4] = [Status::Exact, Status::Fallback, Status::Fitted, Status::Mapped];

/// What an answer says besides its spectrum.
#[derive(Clone, Debug, Default)]
struct RowInfo {
    status: u8,
    step: &'static str,
    delta_e2000: f64,
    input_xyz: [f64; 3],
    output_xyz: [f64; 3],
    blend: Vec<(usize, f64)>,
}

impl RowInfo {
    fn of(a: &Answer) -> RowInfo {
        let status = a.status();
        RowInfo {
            status: STATUSES.iter().position(|s| *s == status).expect("every status is listed") as u8,
            step: a.provenance.step_name(),
            delta_e2000: a.delta_e2000(),
            input_xyz: a.input_xyz.to_array(),
            output_xyz: a.output_xyz.to_array(),
            blend: a.blend.iter().map(|c| (c.index, c.weight)).collect(),
        }
    }
}

/// Answers rows `0..n` with `answer` over rayon's threads, the spectra into one row-major
/// `(n, 81)` block. The first row that fails, in row order, is the error.
fn answer_rows(
    n: usize,
    info: bool,
    answer: &(dyn Fn(usize) -> Result<Answer, String> + Sync),
) -> Result<(Vec<f64>, Vec<RowInfo>), (usize, String)> {
    let mut spectra = vec![0.0f64; n * SAMPLES];
    let mut infos = if info { vec![RowInfo::default(); n] } else { Vec::new() };
    let fill = |c: usize, out: &mut [f64], mut inf: Option<&mut [RowInfo]>| -> Option<(usize, String)> {
        for (k, row) in out.chunks_exact_mut(SAMPLES).enumerate() {
            let i = c * CHUNK + k;
            match answer(i) {
                Ok(a) => {
                    row.copy_from_slice(a.spectrum.values());
                    if let Some(inf) = inf.as_deref_mut() {
                        inf[k] = RowInfo::of(&a);
                    }
                }
                Err(e) => return Some((i, e)),
            }
        }
        None
    };
    let failure = if info {
        spectra
            .par_chunks_mut(CHUNK * SAMPLES)
            .zip(infos.par_chunks_mut(CHUNK))
            .enumerate()
            .filter_map(|(c, (out, inf))| fill(c, out, Some(inf)))
            .min_by_key(|f| f.0)
    } else {
        spectra
            .par_chunks_mut(CHUNK * SAMPLES)
            .enumerate()
            .filter_map(|(c, out)| fill(c, out, None))
            .min_by_key(|f| f.0)
    };
    match failure {
        Some(f) => Err(f),
        None => Ok((spectra, infos)),
    }
}

/// A method made from the Python options: the construction, the maximum-entropy blend, or a
/// table (baked in memory, read from a file, or a [`NativeTable`]).
#[pyclass(frozen, module = "tetraspec._tetraspec")]
pub struct NativeMethod {
    method: Arc<dyn Method>,
}

impl NativeMethod {
    /// Answers rows, releasing the GIL, and returns the `(n, 81)` spectra and the info tuple.
    fn run<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        shape: &[usize],
        info: bool,
        answer: &(dyn Fn(usize) -> Result<Answer, String> + Sync),
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let method = &self.method;
        let result = py.detach(|| {
            method.prepare(n);
            answer_rows(n, info, answer)
        });
        let (spectra, infos) =
            result.map_err(|(row, e)| value_error(format!("{}: {e}", row_name(row, shape))))?;
        let spectra = PyArray1::from_vec(py, spectra).reshape([n, SAMPLES])?.into_any();
        let info = if info { Some(info_tuple(py, &infos)?) } else { None };
        Ok((spectra, info))
    }

    /// The method's answer for one XYZ colour, refused as the command line refuses it.
    fn answer_xyz(&self, xyz: [f64; 3]) -> Result<Answer, String> {
        if xyz.iter().all(|v| v.is_finite()) && xyz.iter().any(|v| *v < 0.0) {
            return Err(format!("XYZ {xyz:?}: XYZ values cannot be negative"));
        }
        self.method.answer_xyz(Xyz::from(xyz)).map_err(|e| e.to_string())
    }
}

/// `(status codes, status names, step codes, step names, delta_e2000, input_xyz, output_xyz,
/// blend indices, blend weights)`: codes index the name lists; blends are padded with index
/// -1 and weight 0 to the longest blend of the batch.
fn info_tuple<'py>(py: Python<'py>, infos: &[RowInfo]) -> PyResult<Bound<'py, PyAny>> {
    let n = infos.len();
    let status: Vec<u8> = infos.iter().map(|r| r.status).collect();
    let status_names: Vec<&str> = STATUSES.iter().map(|s| s.name()).collect();
    let mut step_names: Vec<&'static str> = Vec::new();
    let step: Vec<u16> = infos
        .iter()
        .map(|r| match step_names.iter().position(|s| *s == r.step) {
            Some(k) => k as u16,
            None => {
                step_names.push(r.step);
                (step_names.len() - 1) as u16
            }
        })
        .collect();
    let de: Vec<f64> = infos.iter().map(|r| r.delta_e2000).collect();
    let input: Vec<f64> = infos.iter().flat_map(|r| r.input_xyz).collect();
    let output: Vec<f64> = infos.iter().flat_map(|r| r.output_xyz).collect();
    let width = infos.iter().map(|r| r.blend.len()).max().unwrap_or(0);
    let mut index = vec![-1i64; n * width];
    let mut weight = vec![0.0f64; n * width];
    for (i, r) in infos.iter().enumerate() {
        for (k, &(b, w)) in r.blend.iter().enumerate() {
            index[i * width + k] = b as i64;
            weight[i * width + k] = w;
        }
    }
    let t = (
        PyArray1::from_vec(py, status),
        status_names,
        PyArray1::from_vec(py, step),
        step_names,
        PyArray1::from_vec(py, de),
        PyArray1::from_vec(py, input).reshape([n, 3])?,
        PyArray1::from_vec(py, output).reshape([n, 3])?,
        PyArray1::from_vec(py, index).reshape([n, width])?,
        PyArray1::from_vec(py, weight).reshape([n, width])?,
    );
    Ok(t.into_pyobject(py)?.into_any())
}

/// The contiguous `(n, k)` block of `a`, or a `ValueError`.
pub(crate) fn rows<'a, T: numpy::Element>(
    a: &'a PyReadonlyArray2<'_, T>,
    k: usize,
    what: &str,
) -> PyResult<&'a [T]> {
    if a.shape()[1] != k {
        return Err(value_error(format!("{what}: expected {k} values per row, got {}", a.shape()[1])));
    }
    a.as_slice().map_err(|_| value_error(format!("{what}: the array is not contiguous")))
}

#[pymethods]
impl NativeMethod {
    /// Builds the method from the options (see `tetraspec.Upsampler`).
    #[new]
    fn new(py: Python<'_>, options: &Bound<'_, PyDict>) -> PyResult<Self> {
        if let Some(table) = options.get_item("table")?.filter(|t| !t.is_none()) {
            if let Ok(t) = table.cast::<NativeTable>() {
                return Ok(NativeMethod { method: t.get().method() });
            }
            let path: std::path::PathBuf = table.extract()?;
            let setup = Setup::from(options)?;
            let kind = get::<String>(options, "method")?.map(|m| config::method_kind(&m)).transpose()?;
            if let Some(kind) = kind.filter(|k| !k.is_table()) {
                return Err(value_error(format!(
                    "table {}: method {kind} makes spectra directly, not from a table file: drop one of them",
                    path.display()
                )));
            }
            let space = get::<String>(options, "space")?.map(|s| config::space(&s)).transpose()?;
            let expected = Expected { kind, space, base_fingerprint: setup.base_fingerprint()? };
            let table = py.detach(|| tables::read(&path, &setup.colorimeter, &expected)).map_err(to_py)?;
            return Ok(NativeMethod { method: table.into_method() });
        }
        let setup = Setup::from(options)?;
        let method = py.detach(|| setup.build())?;
        Ok(NativeMethod { method })
    }

    /// Spectra for `(n, 3)` XYZ; `shape` is the caller's leading shape, for errors.
    fn answer_xyz_rows<'py>(
        &self,
        py: Python<'py>,
        xyz: PyReadonlyArray2<'py, f64>,
        shape: Vec<usize>,
        info: bool,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let v = rows(&xyz, 3, "xyz")?;
        let answer = |i: usize| self.answer_xyz([v[3 * i], v[3 * i + 1], v[3 * i + 2]]);
        self.run(py, v.len() / 3, &shape, info, &answer)
    }

    /// Spectra for `(n, 3)` RGB of `space`, linear or sRGB transfer-encoded.
    fn answer_rgb_rows<'py>(
        &self,
        py: Python<'py>,
        rgb: PyReadonlyArray2<'py, f64>,
        space: &str,
        encoded: bool,
        shape: Vec<usize>,
        info: bool,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let space = config::space(space)?;
        let v = rows(&rgb, 3, "rgb")?;
        let method = &self.method;
        let answer = |i: usize| {
            let c = [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
            let linear = if encoded { c.map(srgb_decode) } else { c };
            method.answer_rgb(space, linear).map_err(|e| e.to_string())
        };
        self.run(py, v.len() / 3, &shape, info, &answer)
    }

    /// Spectra for sRGB hex colours (`#rrggbb`, `#rgb`).
    fn answer_hex<'py>(
        &self,
        py: Python<'py>,
        hex: Vec<String>,
        info: bool,
    ) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let linear = hex
            .iter()
            .enumerate()
            .map(|(i, h)| hex_to_linear_srgb(h).map_err(|e| value_error(format!("colour {i} ('{h}'): {e}"))))
            .collect::<PyResult<Vec<[f64; 3]>>>()?;
        let method = &self.method;
        let answer = |i: usize| method.answer_rgb(RgbSpace::Srgb, linear[i]).map_err(|e| e.to_string());
        self.run(py, linear.len(), &[linear.len()], info, &answer)
    }

    /// The figures of `tetraspec eval --json` for `(n, m)` reference spectra on
    /// `wavelengths`, as JSON text: `report`, and `smoothness` when `ramps` > 0.
    #[pyo3(signature = (wavelengths, spectra, inside_cube=None, ramps=50, ramp_steps=400, ramp_seed=1, space="srgb"))]
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        py: Python<'_>,
        wavelengths: Vec<f64>,
        spectra: PyReadonlyArray2<'_, f64>,
        inside_cube: Option<bool>,
        ramps: usize,
        ramp_steps: usize,
        ramp_seed: u64,
        space: &str,
    ) -> PyResult<String> {
        let space = config::space(space)?;
        if ramps > 10_000 || !(1..=100_000).contains(&ramp_steps) {
            return Err(value_error("ramps must be at most 10000 and ramp_steps from 1 to 100000"));
        }
        let n = spectra.shape()[0];
        let values =
            spectra.as_slice().map_err(|_| value_error("reference spectra: the array is not contiguous"))?;
        let mut refs = config::spectra_from("reference spectra", &wavelengths, values, n)?;
        if refs.is_empty() {
            return Err(value_error("reference spectra: no spectra given"));
        }
        let method = &self.method;
        if inside_cube.unwrap_or(false) {
            refs.retain(|s| in_cube(method.colorimeter(), space, s));
        }
        let ramps = Ramps { space, segments: ramps, steps: ramp_steps, seed: ramp_seed, ..Ramps::default() };
        let out = py.detach(|| -> tetraspec::Result<serde_json::Value> {
            method.prepare(refs.len());
            let report = evaluate(method.as_ref(), &refs)?.report();
            let smooth =
                if ramps.segments > 0 { Some(smoothness(method.as_ref(), &ramps)?.summary()) } else { None };
            Ok(serde_json::json!({
                "method": method.kind().name(),
                "report": report,
                "smoothness": smooth.map(|s| serde_json::json!({
                    "ramps": {
                        "segments": ramps.segments, "steps": ramps.steps, "range": ramps.range,
                        "space": ramps.space.name(), "seed": ramps.seed,
                    },
                    "summary": s,
                })),
            }))
        });
        Ok(out.map_err(to_py)?.to_string())
    }

    /// The method's name (`tetra`, `maxent`, `grid`, `sigmoid`).
    #[getter]
    fn kind(&self) -> &'static str {
        self.method.kind().name()
    }

    /// The illuminant's name.
    #[getter]
    fn illuminant(&self) -> String {
        self.method.colorimeter().illuminant().name().to_string()
    }

    /// The observer's name.
    #[getter]
    fn observer(&self) -> &'static str {
        self.method.colorimeter().observer().name()
    }

    /// The XYZ of the perfect white reflector (Y = 1).
    #[getter]
    fn white(&self) -> [f64; 3] {
        self.method.colorimeter().white().to_array()
    }

    /// The working space of a table; `None` for the direct methods.
    #[getter]
    fn table_space(&self) -> Option<&'static str> {
        self.method.table_space().map(RgbSpace::name)
    }

    /// The base set's fingerprint, `None` for the sigmoid table (which has no base set).
    #[getter]
    fn base_fingerprint(&self) -> Option<String> {
        self.method.base_fingerprint()
    }

    /// The names of the base spectra, by index; empty for tables.
    fn base_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let base = self.method.base();
        let names: Vec<&str> = base.map(|b| (0..b.len()).map(|i| b.name(i)).collect()).unwrap_or_default();
        PyList::new(py, names)
    }

    /// The source set of each base spectrum, by index; empty for tables.
    fn base_sources<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let base = self.method.base();
        let names: Vec<&str> =
            base.map(|b| (0..b.len()).map(|i| b.source(i).name.as_str()).collect()).unwrap_or_default();
        PyList::new(py, names)
    }

    /// The base spectra as an `(n, 81)` array, as the method blends them (single precision
    /// values); `(0, 81)` for tables.
    fn base_spectra<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let spectra: &[Spectrum] = self.method.base().map(|b| b.spectra()).unwrap_or(&[]);
        let flat: Vec<f64> = spectra.iter().flat_map(|s| *s.values()).collect();
        Ok(PyArray1::from_vec(py, flat).reshape([spectra.len(), SAMPLES])?.into_any())
    }

    /// Whether the method is a table.
    #[getter]
    fn is_table(&self) -> bool {
        self.method.kind().is_table()
    }
}
