//! Linear RGB working spaces, defined by three primaries and a white.
//!
//! The RGB-to-XYZ matrix ("normalised primary matrix", SMPTE RP 177) has as columns the XYZ of
//! the three primaries, each scaled so that RGB (1, 1, 1) is the white. With primary
//! chromaticities `(xᵢ, yᵢ)` and white `W = (X_w, Y_w, Z_w)`:
//!
//! ```text
//! Pᵢ = (xᵢ / yᵢ, 1, (1 - xᵢ - yᵢ) / yᵢ)    the primary with Y = 1
//! P  = [P_r P_g P_b]                       (as columns)
//! S  = P⁻¹ W                               the luminance of each primary
//! M  = P diag(S)                           so M (1, 1, 1)ᵀ = P S = W
//! ```
//!
//! The nominal matrices take the white from its chromaticity with `Y_w = 1`:
//! `W = (x_w / y_w, 1, (1 - x_w - y_w) / y_w)`. Published matrices differ in their last digits
//! when they start from a rounded white XYZ instead (Lindbloom's D65 is (0.95047, 1, 1.08883),
//! not (0.950456, 1, 1.089058)); [`rgb_to_xyz_matrix`] takes the white as XYZ for that reason.
//!
//! | space          | red            | green          | blue           | white                   |
//! |----------------|----------------|----------------|----------------|-------------------------|
//! | sRGB / Rec.709 | (0.64, 0.33)   | (0.30, 0.60)   | (0.15, 0.06)   | D65 (0.3127, 0.3290)    |
//! | Display P3     | (0.680, 0.320) | (0.265, 0.690) | (0.150, 0.060) | D65                     |
//! | Rec.2020       | (0.708, 0.292) | (0.170, 0.797) | (0.131, 0.046) | D65                     |
//! | ACEScg (AP1)   | (0.713, 0.293) | (0.165, 0.830) | (0.128, 0.044) | ACES (0.32168, 0.33767) |
//! | Adobe RGB 1998 | (0.64, 0.33)   | (0.21, 0.71)   | (0.15, 0.06)   | D65                     |

use std::fmt;
use std::str::FromStr;

use glam::{DMat3, DVec3};
use thiserror::Error;

use super::{Chromaticity, Xyz};

/// The D65 white chromaticity as the RGB standards round it.
const D65_WHITE: Chromaticity = Chromaticity::new(0.3127, 0.3290);

/// The ACES white (ACES S-2008-001), close to but not on the daylight locus: it is no CIE
/// illuminant.
const ACES_WHITE: Chromaticity = Chromaticity::new(0.32168, 0.33767);

/// The valid names, for error messages; kept equal to the `name()`s of [`RgbSpace::ALL`] by a test.
const VALID_NAMES: &str = "srgb, display-p3, rec2020, acescg, adobe-rgb";

/// A linear RGB working space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RgbSpace {
    /// sRGB (IEC 61966-2-1), whose primaries are those of Rec. ITU-R BT.709.
    Srgb,
    /// Display P3: the DCI-P3 primaries with a D65 white.
    DisplayP3,
    /// Rec. ITU-R BT.2020.
    Rec2020,
    /// ACEScg: the ACES AP1 primaries with the ACES white (ACES S-2014-004).
    AcesCg,
    /// Adobe RGB (1998).
    AdobeRgb,
}

impl RgbSpace {
    /// Every space, in the order the command line lists them.
    pub const ALL: [RgbSpace; 5] =
        [RgbSpace::Srgb, RgbSpace::DisplayP3, RgbSpace::Rec2020, RgbSpace::AcesCg, RgbSpace::AdobeRgb];

    /// The space's position in [`RgbSpace::ALL`].
    pub const fn position(self) -> usize {
        self as usize
    }

