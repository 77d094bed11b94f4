//! Tables: baked in memory, read from and written to the library's table files, and looked
//! up the way renderers do (one or more wavelengths per colour, or whole spectra).

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use tetraspec::cie::{Colorimeter, Illuminant};
use tetraspec::methods::{Method, MethodKind, Recipe, RgbToSpectrum};
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::{self, Expected, SigmoidTable, Table, file::read_table, grid};

use crate::batch::rows;
use crate::config::{self, Setup, get};
use crate::{row_name, to_py, value_error};

/// Rows one worker looks up in a go.
const CHUNK: usize = 4096;

/// A grid or sigmoid table with its fast lookup.
#[pyclass(frozen, module = "tetraspec._tetraspec")]
pub struct NativeTable {
    table: Table,
    method: Arc<dyn Method>,
    lookup: Arc<dyn RgbToSpectrum>,
}

impl NativeTable {
    fn new(table: Table) -> PyResult<Self> {
        let method = table.clone().into_method();
        let space = table.header().space;
        let lookup = Arc::clone(&method).lookup(space).map_err(to_py)?;
        Ok(NativeTable { table, method, lookup })
    }

    /// The table as a method with provenance.
    pub fn method(&self) -> Arc<dyn Method> {
        Arc::clone(&self.method)
    }
}

/// The first row of `rgb` (rows of 3) with a non-finite component.
fn first_non_finite(rgb: &[f32]) -> Option<usize> {
    rgb.par_chunks(3 * CHUNK)
        .enumerate()
        .filter_map(|(c, block)| {
            block.chunks_exact(3).position(|p| p.iter().any(|v| !v.is_finite())).map(|k| c * CHUNK + k)
        })
        .min()
}

#[pymethods]
impl NativeTable {
    /// Bakes a table: `method` `sigmoid` (the Jakob-Hanika table), `grid` (a grid of the
    /// construction), or a direct method (`tetra`, `maxent`) whose constructions the grid's
    /// nodes hold; `resolution` nodes per axis; the other options as `tetraspec.Upsampler`'s.
    #[staticmethod]
    fn bake(py: Python<'_>, options: &Bound<'_, PyDict>) -> PyResult<Self> {
        let setup = Setup::from(options)?;
        let resolution = get::<i64>(options, "resolution")?;
        let resolution = match resolution {
            None => None,
            Some(r) => Some(
                usize::try_from(r)
                    .ok()
                    .filter(|r| (2..=SigmoidTable::MAX_RESOLUTION).contains(r))
                    .ok_or_else(|| {
                        value_error(format!(
                            "resolution must be from 2 to {}, not {r}",
                            SigmoidTable::MAX_RESOLUTION
                        ))
                    })?,
            ),
        };
        let r = &setup.recipe;
        let recipe = match r.kind {
            MethodKind::Sigmoid => Recipe {
                sigmoid_resolution: resolution.unwrap_or(SigmoidTable::DEFAULT_RESOLUTION),
                ..r.clone()
            },
            MethodKind::Grid => {
                Recipe { grid_resolution: resolution.unwrap_or(grid::DEFAULT_RESOLUTION), ..r.clone() }
            }
            nodes => Recipe {
                kind: MethodKind::Grid,
                grid_nodes: nodes,
                grid_resolution: resolution.unwrap_or(grid::DEFAULT_RESOLUTION),
                ..r.clone()
            },
        };
        let setup = Setup { recipe, ..setup };
        let table = py.detach(|| -> PyResult<Table> {
            let up = setup.upsampler()?;
            setup.recipe.table(&setup.colorimeter, config::given(up), &|_, _| {}).map_err(to_py)
        })?;
        NativeTable::new(table)
    }

