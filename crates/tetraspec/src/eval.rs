//! Evaluation against measured reflectances: how close constructed spectra come to real ones.
//!
//! For each measured reflectance `R` with colour `P` (under the upsampler's illuminant and
//! observer), the construction `R'` for `P` is compared with `R`:
//!
//! - **spectral RMSE** over 400-700 nm: `sqrt(mean_i (R_i - R'_i)^2)`;
//! - **round trip**: CIEDE2000 between `P` and the colour of `R'` (zero to rounding unless the
//!   colour was mapped);
//! - **metamerism**: CIEDE2000 between the colours of `R` and `R'` under illuminant A and under
//!   F11 (each relative to that illuminant's white, same observer). Two spectra with the same
//!   colour under D65 can differ under another light; real-looking spectra differ little.
//!
//! Results are summarised as median, 95th percentile and maximum.
//! [`cross_validate`] reconstructs a base set from the rest of itself, fold by fold, so that a
//! spectrum is never its own neighbour. Any [`Method`] can be evaluated.

use std::collections::BTreeMap;
use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;

use crate::base::{BaseSet, Bouguer, SourceKind};
use crate::cie::{Colorimeter, Illuminant, ObjectColorSolid};
use crate::color::{RgbSpace, delta_e2000};
use crate::construct::{Options, Upsampler};
use crate::error::Result;
use crate::methods::{Method, Provenance, Recipe, Status};
use crate::random::SplitMix64;
use crate::spectrum::Spectrum;

/// Median, 95th percentile and maximum of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// The median.
    pub median: f64,
    /// The 95th percentile (nearest rank).
    pub p95: f64,
    /// The largest value.
    pub max: f64,
}

impl Summary {
    /// Summarises `values` (NaN-free); all zero for an empty sample.
    pub fn of(values: &[f64]) -> Self {
        match Sorted::of(values) {
            Some(v) => Summary { median: v.median(), p95: v.rank(0.95), max: v.max() },
            None => Summary::default(),
        }
    }
}

/// A non-empty sample in increasing order, for its quantiles.
struct Sorted(Vec<f64>);

impl Sorted {
    fn of(values: &[f64]) -> Option<Self> {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        (!v.is_empty()).then_some(Sorted(v))
    }

    /// The `q` quantile by nearest rank.
    fn rank(&self, q: f64) -> f64 {
        let v = &self.0;
        v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1]
    }

    fn median(&self) -> f64 {
        let v = &self.0;
        if v.len() % 2 == 1 { v[v.len() / 2] } else { 0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2]) }
    }

    fn max(&self) -> f64 {
        self.0[self.0.len() - 1]
    }
}

/// Per-spectrum errors of one evaluation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Errors {
    /// Spectral RMSE over 400-700 nm.
    pub rmse: Vec<f64>,
    /// Round-trip CIEDE2000.
    pub round_trip: Vec<f64>,
    /// CIEDE2000 under illuminant A.
    pub metamerism_a: Vec<f64>,
    /// CIEDE2000 under illuminant F11.
    pub metamerism_f11: Vec<f64>,
    /// How each colour was answered.
    pub provenance: Vec<Provenance>,
}

/// The summary of an evaluation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// Number of reflectances evaluated.
    pub count: usize,
    /// Spectral RMSE over 400-700 nm.
    pub rmse: Summary,
    /// Round-trip CIEDE2000.
    pub round_trip_de2000: Summary,
    /// Metamerism under A.
    pub metamerism_a_de2000: Summary,
    /// Metamerism under F11.
    pub metamerism_f11_de2000: Summary,
    /// Share of colours answered without mapping (inside the base hull, or a table's cube).
    pub in_hull: f64,
    /// Colours per step ([`Provenance::step_name`]).
    pub steps: BTreeMap<&'static str, usize>,
    /// Median spectral RMSE of the colours each step answered.
    pub step_rmse_median: BTreeMap<&'static str, f64>,
}

