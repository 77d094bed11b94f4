//! The maximum-entropy blend of measured neighbours: a construction that is exact, bounded,
//! made of measured spectra, and smooth in the colour.
//!
//! The paper's construction ([`crate::construct`]) blends one tetrahedron of octant neighbours,
//! so its spectrum jumps wherever a neighbour changes. This method blends *all* base colours
//! near the query, with weights that move continuously with it. For a colour `x` (XYZ under
//! the illuminant, white Y = 1):
//!
//! 1. **Neighbours.** In the construction space ([`ConstructionSpace`], distances `d_i` from
//!    `x`), the radius `r(x) = c d_k(x)` is `c` times the distance to the `k`-th nearest
//!    measured (or Bouguer) colour, and every measured colour closer than `r` takes part. The
//!    synthetic surface spectra ([`crate::base::SurfaceSpectra`]) take part likewise with
//!    their own radius, `c` times the distance to their `k`-th nearest.
//! 2. **Prior.** Each takes the prior weight `pi_i = t K(d_i / r)` with a kernel that falls to
//!    exactly zero at 1 ([`Kernel`]), `t = 1` for measured spectra and the small
//!    `t = surface_weight` for synthetic ones, so that they matter only where measured spectra
//!    cannot reach `x`. A colour entering or leaving the set carries zero weight, and `r(x)` is
//!    continuous: the prior is continuous in `x`.
//! 3. **Weights.** `w_i = pi_i exp(lambda . (x_i - x)) / Z`, with `lambda` in R^3 solving
//!    `sum_i w_i x_i = x`: the blend closest to the prior in relative entropy among those with
//!    colour `x` ([`dual`]: Newton's method on the convex dual). A solution exists exactly when
//!    `x` lies strictly inside the hull of the neighbours, and `lambda` is then a smooth
//!    function of `x`.
//! 4. **Spectrum** `sum_i w_i R_i`: a convex blend of base spectra, so in [0, 1], with exactly
//!    the colour `x` (to the solver's tolerance, far below 1e-9 CIEDE2000).
//!
//! Where `x` is not strictly inside the neighbours' hull, the radius is widened
//! ([`Step::Widened`], with the surface spectra at full weight), and what remains goes to the
//! paper's construction with its fallback chain and mapping onto the hull
//! ([`Step::Construction`]). Those switches are where continuity can break; how often they
//! happen, and the measurements behind the defaults, are in `docs/measurements.md`.

pub mod dual;

use std::sync::Arc;

use glam::DVec3;

use crate::base::{BaseSet, SourceKind};
use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::construct::index::{OctantIndex, insert_smallest};
use crate::construct::{ConstructionSpace, Search, SpaceMap, Upsampler};
use crate::error::{Error, Result};
use crate::methods::{
    Answer, Contribution, DirectRgb, Method, MethodKind, Provenance, RgbToSpectrum, Status,
};
use crate::spectrum::Spectrum;

/// A prior kernel `K(t)` on `t = d / r` in [0, 1), zero from `t = 1` on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel {
    /// `(1 - t^2)^3`: smooth (twice continuously differentiable) at the edge.
    Triweight,
    /// `(1 - t^2)^2`: once continuously differentiable at the edge.
    Biweight,
    /// `exp(-a t^2 / (1 - t^2))`: Gaussian near the centre, infinitely smooth at the edge.
    Smooth(f64),
}

impl Kernel {
    /// `K(t)` for `t2 = t^2`.
    pub fn eval2(self, t2: f64) -> f64 {
        if t2.is_nan() || t2 >= 1.0 {
            return 0.0;
        }
        let u = 1.0 - t2;
        match self {
            Kernel::Triweight => u * u * u,
            Kernel::Biweight => u * u,
            Kernel::Smooth(a) => (-a * t2 / u).exp(),
        }
    }
}

impl std::fmt::Display for Kernel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Kernel::Triweight => f.write_str("triweight"),
            Kernel::Biweight => f.write_str("biweight"),
            Kernel::Smooth(a) => write!(f, "smooth:{a}"),
        }
    }
}

impl std::str::FromStr for Kernel {
    type Err = Error;

