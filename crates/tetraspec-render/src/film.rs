//! The image a render makes: CIE XYZ per pixel, optionally spectral radiance in bands.
//!
//! Each sample adds `sum_k w_k L(lambda_k) cmf(lambda_k)`, with `w_k` the wavelength weights of
//! [`Wavelengths::film_weights`] (one over the density, times the hero MIS weight) and `cmf`
//! the CIE 1931 functions over their `ybar` integral: an unbiased estimate of
//! `int L cmf / int ybar`, so a radiance of 1 at every wavelength has Y = 1. Linear sRGB is
//! XYZ through the inverse of the sRGB matrix whose white is the D65 spectrum's own XYZ (as
//! tetraspec's tables use), so an RGB emitter's colour comes back as given.

use std::sync::LazyLock;

use glam::{DMat3, DVec3};
use tetraspec::cie::Colorimeter;
use tetraspec::color::RgbSpace;

use crate::spectral::{Cmf, LAMBDA_HI, LAMBDA_LO, Sampled, Wavelengths};

/// Spectral bands of a film, for the spectral OpenEXR output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bands {
    /// Number of equal bands over 380-780 nm.
    pub count: usize,
}

impl Bands {
    /// Width of a band, nm.
    pub fn width(&self) -> f32 {
        (LAMBDA_HI - LAMBDA_LO) / self.count as f32
    }

    /// Centre of band `i`, nm.
    pub fn centre(&self, i: usize) -> f32 {
        LAMBDA_LO + (i as f32 + 0.5) * self.width()
    }

    #[inline]
    fn of(&self, lambda: f32) -> usize {
        (((lambda - LAMBDA_LO) / self.width()) as usize).min(self.count - 1)
    }
}

/// Accumulates the samples of one pixel.
#[derive(Clone, Debug)]
pub struct PixelSum {
    xyz: [f64; 3],
    bands: Vec<f64>,
    band_layout: Option<Bands>,
}

impl PixelSum {
    /// An empty sum, with bands if wanted.
    pub fn new(bands: Option<Bands>) -> Self {
        PixelSum { xyz: [0.0; 3], bands: vec![0.0; bands.map_or(0, |b| b.count)], band_layout: bands }
    }

    /// Adds a sample's radiance at its wavelengths.
    #[inline]
    pub fn add(&mut self, cmf: &Cmf, wl: &Wavelengths, l: Sampled) {
        let w = wl.film_weights() * l;
        for k in 0..4 {
            if w[k] == 0.0 {
                continue;
            }
            let c = cmf.eval(wl.lambda[k]);
            for (sum, c) in self.xyz.iter_mut().zip(c) {
                *sum += f64::from(w[k] * c);
            }
            if let Some(b) = self.band_layout {
                self.bands[b.of(wl.lambda[k])] += f64::from(w[k] / b.width());
            }
        }
    }
}

/// A rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// CIE XYZ per pixel, rows from the top.
    pub xyz: Vec<[f32; 3]>,
    /// Spectral radiance per pixel and band, when bands were asked for.
    pub spectral: Option<(Bands, Vec<f32>)>,
}

/// The colorimetry of the film: D65 and the CIE 1931 observer. Reflectance tables the
/// renderer uses must be made for it, so that an sRGB colour renders as itself under D65.
pub fn colorimeter() -> &'static Colorimeter {
    static FILM: LazyLock<Colorimeter> = LazyLock::new(Colorimeter::default);
    &FILM
}

/// XYZ to linear sRGB with the white of the D65 spectrum.
pub fn xyz_to_linear_srgb_matrix() -> DMat3 {
    colorimeter().xyz_to_rgb(RgbSpace::Srgb)
}

impl Image {
    /// An image from the pixel sums of `spp` samples each.
    pub fn from_sums(width: usize, height: usize, sums: &[PixelSum], spp: u32) -> Self {
        let k = 1.0 / f64::from(spp.max(1));
        let xyz = sums.iter().map(|s| s.xyz.map(|v| (v * k) as f32)).collect();
        let bands = sums.first().and_then(|s| s.band_layout);
        let spectral = bands.map(|b| {
            let data = sums.iter().flat_map(|s| s.bands.iter().map(move |v| (v * k) as f32)).collect();
            (b, data)
        });
        Image { width, height, xyz, spectral }
    }

    /// Linear sRGB per pixel.
    pub fn linear_srgb(&self) -> Vec<[f32; 3]> {
        let m = xyz_to_linear_srgb_matrix();
        self.xyz
            .iter()
            .map(|p| {
                let v = m * DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
                [v.x as f32, v.y as f32, v.z as f32]
            })
            .collect()
    }

    /// The image's mean linear sRGB.
    pub fn mean_linear_srgb(&self) -> [f64; 3] {
        let rgb = self.linear_srgb();
        let mut s = [0f64; 3];
        for p in &rgb {
            for a in 0..3 {
                s[a] += f64::from(p[a]);
            }
        }
        s.map(|v| v / rgb.len().max(1) as f64)
    }
}
