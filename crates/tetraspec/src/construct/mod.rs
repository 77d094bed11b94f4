//! The paper's spectral construction: a reflectance for any colour as a convex blend of base
//! spectra whose colours surround it.
//!
//! For a colour P ([`Upsampler::upsample_xyz`]):
//!
//! 1. **Paper** ([`Step::PaperTetrahedra`]): the nearest measured (or Bouguer) base colour in
//!    each of the 8 octants around P ([`index`]), named as cube corners A..H, and the five
//!    tetrahedra ABCF, ACDH, AEFH, CFGH, ACFH ([`tetra`]). Of those that contain P, the smallest
//!    is taken. Octants and distances are taken in the [`ConstructionSpace`]; barycentric
//!    weights always in XYZ.
//! 2. **Fallback chain**, where the paper is silent (an empty octant, or no tetrahedron holds
//!    P), measured spectra first: the cube's other split ([`Step::AlternateSplit`]); the
//!    smallest of all 70 tetrahedra of the octant points ([`Step::OctantTetrahedra`]); the most
//!    local containing tetrahedron among the nearest measured colours ([`Step::LocalHull`],
//!    a tiny linear programme, [`simplex`]). Then, beyond the measured colours, the synthetic
//!    surface spectra ([`crate::base::SurfaceSpectra`]) join: the octant tetrahedra with empty
//!    octants filled by the nearest synthetic colour ([`Step::SurfaceTetrahedra`]), the local
//!    hull over the nearest of both ([`Step::SurfaceHull`]), and the most local tetrahedron
//!    over the whole base ([`Step::GlobalHull`]).
//!    The last step succeeds exactly when P is inside the convex hull of the base colours, so
//!    every in-hull colour is answered with its exact colour.
//! 3. **Mapping** ([`Step::MappedToHull`]): a colour outside the hull (with the default base:
//!    a colour no reflectance can have, or one in a thin shell just inside the surface of the
//!    object-colour solid) is moved along the straight line toward the neutral colour of the
//!    same luminance (the illuminant's white times Y, with Y clamped into the luminance range
//!    the hull's neutral axis covers) to the last point still inside the hull, and answered
//!    there. Its status is `mapped` and its `delta_e2000` is the CIEDE2000 between the colour
//!    asked for and the colour returned.
//!
//! The spectrum is `sum_j w_j R_j` with `w_j >= 0` and `sum_j w_j = 1`. Because the colour map
//! is linear its colour is `sum_j w_j X_j = P`; because base spectra lie in [0, 1], so does the
//! blend.
//!
//! ## Defaults
//!
//! Octants and distances are taken in linear Rec.2020 ([`ConstructionSpace`]), chosen by
//! 5-fold cross-validation over the measured base spectra, as the chain's order and the
//! local hull's 64 candidates were; the tables that decided, and what each step answers, are
//! in `docs/measurements.md` (construction space, fallback chain).
//!
//! ## Speed
//!
//! The octant search ([`index`]) walks a k-d tree; [`Upsampler::prepare`] builds candidate
//! cells that make it two to three times as fast, which pays only over long batches (hundreds
//! of thousands of colours), so it is never done implicitly.

pub mod index;
pub(crate) mod packed;
mod result;
pub mod simplex;
mod space;
pub mod tetra;

use result::Blend;
pub use result::{Construction, Step};
pub use space::ConstructionSpace;

use std::sync::Arc;

use glam::DVec3;

use crate::base::{BaseSet, Bouguer, SourceKind, SurfaceSpectra};
use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::error::{Error, Result};
use crate::methods::{Answer, Contribution, DirectRgb, Method, MethodKind, Provenance, RgbToSpectrum};
use crate::random::SplitMix64;
use index::OctantIndex;
use packed::PackedSpectra;
pub(crate) use space::SpaceMap;
use tetra::{ALTERNATE_TETRAHEDRA, Corner, PAPER_TETRAHEDRA};

