//! Python arguments to the library's types: the viewing conditions, the base set and its
//! options, the method's recipe. The Python layer passes a dict of the keyword arguments it
//! was given (absent or `None` means the library's default) and has already turned
//! colour-science objects and arrays into `(name, wavelengths, values)` triples.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use tetraspec::base::{BaseSet, Bouguer, BouguerMode, SurfaceSpectra};
use tetraspec::cie::{Colorimeter, Illuminant, Observer};
use tetraspec::color::RgbSpace;
use tetraspec::construct::{ConstructionSpace, Options, Upsampler};
use tetraspec::maxent::Options as MaxentOptions;
use tetraspec::methods::{Method, MethodKind, Recipe};
use tetraspec::spectrum::{SAMPLES, SpectraTable, Spectrum, read_spectra_csv, wavelengths};

use crate::{to_py, value_error};

/// The value of `key` in `options`, `None` when it is absent or `None`.
pub fn get<'py, T: FromPyObjectOwned<'py>>(options: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<T>> {
    match options.get_item(key)? {
        Some(v) if !v.is_none() => v.extract::<T>().map(Some).map_err(|e| {
            let e: PyErr = e.into();
            value_error(format!("{key}: {e}"))
        }),
        _ => Ok(None),
    }
}

/// A whole number of `key` within `range`, as the command line bounds it.
fn count(
    options: &Bound<'_, PyDict>,
    key: &str,
    range: std::ops::RangeInclusive<usize>,
) -> PyResult<Option<usize>> {
    let Some(v) = get::<i64>(options, key)? else { return Ok(None) };
    match usize::try_from(v) {
        Ok(n) if range.contains(&n) => Ok(Some(n)),
        _ => Err(value_error(format!("{key} must be from {} to {}, not {v}", range.start(), range.end()))),
    }
}

/// A finite number of `key`.
fn number(options: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match get::<f64>(options, key)? {
        Some(v) if !v.is_finite() => Err(value_error(format!("{key} must be a finite number, not {v}"))),
        v => Ok(v),
    }
}

/// Spectra given as `(name, wavelengths, values)`, one spectrum per row of `values`, on the
/// canonical grid as they are and resampled by the library otherwise. `what` names them in
/// errors.
pub fn spectra_from(
    what: &str,
    wavelengths_nm: &[f64],
    values: &[f64],
    rows: usize,
) -> PyResult<Vec<Spectrum>> {
    let m = wavelengths_nm.len();
    if m == 0 || values.len() != rows * m {
        return Err(value_error(format!(
            "{what}: {} values do not make {rows} spectra of {m} wavelengths",
            values.len()
        )));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(value_error(format!(
            "{what}: spectrum {}, {} nm: {} is not a finite number",
            i / m,
            wavelengths_nm[i % m],
            values[i]
        )));
    }
    let canonical = wavelengths();
    if wavelengths_nm == canonical.as_slice() {
        return Ok(values
            .chunks_exact(SAMPLES)
            .map(|c| Spectrum::new(c.try_into().expect("81 samples")))
            .collect());
    }
    let lo = wavelengths_nm.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = wavelengths_nm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // The same bound as the library's CSV reader: spectra in micrometres, or of one
    // wavelength, would otherwise become flat spectra.
    if !(lo <= 420.0 && hi >= 680.0) {
        return Err(value_error(format!(
            "{what}: wavelengths {lo} to {hi} do not cover 420-680 nm (they must be in nm)"
        )));
    }
    values
        .chunks_exact(m)
        .enumerate()
        .map(|(k, row)| {
            let samples: Vec<(f64, f64)> = wavelengths_nm.iter().copied().zip(row.iter().copied()).collect();
            Spectrum::from_samples(&samples).map_err(|e| value_error(format!("{what}: spectrum {k}: {e}")))
        })
        .collect()
}

/// A `(name, wavelengths, values)` triple of spectra (values of shape `(n, m)`).
pub struct Named {
    pub name: String,
    pub names: Vec<String>,
    pub spectra: Vec<Spectrum>,
}

impl Named {
    /// Reads `(name, names, wavelengths, values)` where `values` is `(n, m)`.
    pub fn extract(what: &str, item: &Bound<'_, PyAny>) -> PyResult<Named> {
        let t = item.cast::<PyTuple>().map_err(|_| value_error(format!("{what}: expected spectra")))?;
        if t.len() != 4 {
            return Err(value_error(format!("{what}: expected (name, names, wavelengths, values)")));
        }
        let name: String = t.get_item(0)?.extract()?;
        let names: Vec<String> = t.get_item(1)?.extract()?;
        let wl: Vec<f64> = t.get_item(2)?.extract()?;
        let values: PyReadonlyArray2<f64> = t.get_item(3)?.extract()?;
        let rows = values.shape()[0];
        let values =
            values.as_slice().map_err(|_| value_error(format!("{what}: values are not contiguous")))?;
        let spectra = spectra_from(&format!("{what} '{name}'"), &wl, values, rows)?;
        if names.len() != spectra.len() {
            return Err(value_error(format!("{what}: {} names for {} spectra", names.len(), spectra.len())));
        }
        Ok(Named { name, names, spectra })
    }
}

/// The illuminant: a built-in name, a CSV file of one spectrum (as the command line takes
/// them), or a `(name, names, wavelengths, values)` spectrum.
pub fn illuminant(value: &Bound<'_, PyAny>) -> PyResult<Illuminant> {
    if let Ok(name) = value.extract::<String>() {
        return illuminant_named(&name);
    }
    let named = Named::extract("illuminant", value)?;
    let s = match <[Spectrum; 1]>::try_from(named.spectra) {
        Ok([s]) => s,
        Err(v) => return Err(value_error(format!("illuminant: expected one spectrum, got {}", v.len()))),
    };
    // A built-in illuminant given as its spectrum (colour-science's D65, say) is that
    // illuminant: only the shape counts, and the name ties RGB spaces to their white and
    // tables to their illuminant. Any other spectrum is named so that it cannot pass for a
    // built-in one, as the command line names an illuminant file's.
    if let Some(builtin) = Illuminant::builtin_names().into_iter().find_map(|n| {
        let b = Illuminant::named(n).ok()?;
        same_shape(b.spd(), &s).then_some(b)
    }) {
        return Ok(builtin);
    }
    Ok(Illuminant::custom(format!("spectrum:{}", named.name), s))
}

/// Whether two spectra are proportional, to rounding.
fn same_shape(a: &Spectrum, b: &Spectrum) -> bool {
    let (sa, sb): (f64, f64) = (a.values().iter().sum(), b.values().iter().sum());
    if !(sa > 0.0 && sb > 0.0) {
        return false;
    }
    a.values()
        .iter()
        .zip(b.values())
        .all(|(x, y)| (x / sa - y / sb).abs() <= 1e-9 * (x / sa).abs().max(1e-3 / 81.0))
}

fn illuminant_named(name: &str) -> PyResult<Illuminant> {
    if let Ok(builtin) = Illuminant::named(name) {
        return Ok(builtin);
    }
    let path = Path::new(name);
    if name.to_ascii_lowercase().ends_with(".csv") || path.is_file() {
        let table = read_spectra_csv(path).map_err(to_py)?;
        if table.len() != 1 {
            return Err(value_error(format!(
                "{name}: an illuminant file must hold exactly one spectrum, it holds {}",
                table.len()
            )));
        }
        // Named after the file, so that a column called `D65` cannot pass for the built-in one.
        return Ok(Illuminant::custom(format!("{name}:{}", table.names[0]), table.spectra[0].clone()));
    }
    Illuminant::named(name).map_err(to_py)
}

/// How close (absolute, on values peaking at about 2) colour-matching functions must come to
/// a built-in observer's to be taken for it: tabulations of the same CIE data agree far
/// closer than this, and the two observers differ by far more.
const OBSERVER_TOLERANCE: f64 = 1e-4;

/// The observer: a name (`cie1931`, `cie1964`, ...) or colour-matching functions as a
/// `(name, names, wavelengths, values)` triple of three spectra, which must be one of the two
/// CIE observers the library computes with.
pub fn observer(value: &Bound<'_, PyAny>) -> PyResult<Observer> {
    if let Ok(name) = value.extract::<String>() {
        return name.parse::<Observer>().map_err(to_py);
    }
    let named = Named::extract("observer", value)?;
    if named.spectra.len() != 3 {
        return Err(value_error(format!(
            "observer '{}': expected three colour-matching functions, got {}",
            named.name,
            named.spectra.len()
        )));
    }
    let distance = |o: Observer| {
        o.cmfs()
            .iter()
            .zip(&named.spectra)
            .flat_map(|(a, b)| a.values().iter().zip(b.values()).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max)
    };
    let (best, d) = Observer::ALL
        .into_iter()
        .map(|o| (o, distance(o)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("two observers");
    if d <= OBSERVER_TOLERANCE {
        return Ok(best);
    }
    Err(value_error(format!(
        "observer '{}': tetraspec computes with the CIE 1931 and CIE 1964 observers only, and these \
         colour-matching functions differ from the nearest ({best}) by up to {d:.3e}",
        named.name
    )))
}

/// The colorimeter of `options["illuminant"]` and `options["observer"]` (D65 and CIE 1931
/// unless given).
pub fn colorimeter(options: &Bound<'_, PyDict>) -> PyResult<Colorimeter> {
    let ill = match options.get_item("illuminant")? {
        Some(v) if !v.is_none() => illuminant(&v)?,
        _ => Illuminant::d65(),
    };
    let obs = match options.get_item("observer")? {
        Some(v) if !v.is_none() => observer(&v)?,
        _ => Observer::default(),
    };
    let name = ill.name().to_string();
    Colorimeter::new(ill, obs).map_err(|e| value_error(format!("illuminant {name}: {e}")))
}

/// A working space by name.
pub fn space(name: &str) -> PyResult<RgbSpace> {
    name.parse::<RgbSpace>().map_err(|e| value_error(e.to_string()))
}

/// The base set's options, as the command line's base options give them.
pub struct BaseOptions {
    /// Extra measured sources, in order.
    extra: Vec<Extra>,
    default_base: bool,
    bouguer: Bouguer,
    options: Options,
    surface: SurfaceSpectra,
    /// Whether every option is the default (then a table file's base set is not checked).
    is_default: bool,
}

enum Extra {
    Csv(PathBuf),
    Spectra(Named),
}

impl BaseOptions {
    /// Reads `base`, `default_base`, `bouguer`, `bouguer_lengths`, `construction_space`,
    /// `surface_spectra`, `surface_steepness` and `fallback`.
    pub fn from(options: &Bound<'_, PyDict>) -> PyResult<BaseOptions> {
        let mut extra = Vec::new();
        if let Some(list) = get::<Bound<PyList>>(options, "base")? {
            for (k, item) in list.iter().enumerate() {
                let t = item
                    .cast::<PyTuple>()
                    .map_err(|_| value_error(format!("base {k}: expected a source")))?;
                let kind: String = t.get_item(0)?.extract()?;
                match kind.as_str() {
                    "csv" => extra.push(Extra::Csv(t.get_item(1)?.extract()?)),
                    _ => {
                        let named = Named::extract(&format!("base {k}"), &t.get_item(1)?)?;
                        check_reflectances(&named)?;
                        extra.push(Extra::Spectra(named));
                    }
                }
            }
        }
        let default_base = get::<bool>(options, "default_base")?.unwrap_or(true);
        let d = Bouguer::default();
        let mode = get::<String>(options, "bouguer")?;
        let lengths = match get::<Vec<f64>>(options, "bouguer_lengths")? {
            Some(l) if l.len() > 16 => {
                return Err(value_error(format!(
                    "bouguer_lengths: {} lengths are too many (at most 16)",
                    l.len()
                )));
            }
            Some(l) => Some(l),
            None => None,
        };
        let bouguer = match mode.as_deref() {
            Some(m) if m.eq_ignore_ascii_case("none") => Bouguer::none(),
            m => {
                let mode = match m {
                    Some(m) => m.parse::<BouguerMode>().map_err(to_py)?,
                    None => d.mode,
                };
                Bouguer::new(mode, lengths.clone().unwrap_or(d.lengths)).map_err(to_py)?
            }
        };
        let space = match get::<String>(options, "construction_space")? {
            Some(s) => s.parse::<ConstructionSpace>().map_err(to_py)?,
            None => ConstructionSpace::default(),
        };
        let fallback = get::<bool>(options, "fallback")?.unwrap_or(true);
        let ds = SurfaceSpectra::default();
        let directions = count(options, "surface_spectra", 0..=100_000)?;
        let steepness = number(options, "surface_steepness")?;
        if steepness.is_some_and(|s| s <= 0.0) {
            return Err(value_error("surface_steepness must be a positive number"));
        }
        let is_default = extra.is_empty()
            && default_base
            && mode.is_none()
            && lengths.is_none()
            && get::<String>(options, "construction_space")?.is_none()
            && fallback
            && directions.is_none()
            && steepness.is_none();
        Ok(BaseOptions {
            extra,
            default_base,
            bouguer,
            options: Options { space, fallback, ..Options::default() },
            surface: SurfaceSpectra {
                directions: directions.unwrap_or(ds.directions),
                steepness: steepness.unwrap_or(ds.steepness),
            },
            is_default,
        })
    }

    /// The measured spectra: embedded sets and/or the extra sources, duplicates removed.
    fn measured(&self) -> PyResult<BaseSet> {
        let mut base = if self.default_base { BaseSet::measured_default() } else { BaseSet::new() };
        for e in &self.extra {
            match e {
                Extra::Csv(path) => base.extend(&BaseSet::from_csv(path).map_err(to_py)?),
                Extra::Spectra(named) => base.add_measured(
                    &named.name,
                    &SpectraTable { names: named.names.clone(), spectra: named.spectra.clone() },
                ),
            }
        }
        base.dedup();
        if base.is_empty() {
            return Err(value_error("the base set is empty: give base=..., or leave default_base=True"));
        }
        Ok(base)
    }

    /// The upsampler under `colorimeter`: measured spectra, their Bouguer generation, the
    /// surface spectra.
    pub fn upsampler(&self, colorimeter: &Colorimeter) -> PyResult<Upsampler> {
        let mut base = self.measured()?.with_bouguer(&self.bouguer);
        if self.surface.directions > 0 {
            base.add_synthetic("surface", self.surface.spectra(colorimeter.observer()));
        }
        Upsampler::new(base, colorimeter.clone(), self.options.clone()).map_err(to_py)
    }
}

/// Refuses spectra that are not reflectances, as the library's CSV base reader does.
fn check_reflectances(named: &Named) -> PyResult<()> {
    for (name, s) in named.names.iter().zip(&named.spectra) {
        let (lo, hi) = s.range();
        if lo < -0.01 || hi > 1.01 {
            return Err(value_error(format!(
                "base '{}': spectrum '{name}': values from {lo} to {hi} are not reflectances in [0, 1] (percent?)",
                named.name
            )));
        }
    }
    Ok(())
}

/// The maximum-entropy options, each the library's default unless given.
fn maxent_options(options: &Bound<'_, PyDict>) -> PyResult<MaxentOptions> {
    let d = MaxentOptions::default();
    let parse = |key: &str| -> PyResult<Option<String>> { get::<String>(options, key) };
    let o = MaxentOptions {
        space: parse("maxent_space")?.map(|s| s.parse()).transpose().map_err(to_py)?.unwrap_or(d.space),
        neighbours: count(options, "neighbours", 1..=1024)?.unwrap_or(d.neighbours),
        radius: number(options, "radius")?.unwrap_or(d.radius),
        scale: parse("radius_scale")?.map(|s| s.parse()).transpose().map_err(to_py)?.unwrap_or(d.scale),
        kernel: parse("kernel")?.map(|s| s.parse()).transpose().map_err(to_py)?.unwrap_or(d.kernel),
        surface_weight: number(options, "surface_weight")?.unwrap_or(d.surface_weight),
        surface_neighbours: count(options, "surface_neighbours", 1..=1024)?.unwrap_or(d.surface_neighbours),
        surface_radius: number(options, "surface_radius")?.unwrap_or(d.surface_radius),
        surface_stride: count(options, "surface_stride", 1..=1000)?.unwrap_or(d.surface_stride),
        bouguer: get::<bool>(options, "blend_bouguer")?.unwrap_or(d.bouguer),
        widen: d.widen,
    };
    Ok(o)
}

/// The method by name.
pub fn method_kind(name: &str) -> PyResult<MethodKind> {
    name.parse::<MethodKind>().map_err(to_py)
}

/// The recipe of `kind` with the options' table and maxent settings, tables over `space`.
pub fn recipe(options: &Bound<'_, PyDict>, kind: MethodKind, space: RgbSpace) -> PyResult<Recipe> {
    let d = Recipe::new(kind);
    let grid_nodes = match get::<String>(options, "grid_construction")? {
        Some(n) => method_kind(&n)?,
        None => d.grid_nodes,
    };
    Ok(Recipe {
        space,
        grid_resolution: count(options, "grid_resolution", 2..=tetraspec::tables::grid::MAX_RESOLUTION)?
            .unwrap_or(d.grid_resolution),
        grid_nodes,
        sigmoid_resolution: count(
            options,
            "sigmoid_resolution",
            2..=tetraspec::tables::SigmoidTable::MAX_RESOLUTION,
        )?
        .unwrap_or(d.sigmoid_resolution),
        maxent: maxent_options(options)?,
        ..d
    })
}

/// Everything a method is made of.
pub struct Setup {
    pub colorimeter: Colorimeter,
    pub base: BaseOptions,
    pub recipe: Recipe,
}

impl Setup {
    /// Reads the options; `method` and `space` (of tables) by name.
    pub fn from(options: &Bound<'_, PyDict>) -> PyResult<Setup> {
        let kind = method_kind(&get::<String>(options, "method")?.unwrap_or_else(|| "tetra".into()))?;
        let space = space(&get::<String>(options, "space")?.unwrap_or_else(|| "srgb".into()))?;
        Ok(Setup {
            colorimeter: colorimeter(options)?,
            base: BaseOptions::from(options)?,
            recipe: recipe(options, kind, space)?,
        })
    }

    /// The upsampler when the recipe needs one (the sigmoid table needs none).
    pub fn upsampler(&self) -> PyResult<Option<Arc<Upsampler>>> {
        let needs = self.recipe.kind.uses_base()
            || (self.recipe.kind == MethodKind::Grid && self.recipe.grid_nodes.uses_base());
        Ok(if needs { Some(Arc::new(self.base.upsampler(&self.colorimeter)?)) } else { None })
    }

    /// The method built in memory.
    pub fn build(&self) -> PyResult<Arc<dyn Method>> {
        let up = self.upsampler()?;
        self.recipe.build(&self.colorimeter, given(up)).map_err(to_py)
    }

    /// The base set's fingerprint when the base options are not all defaults: what a table
    /// file given along with them must have been baked from.
    pub fn base_fingerprint(&self) -> PyResult<Option<String>> {
        if self.base.is_default {
            return Ok(None);
        }
        Ok(self.base.upsampler(&self.colorimeter)?.base_fingerprint())
    }
}

/// Hands a [`Recipe`] the upsampler built for it.
pub fn given(up: Option<Arc<Upsampler>>) -> impl FnOnce() -> tetraspec::Result<Arc<Upsampler>> {
    move || up.ok_or_else(|| tetraspec::Error::InvalidParameter("no base set was built".into()))
}