    /// The name the command line uses, also accepted by [`FromStr`].
    pub const fn name(self) -> &'static str {
        match self {
            RgbSpace::Srgb => "srgb",
            RgbSpace::DisplayP3 => "display-p3",
            RgbSpace::Rec2020 => "rec2020",
            RgbSpace::AcesCg => "acescg",
            RgbSpace::AdobeRgb => "adobe-rgb",
        }
    }

    /// The chromaticities of the red, green and blue primaries.
    pub const fn primaries(self) -> [Chromaticity; 3] {
        let c = Chromaticity::new;
        match self {
            RgbSpace::Srgb => [c(0.64, 0.33), c(0.30, 0.60), c(0.15, 0.06)],
            RgbSpace::DisplayP3 => [c(0.680, 0.320), c(0.265, 0.690), c(0.150, 0.060)],
            RgbSpace::Rec2020 => [c(0.708, 0.292), c(0.170, 0.797), c(0.131, 0.046)],
            RgbSpace::AcesCg => [c(0.713, 0.293), c(0.165, 0.830), c(0.128, 0.044)],
            RgbSpace::AdobeRgb => [c(0.64, 0.33), c(0.21, 0.71), c(0.15, 0.06)],
        }
    }

    /// The chromaticity of the space's white, RGB (1, 1, 1).
    pub const fn white(self) -> Chromaticity {
        match self {
            RgbSpace::AcesCg => ACES_WHITE,
            _ => D65_WHITE,
        }
    }

    /// The CIE illuminant whose chromaticity the white is, or `None` when the white is not
    /// one (ACEScg).
    pub const fn white_illuminant(self) -> Option<&'static str> {
        match self {
            RgbSpace::AcesCg => None,
            _ => Some("D65"),
        }
    }

    /// The white as XYZ with `Y = 1`.
    pub fn nominal_white(self) -> Xyz {
        self.white().to_xyz(1.0)
    }

    /// The linear-RGB-to-XYZ matrix from the primaries and the nominal white with `Y = 1`.
    pub fn nominal_rgb_to_xyz(self) -> DMat3 {
        rgb_to_xyz_matrix(self.primaries(), self.nominal_white())
    }

    /// The inverse of [`RgbSpace::nominal_rgb_to_xyz`].
    pub fn nominal_xyz_to_rgb(self) -> DMat3 {
        self.nominal_rgb_to_xyz().inverse()
    }

    /// The matrix taking linear RGB of `self` to linear RGB of `to`: through XYZ with the
    /// nominal matrices, Bradford-adapted where the whites differ (ACEScg's white and D65) so
    /// that white stays white; the identity for the same space.
    ///
    /// ```
    /// use glam::DVec3;
    /// use tetraspec::color::RgbSpace;
    ///
    /// // sRGB red lies inside Display P3.
    /// let red = RgbSpace::Srgb.conversion_to(RgbSpace::DisplayP3) * DVec3::X;
    /// assert!((red - DVec3::new(0.82246, 0.03319, 0.01708)).abs().max_element() < 1e-5);
    /// ```
    pub fn conversion_to(self, to: RgbSpace) -> DMat3 {
        if self == to {
            return DMat3::IDENTITY;
        }
        let mut to_xyz = self.nominal_rgb_to_xyz();
        if self.white() != to.white() {
            to_xyz = super::bradford(self.nominal_white(), to.nominal_white()) * to_xyz;
        }
        to.nominal_xyz_to_rgb() * to_xyz
    }
}

impl fmt::Display for RgbSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A colour space name that [`RgbSpace::from_str`] does not know.
#[derive(Clone, Debug, PartialEq, Eq, Error)]
#[error("unknown RGB space {0:?}; valid names are: {VALID_NAMES}")]
pub struct UnknownSpace(pub String);

impl FromStr for RgbSpace {
    type Err = UnknownSpace;

    /// Parses a [`RgbSpace::name`] or a common alias ("p3", "bt2020", "rec.2020", "aces",
    /// "adobe", ...), ignoring case and the separators `-`, `_`, `.` and spaces.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let key: String = s
            .trim()
            .chars()
            .filter(|c| !matches!(c, '-' | '_' | '.' | ' '))
            .map(|c| c.to_ascii_lowercase())
            .collect();
        match key.as_str() {
            "srgb" => Ok(RgbSpace::Srgb),
            "displayp3" | "p3" | "p3d65" => Ok(RgbSpace::DisplayP3),
            "rec2020" | "bt2020" | "itur2020" | "iturbt2020" => Ok(RgbSpace::Rec2020),
            "acescg" | "aces" | "ap1" => Ok(RgbSpace::AcesCg),
            "adobergb" | "adobe" | "adobergb1998" | "adobe1998" => Ok(RgbSpace::AdobeRgb),
            _ => Err(UnknownSpace(s.to_owned())),
        }
    }
}

