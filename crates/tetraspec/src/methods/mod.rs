//! One way from a colour to a spectrum: the [`Method`] trait that every method implements,
//! the typed [`Provenance`] of its answers, and the fast [`RgbToSpectrum`] lookups renderers
//! use.
//!
//! The methods ([`MethodKind`]):
//!
//! - `maxent`, [`crate::maxent::Maxent`]: the maximum-entropy blend of measured neighbours
//!   (exact, smooth in the colour, blends about a hundred measured spectra);
//! - `tetra`, [`crate::construct::Upsampler`]: the paper's construction (exact, a few
//!   microseconds, blends up to four measured spectra);
//! - `grid`, [`crate::tables::Grid`]: a table of a direct method's constructions over the RGB
//!   cube of a working space, blended trilinearly (constant time);
//! - `sigmoid`, [`crate::tables::SigmoidTable`]: the Jakob-Hanika 2019 sigmoid-polynomial
//!   table, the reference method.
//!
//! A [`Method`] answers XYZ (under its colorimeter's illuminant and observer, white Y = 1) or
//! linear RGB of any working space with an [`Answer`]: the spectrum, its [`Provenance`] (which
//! method, which step; for a table whether the input was inside its cube), the base spectra
//! blended with their weights, and the round-trip CIEDE2000. A colour is never answered with a
//! silently wrong spectrum: it is an error (non-finite input) or its status says `mapped`.
//!
//! [`Method::lookup`] gives the fast path for one working space, without provenance and
//! without allocation in the tables: one wavelength, four, or a whole spectrum. Inputs a
//! reflectance cannot have are brought onto what one can: tables clamp RGB to their cube (NaN
//! counts as 0), direct methods map the colour onto the hull of their base colours.
//!
//! ```
//! use std::sync::Arc;
//! use tetraspec::cie::Colorimeter;
//! use tetraspec::color::RgbSpace;
//! use tetraspec::methods::{Method, MethodKind, Recipe, Status};
//!
//! let colorimeter = Colorimeter::default();
//! let recipe = Recipe { grid_resolution: 8, ..Recipe::new(MethodKind::Grid) };
//! let grid = recipe.build(&colorimeter, || Ok(Arc::new(tetraspec::construct::Upsampler::default_d65()))).unwrap();
//! let answer = grid.answer_rgb(RgbSpace::Srgb, [0.6, 0.3, 0.2]).unwrap();
//! assert_eq!(answer.status(), Status::Exact);
//! assert!(answer.delta_e2000() < 1e-4);
//!
//! // The renderer's fast path: four wavelengths, no allocation.
//! let lookup = Arc::clone(&grid).lookup(RgbSpace::Srgb).unwrap();
//! let mut r = [0.0f32; 4];
//! lookup.values([0.6, 0.3, 0.2], &[450.0, 550.0, 650.0, 700.0], &mut r);
//! assert!(r[2] > r[0]);
//! ```

use std::fmt;
use std::str::FromStr;
use std::sync::Arc;

use serde::Serialize;

use crate::base::BaseSet;
use crate::cie::Colorimeter;
use crate::color::{Lab, RgbSpace, Xyz, delta_e2000};
use crate::construct::tetra::Corner;
use crate::construct::{Step, Upsampler};
use crate::error::{Error, Result};
use crate::spectrum::{SAMPLES, Spectrum};
use crate::tables::{Grid, SigmoidTable, Table};

/// The methods, by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodKind {
    /// The maximum-entropy blend of measured neighbours.
    Maxent,
    /// The paper's direct tetrahedral construction.
    Tetra,
    /// A grid table of a direct method's constructions.
    Grid,
    /// The Jakob-Hanika 2019 sigmoid table.
    Sigmoid,
}

impl MethodKind {
    /// Every method, in the order the command line lists them.
    pub const ALL: [MethodKind; 4] =
        [MethodKind::Maxent, MethodKind::Tetra, MethodKind::Grid, MethodKind::Sigmoid];

