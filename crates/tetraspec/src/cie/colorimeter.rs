//! Colour of a reflectance under an illuminant and observer.
//!
//! For a reflectance `R` sampled on the canonical grid, illuminant `S` and colour-matching
//! functions `xbar, ybar, zbar` (all at the tabulated 5 nm points),
//!
//! ```text
//! X = sum_i R_i S_i xbar_i / N,   Y = sum_i R_i S_i ybar_i / N,   Z = sum_i R_i S_i zbar_i / N,
//! N = sum_i S_i ybar_i,
//! ```
//!
//! so that the perfect white reflector (`R = 1`) has `Y = 1`, and its XYZ is the illuminant's
//! white. The map from `R` to XYZ is linear: `XYZ = W R` with the 3 x 81 matrix of weights
//! `W_ki = S_i cmf_ki / N`, which is what makes tetrahedral interpolation of spectra exact in
//! colour.
//!
//! RGB working spaces are tied to the illuminant as pbrt-v4 does: when the space's white is this
//! illuminant (sRGB and D65, say) the RGB-to-XYZ matrix comes from the space's primaries and the
//! white *computed* from the illuminant's spectrum, so RGB (1, 1, 1) is exactly the perfect white
//! reflector. Otherwise the space's own matrix is followed by a Bradford adaptation from the
//! space's white to the illuminant's white, which again sends (1, 1, 1) to the perfect white.

use glam::{DMat3, DVec3};

use super::{Illuminant, Observer};
use crate::color::{Lab, RgbSpace, Xyz, bradford, rgb_to_xyz_matrix};
use crate::error::{Error, Result};
use crate::spectrum::{SAMPLES, Spectrum};

/// Computes colours of reflectances under one illuminant and observer.
#[derive(Clone, Debug)]
pub struct Colorimeter {
    illuminant: Illuminant,
    observer: Observer,
    weights: [[f64; SAMPLES]; 3],
    white: Xyz,
    /// Linear RGB to XYZ and back, per space of [`RgbSpace::ALL`] (see module docs): derived
    /// once here, so that every part of the program converts with the same matrices.
    to_xyz: [DMat3; RgbSpace::ALL.len()],
    from_xyz: [DMat3; RgbSpace::ALL.len()],
}

impl Default for Colorimeter {
    /// D65 and the CIE 1931 2 degree observer.
    fn default() -> Self {
        Self::new(Illuminant::d65(), Observer::Cie1931).expect("D65 has power")
    }
}

impl Colorimeter {
    /// A colorimeter for `illuminant` seen by `observer`.
    ///
    /// Fails if the illuminant has no power where the observer sees (N = 0), has negative or
    /// non-finite values, or lights too few wavelengths for colours to span three dimensions.
    ///
    /// ```
    /// use tetraspec::cie::{Colorimeter, Illuminant, Observer};
    /// use tetraspec::spectrum::Spectrum;
    /// let c = Colorimeter::new(Illuminant::d65(), Observer::Cie1931).unwrap();
    /// let white = c.xyz(&Spectrum::constant(1.0));
    /// assert!((white.y - 1.0).abs() < 1e-12);
    /// assert!((white.x - 0.9504).abs() < 1e-3);
    /// ```
    pub fn new(illuminant: Illuminant, observer: Observer) -> Result<Self> {
        let spd = illuminant.spd().values();
        if spd.iter().any(|v| !v.is_finite() || *v < 0.0) {
            return Err(Error::InvalidSpectrum(format!(
                "illuminant '{}' has negative or non-finite values",
                illuminant.name()
            )));
        }
        let [xb, yb, zb] = observer.cmfs();
        let norm: f64 = (0..SAMPLES).map(|i| spd[i] * yb.values()[i]).sum();
        if norm <= 0.0 {
            return Err(Error::InvalidSpectrum(format!(
                "illuminant '{}' has no visible power",
                illuminant.name()
            )));
        }
        let weights: [[f64; SAMPLES]; 3] =
            [xb, yb, zb].map(|cmf| std::array::from_fn(|i| spd[i] * cmf.values()[i] / norm));
        // Reflectances are told apart only if the three weighted colour-matching functions are
        // independent: a light of one or two spectral lines makes every colour lie on a line or
        // a plane, where no construction can work. Their Gram matrix then is singular.
        let gram = DMat3::from_cols_array_2d(&std::array::from_fn(|j| {
            std::array::from_fn(|k| (0..SAMPLES).map(|i| weights[j][i] * weights[k][i]).sum())
        }));
        let scale = (gram.x_axis.x + gram.y_axis.y + gram.z_axis.z) / 3.0;
        if gram.determinant() <= 1e-9 * scale.powi(3) {
            return Err(Error::InvalidSpectrum(format!(
                "illuminant '{}' lights too few wavelengths to tell colours apart (its colours would \
                 lie on a line or a plane); give a spectrum with power across the visible range",
                illuminant.name()
            )));
        }
        let white = Xyz::new(weights[0].iter().sum(), weights[1].iter().sum(), weights[2].iter().sum());
        let to_xyz = RgbSpace::ALL.map(|space| {
            if space.white_illuminant() == Some(illuminant.name()) {
                rgb_to_xyz_matrix(space.primaries(), white)
            } else {
                bradford(space.white().to_xyz(1.0), white) * space.nominal_rgb_to_xyz()
            }
        });
        let from_xyz = to_xyz.map(|m| m.inverse());
        Ok(Self { illuminant, observer, weights, white, to_xyz, from_xyz })
    }