    /// `triweight`, `biweight` or `smooth:A` (`smooth` alone is `smooth:4`).
    fn from_str(s: &str) -> Result<Self> {
        let key = s.trim().to_ascii_lowercase();
        let bad = || {
            Error::InvalidParameter(format!("unknown kernel '{s}' (known: triweight, biweight, smooth:A)"))
        };
        match key.split_once(':') {
            None if key == "triweight" => Ok(Kernel::Triweight),
            None if key == "biweight" => Ok(Kernel::Biweight),
            None if key == "smooth" => Ok(Kernel::Smooth(4.0)),
            Some(("smooth", a)) => {
                a.parse().ok().filter(|a: &f64| a.is_finite() && *a > 0.0).map(Kernel::Smooth).ok_or_else(bad)
            }
            _ => Err(bad()),
        }
    }
}

impl std::fmt::Display for Scale {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Scale::Kth => "kth",
            Scale::Smooth => "smooth",
        })
    }
}

impl std::str::FromStr for Scale {
    type Err = Error;

    /// `kth` or `smooth`.
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "kth" => Ok(Scale::Kth),
            "smooth" => Ok(Scale::Smooth),
            _ => Err(Error::InvalidParameter(format!("unknown radius scale '{s}' (known: kth, smooth)"))),
        }
    }
}

/// How the scale `s` of the radius `r = c s` follows the query.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// `s = d_k`, the distance to the `k`-th nearest colour: continuous, but its gradient
    /// jumps where the `k`-th neighbour changes.
    Kth,
    /// `s` solves `sum_i (1 - d_i^2 / s^2)_+^3 = k`, a smooth count of neighbours: as smooth in
    /// the query as the count's kernel (twice continuously differentiable).
    Smooth,
}

/// Settings of a [`Maxent`].
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Where distances are taken.
    pub space: ConstructionSpace,
    /// The neighbour count `k` that sets the radius's scale.
    pub neighbours: usize,
    /// The radius factor `c`.
    pub radius: f64,
    /// How the radius's scale is found.
    pub scale: Scale,
    /// The prior kernel.
    pub kernel: Kernel,
    /// The prior factor `t` of the synthetic surface spectra (0: they join only when widened).
    pub surface_weight: f64,
    /// The neighbour count of the surface spectra's radius.
    pub surface_neighbours: usize,
    /// The radius factor of the surface spectra.
    pub surface_radius: f64,
    /// Every how many of the base's synthetic surface spectra the blend takes (1: all): the
    /// blend needs far fewer than the paper's construction does to reach the solid's surface,
    /// and each one it takes costs time.
    pub surface_stride: usize,
    /// Whether the Bouguer spectra are blended (else measured ones only, with surface spectra).
    pub bouguer: bool,
    /// The factor the radii grow by in the widened step.
    pub widen: f64,
}

impl Default for Options {
    /// The settings chosen by cross-validation (`docs/measurements.md`).
    fn default() -> Self {
        Options {
            space: ConstructionSpace::LinearRgb(RgbSpace::Rec2020),
            neighbours: 5,
            radius: 1.25,
            scale: Scale::Smooth,
            kernel: Kernel::Triweight,
            surface_weight: 1e-8,
            surface_neighbours: 4,
            surface_radius: 2.0,
            surface_stride: 16,
            bouguer: false,
            widen: 2.0,
        }
    }
}

/// The settings in a line, as `tetraspec info` and `eval` print them.
///
/// ```
/// let o = tetraspec::maxent::Options::default();
/// assert!(o.to_string().starts_with("rec2020, k 5, c 1.25"));
/// ```
impl std::fmt::Display for Options {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let tiers = if self.bouguer { "measured and Bouguer" } else { "measured" };
        write!(
            f,
            "{}, k {}, c {} ({} scale), {} kernel, {tiers} spectra; surface spectra 1 in {} at prior {:e}, k {}, c {}; widened x{}",
            self.space,
            self.neighbours,
            self.radius,
            self.scale,
            self.kernel,
            self.surface_stride,
            self.surface_weight,
            self.surface_neighbours,
            self.surface_radius,
            self.widen
        )
    }
}