    /// The name the command line takes and reports print.
    pub const fn name(self) -> &'static str {
        match self {
            MethodKind::Maxent => "maxent",
            MethodKind::Tetra => "tetra",
            MethodKind::Grid => "grid",
            MethodKind::Sigmoid => "sigmoid",
        }
    }

    /// Whether the method is a precomputed table (a file can hold it).
    pub const fn is_table(self) -> bool {
        matches!(self, MethodKind::Grid | MethodKind::Sigmoid)
    }

    /// Whether the method is built from a base set of spectra (the sigmoid table is not).
    pub const fn uses_base(self) -> bool {
        !matches!(self, MethodKind::Sigmoid)
    }
}

impl fmt::Display for MethodKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for MethodKind {
    type Err = Error;

    /// A [`MethodKind::name`], ignoring case.
    fn from_str(s: &str) -> Result<Self> {
        let key = s.trim().to_ascii_lowercase();
        MethodKind::ALL.into_iter().find(|k| k.name() == key).ok_or_else(|| {
            let known: Vec<&str> = MethodKind::ALL.iter().map(|k| k.name()).collect();
            Error::InvalidParameter(format!("unknown method '{s}' (known: {})", known.join(", ")))
        })
    }
}

/// How a colour was answered, in one word.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The method's own rule answered with the colour asked for (for the construction, one of
    /// the paper's five tetrahedra; for a grid, a cell of exact nodes).
    Exact,
    /// A later step of the construction's fallback chain answered: exact colour all the same.
    Fallback,
    /// The sigmoid table: close to the colour (its fit and interpolation), never exact.
    Fitted,
    /// No reflectance of the method has the colour (outside the base hull, or a table's cube):
    /// it was brought onto what the method reaches; the answer's `delta_e2000` says how far.
    Mapped,
}

impl Status {
    /// `exact`, `fallback`, `fitted` or `mapped`.
    pub const fn name(self) -> &'static str {
        match self {
            Status::Exact => "exact",
            Status::Fallback => "fallback",
            Status::Fitted => "fitted",
            Status::Mapped => "mapped",
        }
    }
}

/// Where a table lookup's input lay.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TableInput {
    /// Inside the table's cube (and, for a grid, in a cell of exactly constructed nodes).
    Inside,
    /// Inside the cube, in a grid cell with a node whose colour was mapped onto the hull.
    MappedCell,
    /// Outside the cube: the RGB was clamped onto it.
    Clamped,
}

/// How an answer was made: the method, and its step or how a table met the input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Provenance {
    /// The maximum-entropy blend, and the step that answered.
    Maxent(crate::maxent::Step),
    /// The tetrahedral construction, and the step of its chain that answered.
    Tetra(Step),
    /// A grid table whose nodes the direct method `nodes` made.
    Grid {
        /// The method of the nodes' spectra.
        nodes: MethodKind,
        /// Where the input lay.
        input: TableInput,
    },
    /// The sigmoid table.
    Sigmoid {
        /// Where the input lay.
        input: TableInput,
    },
}

impl Provenance {
    /// The method that answered.
    pub const fn method(self) -> MethodKind {
        match self {
            Provenance::Maxent(_) => MethodKind::Maxent,
            Provenance::Tetra(_) => MethodKind::Tetra,
            Provenance::Grid { .. } => MethodKind::Grid,
            Provenance::Sigmoid { .. } => MethodKind::Sigmoid,
        }
    }

    /// The status this provenance gives an answer.
    pub const fn status(self) -> Status {
        match self {
            Provenance::Maxent(step) => step.status(),
            Provenance::Tetra(step) => step.status(),
            Provenance::Grid { input: TableInput::Inside, .. } => Status::Exact,
            Provenance::Sigmoid { input: TableInput::Inside } => Status::Fitted,
            Provenance::Grid { .. } | Provenance::Sigmoid { .. } => Status::Mapped,
        }
    }

