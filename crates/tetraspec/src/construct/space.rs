//! The space in which octants and distances are taken.
//!
//! The paper works in CIE XYZ. Octants and nearest points can equally be taken in another
//! space; the barycentric weights are always solved in XYZ, so the colour stays exact whatever
//! the choice. Linear RGB is an affine image of XYZ, so a tetrahedron contains P in one exactly
//! when it does in the other; CIELAB is not, and only its octants and distances change.

use std::fmt;
use std::str::FromStr;

use glam::{DMat3, DVec3};

use crate::cie::Colorimeter;
use crate::color::{Lab, RgbSpace, Xyz};
use crate::error::{Error, Result};

/// Where octants and distances are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ConstructionSpace {
    /// CIE XYZ, as in the paper.
    Xyz,
    /// CIELAB relative to the illuminant's white.
    Lab,
    /// Linear RGB of a working space (under the illuminant, see [`Colorimeter::rgb_to_xyz`]).
    LinearRgb(RgbSpace),
}

impl Default for ConstructionSpace {
    /// Linear Rec.2020, chosen by cross-validation (see [`crate::construct`]).
    fn default() -> Self {
        ConstructionSpace::LinearRgb(RgbSpace::Rec2020)
    }
}

impl fmt::Display for ConstructionSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConstructionSpace::Xyz => f.write_str("xyz"),
            ConstructionSpace::Lab => f.write_str("lab"),
            ConstructionSpace::LinearRgb(s) => write!(f, "{s}"),
        }
    }
}

impl FromStr for ConstructionSpace {
    type Err = Error;

    /// `xyz`, `lab`, or the name of an RGB working space (`srgb`, `rec2020`, ...).
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "xyz" => Ok(ConstructionSpace::Xyz),
            "lab" | "cielab" => Ok(ConstructionSpace::Lab),
            other => other.parse::<RgbSpace>().map(ConstructionSpace::LinearRgb).map_err(|_| {
                Error::InvalidParameter(format!(
                    "unknown construction space '{s}' (known: xyz, lab, srgb, display-p3, rec2020, acescg, adobe-rgb)"
                ))
            }),
        }
    }
}

/// A construction space resolved for one colorimeter: the map from XYZ to its coordinates.
#[derive(Clone, Debug)]
pub(crate) enum SpaceMap {
    Xyz,
    Lab(Xyz),
    Linear(DMat3),
}

impl SpaceMap {
    pub(crate) fn new(space: ConstructionSpace, colorimeter: &Colorimeter) -> Self {
        match space {
            ConstructionSpace::Xyz => SpaceMap::Xyz,
            ConstructionSpace::Lab => SpaceMap::Lab(colorimeter.white()),
            ConstructionSpace::LinearRgb(s) => SpaceMap::Linear(colorimeter.xyz_to_rgb(s)),
        }
    }

    #[inline]
    pub(crate) fn apply(&self, xyz: DVec3) -> DVec3 {
        match self {
            SpaceMap::Xyz => xyz,
            SpaceMap::Lab(white) => {
                let lab = Lab::from_xyz(Xyz::from(xyz), *white);
                DVec3::new(lab.l, lab.a, lab.b)
            }
            SpaceMap::Linear(m) => *m * xyz,
        }
    }
}