    /// A fingerprint of the colour weights (illuminant spectrum and observer): equal exactly
    /// when two colorimeters compute the same colours.
    pub fn fingerprint(&self) -> String {
        format!("{:016x}", crate::spectrum::fingerprint(self.weights.iter().flatten().copied()))
    }

    /// The illuminant.
    pub fn illuminant(&self) -> &Illuminant {
        &self.illuminant
    }

    /// The observer.
    pub fn observer(&self) -> Observer {
        self.observer
    }

    /// The colour of the perfect white reflector (Y = 1).
    pub fn white(&self) -> Xyz {
        self.white
    }

    /// The illuminant scaled to luminance 1 as a radiance: `S / N` with
    /// `N = sum S ybar / sum ybar`, so that `sum (S / N) ybar / sum ybar = 1`. A reflectance
    /// `R` lit by it has the radiance `R S / N`, whose colour (integrated with the same `ybar`
    /// sum as unit) is the reflectance's colour under this colorimeter.
    pub fn unit_luminance_illuminant(&self) -> Spectrum {
        let spd = self.illuminant.spd().values();
        let ybar = self.observer.cmfs()[1].values();
        let n: f64 = (0..SAMPLES).map(|i| spd[i] * ybar[i]).sum::<f64>() / ybar.iter().sum::<f64>();
        Spectrum::new(spd.map(|v| v / n))
    }

    /// The weights `W_ki` of the linear map from reflectance to XYZ.
    pub fn weights(&self) -> &[[f64; SAMPLES]; 3] {
        &self.weights
    }