impl Errors {
    /// Appends another evaluation's errors.
    pub fn extend(&mut self, other: Errors) {
        self.rmse.extend(other.rmse);
        self.round_trip.extend(other.round_trip);
        self.metamerism_a.extend(other.metamerism_a);
        self.metamerism_f11.extend(other.metamerism_f11);
        self.provenance.extend(other.provenance);
    }

    /// The summary.
    pub fn report(&self) -> Report {
        let count = self.rmse.len();
        let mut by_step: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
        for (p, rmse) in self.provenance.iter().zip(&self.rmse) {
            by_step.entry(p.step_name()).or_default().push(*rmse);
        }
        let steps: BTreeMap<&'static str, usize> = by_step.iter().map(|(k, v)| (*k, v.len())).collect();
        let mapped = self.provenance.iter().filter(|p| p.status() == Status::Mapped).count();
        Report {
            count,
            rmse: Summary::of(&self.rmse),
            round_trip_de2000: Summary::of(&self.round_trip),
            metamerism_a_de2000: Summary::of(&self.metamerism_a),
            metamerism_f11_de2000: Summary::of(&self.metamerism_f11),
            in_hull: if count == 0 { 0.0 } else { 1.0 - mapped as f64 / count as f64 },
            step_rmse_median: by_step.iter().map(|(k, v)| (*k, Summary::of(v).median)).collect(),
            steps,
        }
    }
}

/// Colorimeters for the metamerism illuminants, with the upsampler's observer.
struct Metamerism {
    a: Colorimeter,
    f11: Colorimeter,
}

impl Metamerism {
    fn new(colorimeter: &Colorimeter) -> Result<Self> {
        Ok(Metamerism {
            a: Colorimeter::new(Illuminant::named("A")?, colorimeter.observer())?,
            f11: Colorimeter::new(Illuminant::named("F11")?, colorimeter.observer())?,
        })
    }

    fn de(c: &Colorimeter, x: &Spectrum, y: &Spectrum) -> f64 {
        delta_e2000(c.lab(c.xyz(x)), c.lab(c.xyz(y)))
    }
}

/// Reconstructs each of `references` from its colour under the method's colorimeter.
pub fn evaluate(method: &dyn Method, references: &[Spectrum]) -> Result<Errors> {
    let colorimeter = method.colorimeter();
    let meta = Metamerism::new(colorimeter)?;
    let rows: Vec<_> = references
        .par_iter()
        .map(|r| {
            let xyz = colorimeter.xyz(r);
            let answer = method.answer_xyz(xyz)?;
            let s = &answer.spectrum;
            let de = delta_e2000(colorimeter.lab(xyz), colorimeter.lab(colorimeter.xyz(s)));
            Ok((
                r.rmse(s, 400.0, 700.0),
                de,
                Metamerism::de(&meta.a, r, s),
                Metamerism::de(&meta.f11, r, s),
                answer.provenance,
            ))
        })
        .collect::<Result<_>>()?;
    let mut errors = Errors::default();
    for (rmse, de, a, f11, provenance) in rows {
        errors.rmse.push(rmse);
        errors.round_trip.push(de);
        errors.metamerism_a.push(a);
        errors.metamerism_f11.push(f11);
        errors.provenance.push(provenance);
    }
    Ok(errors)
}

/// Seeded ramps of colours: straight segments between random points of `[lo, hi]^3` in a
/// working space's linear RGB, each cut into equal steps. The smoothness of a method is how
/// far the spectra of adjacent colours differ where their colours are close: a method whose
/// spectra jump shows bands under other lights than the one they were matched under.
#[derive(Clone, Debug, PartialEq)]
pub struct Ramps {
    /// The working space of the ramps' linear RGB.
    pub space: RgbSpace,
    /// Number of segments.
    pub segments: usize,
    /// Equal steps per segment (each segment has `steps + 1` colours).
    pub steps: usize,
    /// The range of every component of the segments' ends.
    pub range: [f64; 2],
    /// Seed of the ends.
    pub seed: u64,
}

impl Default for Ramps {
    /// 50 segments of 400 steps between random points of [0.1, 0.9]^3 of linear sRGB, seed 1.
    fn default() -> Self {
        Ramps { space: RgbSpace::Srgb, segments: 50, steps: 400, range: [0.1, 0.9], seed: 1 }
    }
}