impl Options {
    fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidParameter(format!("maxent: {m}")));
        for (what, k) in [("neighbours", self.neighbours), ("surface neighbours", self.surface_neighbours)] {
            if !(1..=1024).contains(&k) {
                return bad(format!("{what} {k} must be from 1 to 1024"));
            }
        }
        for (what, c) in [("radius factor", self.radius), ("surface radius factor", self.surface_radius)] {
            if !(c.is_finite() && c > 0.0 && c <= 16.0) {
                return bad(format!("{what} {c} must be above 0 and at most 16"));
            }
        }
        if !(self.surface_weight.is_finite() && (0.0..=1.0).contains(&self.surface_weight)) {
            return bad(format!("surface weight {} must be between 0 and 1", self.surface_weight));
        }
        if !(self.widen.is_finite() && self.widen >= 1.0 && self.widen <= 16.0) {
            return bad(format!("widening factor {} must be from 1 to 16", self.widen));
        }
        if !(1..=1000).contains(&self.surface_stride) {
            return bad(format!("surface stride {} must be from 1 to 1000", self.surface_stride));
        }
        if let Kernel::Smooth(a) = self.kernel
            && !(a.is_finite() && a > 0.0)
        {
            return bad(format!("kernel parameter {a} must be positive"));
        }
        Ok(())
    }
}

/// Which step of the maximum-entropy construction answered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// The blend of the neighbours within the radius.
    Neighbours,
    /// The blend of the neighbours within the widened radius, surface spectra at full weight.
    Widened,
    /// The paper's construction and the step of its chain that answered.
    Construction(crate::construct::Step),
}

impl Step {
    /// The status: `exact` for the neighbours' blend, `fallback` for the rest unless the
    /// construction mapped the colour.
    pub const fn status(self) -> Status {
        match self {
            Step::Neighbours => Status::Exact,
            Step::Construction(crate::construct::Step::MappedToHull) => Status::Mapped,
            _ => Status::Fallback,
        }
    }

    /// `maxent`, `maxent-widened`, or the construction's step name.
    pub const fn name(self) -> &'static str {
        match self {
            Step::Neighbours => "maxent",
            Step::Widened => "maxent-widened",
            Step::Construction(s) => s.name(),
        }
    }
}

/// Points per leaf of a tier's index: the radius queries scan every point of a leaf they
/// reach, and smaller leaves than the octant queries' waste fewer distances outside the radius.
const LEAF: usize = 32;

/// The base colours of one tier (measured, or synthetic) and their index, kept in the index's
/// position order so that the colours a query finds lie close together in memory.
#[derive(Clone, Debug)]
struct Tier {
    index: OctantIndex,
    /// Base indices of the tier's colours, by position.
    ids: Vec<u32>,
    /// Their construction-space coordinates, by position.
    points: Vec<DVec3>,
    /// Their XYZ, by position.
    xyz: Vec<DVec3>,
    /// The prior factor `t`.
    weight: f64,
    /// The neighbour count `k` and radius factor `c` of the tier's radius.
    k: usize,
    c: f64,
}

impl Tier {
    fn new(ids: Vec<u32>, map: &SpaceMap, up: &Upsampler, weight: f64, k: usize, c: f64) -> Option<Tier> {
        if ids.is_empty() {
            return None;
        }
        let points: Vec<DVec3> = ids.iter().map(|&i| map.apply(up.base_xyz(i as usize).to_vec3())).collect();
        let index = OctantIndex::with_leaf_size(points.clone(), LEAF);
        let ids: Vec<u32> = (0..ids.len() as u32).map(|p| ids[index.original_index(p) as usize]).collect();
        let points = (0..ids.len() as u32).map(|p| points[index.original_index(p) as usize]).collect();
        let xyz = ids.iter().map(|&i| up.base_xyz(i as usize).to_vec3()).collect();
        Some(Tier { index, ids, points, xyz, weight, k, c })
    }

    /// The tier's colours closer to `q` than `sqrt(r2)`, as (position, squared distance).
    fn within(&self, q: DVec3, r2: f64, search: Search, out: &mut Vec<(u32, f64)>) {
        out.clear();
        match search {
            Search::Index => self.index.within(q, r2, out),
            Search::Scan => out.extend(
                self.points
                    .iter()
                    .enumerate()
                    .map(|(i, p)| (i as u32, p.distance_squared(q)))
                    .filter(|e| e.1 < r2),
            ),
        }
    }

    /// The squared distance from `q` to the tier's `k`-th nearest colour.
    fn kth2(&self, q: DVec3, k: usize, search: Search) -> f64 {
        let k = k.clamp(1, self.points.len());
        match search {
            Search::Index => self.index.nearest(q, k).last().map_or(0.0, |e| e.1),
            Search::Scan => {
                let mut d: Vec<f64> = self.points.iter().map(|p| p.distance_squared(q)).collect();
                *d.select_nth_unstable_by(k - 1, f64::total_cmp).1
            }
        }
    }

