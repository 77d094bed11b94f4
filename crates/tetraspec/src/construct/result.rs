//! What a construction returns: the spectrum and how it was made.

use serde::Serialize;

use super::tetra::Corner;
use crate::color::{Lab, Xyz, delta_e2000};
use crate::methods::{Contribution, Status};
use crate::spectrum::Spectrum;

/// The step of the construction chain that produced a result, in the order they are tried.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Step {
    /// The paper: the smallest of ABCF, ACDH, AEFH, CFGH, ACFH that contains P.
    PaperTetrahedra,
    /// The cube's other split (ABDE, BCDG, BEFG, DEGH, BDEG) of the same octant points.
    AlternateSplit,
    /// The smallest of all 70 tetrahedra of the octant points that contains P.
    OctantTetrahedra,
    /// The most local tetrahedron (least distance-weighted) among the nearest measured (and
    /// Bouguer) base points.
    LocalHull,
    /// Beyond the measured spectra: the octant tetrahedra (the paper's split, the other one, all
    /// 70) with empty octants filled by the nearest synthetic surface spectrum.
    SurfaceTetrahedra,
    /// The most local tetrahedron among the nearest measured and the nearest synthetic surface
    /// points together.
    SurfaceHull,
    /// The most local tetrahedron over the whole base set.
    GlobalHull,
    /// Outside the hull: moved toward the neutral axis at constant luminance onto the hull.
    MappedToHull,
}

impl Step {
    /// The status a result of this step has.
    pub const fn status(self) -> Status {
        match self {
            Step::PaperTetrahedra => Status::Exact,
            Step::MappedToHull => Status::Mapped,
            _ => Status::Fallback,
        }
    }

    /// The step's name as printed (`paper-tetrahedra`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Step::PaperTetrahedra => "paper-tetrahedra",
            Step::AlternateSplit => "alternate-split",
            Step::OctantTetrahedra => "octant-tetrahedra",
            Step::LocalHull => "local-hull",
            Step::SurfaceTetrahedra => "surface-tetrahedra",
            Step::SurfaceHull => "surface-hull",
            Step::GlobalHull => "global-hull",
            Step::MappedToHull => "mapped-to-hull",
        }
    }
}

/// The base spectra of a blend: one to four vertices, held inline (a query allocates nothing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Blend {
    vertices: [Contribution; 4],
    count: usize,
}

impl Blend {
    /// The vertices.
    pub(crate) fn as_slice(&self) -> &[Contribution] {
        &self.vertices[..self.count]
    }

    /// The same blend with its weights divided by their sum: solvers leave it a few ulps off
    /// 1, and a blend must sum to 1 (to rounding) for its spectrum to stay in [0, 1].
    pub(crate) fn normalised(mut self) -> Self {
        let sum: f64 = self.as_slice().iter().map(|v| v.weight).sum();
        self.vertices[..self.count].iter_mut().for_each(|v| v.weight /= sum);
        self
    }
}

impl FromIterator<Contribution> for Blend {
    /// Collects at most four vertices: a tetrahedron has four corners, and a linear programme
    /// with four equality constraints (colour and weight sum) at most four basic variables.
    fn from_iter<I: IntoIterator<Item = Contribution>>(iter: I) -> Self {
        let mut blend =
            Blend { vertices: [Contribution { index: 0, weight: 0.0, corner: None }; 4], count: 0 };
        for v in iter {
            blend.vertices[blend.count] = v;
            blend.count += 1;
        }
        blend
    }
}

/// A constructed reflectance and how it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct Construction {
    /// The reflectance, every value in [0, 1].
    pub spectrum: Spectrum,
    /// Exact, fallback or mapped.
    pub status: Status,
    /// The step that answered.
    pub step: Step,
    /// The colour asked for.
    pub input_xyz: Xyz,
    /// The colour of `spectrum`, recomputed from it.
    pub output_xyz: Xyz,
    /// The illuminant's white, for [`Construction::delta_e2000`].
    pub white: Xyz,
    blend: Blend,
}

impl Construction {
    /// A result whose `spectrum` (all zero) and `output_xyz` the caller then computes in
    /// place: the result is large, and building it where it is returned spares moving it.
    pub(crate) fn unfilled(step: Step, input_xyz: Xyz, white: Xyz, blend: Blend) -> Self {
        Construction {
            spectrum: Spectrum::constant(0.0),
            status: step.status(),
            step,
            input_xyz,
            output_xyz: Xyz::default(),
            white,
            blend,
        }
    }

    /// CIEDE2000 between the colour asked for and the colour of the spectrum (CIELAB relative to
    /// the illuminant's white): rounding noise (below 1e-6) unless the status is `mapped`.
    /// Computed on demand, so that renderers and table bakers that never ask pay nothing.
    pub fn delta_e2000(&self) -> f64 {
        delta_e2000(Lab::from_xyz(self.input_xyz, self.white), Lab::from_xyz(self.output_xyz, self.white))
    }

    /// The base spectra blended (one to four), with their weights.
    pub fn blend(&self) -> &[Contribution] {
        self.blend.as_slice()
    }
}

impl Serialize for Corner {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{self:?}"))
    }
}