    /// The step's name as reports print it: the construction's step (`paper-tetrahedra`, ...),
    /// or the table and where the input lay (`grid`, `grid-mapped-cell`, `grid-clamped`,
    /// `sigmoid`, `sigmoid-clamped`).
    pub const fn step_name(self) -> &'static str {
        match self {
            Provenance::Maxent(step) => step.name(),
            Provenance::Tetra(step) => step.name(),
            Provenance::Grid { input: TableInput::Inside, .. } => "grid",
            Provenance::Grid { input: TableInput::MappedCell, .. } => "grid-mapped-cell",
            Provenance::Grid { input: TableInput::Clamped, .. } => "grid-clamped",
            Provenance::Sigmoid { input: TableInput::Clamped } => "sigmoid-clamped",
            Provenance::Sigmoid { .. } => "sigmoid",
        }
    }
}

/// One base spectrum of a blend.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Contribution {
    /// Index in the method's base set ([`Method::base`]).
    pub index: usize,
    /// Its weight (the weights of a blend are at least 0 and sum to 1).
    pub weight: f64,
    /// The octant corner it filled, when the construction's octant search found it.
    pub corner: Option<Corner>,
}

/// A spectrum for a colour, and how it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// The reflectance, every value in [0, 1].
    pub spectrum: Spectrum,
    /// Which method and step made it.
    pub provenance: Provenance,
    /// The base spectra blended, with their weights; empty for tables, whose nodes are not
    /// base spectra.
    pub blend: Vec<Contribution>,
    /// The colour asked for (XYZ under the method's illuminant, white Y = 1).
    pub input_xyz: Xyz,
    /// The colour of `spectrum`.
    pub output_xyz: Xyz,
    /// The illuminant's white, for [`Answer::delta_e2000`].
    pub white: Xyz,
}

impl Answer {
    /// An answer for `input_xyz` whose colour is computed from `spectrum`.
    pub fn new(
        colorimeter: &Colorimeter,
        input_xyz: Xyz,
        spectrum: Spectrum,
        provenance: Provenance,
        blend: Vec<Contribution>,
    ) -> Self {
        let output_xyz = colorimeter.xyz(&spectrum);
        Answer { spectrum, provenance, blend, input_xyz, output_xyz, white: colorimeter.white() }
    }

    /// The status: exact, fallback, fitted or mapped.
    pub fn status(&self) -> Status {
        self.provenance.status()
    }

    /// CIEDE2000 between the colour asked for and the colour of the spectrum (CIELAB relative
    /// to the illuminant's white): rounding noise for exact methods unless the status is
    /// `mapped`.
    pub fn delta_e2000(&self) -> f64 {
        delta_e2000(Lab::from_xyz(self.input_xyz, self.white), Lab::from_xyz(self.output_xyz, self.white))
    }
}

/// A way from a colour to a reflectance spectrum with its provenance. Implementations are
/// `Send + Sync` and immutable: share one across threads.
pub trait Method: Send + Sync {
    /// Which method this is.
    fn kind(&self) -> MethodKind;

    /// The illuminant and observer whose XYZ the method takes.
    fn colorimeter(&self) -> &Colorimeter;

    /// The base set that [`Answer::blend`] indexes, for methods that blend base spectra.
    fn base(&self) -> Option<&BaseSet> {
        None
    }

    /// [`BaseSet::fingerprint`] (hex) of the base spectra the method's answers come from, if
    /// they come from a base set.
    fn base_fingerprint(&self) -> Option<String> {
        self.base().map(|b| format!("{:016x}", b.fingerprint()))
    }

    /// The working space of a table (whose lookups take that space's linear RGB); `None` for
    /// methods that take any.
    fn table_space(&self) -> Option<RgbSpace> {
        None
    }

    /// The spectrum for an XYZ colour under [`Method::colorimeter`]; fails for a non-finite
    /// colour.
    fn answer_xyz(&self, xyz: Xyz) -> Result<Answer>;