    /// The colours around `q` that take part, as (position in the tier, squared kernel
    /// argument `t^2 = d^2 / r^2` in [0, 1)), within `r`, `c` times the scale `s` (widened by
    /// `factor`).
    #[allow(clippy::too_many_arguments)]
    fn neighbours(
        &self,
        q: DVec3,
        scale: Scale,
        factor: f64,
        search: Search,
        out: &mut Vec<(u32, f64)>,
        nearest: &mut Vec<f64>,
        d2: &mut Vec<f64>,
    ) {
        let c = self.c * factor;
        if search == Search::Index && self.points.len() <= SCAN_AT_MOST {
            return self.neighbours_in_one_pass(q, scale, c, out, nearest, d2);
        }
        let (s2, known) = match scale {
            Scale::Kth => (self.kth2(q, self.k, search), 0.0),
            Scale::Smooth => {
                // At s = 2.2 d_2k the 2k nearest have (1 - d^2/s^2)^3 >= 0.502, so the count is
                // at least k there: the root lies below, among the colours nearer than that. The
                // index finds the 2k nearest and those colours in one traversal.
                let spread = 2.2 * 2.2;
                let bound = match search {
                    Search::Index => {
                        out.clear();
                        spread * self.index.within_factor_of_kth(q, 2 * self.k, spread, out, nearest)
                    }
                    Search::Scan => {
                        let bound = spread * self.kth2(q, 2 * self.k, search);
                        self.within(q, bound, search, out);
                        nearest.clear();
                        nearest.extend(out.iter().map(|e| e.1));
                        nearest.sort_by(f64::total_cmp);
                        nearest.truncate(2 * self.k);
                        bound
                    }
                };
                (smooth_scale2(out, self.k as f64, bound, nearest, d2), bound)
            }
        };
        // A query on top of k coincident colours still gets a radius that holds them.
        let r2 = (c * c * s2).max(f64::MIN_POSITIVE);
        if r2 > known {
            self.within(q, r2, search, out);
        }
        // Every colour within r is in hand: those kept, scaled to `t^2`.
        keep_within(out, r2);
    }
}

impl Tier {
    /// [`Tier::neighbours`] of a tier small enough that most of its colours take part (the
    /// surface tier: some 100 of its 127 around a colour of the hull): every distance once, in
    /// one pass, instead of one traversal for the scale and another for the radius that reach
    /// nearly every colour anyway. The same distances as the index's, so the same answers.
    fn neighbours_in_one_pass(
        &self,
        q: DVec3,
        scale: Scale,
        c: f64,
        out: &mut Vec<(u32, f64)>,
        nearest: &mut Vec<f64>,
        d2: &mut Vec<f64>,
    ) {
        out.clear();
        out.extend(self.points.iter().enumerate().map(|(i, p)| (i as u32, q.distance_squared(*p))));
        // The k smallest, ascending, by insertion: few of the distances after the first k
        // enter the list.
        let smallest = |k: usize, nearest: &mut Vec<f64>| {
            let k = k.clamp(1, out.len());
            nearest.clear();
            for &(_, d2) in out.iter() {
                insert_smallest(nearest, k, d2);
            }
        };
        let s2 = match scale {
            Scale::Kth => {
                smallest(self.k, nearest);
                nearest.last().copied().unwrap_or(0.0)
            }
            Scale::Smooth => {
                // As in `neighbours`.
                let spread = 2.2 * 2.2;
                smallest(2 * self.k, nearest);
                let bound = spread * nearest.last().copied().unwrap_or(0.0);
                // Every colour, not only those nearer than the bound: the scale's sums leave
                // out those beyond its start, which lies within the bound, and the bound
                // holds the 2k nearest, more than k, so that the outcome is the same.
                smooth_scale2(out, self.k as f64, bound, nearest, d2)
            }
        };
        keep_within(out, (c * c * s2).max(f64::MIN_POSITIVE));
    }
}