/// Settings of an [`Upsampler`].
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Where octants and distances are taken.
    pub space: ConstructionSpace,
    /// How many nearest base colours the local-hull step considers.
    pub local_candidates: usize,
    /// Whether the fallback chain runs; without it an unanswered in-hull colour is mapped.
    pub fallback: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { space: ConstructionSpace::default(), local_candidates: 64, fallback: true }
    }
}

/// Builds reflectances for colours from a base set; immutable, `Send + Sync`, cheap to query
/// from many threads.
///
/// The upsampler keeps its base spectra at single precision
/// ([`BaseSet::round_to_single_precision`]: relative changes below 6e-8, where measurements
/// carry 4 decimals), which halves the memory a query reads; [`Upsampler::base`] returns them
/// so rounded, and its base colours are computed from them, so that the colour round trip is
/// exact to rounding.
///
/// ```
/// use tetraspec::construct::Upsampler;
/// use tetraspec::color::RgbSpace;
/// use tetraspec::methods::Status;
///
/// let up = Upsampler::default_d65();
/// let c = up.upsample_rgb(RgbSpace::Srgb, [0.5, 0.2, 0.1]).unwrap();
/// assert_eq!(c.status, Status::Exact);
/// assert!(c.delta_e2000() < 1e-6);
/// let (lo, hi) = c.spectrum.range();
/// assert!(lo >= 0.0 && hi <= 1.0);
/// ```
#[derive(Clone, Debug)]
pub struct Upsampler {
    colorimeter: Colorimeter,
    base: BaseSet,
    packed: PackedSpectra,
    options: Options,
    map: SpaceMap,
    xyz: Vec<DVec3>,
    points: Vec<DVec3>,
    /// The measured (and Bouguer) spectra, if any.
    measured: Option<Tier>,
    /// The synthetic surface spectra, if any: an octant takes its corner from the measured
    /// tier when that has a point in it, from this one otherwise.
    surface: Option<Tier>,
    /// Base colours whose hull is the whole base's hull (see `find_hull_candidates`), found on
    /// the first colour that needs mapping.
    hull_candidates: std::sync::OnceLock<Vec<usize>>,
    /// The hull's neutral axis covers luminances `[lo, hi]`, if it reaches it at all.
    neutral_range: Option<(f64, f64)>,
    centroid: DVec3,
}

impl Upsampler {
    /// An upsampler over `base` seen through `colorimeter`.
    ///
    /// Fails when the base set is empty or its colours do not span a volume.
    pub fn new(mut base: BaseSet, colorimeter: Colorimeter, options: Options) -> Result<Self> {
        base.check_not_empty()?;
        base.round_to_single_precision();
        let packed = PackedSpectra::new(&base);
        if options.local_candidates < 4 {
            return Err(Error::InvalidParameter("local_candidates must be at least 4".into()));
        }
        let map = SpaceMap::new(options.space, &colorimeter);
        let xyz: Vec<DVec3> = base.spectra().iter().map(|s| colorimeter.xyz(s).to_vec3()).collect();
        check_spans_volume(&xyz)?;
        let points: Vec<DVec3> = xyz.iter().map(|&p| map.apply(p)).collect();
        let synthetic = |i: &usize| base.source(*i).kind == SourceKind::Synthetic;
        let (surface, measured): (Vec<usize>, Vec<usize>) = (0..base.len()).partition(synthetic);
        let tier = |ids: Vec<usize>| (!ids.is_empty()).then(|| Tier::new(ids, &points, &xyz));
        let (measured, surface) = (tier(measured), tier(surface));
        let centroid = xyz.iter().sum::<DVec3>() / xyz.len() as f64;
        let mut up = Upsampler {
            colorimeter,
            base,
            packed,
            options,
            map,
            xyz,
            points,
            measured,
            surface,
            hull_candidates: Default::default(),
            neutral_range: None,
            centroid,
        };
        up.neutral_range = up.neutral_luminance_range();
        Ok(up)
    }

    /// The default: measured base with the default Bouguer generation and surface spectra,
    /// D65, CIE 1931, default options.
    pub fn default_d65() -> Self {
        Self::with_defaults(Colorimeter::default()).expect("the default base set spans a volume")
    }