    /// The spectrum for linear RGB of `space`; components outside [0, 1] are colours outside
    /// the space's gamut and take the same path as any colour.
    fn answer_rgb(&self, space: RgbSpace, rgb: [f64; 3]) -> Result<Answer> {
        check_finite_rgb(rgb)?;
        self.answer_xyz(self.colorimeter().rgb_to_xyz_color(space, rgb))
    }

    /// The fast path for linear RGB of `space`. A table gives itself, and refuses another
    /// space than its own; a direct method gives [`DirectRgb`].
    fn lookup(self: Arc<Self>, space: RgbSpace) -> Result<Arc<dyn RgbToSpectrum>>;

    /// Readies the method for a batch of about `queries` colours, where that pays: the
    /// construction then builds its index's candidate cells ([`Upsampler::prepare`]). Answers
    /// are the same either way.
    fn prepare(&self, queries: usize) {
        let _ = queries;
    }
}

/// Fails for RGB with a non-finite component.
pub(crate) fn check_finite_rgb(rgb: [f64; 3]) -> Result<()> {
    if rgb.iter().any(|v| !v.is_finite()) {
        return Err(Error::InvalidColor(format!("RGB {rgb:?} has a non-finite component")));
    }
    Ok(())
}

/// Linear RGB of one working space to reflectance: the renderer's inner loop.
///
/// Implementations are `Send + Sync`; tables do not allocate per lookup.
pub trait RgbToSpectrum: Send + Sync {
    /// The working space whose linear RGB the lookups take.
    fn space(&self) -> RgbSpace;

    /// The reflectance at `lambda_nm` for linear `rgb`.
    fn value(&self, rgb: [f32; 3], lambda_nm: f32) -> f32;

    /// Reflectances at several wavelengths (a renderer's hero wavelengths, say) at once.
    fn values(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) {
        for (o, &l) in out.iter_mut().zip(lambdas_nm) {
            *o = self.value(rgb, l);
        }
    }

    /// The reflectance on the canonical 380-780 nm / 5 nm grid.
    fn spectrum(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.value(rgb, crate::spectrum::wavelength(i) as f32);
        }
    }

    /// [`RgbToSpectrum::spectrum`], and whether `rgb` had to be brought onto what a reflectance
    /// can have first: clamped to a table's unit cube, or mapped onto a direct method's hull.
    /// Converters count these to report them. The default is the table's rule, the cube.
    ///
    /// ```
    /// use tetraspec::methods::RgbToSpectrum;
    /// let grid = &*tetraspec::tables::grid::DEFAULT_SRGB;
    /// let mut s = [0.0; tetraspec::spectrum::SAMPLES];
    /// assert!(!grid.spectrum_mapped([0.2, 0.5, 0.3], &mut s));
    /// assert!(grid.spectrum_mapped([1e7, 1e7, 1e7], &mut s));
    /// assert!(s.iter().all(|v| (0.99..=1.0).contains(v))); // white, not black
    /// ```
    fn spectrum_mapped(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) -> bool {
        self.spectrum(rgb, out);
        !crate::tables::inside_cube(rgb)
    }

    /// [`RgbToSpectrum::values`], and whether `rgb` was brought onto what a reflectance can
    /// have, as [`RgbToSpectrum::spectrum_mapped`] says.
    fn values_mapped(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) -> bool {
        self.values(rgb, lambdas_nm, out);
        !crate::tables::inside_cube(rgb)
    }
}

/// A direct method's fast path for linear RGB of one space: each lookup constructs the
/// spectrum (microseconds, allocating in the construction's rarer steps). A NaN component
/// counts as 0 and an infinite one as the largest `f32`, so that every input has an answer:
/// colours no reflectance has, however bright, are mapped onto the hull.
#[derive(Clone, Debug)]
pub struct DirectRgb<M> {
    method: Arc<M>,
    space: RgbSpace,
}

impl<M: Method> DirectRgb<M> {
    /// The fast path of `method` for linear RGB of `space`.
    pub fn new(method: Arc<M>, space: RgbSpace) -> Self {
        DirectRgb { method, space }
    }