/// Keeps the colours of `found` nearer than `sqrt(r2)`, their squared distances divided by
/// `r2`. Without branches, as in the index's leaves: whether a colour near the radius is
/// inside is as good as random to a branch predictor.
fn keep_within(found: &mut Vec<(u32, f64)>, r2: f64) {
    let inv = 1.0 / r2;
    let mut len = 0;
    for i in 0..found.len() {
        let e = found[i];
        found[len] = (e.0, e.1 * inv);
        len += (e.1 < r2) as usize;
    }
    found.truncate(len);
}

/// Tiers of at most this many colours are searched by [`Tier::neighbours_in_one_pass`].
const SCAN_AT_MOST: usize = 256;

/// The squared scale `s^2` with `sum_i (1 - d_i^2 / s^2)_+^3 = k` over the squared distances
/// `found` (every colour nearer than `sqrt(bound)`, where the sum is at least `k`), of which
/// `nearest` are the smallest. In `u = 1 / s^2` the sum is convex and decreasing, so Newton's
/// method from `u = 1 / bound` climbs monotonically to the root. It climbs first to the root of
/// the nearest colours' sum, which is at most the whole sum, so that root lies at or below the
/// whole one and starts its climb close to it: a few steps over the nearest instead of many
/// over every colour. `d2` is scratch for the distances.
fn smooth_scale2(found: &[(u32, f64)], k: f64, bound: f64, nearest: &[f64], d2: &mut Vec<f64>) -> f64 {
    if bound.is_nan() || bound <= 0.0 || found.len() as f64 <= k {
        return bound.max(f64::MIN_POSITIVE);
    }
    let start = climb(nearest, k, 1.0 / bound);
    // The distances contiguous, so that each iteration's sums vectorise, and only those that
    // count: the climb only raises `u`, so a colour with `d2 u >= 1` at the start adds
    // exactly 0 to every sum from there on.
    d2.clear();
    d2.resize(found.len(), 0.0);
    let mut len = 0;
    for e in found {
        // Without branches: whether a colour is inside is as good as random.
        d2[len] = e.1;
        len += (e.1 * start < 1.0) as usize;
    }
    d2.truncate(len);
    // The first steps raise u the most: after each, the colours they pass are left out too,
    // where there are enough for that pass to pay.
    let mut u = start;
    for _ in 0..if d2.len() > 96 { 2 } else { 0 } {
        let (next, done) = climb_by(d2, k, u, 1);
        if done {
            return 1.0 / next;
        }
        u = next;
        keep_below(d2, u);
    }
    1.0 / climb(d2, k, u)
}

/// Keeps the squared distances `d2` with `d2 u < 1`, those that add to the count at `u` and
/// beyond. Without branches: whether a colour is inside is as good as random.
fn keep_below(d2: &mut Vec<f64>, u: f64) {
    let mut len = 0;
    for i in 0..d2.len() {
        let d = d2[i];
        d2[len] = d;
        len += (d * u < 1.0) as usize;
    }
    d2.truncate(len);
}

/// Newton's method for the `u` with `sum_i (1 - d2_i u)_+^3 = k`, from `u` (below it).
fn climb(d2: &[f64], k: f64, u: f64) -> f64 {
    climb_by(d2, k, u, 60).0
}

/// [`climb`] of at most `steps` steps, and whether it stopped before.
fn climb_by(d2: &[f64], k: f64, mut u: f64, steps: usize) -> (f64, bool) {
    for _ in 0..steps {
        let (f, df) = count_and_slope(d2, u);
        if df.is_nan() || df >= 0.0 {
            return (u, true);
        }
        let step = (f - k) / df;
        u -= step;
        if step.abs() <= 1e-15 * u {
            return (u, true);
        }
    }
    (u, false)
}

/// `sum_i t_i^3` and its derivative in `u`, `-3 sum_i d2_i t_i^2`, with `t_i = (1 - d2_i u)_+`.
/// With AVX2 and FMA, detected at run time, four lanes and fused multiply-adds.
fn count_and_slope(d2: &[f64], u: f64) -> (f64, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { count_and_slope_avx2(d2, u) };
    }
    count_and_slope_with(d2, u)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn count_and_slope_avx2(d2: &[f64], u: f64) -> (f64, f64) {
    count_and_slope_with(d2, u)
}