    /// The default base and options under another illuminant or observer: the measured
    /// spectra, their default Bouguer generation, and the default surface spectra.
    pub fn with_defaults(colorimeter: Colorimeter) -> Result<Self> {
        let mut base = BaseSet::measured_default().with_bouguer(&Bouguer::default());
        base.add_synthetic("surface", SurfaceSpectra::default().spectra(colorimeter.observer()));
        Self::new(base, colorimeter, Options::default())
    }

    /// Builds the spatial index's candidate cells (a few hundred milliseconds on two cores;
    /// see [`index`]), which make later queries faster. Results are the same either way; it
    /// pays for batches of several hundred thousand colours.
    pub fn prepare(&self) {
        self.tiers().for_each(|t| t.index.prepare());
    }

    /// The tier whose points fill octants first: the measured one, or the surface one when the
    /// base has no measured spectra.
    fn primary(&self) -> &Tier {
        self.measured.as_ref().or(self.surface.as_ref()).expect("the base set is not empty")
    }

    /// The surface tier when there is also a measured one: the points that fill the octants the
    /// primary tier leaves empty.
    fn secondary(&self) -> Option<&Tier> {
        self.measured.as_ref().and(self.surface.as_ref())
    }

    fn tiers(&self) -> impl Iterator<Item = &Tier> {
        self.measured.iter().chain(&self.surface)
    }

    /// The base spectra at single precision, for blending.
    pub(crate) fn packed(&self) -> &PackedSpectra {
        &self.packed
    }

    /// The base set.
    pub fn base(&self) -> &BaseSet {
        &self.base
    }