    fn answer(&self, rgb: [f32; 3]) -> Answer {
        let rgb = rgb.map(|v| if v.is_nan() { 0.0 } else { v.clamp(f32::MIN, f32::MAX) });
        match self.method.answer_rgb(self.space, rgb.map(f64::from)) {
            Ok(a) => a,
            Err(e) => unreachable!("a finite colour is always answered: {e}"),
        }
    }

    fn construct(&self, rgb: [f32; 3]) -> Spectrum {
        self.answer(rgb).spectrum
    }
}

impl<M: Method> RgbToSpectrum for DirectRgb<M> {
    fn space(&self) -> RgbSpace {
        self.space
    }

    fn value(&self, rgb: [f32; 3], lambda_nm: f32) -> f32 {
        self.construct(rgb).value_at(f64::from(lambda_nm)) as f32
    }

    fn values(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) {
        let s = self.construct(rgb);
        for (o, &l) in out.iter_mut().zip(lambdas_nm) {
            *o = s.value_at(f64::from(l)) as f32;
        }
    }

    fn spectrum(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) {
        let s = self.construct(rgb);
        for (o, v) in out.iter_mut().zip(s.values()) {
            *o = *v as f32;
        }
    }

    fn spectrum_mapped(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) -> bool {
        let a = self.answer(rgb);
        for (o, v) in out.iter_mut().zip(a.spectrum.values()) {
            *o = *v as f32;
        }
        a.status() == Status::Mapped
    }

    fn values_mapped(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) -> bool {
        let a = self.answer(rgb);
        for (o, &l) in out.iter_mut().zip(lambdas_nm) {
            *o = a.spectrum.value_at(f64::from(l)) as f32;
        }
        a.status() == Status::Mapped
    }
}

/// How to make a method in memory: what the command line's `--method` and table options say.
#[derive(Clone, Debug, PartialEq)]
pub struct Recipe {
    /// The method.
    pub kind: MethodKind,
    /// The working space of a table.
    pub space: RgbSpace,
    /// Nodes per axis of a grid.
    pub grid_resolution: usize,
    /// The direct method whose constructions a grid's nodes hold.
    pub grid_nodes: MethodKind,
    /// Nodes per axis of a sigmoid table.
    pub sigmoid_resolution: usize,
    /// The settings of the maximum-entropy blend.
    pub maxent: crate::maxent::Options,
}

impl Recipe {
    /// `kind` with the default settings: sRGB, a 16^3 grid of tetra constructions, a 64^3
    /// sigmoid table.
    pub fn new(kind: MethodKind) -> Self {
        Recipe {
            kind,
            space: RgbSpace::Srgb,
            grid_resolution: crate::tables::grid::DEFAULT_RESOLUTION,
            grid_nodes: MethodKind::Tetra,
            sigmoid_resolution: SigmoidTable::DEFAULT_RESOLUTION,
            maxent: crate::maxent::Options::default(),
        }
    }

    /// Builds the method for colours under `colorimeter`; `upsampler` makes the direct
    /// construction (over the caller's base set, under the same colorimeter) when the method
    /// needs one, and is not called otherwise.
    pub fn build(
        &self,
        colorimeter: &Colorimeter,
        upsampler: impl FnOnce() -> Result<Arc<Upsampler>>,
    ) -> Result<Arc<dyn Method>> {
        match self.kind {
            MethodKind::Maxent => {
                Ok(Arc::new(crate::maxent::Maxent::new(upsampler()?, self.maxent.clone())?))
            }
            MethodKind::Tetra => Ok(upsampler()?),
            MethodKind::Grid | MethodKind::Sigmoid => {
                Ok(self.table(colorimeter, upsampler, &|_, _| {})?.into_method())
            }
        }
    }