    /// Reads a table file. The illuminant and observer are the file's own (when they are
    /// built in) unless `options` gives them; `method` and `space`, when given, must be the
    /// file's.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf, options: &Bound<'_, PyDict>) -> PyResult<Self> {
        let given = |k: &str| -> PyResult<bool> { Ok(options.get_item(k)?.is_some_and(|v| !v.is_none())) };
        let colorimeter = if given("illuminant")? || given("observer")? {
            config::colorimeter(options)?
        } else {
            let (header, _) = py.detach(|| read_table(&path)).map_err(to_py)?;
            let illuminant = Illuminant::named(&header.illuminant).map_err(|_| {
                value_error(format!(
                    "{}: the table was made for illuminant '{}', which is not built in: pass illuminant=... (its spectrum)",
                    path.display(),
                    header.illuminant
                ))
            })?;
            Colorimeter::new(illuminant, header.observer).map_err(to_py)?
        };
        let kind = get::<String>(options, "method")?.map(|m| config::method_kind(&m)).transpose()?;
        let space = get::<String>(options, "space")?.map(|s| config::space(&s)).transpose()?;
        let expected = Expected { kind, space, base_fingerprint: None };
        let table = py.detach(|| tables::read(&path, &colorimeter, &expected)).map_err(to_py)?;
        NativeTable::new(table)
    }

    /// Writes the table file.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| {
            let mut bytes = Vec::new();
            self.table.write(&mut bytes)?;
            std::fs::write(&path, bytes)
        })
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", path.display())))
    }

    /// Whole spectra, `(n, 81)` float32, for `(n, 3)` linear RGB of the table's space.
    fn spectra<'py>(
        &self,
        py: Python<'py>,
        rgb: PyReadonlyArray2<'py, f32>,
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = rows(&rgb, 3, "rgb")?;
        let n = v.len() / 3;
        let lookup = &self.lookup;
        let out = py.detach(|| -> Result<Vec<f32>, usize> {
            if let Some(row) = first_non_finite(v) {
                return Err(row);
            }
            let mut out = vec![0f32; n * SAMPLES];
            out.par_chunks_mut(CHUNK * SAMPLES).zip(v.par_chunks(3 * CHUNK)).for_each(|(o, p)| {
                for (o, p) in o.chunks_exact_mut(SAMPLES).zip(p.chunks_exact(3)) {
                    let o: &mut [f32; SAMPLES] = o.try_into().expect("81 samples");
                    lookup.spectrum([p[0], p[1], p[2]], o);
                }
            });
            Ok(out)
        });
        let out = out.map_err(|row| non_finite(v, row, &shape))?;
        Ok(PyArray1::from_vec(py, out).reshape([n, SAMPLES])?.into_any())
    }

    /// Reflectances `(n, k)` float32 at the same `k` wavelengths (nm) for every colour of
    /// `(n, 3)` linear RGB.
    fn values_shared<'py>(
        &self,
        py: Python<'py>,
        rgb: PyReadonlyArray2<'py, f32>,
        wavelengths: PyReadonlyArray1<'py, f32>,
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = rows(&rgb, 3, "rgb")?;
        let l =
            wavelengths.as_slice().map_err(|_| value_error("wavelengths: the array is not contiguous"))?;
        check_wavelengths(l)?;
        let (n, k) = (v.len() / 3, l.len());
        let lookup = &self.lookup;
        let out = py.detach(|| -> Result<Vec<f32>, usize> {
            if let Some(row) = first_non_finite(v) {
                return Err(row);
            }
            let mut out = vec![0f32; n * k];
            if k == 1 {
                // One wavelength: the renderer's commonest call, without the slice loop.
                let l = l[0];
                out.par_chunks_mut(CHUNK).zip(v.par_chunks(3 * CHUNK)).for_each(|(o, p)| {
                    for (o, p) in o.iter_mut().zip(p.chunks_exact(3)) {
                        *o = lookup.value([p[0], p[1], p[2]], l);
                    }
                });
            } else if k > 0 {
                out.par_chunks_mut(CHUNK * k).zip(v.par_chunks(3 * CHUNK)).for_each(|(o, p)| {
                    for (o, p) in o.chunks_exact_mut(k).zip(p.chunks_exact(3)) {
                        lookup.values([p[0], p[1], p[2]], l, o);
                    }
                });
            }
            Ok(out)
        });
        let out = out.map_err(|row| non_finite(v, row, &shape))?;
        Ok(PyArray1::from_vec(py, out).reshape([n, k])?.into_any())
    }

    /// Reflectances `(n, k)` float32, row `i` at its own `k` wavelengths `wavelengths[i]`
    /// (a path's hero wavelengths, say), for `(n, 3)` linear RGB.
    fn values_per_row<'py>(
        &self,
        py: Python<'py>,
        rgb: PyReadonlyArray2<'py, f32>,
        wavelengths: PyReadonlyArray2<'py, f32>,
        shape: Vec<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let v = rows(&rgb, 3, "rgb")?;
        let n = v.len() / 3;
        let k = wavelengths.shape()[1];
        if wavelengths.shape()[0] != n {
            return Err(value_error(format!("wavelengths: {} rows for {n} colours", wavelengths.shape()[0])));
        }
        let l = rows(&wavelengths, k, "wavelengths")?;
        check_wavelengths(l)?;
        let lookup = &self.lookup;
        let out = py.detach(|| -> Result<Vec<f32>, usize> {
            if let Some(row) = first_non_finite(v) {
                return Err(row);
            }
            let mut out = vec![0f32; n * k];
            if k > 0 {
                out.par_chunks_mut(CHUNK * k)
                    .zip(v.par_chunks(3 * CHUNK))
                    .zip(l.par_chunks(CHUNK * k))
                    .for_each(|((o, p), l)| {
                        for ((o, p), l) in o.chunks_exact_mut(k).zip(p.chunks_exact(3)).zip(l.chunks_exact(k))
                        {
                            lookup.values([p[0], p[1], p[2]], l, o);
                        }
                    });
            }
            Ok(out)
        });
        let out = out.map_err(|row| non_finite(v, row, &shape))?;
        Ok(PyArray1::from_vec(py, out).reshape([n, k])?.into_any())
    }

    /// `grid` or `sigmoid`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.table.kind().name()
    }

    /// The working space whose linear RGB the lookups take.
    #[getter]
    fn space(&self) -> &'static str {
        self.table.header().space.name()
    }

    /// The illuminant the table was made for.
    #[getter]
    fn illuminant(&self) -> String {
        self.table.header().illuminant
    }

    /// The observer the table was made for.
    #[getter]
    fn observer(&self) -> &'static str {
        self.table.header().observer.name()
    }

    /// Nodes per axis.
    #[getter]
    fn resolution(&self) -> usize {
        self.table.header().resolution
    }

    /// The file header as JSON text.
    #[getter]
    fn header_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.table.header()).map_err(|e| value_error(e.to_string()))
    }
}

/// Wavelengths must be finite; any finite one is answered (held at the grid's ends beyond it).
fn check_wavelengths(l: &[f32]) -> PyResult<()> {
    match l.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(value_error(format!("wavelengths: value {i} ({}) is not a finite number", l[i]))),
        None => Ok(()),
    }
}

fn non_finite(rgb: &[f32], row: usize, shape: &[usize]) -> PyErr {
    let p = &rgb[3 * row..3 * row + 3];
    value_error(format!("{}: invalid colour: RGB {p:?} has a non-finite component", row_name(row, shape)))
}