    /// The colorimeter.
    pub fn colorimeter(&self) -> &Colorimeter {
        &self.colorimeter
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The colour of base spectrum `i`.
    pub fn base_xyz(&self, i: usize) -> Xyz {
        Xyz::from(self.xyz[i])
    }

    /// The coordinates of base spectrum `i` in the construction space.
    pub fn base_point(&self, i: usize) -> DVec3 {
        self.points[i]
    }

    /// A colour's coordinates in the construction space.
    pub fn to_construction_space(&self, xyz: Xyz) -> DVec3 {
        self.map.apply(xyz.to_vec3())
    }

    /// The base spectrum each octant around `xyz` contributes, in corner order A..H: the nearest
    /// measured (or Bouguer) one, or the nearest synthetic one where the octant has none.
    pub fn octant_neighbours(&self, xyz: Xyz, search: Search) -> [Option<usize>; 8] {
        let q = self.map.apply(xyz.to_vec3());
        let octants = self.fill_from_surface(self.tier_octants(self.primary(), q, search), q, search);
        Corner::ALL.map(|c| octants[c.octant()].map(|f| f.index))
    }

    /// `found` with its empty octants filled from the synthetic tier, when there is one.
    fn fill_from_surface(
        &self,
        mut found: [Option<Found>; 8],
        q: DVec3,
        search: Search,
    ) -> [Option<Found>; 8] {
        if let Some(surface) = self.secondary().filter(|_| found.iter().any(Option::is_none)) {
            for (f, s) in found.iter_mut().zip(self.tier_octants(surface, q, search)) {
                if f.is_none() {
                    *f = s;
                }
            }
        }
        found
    }

    /// The nearest point of `tier` in each octant, by octant code.
    fn tier_octants(&self, tier: &Tier, q: DVec3, search: Search) -> [Option<Found>; 8] {
        match search {
            Search::Scan => {
                let hits = index::octant_nearest_brute_force(&tier.points, q);
                hits.map(|h| h.map(|h| self.found(tier.ids[h.index as usize])))
            }
            Search::Index => {
                tier.index.octant_nearest_positions(q).map(|h| h.map(|h| tier.by_position[h.index as usize]))
            }
        }
    }

    fn found(&self, index: usize) -> Found {
        Found { index, xyz: self.xyz[index] }
    }

    /// The reflectance for linear RGB of `space`; components outside [0, 1] are colours outside
    /// the space's gamut and take the same path as any colour.
    pub fn upsample_rgb(&self, space: RgbSpace, rgb: [f64; 3]) -> Result<Construction> {
        crate::methods::check_finite_rgb(rgb)?;
        self.upsample_xyz(self.colorimeter.rgb_to_xyz_color(space, rgb))
    }

    /// The reflectance for an XYZ colour under the upsampler's illuminant (white Y = 1).
    pub fn upsample_xyz(&self, xyz: Xyz) -> Result<Construction> {
        self.upsample_xyz_with(xyz, Search::Index)
    }

    /// As [`Upsampler::upsample_xyz`], with the octant neighbours found by `search`:
    /// [`Search::Scan`] is the reference that tests and benchmarks compare the index against
    /// (same results, linear time).
    pub fn upsample_xyz_with(&self, xyz: Xyz, search: Search) -> Result<Construction> {
        let p = finite(xyz)?;
        let q = self.map.apply(p);
        let (step, blend) = self.find_blend(p, q, search);
        Ok(self.finish(xyz, step, blend))
    }

    /// The result for a blend whose weights sum to 1 (to rounding; the clamp of the blend
    /// absorbs the last ulp).
    fn finish(&self, input: Xyz, step: Step, blend: Blend) -> Construction {
        // Built in place: the result is large (the spectrum alone is 648 bytes), and moving it
        // costs a fair share of a query.
        let mut out = Construction::unfilled(step, input, self.colorimeter.white(), blend);
        self.packed.blend_into(blend.as_slice(), out.spectrum.values_mut());
        out.output_xyz = self.colorimeter.xyz(&out.spectrum);
        out
    }

    fn find_blend(&self, p: DVec3, q: DVec3, search: Search) -> (Step, Blend) {
        let measured = self.tier_octants(self.primary(), q, search);
        let primary = &measured;
        if let Some(blend) = self.smallest_containing(p, primary, &PAPER_TETRAHEDRA) {
            return (Step::PaperTetrahedra, blend);
        }
        if !self.options.fallback {
            return (Step::MappedToHull, self.map_to_hull(p));
        }
        if let Some(blend) = self.smallest_containing(p, primary, &ALTERNATE_TETRAHEDRA) {
            return (Step::AlternateSplit, blend);
        }
        if let Some(blend) = self.smallest_containing(p, primary, &ALL_OCTANT_TETRAHEDRA) {
            return (Step::OctantTetrahedra, blend);
        }
        if let Some(blend) = self.local_hull(p, q, &[self.primary()]) {
            return (Step::LocalHull, blend);
        }
        if let Some(surface) = self.secondary() {
            // Beyond the measured spectra: empty octants take the nearest synthetic point. With
            // no octant empty the corners are the measured ones, already tried above.
            let filled = self.fill_from_surface(measured, q, search);
            let tetrahedra = [&PAPER_TETRAHEDRA[..], &ALTERNATE_TETRAHEDRA[..], &ALL_OCTANT_TETRAHEDRA[..]];
            for tets in tetrahedra.into_iter().filter(|_| filled != measured) {
                if let Some(blend) = self.smallest_containing(p, &filled, tets) {
                    return (Step::SurfaceTetrahedra, blend);
                }
            }
            if let Some(blend) = self.local_hull(p, q, &[self.primary(), surface]) {
                return (Step::SurfaceHull, blend);
            }
        }
        let all: Vec<usize> = (0..self.xyz.len()).collect();
        let costs: Vec<f64> = self.points.iter().map(|x| x.distance_squared(q)).collect();
        if let Some(blend) = self.hull_blend(p, &all, &costs) {
            return (Step::GlobalHull, blend);
        }
        (Step::MappedToHull, self.map_to_hull(p))
    }

    /// The most local containing tetrahedron among the nearest points of `tiers`.
    fn local_hull(&self, p: DVec3, q: DVec3, tiers: &[&Tier]) -> Option<Blend> {
        let near: Vec<(usize, f64)> = tiers
            .iter()
            .flat_map(|t| {
                t.index
                    .nearest(q, self.options.local_candidates)
                    .into_iter()
                    .map(|(k, d)| (t.ids[k as usize], d))
            })
            .collect();
        let candidates: Vec<usize> = near.iter().map(|e| e.0).collect();
        let costs: Vec<f64> = near.iter().map(|e| e.1).collect();
        self.hull_blend(p, &candidates, &costs)
    }

    /// Of the tetrahedra whose corners all exist, the smallest that contains `p`; `octants`
    /// holds the corners by octant code.
    fn smallest_containing(
        &self,
        p: DVec3,
        octants: &[Option<Found>; 8],
        tets: &[[Corner; 4]],
    ) -> Option<Blend> {
        // (volume, location, corners) of the smallest so far.
        let mut best: Option<(f64, tetra::Location, &[Corner; 4])> = None;
        for tet in tets {
            let [Some(a), Some(b), Some(c), Some(d)] = tet.map(|k| octants[k.octant()].map(|f| f.xyz)) else {
                continue;
            };
            let Some(at) = tetra::locate([a, b, c, d], p) else {
                continue;
            };
            let vol = at.volume();
            if best.is_none_or(|b| vol < b.0) {
                best = Some((vol, at, tet));
            }
        }
        let (_, at, tet) = best?;
        let w = at.weights();
        Some(
            tet.iter()
                .zip(w)
                .filter(|&(_, w)| w > 0.0)
                .filter_map(|(&k, weight)| {
                    octants[k.octant()].map(|f| Contribution { index: f.index, weight, corner: Some(k) })
                })
                .collect(),
        )
    }

    /// The least-cost convex combination of `candidates` with colour `p`.
    fn hull_blend(&self, p: DVec3, candidates: &[usize], costs: &[f64]) -> Option<Blend> {
        let columns: Vec<[f64; 4]> = candidates.iter().map(|&i| column(self.xyz[i])).collect();
        let sol = simplex::solve(&columns, costs, [p.x, p.y, p.z, 1.0]).ok()?;
        Some(
            sol.terms
                .iter()
                .map(|&(j, w)| Contribution { index: candidates[j], weight: w, corner: None })
                .collect::<Blend>()
                .normalised(),
        )
    }

    /// A subset of the base colours with the same convex hull: the synthetic surface colours
    /// and the measured ones not shown to lie inside the surface colours' hull (by the
    /// octant tetrahedra of the surface tier, a cheap sufficient test). Mapping solves its
    /// linear programme over these only, several times faster than over every colour.
    fn find_hull_candidates(&self) -> Vec<usize> {
        let Some(surface) = self.secondary() else {
            return (0..self.xyz.len()).collect();
        };
        let mut ids = surface.ids.clone();
        for &i in &self.primary().ids {
            let q = self.points[i];
            let octants = self.tier_octants(surface, q, Search::Index);
            let inside = [&PAPER_TETRAHEDRA[..], &ALTERNATE_TETRAHEDRA[..], &ALL_OCTANT_TETRAHEDRA[..]]
                .iter()
                .any(|tets| self.smallest_containing(self.xyz[i], &octants, tets).is_some());
            if !inside {
                ids.push(i);
            }
        }
        ids
    }

    /// The luminance range of the neutral axis inside the hull.
    fn neutral_luminance_range(&self) -> Option<(f64, f64)> {
        let white = self.colorimeter.white().to_vec3();
        let mut columns: Vec<[f64; 4]> = self.xyz.iter().map(|&x| column(x)).collect();
        columns.push([-white.x, -white.y, -white.z, 0.0]);
        let extreme = |sign: f64| {
            let mut costs = vec![0.0; columns.len()];
            costs[columns.len() - 1] = sign;
            let sol = simplex::solve(&columns, &costs, [0.0, 0.0, 0.0, 1.0]).ok()?;
            Some(sol.terms.iter().find(|t| t.0 == columns.len() - 1).map_or(0.0, |t| t.1))
        };
        let (lo, hi) = (extreme(1.0)?, extreme(-1.0)?);
        (hi > lo).then_some((lo, hi))
    }

    /// The anchor a colour outside the hull is moved toward.
    fn anchor(&self, p: DVec3) -> DVec3 {
        match self.neutral_range {
            Some((lo, hi)) => {
                let margin = 1e-3 * (hi - lo);
                self.colorimeter.white().to_vec3() * p.y.clamp(lo + margin, hi - margin)
            }
            None => self.centroid,
        }
    }

    /// The blend for the last point inside the hull on the segment from the anchor to `p`.
    fn map_to_hull(&self, p: DVec3) -> Blend {
        let anchor = self.anchor(p);
        let d = p - anchor;
        let ids = self.hull_candidates.get_or_init(|| self.find_hull_candidates());
        let mut columns: Vec<[f64; 4]> = ids.iter().map(|&i| column(self.xyz[i])).collect();
        columns.push([-d.x, -d.y, -d.z, 0.0]);
        let t_col = columns.len() - 1;
        let mut costs = vec![0.0; columns.len()];
        costs[t_col] = -1.0;
        match simplex::solve(&columns, &costs, [anchor.x, anchor.y, anchor.z, 1.0]) {
            Ok(sol) => sol
                .terms
                .iter()
                .filter(|t| t.0 != t_col)
                .map(|&(j, w)| Contribution { index: ids[j], weight: w, corner: None })
                .collect::<Blend>()
                .normalised(),
            // The anchor is inside the hull by construction; should rounding ever say otherwise,
            // answer with the nearest base spectrum rather than fail.
            Err(_) => {
                let q = self.map.apply(p);
                let i = (0..self.points.len())
                    .min_by(|&a, &b| {
                        self.points[a].distance_squared(q).total_cmp(&self.points[b].distance_squared(q))
                    })
                    .expect("the base set is not empty");
                [Contribution { index: i, weight: 1.0, corner: None }].into_iter().collect()
            }
        }
    }
}

impl Method for Upsampler {
    fn kind(&self) -> MethodKind {
        MethodKind::Tetra
    }

