//! Synthetic spectra near the surface of the object-colour solid, so that the base hull holds
//! (almost) every colour a reflectance can have.
//!
//! Measured and Bouguer spectra cover well under half of the linear sRGB cube: bright saturated
//! colours are beyond any real paint. The solid's surface is made of the *optimal* reflectances:
//! for a direction `u` in XYZ, the reflectance maximising `u . XYZ` is the block spectrum
//! `R(lambda) = [u . cmf(lambda) > 0]` (independent of the illuminant, whose power is positive).
//! A smooth stand-in keeps its shape but not its jumps:
//!
//! ```text
//! R_u(lambda) = 1 / (1 + exp(-k f_u(lambda))),   f_u(lambda) = u . cmf(lambda) / max_lambda |u . cmf(lambda)|,
//! ```
//!
//! a logistic of the normalised support function; the steepness `k` sets how close the colour
//! comes to the surface (`k -> inf` gives the block spectrum). Directions are spread evenly
//! (a Fibonacci sphere) in linear Rec.2020 coordinates, whose axes are closer to perceptual
//! than XYZ's, and mapped to XYZ functionals by the transpose of the RGB-to-XYZ matrix. The
//! perfect white (R = 1) and black (R = 0) reflectors, both on the surface, are added exactly.
//!
//! Measured spectra stay preferred wherever they reach: the construction takes the *nearest*
//! base colours around P, and inside the measured region those are measured. The steepness and
//! number of directions were chosen by measurement (`docs/measurements.md`).

use glam::DVec3;

use crate::cie::Observer;
use crate::color::RgbSpace;
use crate::spectrum::{SAMPLES, Spectrum};

/// Parameters of the surface spectra.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceSpectra {
    /// Number of directions (spectra), white and black not counted.
    pub directions: usize,
    /// Steepness `k` of the logistic.
    pub steepness: f64,
}

impl Default for SurfaceSpectra {
    /// Chosen by measurement: see `docs/measurements.md`.
    fn default() -> Self {
        SurfaceSpectra { directions: 2000, steepness: 80.0 }
    }
}

impl SurfaceSpectra {
    /// The spectra for `observer`, named `surface-0001` ..., then `white` and `black`.
    pub fn spectra(&self, observer: Observer) -> Vec<(String, Spectrum)> {
        let [xb, yb, zb] = observer.cmfs();
        let cmf: Vec<DVec3> =
            (0..SAMPLES).map(|i| DVec3::new(xb.values()[i], yb.values()[i], zb.values()[i])).collect();
        // A direction v in Rec.2020 coordinates is the functional v . (M^-1 XYZ) = (M^-T v) . XYZ.
        let to_xyz_functional = RgbSpace::Rec2020.nominal_xyz_to_rgb().transpose();
        let n = self.directions;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let mut out: Vec<(String, Spectrum)> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = golden * i as f64;
                let u = to_xyz_functional * DVec3::new(r * phi.cos(), r * phi.sin(), z);
                let f: Vec<f64> = cmf.iter().map(|c| u.dot(*c)).collect();
                let peak = f.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
                let s = Spectrum::new(std::array::from_fn(|k| {
                    1.0 / (1.0 + (-self.steepness * f[k] / peak).exp())
                }));
                (format!("surface-{:04}", i + 1), s)
            })
            .collect();
        out.push(("white".into(), Spectrum::constant(1.0)));
        out.push(("black".into(), Spectrum::constant(0.0)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cie::{Colorimeter, ObjectColorSolid};

    #[test]
    fn surface_spectra_are_valid_and_near_the_surface() {
        let c = Colorimeter::default();
        let solid = ObjectColorSolid::new(&c);
        let spectra = SurfaceSpectra { directions: 200, steepness: 40.0 }.spectra(Observer::Cie1931);
        assert_eq!(spectra.len(), 202);
        for (name, s) in &spectra {
            let (lo, hi) = s.range();
            assert!((0.0..=1.0).contains(&lo) && hi <= 1.0, "{name}");
            let m = solid.margin(c.xyz(s));
            assert!((-1e-9..0.02).contains(&m), "{name}: margin {m}");
        }
        // Steeper logistics come closer to the surface.
        let soft = SurfaceSpectra { directions: 50, steepness: 10.0 }.spectra(Observer::Cie1931);
        let hard = SurfaceSpectra { directions: 50, steepness: 80.0 }.spectra(Observer::Cie1931);
        let mean =
            |v: &[(String, Spectrum)]| v[..50].iter().map(|(_, s)| solid.margin(c.xyz(s))).sum::<f64>();
        assert!(mean(&hard) < mean(&soft));
    }
}