    /// The colour of a reflectance.
    pub fn xyz(&self, reflectance: &Spectrum) -> Xyz {
        let r = reflectance.values();
        // Four partial sums per component: one chain of 81 dependent additions is bound by the
        // adder's latency, four independent ones overlap.
        let dot = |w: &[f64; SAMPLES]| {
            let mut acc = [0.0; 4];
            for (wc, rc) in w.chunks_exact(4).zip(r.chunks_exact(4)) {
                for k in 0..4 {
                    acc[k] += wc[k] * rc[k];
                }
            }
            let tail: f64 = w[SAMPLES / 4 * 4..].iter().zip(&r[SAMPLES / 4 * 4..]).map(|(a, b)| a * b).sum();
            (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
        };
        Xyz::new(dot(&self.weights[0]), dot(&self.weights[1]), dot(&self.weights[2]))
    }

    /// CIELAB of an XYZ colour, relative to this illuminant's white.
    pub fn lab(&self, xyz: Xyz) -> Lab {
        Lab::from_xyz(xyz, self.white)
    }

    /// The matrix taking linear RGB of `space` to XYZ under this illuminant (see module docs).
    pub fn rgb_to_xyz(&self, space: RgbSpace) -> DMat3 {
        self.to_xyz[space.position()]
    }

    /// The matrix taking XYZ under this illuminant to linear RGB of `space`: the inverse of
    /// [`Colorimeter::rgb_to_xyz`].
    ///
    /// ```
    /// use tetraspec::cie::Colorimeter;
    /// use tetraspec::color::RgbSpace;
    /// let c = Colorimeter::default();
    /// let rgb = c.xyz_to_rgb(RgbSpace::Srgb) * c.white().to_vec3();
    /// assert!((rgb - glam::DVec3::ONE).abs().max_element() < 1e-12);
    /// ```
    pub fn xyz_to_rgb(&self, space: RgbSpace) -> DMat3 {
        self.from_xyz[space.position()]
    }

    /// Linear RGB of `space` for an XYZ colour.
    pub fn xyz_to_rgb_color(&self, space: RgbSpace, xyz: Xyz) -> [f64; 3] {
        (self.xyz_to_rgb(space) * xyz.to_vec3()).to_array()
    }

    /// The colour of linear RGB `rgb` of `space`.
    pub fn rgb_to_xyz_color(&self, space: RgbSpace, rgb: [f64; 3]) -> Xyz {
        Xyz::from(self.rgb_to_xyz(space) * DVec3::from_array(rgb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_white_matches_published_tristimulus() {
        // CIE 015:2018 Table 11: D65, 2 degree: (95.04, 100, 108.88); 10 degree: (94.81, 100, 107.32).
        let c = Colorimeter::default();
        assert!((c.white().x - 0.9504).abs() < 2e-4 && (c.white().z - 1.0888).abs() < 2e-4);
        let c10 = Colorimeter::new(Illuminant::d65(), Observer::Cie1964).unwrap();
        assert!((c10.white().x - 0.9481).abs() < 2e-4 && (c10.white().z - 1.0732).abs() < 2e-4);
        // Illuminant A, 2 degree: (109.85, 100, 35.58).
        let a = Colorimeter::new(Illuminant::named("A").unwrap(), Observer::Cie1931).unwrap();
        assert!((a.white().x - 1.0985).abs() < 2e-4 && (a.white().z - 0.3558).abs() < 2e-4);
    }

    #[test]
    fn srgb_matrix_matches_published_and_keeps_white() {
        let c = Colorimeter::default();
        let m = c.rgb_to_xyz(RgbSpace::Srgb);
        let published = [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]];
        for (r, row) in published.iter().enumerate() {
            for (k, v) in row.iter().enumerate() {
                assert!((m.col(k)[r] - v).abs() < 1e-3, "sRGB matrix [{r}][{k}]");
            }
        }
        for space in RgbSpace::ALL {
            let w = c.rgb_to_xyz_color(space, [1.0, 1.0, 1.0]);
            assert!((w.to_vec3() - c.white().to_vec3()).abs().max_element() < 1e-12, "{space:?}");
        }
        // Under illuminant A, sRGB white is adapted onto A's white.
        let a = Colorimeter::new(Illuminant::named("A").unwrap(), Observer::Cie1931).unwrap();
        let w = a.rgb_to_xyz_color(RgbSpace::Srgb, [1.0, 1.0, 1.0]);
        assert!((w.to_vec3() - a.white().to_vec3()).abs().max_element() < 1e-12);
    }

    #[test]
    fn bad_illuminants_are_refused() {
        let dark = Illuminant::custom("dark", Spectrum::constant(0.0));
        assert!(Colorimeter::new(dark, Observer::Cie1931).is_err());
        let neg = Illuminant::custom("neg", Spectrum::constant(-1.0));
        assert!(Colorimeter::new(neg, Observer::Cie1931).is_err());
    }
}