impl Ramps {
    /// The segments' colours, as linear RGB, segment after segment.
    pub fn colours(&self) -> Vec<Vec<[f64; 3]>> {
        let mut rng = SplitMix64::new(self.seed);
        let [lo, hi] = self.range;
        let mut point = || [0; 3].map(|_| lo + (hi - lo) * rng.next_f64());
        (0..self.segments)
            .map(|_| {
                let (a, b) = (point(), point());
                (0..=self.steps)
                    .map(|j| {
                        let t = j as f64 / self.steps as f64;
                        std::array::from_fn(|k| a[k] + t * (b[k] - a[k]))
                    })
                    .collect()
            })
            .collect()
    }
}

/// Per adjacent pair of ramp colours: how far their spectra differ.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Steps {
    /// CIEDE2000 between the two spectra's colours under illuminant A.
    pub a: Vec<f64>,
    /// The same under F11.
    pub f11: Vec<f64>,
    /// The same under the method's own illuminant (the colours' own step).
    pub own: Vec<f64>,
    /// The largest difference of the two spectra at any wavelength.
    pub jump: Vec<f64>,
    /// Whether the two were answered by different steps of the method.
    pub switch: Vec<bool>,
    /// How each colour of the ramps was answered.
    pub provenance: Vec<Provenance>,
}

/// Median, 99th percentile and maximum of a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Tail {
    /// The median.
    pub median: f64,
    /// The 99th percentile (nearest rank).
    pub p99: f64,
    /// The largest value.
    pub max: f64,
}

impl Tail {
    /// Summarises `values` (NaN-free); all zero for an empty sample.
    pub fn of(values: &[f64]) -> Self {
        match Sorted::of(values) {
            Some(v) => Tail { median: v.median(), p99: v.rank(0.99), max: v.max() },
            None => Tail::default(),
        }
    }
}

/// The summary of a method's smoothness along [`Ramps`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Smoothness {
    /// Number of adjacent pairs.
    pub steps: usize,
    /// CIEDE2000 of a step under A.
    pub a_de2000: Tail,
    /// CIEDE2000 of a step under F11.
    pub f11_de2000: Tail,
    /// CIEDE2000 of a step under the method's own illuminant.
    pub own_de2000: Tail,
    /// The largest spectral difference of a step.
    pub spectral_jump: Tail,
    /// Steps whose two colours were answered by different steps of the method.
    pub switches: usize,
    /// The ramps' colours per step of the method ([`Provenance::step_name`]).
    pub answered: BTreeMap<&'static str, usize>,
}

impl Steps {
    /// The summary.
    pub fn summary(&self) -> Smoothness {
        Smoothness {
            steps: self.a.len(),
            a_de2000: Tail::of(&self.a),
            f11_de2000: Tail::of(&self.f11),
            own_de2000: Tail::of(&self.own),
            spectral_jump: Tail::of(&self.jump),
            switches: self.switch.iter().filter(|s| **s).count(),
            answered: self.provenance.iter().fold(BTreeMap::new(), |mut m, p| {
                *m.entry(p.step_name()).or_insert(0) += 1;
                m
            }),
        }
    }
}