    fn colorimeter(&self) -> &Colorimeter {
        &self.colorimeter
    }

    fn base(&self) -> Option<&BaseSet> {
        Some(&self.base)
    }

    fn answer_xyz(&self, xyz: Xyz) -> Result<Answer> {
        self.upsample_xyz(xyz).map(Answer::from)
    }

    fn lookup(self: Arc<Self>, space: RgbSpace) -> Result<Arc<dyn RgbToSpectrum>> {
        Ok(Arc::new(DirectRgb::new(self, space)))
    }

    fn prepare(&self, queries: usize) {
        if queries >= PREPARE_PAYS_AFTER {
            Upsampler::prepare(self);
        }
    }
}

/// The batch size from which [`Upsampler::prepare`] pays for itself: building the candidate
/// cells costs about as much as the time they save over this many queries (measured on two
/// cores with the default base; `docs/measurements.md`).
pub const PREPARE_PAYS_AFTER: usize = 1_000_000;

impl From<Construction> for Answer {
    fn from(c: Construction) -> Self {
        Answer {
            provenance: Provenance::Tetra(c.step),
            blend: c.blend().to_vec(),
            input_xyz: c.input_xyz,
            output_xyz: c.output_xyz,
            white: c.white,
            spectrum: c.spectrum,
        }
    }
}

/// `n` random colours inside the hull of the upsampler's measured (and Bouguer) colours, or of
/// all its base colours when it has no others: convex combinations of four random such colours
/// with uniformly distributed (Dirichlet(1)) weights. Deterministic for a seed; for tests and
/// benchmarks.
pub fn random_in_hull_colours(up: &Upsampler, n: usize, seed: u64) -> Vec<Xyz> {
    let ids = &up.primary().ids;
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|_| {
            let w: [f64; 4] = std::array::from_fn(|_| -(1.0 - rng.next_f64()).ln());
            let sum: f64 = w.iter().sum();
            let p: DVec3 = w.iter().map(|wk| wk / sum * up.xyz[ids[rng.below(ids.len())]]).sum();
            Xyz::from(p)
        })
        .collect()
}