/// [`count_and_slope`] without branches, in interleaved lanes that vectorise (a branch on
/// `t > 0` would be mispredicted for the many colours near the scale).
#[inline(always)]
fn count_and_slope_with(d2: &[f64], u: f64) -> (f64, f64) {
    const LANES: usize = 8;
    let (mut f, mut df) = ([0.0; LANES], [0.0; LANES]);
    let mut chunks = d2.chunks_exact(LANES);
    for c in &mut chunks {
        for j in 0..LANES {
            let t = (1.0 - c[j] * u).max(0.0);
            f[j] += t * t * t;
            df[j] -= c[j] * t * t;
        }
    }
    let (mut f_rest, mut df_rest) = (0.0, 0.0);
    for &d in chunks.remainder() {
        let t = (1.0 - d * u).max(0.0);
        f_rest += t * t * t;
        df_rest -= d * t * t;
    }
    (f.iter().sum::<f64>() + f_rest, 3.0 * (df.iter().sum::<f64>() + df_rest))
}

fn is_constant(s: &Spectrum) -> bool {
    s.values().iter().all(|v| *v == s.values()[0])
}

thread_local! {
    /// Each thread's buffers for the candidates of a query, kept between queries.
    static SCRATCH: std::cell::RefCell<Scratch> = Default::default();
}

/// The colours one blend chooses from: base indices, the dual problem of their offsets from the
/// query and their priors, and a tier's neighbours as found with their squared distances.
#[derive(Default)]
struct Scratch {
    ids: Vec<usize>,
    problem: dual::Problem,
    found: Vec<(u32, f64)>,
    nearest: Vec<f64>,
    d2: Vec<f64>,
    work: dual::Workspace,
}

impl Scratch {
    fn clear(&mut self) {
        self.ids.clear();
        self.problem.clear();
    }

    /// The blend of the candidates with the weights of the last solve.
    fn blend(&self) -> Vec<Contribution> {
        let weights = self.work.weights();
        let mut blend = Vec::with_capacity(weights.iter().filter(|w| **w > 0.0).count());
        blend.extend(
            self.ids.iter().zip(weights).filter(|e| *e.1 > 0.0).map(|(&index, &weight)| Contribution {
                index,
                weight,
                corner: None,
            }),
        );
        blend
    }
}

/// The maximum-entropy construction over the base set of an [`Upsampler`], whose paper
/// construction answers what the blend cannot. Immutable and `Send + Sync`.
///
/// ```
/// use std::sync::Arc;
/// use tetraspec::color::RgbSpace;
/// use tetraspec::construct::Upsampler;
/// use tetraspec::maxent::{Maxent, Options};
/// use tetraspec::methods::{Method, Status};
///
/// let m = Maxent::new(Arc::new(Upsampler::default_d65()), Options::default()).unwrap();
/// let a = m.answer_rgb(RgbSpace::Srgb, [0.5, 0.2, 0.1]).unwrap();
/// assert_eq!(a.status(), Status::Exact);
/// assert!(a.delta_e2000() < 1e-9);
/// assert!(a.blend.len() > 4); // many measured spectra, each with a small weight
/// let (lo, hi) = a.spectrum.range();
/// assert!(lo >= 0.0 && hi <= 1.0);
/// ```
#[derive(Clone, Debug)]
pub struct Maxent {
    up: Arc<Upsampler>,
    options: Options,
    map: SpaceMap,
    measured: Option<Tier>,
    surface: Option<Tier>,
}

impl Maxent {
    /// The method over `upsampler`'s base set and colorimeter.
    pub fn new(upsampler: Arc<Upsampler>, options: Options) -> Result<Self> {
        options.check()?;
        let map = SpaceMap::new(options.space, upsampler.colorimeter());
        let base = upsampler.base();
        let kind = |i: u32| &base.source(i as usize).kind;
        let all = 0..base.len() as u32;
        let measured: Vec<u32> = all
            .clone()
            .filter(|&i| match kind(i) {
                SourceKind::Measured => true,
                SourceKind::Bouguer { .. } => options.bouguer,
                SourceKind::Synthetic => false,
            })
            .collect();
        let surface: Vec<u32> = all
            .filter(|&i| *kind(i) == SourceKind::Synthetic)
            .enumerate()
            // White and black, the solid's ends, always take part.
            .filter(|&(k, i)| k % options.surface_stride == 0 || is_constant(base.spectrum(i as usize)))
            .map(|(_, i)| i)
            .collect();
        let o = &options;
        let measured = Tier::new(measured, &map, &upsampler, 1.0, o.neighbours, o.radius);
        let surface =
            Tier::new(surface, &map, &upsampler, o.surface_weight, o.surface_neighbours, o.surface_radius);
        Ok(Maxent { map, measured, surface, options, up: upsampler })
    }