/// The linear-RGB-to-XYZ matrix of the space with `primaries` (red, green, blue) in which RGB
/// (1, 1, 1) is exactly `white`: the primaries' XYZ as columns, each scaled by `P⁻¹ W`.
///
/// The primaries must not be collinear.
pub fn rgb_to_xyz_matrix(primaries: [Chromaticity; 3], white: Xyz) -> DMat3 {
    let unit_y = |c: Chromaticity| DVec3::new(c.x / c.y, 1.0, (1.0 - c.x - c.y) / c.y);
    let p = DMat3::from_cols(unit_y(primaries[0]), unit_y(primaries[1]), unit_y(primaries[2]));
    let scale = p.inverse() * white.to_vec3();
    p * DMat3::from_diagonal(scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asserts that every entry of `got` rounds to the published `want`, which is given to
    /// `digits` decimals: the difference is at most half a unit in the last place.
    fn assert_rounds_to(got: DMat3, want: [[f64; 3]; 3], digits: i32, what: &str) {
        let tol = 0.5 * 10f64.powi(-digits) + 1e-12;
        for (r, row) in want.iter().enumerate() {
            for (c, &w) in row.iter().enumerate() {
                let g = got.row(r)[c];
                assert!((g - w).abs() <= tol, "{what}[{r}][{c}]: got {g}, published {w}");
            }
        }
    }

    #[test]
    fn srgb_matches_iec_61966_2_1() {
        let published = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        assert_rounds_to(RgbSpace::Srgb.nominal_rgb_to_xyz(), published, 4, "sRGB");
    }

    #[test]
    fn srgb_matches_lindbloom_with_his_white() {
        let published = [
            [0.4124564, 0.3575761, 0.1804375],
            [0.2126729, 0.7151522, 0.0721750],
            [0.0193339, 0.1191920, 0.9503041],
        ];
        let got = rgb_to_xyz_matrix(RgbSpace::Srgb.primaries(), Xyz::new(0.95047, 1.0, 1.08883));
        assert_rounds_to(got, published, 7, "sRGB (Lindbloom)");
    }

    #[test]
    fn display_p3_matches_published() {
        let published = [
            [0.4865709, 0.2656677, 0.1982173],
            [0.2289746, 0.6917385, 0.0792869],
            [0.0000000, 0.0451134, 1.0439444],
        ];
        assert_rounds_to(RgbSpace::DisplayP3.nominal_rgb_to_xyz(), published, 7, "Display P3");
    }

    #[test]
    fn rec2020_matches_bt_2087() {
        let published = [[0.6370, 0.1446, 0.1689], [0.2627, 0.6780, 0.0593], [0.0000, 0.0281, 1.0610]];
        assert_rounds_to(RgbSpace::Rec2020.nominal_rgb_to_xyz(), published, 4, "Rec.2020");
    }

    #[test]
    fn acescg_matches_aces_s_2014_004() {
        let published = [
            [0.6624541811, 0.1340042065, 0.1561876870],
            [0.2722287168, 0.6740817658, 0.0536895174],
            [-0.0055746495, 0.0040607335, 1.0103391003],
        ];
        assert_rounds_to(RgbSpace::AcesCg.nominal_rgb_to_xyz(), published, 10, "ACEScg");
    }

    #[test]
    fn adobe_rgb_matches_adobe_specification() {
        // Adobe RGB (1998) Color Image Encoding, section 4.3.4.3, from the D65 chromaticity.
        let published =
            [[0.57667, 0.18556, 0.18823], [0.29734, 0.62736, 0.07529], [0.02703, 0.07069, 0.99134]];
        assert_rounds_to(RgbSpace::AdobeRgb.nominal_rgb_to_xyz(), published, 5, "Adobe RGB");
    }

    #[test]
    fn adobe_rgb_matches_lindbloom_with_his_white() {
        let published = [
            [0.5767309, 0.1855540, 0.1881852],
            [0.2973769, 0.6273491, 0.0752741],
            [0.0270343, 0.0706872, 0.9911085],
        ];
        let got = rgb_to_xyz_matrix(RgbSpace::AdobeRgb.primaries(), Xyz::new(0.95047, 1.0, 1.08883));
        assert_rounds_to(got, published, 7, "Adobe RGB (Lindbloom)");
    }

    #[test]
    fn rgb_white_maps_onto_white() {
        for space in RgbSpace::ALL {
            let white = space.nominal_white().to_vec3();
            let got = space.nominal_rgb_to_xyz() * DVec3::ONE;
            assert!((got - white).abs().max_element() < 1e-14, "{space}: {got} vs {white}");
            assert!((space.nominal_xyz_to_rgb() * white - DVec3::ONE).abs().max_element() < 1e-14);
        }
        // Any white, not only the nominal one.
        let white = Xyz::new(0.5, 0.4, 0.3);
        let got = rgb_to_xyz_matrix(RgbSpace::Rec2020.primaries(), white) * DVec3::ONE;
        assert!((got - white.to_vec3()).abs().max_element() < 1e-14);
    }

    #[test]
    fn primaries_keep_their_chromaticity() {
        for space in RgbSpace::ALL {
            let m = space.nominal_rgb_to_xyz();
            for (i, p) in space.primaries().into_iter().enumerate() {
                let xyy = Xyz::from(m.col(i)).to_xyy();
                assert!((xyy.x - p.x).abs() < 1e-14 && (xyy.y - p.y).abs() < 1e-14, "{space} primary {i}");
            }
        }
    }

    #[test]
    fn conversions_match_published_matrices_and_keep_white() {
        // sRGB to Display P3 as CSS Color 4 has it (rounded to 6 decimals: its last digit
        // differs by rounding in its derivation), to Rec.2020 as BT.2087 publishes it.
        let srgb_to_p3 =
            [[0.822462, 0.177538, 0.0], [0.033194, 0.966806, 0.0], [0.017083, 0.072397, 0.910520]];
        assert_rounds_to(RgbSpace::Srgb.conversion_to(RgbSpace::DisplayP3), srgb_to_p3, 6, "sRGB to P3");
        let srgb_to_2020 = [[0.6274, 0.3293, 0.0433], [0.0691, 0.9195, 0.0114], [0.0164, 0.0880, 0.8956]];
        assert_rounds_to(RgbSpace::Srgb.conversion_to(RgbSpace::Rec2020), srgb_to_2020, 4, "sRGB to 2020");
        for from in RgbSpace::ALL {
            for to in RgbSpace::ALL {
                let m = from.conversion_to(to);
                assert!((m * DVec3::ONE - DVec3::ONE).abs().max_element() < 1e-12, "{from} -> {to}");
                let back = to.conversion_to(from) * m;
                assert!((back - DMat3::IDENTITY).to_cols_array().iter().all(|v| v.abs() < 1e-12));
            }
        }
        assert_eq!(RgbSpace::AcesCg.conversion_to(RgbSpace::AcesCg), DMat3::IDENTITY);
    }

    #[test]
    fn whites() {
        for space in RgbSpace::ALL {
            match space {
                RgbSpace::AcesCg => {
                    assert_eq!(space.white(), Chromaticity::new(0.32168, 0.33767));
                    assert_eq!(space.white_illuminant(), None);
                }
                _ => {
                    assert_eq!(space.white(), Chromaticity::new(0.3127, 0.3290));
                    assert_eq!(space.white_illuminant(), Some("D65"));
                }
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for (i, space) in RgbSpace::ALL.into_iter().enumerate() {
            assert_eq!(space.position(), i);
            assert_eq!(space.name().parse::<RgbSpace>(), Ok(space));
            assert_eq!(space.name().to_uppercase().parse::<RgbSpace>(), Ok(space));
            assert_eq!(space.to_string(), space.name());
        }
        let names: Vec<_> = RgbSpace::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names.join(", "), VALID_NAMES);
    }

    #[test]
    fn aliases() {
        let cases = [
            ("sRGB", RgbSpace::Srgb),
            ("P3", RgbSpace::DisplayP3),
            ("Display P3", RgbSpace::DisplayP3),
            ("bt2020", RgbSpace::Rec2020),
            ("Rec.2020", RgbSpace::Rec2020),
            ("BT.2020", RgbSpace::Rec2020),
            ("ACES", RgbSpace::AcesCg),
            ("ACEScg", RgbSpace::AcesCg),
            ("adobe", RgbSpace::AdobeRgb),
            ("AdobeRGB", RgbSpace::AdobeRgb),
        ];
        for (name, want) in cases {
            assert_eq!(name.parse::<RgbSpace>(), Ok(want), "{name}");
        }
    }

    #[test]
    fn unknown_names_list_the_valid_ones() {
        for bad in ["", "xyz", "rec709", "srgb2", "aces2065"] {
            let err = bad.parse::<RgbSpace>().unwrap_err();
            assert_eq!(err, UnknownSpace(bad.to_owned()));
            let msg = err.to_string();
            assert!(msg.contains(&format!("{bad:?}")), "{msg}");
            for space in RgbSpace::ALL {
                assert!(msg.contains(space.name()), "{msg}");
            }
        }
    }
}
