//! Bouguer generation: more saturated spectra from measured ones.
//!
//! Bouguer's (Beer-Lambert's) law gives the transmittance of a path of length `l` through a
//! medium of absorptivity `a(lambda)`: `T = 10^(-a(lambda) l)`. Two readings make a family of
//! reflectances from a measured reflectance `R`, saturating as `l` grows:
//!
//! - [`BouguerMode::Paper`], the paper's Eq. (6), `R'_l = 10^(-l R)`: the reflectance itself
//!   taken as the absorptivity. It reverses the spectrum's shape (high R gives low R') and lies
//!   in `[10^-l, 1]`.
//! - [`BouguerMode::Density`], the physical reading, `R'_l = R^l`: R taken as one pass of
//!   transmittance, so `-log10 R` is the optical density and `l` passes multiply it. It keeps
//!   the spectrum's shape, deepens its absorption bands (`l > 1`) or lightens them (`l < 1`).
//!
//! Both map `[0, 1]` into `[0, 1]`.
//!
//! ## Default
//!
//! `density` with l in {0.7, 2}, chosen by 5-fold cross-validation over the measured base
//! spectra: it brings nearly all real colours inside the hull for about 3% more spectral RMSE
//! than measured spectra alone, where `paper` covers more of the sRGB cube with clearly less
//! realistic spectra. The table that decided is in `docs/measurements.md` (Bouguer generation).

use std::fmt;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::spectrum::Spectrum;

/// Which reading of Bouguer's law generates spectra.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BouguerMode {
    /// `R' = 10^(-l R)`, the paper's Eq. (6) taken literally.
    Paper,
    /// `R' = R^l`, the reflectance as one pass of transmittance.
    Density,
}

impl BouguerMode {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BouguerMode::Paper => "paper",
            BouguerMode::Density => "density",
        }
    }

    /// The spectrum generated from `r` (clamped to [0, 1] first) with path length `l`.
    ///
    /// ```
    /// use tetraspec::base::BouguerMode;
    /// use tetraspec::spectrum::Spectrum;
    /// let r = Spectrum::constant(0.5);
    /// assert_eq!(BouguerMode::Density.apply(&r, 2.0).values()[0], 0.25);
    /// assert!((BouguerMode::Paper.apply(&r, 2.0).values()[0] - 0.1).abs() < 1e-15);
    /// ```
    pub fn apply(self, r: &Spectrum, l: f64) -> Spectrum {
        match self {
            BouguerMode::Paper => r.map(|v| 10f64.powf(-l * v.clamp(0.0, 1.0))),
            BouguerMode::Density => r.map(|v| v.clamp(0.0, 1.0).powf(l)),
        }
    }
}

impl fmt::Display for BouguerMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for BouguerMode {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "paper" => Ok(BouguerMode::Paper),
            "density" => Ok(BouguerMode::Density),
            _ => Err(Error::InvalidParameter(format!("unknown Bouguer mode '{s}' (known: paper, density)"))),
        }
    }
}

/// A Bouguer generation: a mode and the path lengths to generate.
#[derive(Clone, Debug, PartialEq)]
pub struct Bouguer {
    /// The reading of the law.
    pub mode: BouguerMode,
    /// Path lengths `l`; each makes one new spectrum per measured one.
    pub lengths: Vec<f64>,
}

impl Default for Bouguer {
    /// `density` with `l` in {0.7, 2}, chosen by measurement (module docs).
    fn default() -> Self {
        Bouguer { mode: BouguerMode::Density, lengths: vec![0.7, 2.0] }
    }
}

impl Bouguer {
    /// No generation at all: measured spectra only.
    pub fn none() -> Self {
        Bouguer { mode: BouguerMode::Density, lengths: Vec::new() }
    }

    /// A generation; every length must be finite and positive.
    pub fn new(mode: BouguerMode, lengths: Vec<f64>) -> Result<Self> {
        if let Some(l) = lengths.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
            return Err(Error::InvalidParameter(format!(
                "Bouguer path length {l} must be a positive number"
            )));
        }
        Ok(Bouguer { mode, lengths })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn generated_spectra_stay_in_unit_range(v in -0.1f64..1.1, l in 0.05f64..8.0) {
            let r = Spectrum::constant(v);
            for mode in [BouguerMode::Paper, BouguerMode::Density] {
                let g = mode.apply(&r, l).values()[0];
                prop_assert!((0.0..=1.0).contains(&g));
            }
        }
    }

    #[test]
    fn density_saturates_as_length_grows() {
        let r = Spectrum::new(std::array::from_fn(|i| if i < 40 { 0.2 } else { 0.8 }));
        let g = BouguerMode::Density.apply(&r, 2.0);
        // The ratio between the bright and the dark band grows from 4 to 16.
        assert!((g.values()[80] / g.values()[0] - 16.0).abs() < 1e-12);
    }

    #[test]
    fn bad_lengths_are_refused() {
        assert!(Bouguer::new(BouguerMode::Density, vec![0.0]).is_err());
        assert!(Bouguer::new(BouguerMode::Paper, vec![f64::NAN]).is_err());
        assert!("sideways".parse::<BouguerMode>().is_err());
    }
}