    /// The default base set and settings for `colorimeter`: [`Upsampler::with_defaults`] and
    /// [`Options::default`].
    pub fn with_defaults(colorimeter: Colorimeter) -> Result<Self> {
        Maxent::new(Arc::new(Upsampler::with_defaults(colorimeter)?), Options::default())
    }

    /// The settings.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The upsampler whose base set the blends index and whose construction is the fallback.
    pub fn upsampler(&self) -> &Upsampler {
        &self.up
    }

    /// The spectrum for an XYZ colour, with its neighbours found by `search`
    /// ([`Search::Scan`] is the reference the tests compare the index against).
    pub fn answer_xyz_with(&self, xyz: Xyz, search: Search) -> Result<Answer> {
        // Refused if not finite, scaled down if beyond what the construction takes.
        let x = crate::construct::finite(xyz)?;
        let q = self.map.apply(x);
        // Exact to rounding: a blend's colour is within this of x in every component.
        let tolerance = 1e-14 * x.abs().max_element().max(1.0);
        let answered = SCRATCH.with_borrow_mut(|scratch| {
            for (step, factor) in [(Step::Neighbours, 1.0), (Step::Widened, self.options.widen)] {
                scratch.clear();
                if let Some(m) = &self.measured {
                    self.gather(m, q, x, factor, 1.0, search, scratch);
                }
                // Widened, the surface spectra take part with their full prior.
                if let Some(s) = &self.surface {
                    let weight = if step == Step::Widened { 1.0 } else { s.weight };
                    if weight > 0.0 {
                        self.gather(s, q, x, factor, weight, search, scratch);
                    }
                }
                if dual::solve_from(&scratch.problem, tolerance, DVec3::ZERO, &mut scratch.work).is_some() {
                    return Some((step, scratch.blend()));
                }
            }
            None
        });
        if let Some((step, blend)) = answered {
            return Ok(self.answer(xyz, step, blend));
        }
        let c = self.up.upsample_xyz_with(xyz, search)?;
        let step = Step::Construction(c.step);
        let mut a = Answer::from(c);
        a.provenance = Provenance::Maxent(step);
        Ok(a)
    }

    /// Adds the colours of `tier` around `x` (construction-space point `q`), within `factor`
    /// times its radius, with the prior factor `weight`, to `c`.
    #[allow(clippy::too_many_arguments)]
    fn gather(
        &self,
        tier: &Tier,
        q: DVec3,
        x: DVec3,
        factor: f64,
        weight: f64,
        search: Search,
        c: &mut Scratch,
    ) {
        tier.neighbours(q, self.options.scale, factor, search, &mut c.found, &mut c.nearest, &mut c.d2);
        let kernel = self.options.kernel;
        let items = c.found.iter().map(|&(pos, t2)| {
            let pos = pos as usize;
            (tier.ids[pos] as usize, tier.xyz[pos] - x, weight * kernel.eval2(t2))
        });
        c.problem.extend_positive(&mut c.ids, items);
    }

    fn answer(&self, xyz: Xyz, step: Step, blend: Vec<Contribution>) -> Answer {
        let mut spectrum = Spectrum::constant(0.0);
        self.up.packed().blend_into(&blend, spectrum.values_mut());
        Answer::new(self.up.colorimeter(), xyz, spectrum, Provenance::Maxent(step), blend)
    }
}

impl Method for Maxent {
    fn kind(&self) -> MethodKind {
        MethodKind::Maxent
    }

    fn colorimeter(&self) -> &Colorimeter {
        self.up.colorimeter()
    }

    fn base(&self) -> Option<&BaseSet> {
        Some(self.up.base())
    }

    fn answer_xyz(&self, xyz: Xyz) -> Result<Answer> {
        self.answer_xyz_with(xyz, Search::Index)
    }

    fn lookup(self: Arc<Self>, space: RgbSpace) -> Result<Arc<dyn RgbToSpectrum>> {
        Ok(Arc::new(DirectRgb::new(self, space)))
    }

    fn prepare(&self, queries: usize) {
        Method::prepare(self.up.as_ref(), queries);
    }
}