    /// Bakes the table of a table method, calling `progress(done, total)` as it goes (see
    /// [`Grid::bake`] and [`SigmoidTable::bake`]).
    pub fn table(
        &self,
        colorimeter: &Colorimeter,
        upsampler: impl FnOnce() -> Result<Arc<Upsampler>>,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<Table> {
        match self.kind {
            MethodKind::Grid => {
                if self.grid_nodes.is_table() {
                    return Err(Error::InvalidParameter(format!(
                        "a grid's nodes come from a direct method, not {}",
                        self.grid_nodes
                    )));
                }
                let nodes = Recipe { kind: self.grid_nodes, ..self.clone() }.build(colorimeter, upsampler)?;
                Ok(Table::Grid(Grid::bake(nodes.as_ref(), self.space, self.grid_resolution, progress)?))
            }
            MethodKind::Sigmoid => Ok(Table::Sigmoid(SigmoidTable::bake(
                colorimeter,
                self.space,
                self.sigmoid_resolution,
                progress,
            )?)),
            kind => Err(Error::InvalidParameter(format!("{kind} is no table"))),
        }
    }
}

/// The scale `s = 2 max(rgb)` of an RGB emission (see [`rgb_emission`]); 0 for black.
pub fn emission_scale(rgb: [f64; 3]) -> f64 {
    2.0 * rgb.iter().copied().fold(0.0, f64::max)
}

/// The radiance of an RGB emitter as pbrt-v4 (`RGBIlluminantSpectrum`) and Mitsuba 3 make it:
/// `L(lambda) = s R(rgb / s)(lambda) S(lambda)` with `s = 2 max(rgb)`, so that the
/// reflectance `R` looked up stays well inside the table's range, and `S` the illuminant of
/// the RGB space's white scaled to luminance 1 (`sum S ybar = sum ybar`). The radiance's
/// colour, `sum L cmf / sum ybar`, is then the colour of `rgb`; black gives no light.
///
/// ```
/// use tetraspec::cie::Colorimeter;
/// use tetraspec::methods::{RgbToSpectrum, rgb_emission};
/// let grid = &*tetraspec::tables::grid::DEFAULT_SRGB;
/// let d65 = Colorimeter::default().unit_luminance_illuminant().values().map(|v| v as f32);
/// let l = rgb_emission(grid, [4.0, 2.0, 1.0], &d65);
/// assert!(l.iter().all(|v| *v >= 0.0) && l[60] > l[20]); // a warm light
/// ```
pub fn rgb_emission(
    lookup: &dyn RgbToSpectrum,
    rgb: [f32; 3],
    illuminant: &[f32; SAMPLES],
) -> [f32; SAMPLES] {
    let scale = emission_scale(rgb.map(f64::from)) as f32;
    if scale <= 0.0 {
        return [0.0; SAMPLES];
    }
    let mut r = [0.0; SAMPLES];
    lookup.spectrum(rgb.map(|v| v / scale), &mut r);
    std::array::from_fn(|i| scale * r[i] * illuminant[i])
}

/// [`rgb_emission`] through a method with provenance: the emission of the colour `xyz` (under
/// the method's colorimeter) whose linear RGB of `space` sets the scale. Returns the
/// reflectance's answer (for `xyz / s`) and the radiance, `s R S` with `S` the method's
/// illuminant at luminance 1.
pub fn emission(method: &dyn Method, space: RgbSpace, xyz: Xyz) -> Result<(Answer, Spectrum)> {
    let colorimeter = method.colorimeter();
    let scale = emission_scale(colorimeter.xyz_to_rgb_color(space, xyz));
    if scale <= 0.0 || !scale.is_finite() {
        let black = method.answer_xyz(Xyz::new(0.0, 0.0, 0.0))?;
        return Ok((black, Spectrum::constant(0.0)));
    }
    let answer = method.answer_xyz(Xyz::from(xyz.to_vec3() / scale))?;
    let s = colorimeter.unit_luminance_illuminant();
    let radiance =
        Spectrum::new(std::array::from_fn(|i| scale * answer.spectrum.values()[i] * s.values()[i]));
    Ok((answer, radiance))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_names_round_trip() {
        for k in MethodKind::ALL {
            assert_eq!(k.name().parse::<MethodKind>().unwrap(), k);
            assert_eq!(k.to_string().to_uppercase().parse::<MethodKind>().unwrap(), k);
        }
        let e = "lut".parse::<MethodKind>().unwrap_err().to_string();
        assert!(e.contains("'lut'") && e.contains("tetra, grid, sigmoid"), "{e}");
    }

    #[test]
    fn provenance_gives_status_and_names() {
        let grid = |input| Provenance::Grid { nodes: MethodKind::Tetra, input };
        assert_eq!(grid(TableInput::Inside).status(), Status::Exact);
        assert_eq!(grid(TableInput::MappedCell).status(), Status::Mapped);
        assert_eq!(grid(TableInput::Clamped).step_name(), "grid-clamped");
        assert_eq!(Provenance::Sigmoid { input: TableInput::Inside }.status(), Status::Fitted);
        assert_eq!(Provenance::Sigmoid { input: TableInput::Clamped }.status(), Status::Mapped);
        assert_eq!(Provenance::Tetra(Step::PaperTetrahedra).status(), Status::Exact);
        assert_eq!(Provenance::Tetra(Step::SurfaceHull).status(), Status::Fallback);
        assert_eq!(Provenance::Tetra(Step::MappedToHull).method(), MethodKind::Tetra);
    }

    #[test]
    fn direct_lookups_answer_every_input_and_never_black_by_accident() {
        let up = Arc::new(Upsampler::default_d65());
        let lookup = Arc::clone(&up).lookup(RgbSpace::Srgb).unwrap();
        let mut s = [0f32; SAMPLES];
        // Far brighter than white (an HDR texel): mapped onto the hull, the brightest white.
        lookup.spectrum([1e7, 1e7, 1e7], &mut s);
        assert!(s.iter().all(|v| (0.9..=1.0).contains(v)), "{s:?}");
        lookup.spectrum([f32::INFINITY, 0.5, f32::NAN], &mut s);
        assert!(s.iter().all(|v| (0.0..=1.0).contains(v)) && s.iter().any(|v| *v > 0.1), "{s:?}");
        // In the gamut, the same spectrum as the construction with provenance.
        lookup.spectrum([0.3, 0.5, 0.2], &mut s);
        let a = up.answer_rgb(RgbSpace::Srgb, [0.3f32, 0.5, 0.2].map(f64::from)).unwrap();
        for (x, y) in s.iter().zip(a.spectrum.values()) {
            assert_eq!(*x, *y as f32);
        }
        assert_eq!(a.provenance, Provenance::Tetra(Step::PaperTetrahedra));
        assert_eq!(
            a.blend.len(),
            up.upsample_rgb(RgbSpace::Srgb, [0.3f32, 0.5, 0.2].map(f64::from)).unwrap().blend().len()
        );
    }

    #[test]
    fn emission_of_black_is_dark_and_a_scaled_colour_keeps_its_colour() {
        let up = Upsampler::default_d65();
        let c = up.colorimeter().clone();
        let (_, dark) = emission(&up, RgbSpace::Srgb, Xyz::new(0.0, 0.0, 0.0)).unwrap();
        assert!(dark.values().iter().all(|v| *v == 0.0));
        let rgb = [3.0, 1.5, 0.5];
        let xyz = c.rgb_to_xyz_color(RgbSpace::Srgb, rgb);
        let (answer, radiance) = emission(&up, RgbSpace::Srgb, xyz).unwrap();
        assert_eq!(answer.status(), Status::Exact);
        // The radiance's colour (white luminance 1) is the colour asked for.
        let cmf = crate::cie::Observer::Cie1931.cmfs();
        let y_sum: f64 = cmf[1].values().iter().sum();
        for (k, want) in xyz.to_array().iter().enumerate() {
            let got: f64 =
                radiance.values().iter().zip(cmf[k].values()).map(|(l, c)| l * c).sum::<f64>() / y_sum;
            assert!((got - want).abs() < 1e-6 * want.abs().max(1.0), "{k}: {got} vs {want}");
        }
    }
}