/// How the octant neighbours are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Search {
    /// Through the spatial index ([`index`]): what every query uses.
    Index,
    /// By scanning every base colour: the reference for tests and benchmarks.
    Scan,
}

/// A base colour an octant search found.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Found {
    /// Its index in the base set.
    index: usize,
    xyz: DVec3,
}

/// The points of one tier of the base set and their index.
#[derive(Clone, Debug)]
struct Tier {
    /// Base indices of the tier's points.
    ids: Vec<usize>,
    /// Their construction-space coordinates.
    points: Vec<DVec3>,
    index: OctantIndex,
    /// The points in the index's position order, so that a search's hits lead to their base
    /// colours in one read (a query is bound by such dependent cache misses).
    by_position: Vec<Found>,
}

impl Tier {
    fn new(ids: Vec<usize>, all: &[DVec3], xyz: &[DVec3]) -> Self {
        let points: Vec<DVec3> = ids.iter().map(|&i| all[i]).collect();
        let index = OctantIndex::new(points.clone());
        let by_position = (0..ids.len() as u32)
            .map(|k| {
                let i = ids[index.original_index(k) as usize];
                Found { index: i, xyz: xyz[i] }
            })
            .collect();
        Tier { index, ids, points, by_position }
    }
}

/// The largest XYZ component constructed from: a million times the white's luminance is far
/// beyond any colour a reflectance can have. A brighter colour (an HDR highlight, say) is
/// scaled down to it, keeping its chromaticity, and then mapped onto the hull like any other
/// colour no reflectance has: it is answered as `mapped`, never refused and never black.
pub const MAX_XYZ: f64 = 1e6;