/// Answers every colour of `ramps` with `method` and measures each step, whatever its status.
pub fn smoothness(method: &dyn Method, ramps: &Ramps) -> Result<Steps> {
    let colorimeter = method.colorimeter();
    let meta = Metamerism::new(colorimeter)?;
    let segments: Vec<Vec<(Spectrum, Provenance)>> = ramps
        .colours()
        .par_iter()
        .map(|segment| {
            segment
                .iter()
                .map(|&rgb| method.answer_rgb(ramps.space, rgb).map(|a| (a.spectrum, a.provenance)))
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<_>>()?;
    let mut steps = Steps::default();
    for segment in &segments {
        steps.provenance.extend(segment.iter().map(|s| s.1));
        for pair in segment.windows(2) {
            let ((x, px), (y, py)) = (&pair[0], &pair[1]);
            steps.a.push(Metamerism::de(&meta.a, x, y));
            steps.f11.push(Metamerism::de(&meta.f11, x, y));
            steps.own.push(Metamerism::de(colorimeter, x, y));
            let jump = x.values().iter().zip(y.values()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            steps.jump.push(jump);
            steps.switch.push(px != py);
        }
    }
    Ok(steps)
}

/// Whether the colour of `s` under `colorimeter` lies in the unit cube of `space`'s linear RGB
/// (to [`crate::tables::CUBE_TOLERANCE`]).
pub fn in_cube(colorimeter: &Colorimeter, space: RgbSpace, s: &Spectrum) -> bool {
    let rgb = colorimeter.xyz_to_rgb_color(space, colorimeter.xyz(s));
    crate::tables::inside_cube(rgb.map(|v| v as f32))
}

/// How much of the unit cube of a linear RGB space the construction reaches.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Coverage {
    /// Share of the grid's colours inside the hull of the base colours (exact colour).
    pub in_hull: f64,
    /// Share of the grid's colours some reflectance in [0, 1] can have.
    pub realisable: f64,
    /// Largest CIEDE2000 of a mapped colour that is realisable (the shell between hull and solid).
    pub shell_max_de2000: f64,
}

/// Coverage of an `n x n x n` grid over the unit cube of linear RGB `space`.
pub fn cube_coverage(up: &Upsampler, space: RgbSpace, n: usize) -> Coverage {
    let n = n.max(2);
    let step = 1.0 / (n - 1) as f64;
    let solid = ObjectColorSolid::new(up.colorimeter());
    let rows: Vec<(bool, bool, f64)> = (0..n * n * n)
        .into_par_iter()
        .map(|k| {
            let rgb = [k % n, k / n % n, k / (n * n)].map(|i| i as f64 * step);
            let xyz = up.colorimeter().rgb_to_xyz_color(space, rgb);
            let c = up.upsample_xyz(xyz).expect("grid colours are finite");
            let inside = c.status != Status::Mapped;
            let realisable = solid.contains(xyz);
            (inside, realisable, if !inside && realisable { c.delta_e2000() } else { 0.0 })
        })
        .collect();
    let share = |f: &dyn Fn(&(bool, bool, f64)) -> bool| {
        rows.iter().filter(|r| f(r)).count() as f64 / rows.len() as f64
    };
    Coverage {
        in_hull: share(&|r| r.0),
        realisable: share(&|r| r.1),
        shell_max_de2000: rows.iter().map(|r| r.2).fold(0.0, f64::max),
    }
}

/// Settings of a cross-validation.
#[derive(Clone, Debug)]
pub struct CrossValidation {
    /// Number of folds.
    pub folds: usize,
    /// Seed of the assignment of spectra to folds.
    pub seed: u64,
    /// Bouguer generation applied to the training spectra of each fold.
    pub bouguer: Bouguer,
    /// Construction options.
    pub options: Options,
    /// When given, only the measured spectra whose colours lie in the unit cube of this space's
    /// linear RGB are reconstructed (they still train the other folds): the colours a table
    /// over that cube answers without clamping.
    pub inside: Option<RgbSpace>,
}

impl Default for CrossValidation {
    fn default() -> Self {
        CrossValidation {
            folds: 5,
            seed: 1,
            bouguer: Bouguer::default(),
            options: Options::default(),
            inside: None,
        }
    }
}

/// k-fold cross-validation of the method `recipe` makes over the measured spectra of `base`:
/// each fold is reconstructed by the method built from an upsampler of the other folds (plus
/// their Bouguer spectra, and any non-measured spectra of `base`). A method that uses no base
/// set (the sigmoid table) is built once for every fold.
pub fn cross_validate(
    base: &BaseSet,
    colorimeter: &Colorimeter,
    cv: &CrossValidation,
    recipe: &Recipe,
) -> Result<Errors> {
    let shared: Option<Arc<dyn Method>> = if recipe.kind.uses_base() {
        None
    } else {
        let no_base = || Err(crate::Error::InvalidParameter(format!("{} uses no base set", recipe.kind)));
        Some(recipe.build(colorimeter, no_base)?)
    };
    cross_validate_with(base, colorimeter, cv, &|up, test| match &shared {
        Some(method) => evaluate(method.as_ref(), test),
        None => evaluate(recipe.build(colorimeter, || Ok(Arc::new(up)))?.as_ref(), test),
    })
}

/// As [`cross_validate`], with `fold(upsampler, test spectra)` evaluating each fold: a grid
/// baked from the fold's upsampler, say.
pub fn cross_validate_with(
    base: &BaseSet,
    colorimeter: &Colorimeter,
    cv: &CrossValidation,
    fold: &dyn Fn(Upsampler, &[Spectrum]) -> Result<Errors>,
) -> Result<Errors> {
    let folds = cv.folds.max(2);
    let measured: Vec<usize> =
        (0..base.len()).filter(|&i| base.source(i).kind == SourceKind::Measured).collect();
    let fold_of =
        |i: usize| SplitMix64::new(cv.seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)).below(folds);
    let mut errors = Errors::default();
    for k in 0..folds {
        let mut train = base.clone();
        train.retain(|i| base.source(i).kind != SourceKind::Measured || fold_of(i) != k);
        let train = train.with_bouguer(&cv.bouguer);
        let up = Upsampler::new(train, colorimeter.clone(), cv.options.clone())?;
        let test: Vec<Spectrum> = measured
            .iter()
            .filter(|&&i| fold_of(i) == k)
            .map(|&i| base.spectrum(i))
            .filter(|s| cv.inside.is_none_or(|space| in_cube(colorimeter, space, s)))
            .cloned()
            .collect();
        errors.extend(fold(up, &test)?);
    }
    Ok(errors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_statistics() {
        let s = Summary::of(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!((s.median, s.max), (3.0, 5.0));
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        let s = Summary::of(&v);
        assert_eq!((s.median, s.p95, s.max), (50.5, 95.0, 100.0));
    }

    #[test]
    fn a_method_that_returns_the_truth_scores_zero() {
        struct Oracle(Vec<Spectrum>, Colorimeter);
        impl Method for Oracle {
            fn kind(&self) -> crate::methods::MethodKind {
                crate::methods::MethodKind::Tetra
            }
            fn colorimeter(&self) -> &Colorimeter {
                &self.1
            }
            fn answer_xyz(&self, xyz: crate::color::Xyz) -> Result<crate::methods::Answer> {
                let s = self.0.iter().find(|s| self.1.xyz(s) == xyz).unwrap().clone();
                let p = Provenance::Tetra(crate::construct::Step::PaperTetrahedra);
                Ok(crate::methods::Answer::new(&self.1, xyz, s, p, Vec::new()))
            }
            fn lookup(self: Arc<Self>, _: RgbSpace) -> Result<Arc<dyn crate::methods::RgbToSpectrum>> {
                Err(crate::Error::InvalidParameter("the oracle has no fast path".into()))
            }
        }
        let refs: Vec<Spectrum> = BaseSet::munsell().spectra()[..20].to_vec();
        let c = Colorimeter::default();
        let e = evaluate(&Oracle(refs.clone(), c.clone()), &refs).unwrap();
        assert!(e.rmse.iter().chain(&e.metamerism_a).all(|&x| x == 0.0));
        assert_eq!(e.report().steps["paper-tetrahedra"], 20);
        assert_eq!(e.report().in_hull, 1.0);
    }

    #[test]
    fn cross_validation_never_uses_the_spectrum_itself() {
        let base = BaseSet::munsell();
        let cv = CrossValidation { bouguer: Bouguer::none(), ..Default::default() };
        let recipe = Recipe::new(crate::methods::MethodKind::Tetra);
        let e = cross_validate(&base, &Colorimeter::default(), &cv, &recipe).unwrap();
        assert_eq!(e.rmse.len(), base.len());
        // A spectrum found in its own training set would give RMSE 0 with paper tetrahedra.
        assert!(e.rmse.iter().filter(|&&x| x < 1e-9).count() < 5);
    }
}