/// `xyz` as a vector: refused if not finite, scaled down to [`MAX_XYZ`] if beyond it.
pub(crate) fn finite(xyz: Xyz) -> Result<DVec3> {
    if !xyz.is_finite() {
        return Err(Error::InvalidColor(format!("XYZ {:?} has a non-finite component", xyz.to_array())));
    }
    let p = xyz.to_vec3();
    let largest = p.abs().max_element();
    Ok(if largest > MAX_XYZ { p * (MAX_XYZ / largest) } else { p })
}

fn column(x: DVec3) -> [f64; 4] {
    [x.x, x.y, x.z, 1.0]
}

/// All 70 four-corner subsets of the octant cube.
static ALL_OCTANT_TETRAHEDRA: std::sync::LazyLock<Vec<[Corner; 4]>> = std::sync::LazyLock::new(|| {
    let c = Corner::ALL;
    let mut out = Vec::with_capacity(70);
    for a in 0..8 {
        for b in a + 1..8 {
            for d in b + 1..8 {
                for e in d + 1..8 {
                    out.push([c[a], c[b], c[d], c[e]]);
                }
            }
        }
    }
    out
});

/// Fails unless some four colours span a tetrahedron of non-negligible volume.
fn check_spans_volume(xyz: &[DVec3]) -> Result<()> {
    let err = || {
        Error::BadBaseSet(
            "its colours do not span a volume (at least 4 spectra of independent colours are needed)".into(),
        )
    };
    let a = xyz[0];
    let b =
        *xyz.iter().max_by(|p, q| p.distance_squared(a).total_cmp(&q.distance_squared(a))).ok_or_else(err)?;
    let ab = b - a;
    if ab.length() < 1e-9 {
        return Err(err());
    }
    let c = *xyz
        .iter()
        .max_by(|p, q| (**p - a).cross(ab).length().total_cmp(&(**q - a).cross(ab).length()))
        .ok_or_else(err)?;
    let n = ab.cross(c - a);
    if n.length() < 1e-12 {
        return Err(err());
    }
    let far = xyz.iter().map(|p| (*p - a).dot(n).abs() / n.length()).fold(0.0, f64::max);
    if far < 1e-9 {
        return Err(err());
    }
    Ok(())
}
