//! The image a render makes: CIE XYZ per pixel, optionally spectral radiance in bands.
//!
//! Each sample adds `sum_k w_k L(lambda_k) cmf(lambda_k)`, with `w_k` the wavelength weights of
//! [`Wavelengths::film_weights`] (one over the density, times the hero MIS weight) and `cmf`
//! the CIE 1931 functions over their `ybar` integral: an unbiased estimate of
//! `int L cmf / int ybar`, so a radiance of 1 at every wavelength has Y = 1. Linear sRGB is
//! XYZ through the inverse of the sRGB matrix whose white is the D65 spectrum's own XYZ (as
//! tetraspec's tables use), so an RGB emitter's colour comes back as given.

use std::sync::LazyLock;
use std::sync::atomic::{AtomicI64, Ordering};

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
        let (xyz, bands) = (&mut self.xyz, &mut self.bands);
        PixelSum::contributions(cmf, self.band_layout, wl, l, |c, v| {
            if c < 3 {
                xyz[c] += v;
            } else {
                bands[c - 3] += v;
            }
        });
    }
}

impl PixelSum {
    /// What one sample's radiance at its wavelengths adds to each XYZ channel and band
    /// (unscaled), passed to `out` as (channel, value): channels 0-2 are X, Y, Z and `3 + i`
    /// band `i`.
    #[inline]
    fn contributions(
        cmf: &Cmf,
        bands: Option<Bands>,
        wl: &Wavelengths,
        l: Sampled,
        mut out: impl FnMut(usize, f64),
    ) {
        let w = wl.film_weights() * l;
        for k in 0..4 {
            if w[k] == 0.0 {
                continue;
            }
            for (a, c) in cmf.eval(wl.lambda[k]).into_iter().enumerate() {
                out(a, f64::from(w[k] * c));
            }
            if let Some(b) = bands {
                out(3 + b.of(wl.lambda[k]), f64::from(w[k] / b.width()));
            }
        }
    }
}

/// Light-tracing contributions ("splats") to the pixels of a whole image, which any tile's
/// paths may add to, from any thread.
///
/// Each pixel's channels (X, Y, Z and the bands) are sums in fixed point: 64-bit integers in
/// units of 2^-28, so a contribution is rounded to within 1.9e-9 and the sums are exact
/// integers whatever order the threads add them in: the image does not depend on the
/// number of threads or on how the tiles were scheduled. A pixel's channel holds up to
/// 2^35 (3.4e10) in magnitude; a single contribution is clamped to 2^33 (8.6e9) so that it
/// cannot wrap the sum on its own.
#[derive(Debug)]
pub struct Splats {
    width: usize,
    height: usize,
    bands: Option<Bands>,
    channels: usize,
    sums: Vec<AtomicI64>,
}

/// Fixed-point units per unit of a splat.
const SPLAT_SCALE: f64 = (1u64 << 28) as f64;
/// The largest contribution added, in magnitude.
const SPLAT_MAX: f64 = (1u64 << 33) as f64;

impl Splats {
    /// Empty sums for every pixel of a `width` x `height` image, with bands if wanted.
    pub fn new(width: usize, height: usize, bands: Option<Bands>) -> Self {
        let channels = 3 + bands.map_or(0, |b| b.count);
        Splats {
            width,
            height,
            bands,
            channels,
            sums: (0..width * height * channels).map(|_| AtomicI64::new(0)).collect(),
        }
    }

    /// Adds radiance `l` at wavelengths `wl` to the pixel holding film position `(x, y)`.
    #[inline]
    pub fn add(&self, cmf: &Cmf, x: usize, y: usize, wl: &Wavelengths, l: Sampled) {
        if x >= self.width || y >= self.height || !l.is_finite() {
            return;
        }
        let base = (y * self.width + x) * self.channels;
        PixelSum::contributions(cmf, self.bands, wl, l, |c, v| {
            let q = (v * SPLAT_SCALE).clamp(-SPLAT_MAX * SPLAT_SCALE, SPLAT_MAX * SPLAT_SCALE).round() as i64;
            if q != 0 {
                self.sums[base + c].fetch_add(q, Ordering::Relaxed);
            }
        });
    }

    /// Adds the splats of the pixels `bounds` to their sums (row-major, `bounds` of this
    /// image).
    pub fn add_to(&self, bounds: PixelBounds, sums: &mut [PixelSum]) {
        for (i, sum) in sums.iter_mut().enumerate() {
            let (x, y) = (bounds.x0 + i % bounds.width(), bounds.y0 + i / bounds.width());
            let base = (y * self.width + x) * self.channels;
            let v = |c: usize| self.sums[base + c].load(Ordering::Relaxed) as f64 / SPLAT_SCALE;
            for (a, s) in sum.xyz.iter_mut().enumerate() {
                *s += v(a);
            }
            for (b, s) in sum.bands.iter_mut().enumerate() {
                *s += v(3 + b);
            }
        }
    }
}

/// A rectangle of pixels of an image: columns `x0..x1` and rows `y0..y1` (end exclusive,
/// rows from the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PixelBounds {
    /// First column.
    pub x0: usize,
    /// One past the last column.
    pub x1: usize,
    /// First row.
    pub y0: usize,
    /// One past the last row.
    pub y1: usize,
}

impl PixelBounds {
    /// Every pixel of a `width` x `height` image.
    pub fn full(width: usize, height: usize) -> Self {
        PixelBounds { x0: 0, x1: width, y0: 0, y1: height }
    }

    /// The pixels of a crop window `[x0, x1] x [y0, y1]` given as fractions of a `width` x
    /// `height` image, each edge at the ceiling of its fraction of the side, as pbrt-v4 rounds
    /// its crop window: windows that share an edge share it in pixels too, so crops that tile
    /// the unit square tile the image.
    ///
    /// ```
    /// use tetraspec_render::film::PixelBounds;
    ///
    /// let left = PixelBounds::from_crop(101, 10, [0.0, 0.5, 0.0, 1.0]);
    /// let right = PixelBounds::from_crop(101, 10, [0.5, 1.0, 0.0, 1.0]);
    /// assert_eq!((left.x0, left.x1, right.x0, right.x1), (0, 51, 51, 101));
    /// ```
    pub fn from_crop(width: usize, height: usize, crop: [f64; 4]) -> Self {
        let at = |f: f64, side: usize| ((side as f64 * f.clamp(0.0, 1.0)).ceil() as usize).min(side);
        PixelBounds {
            x0: at(crop[0], width),
            x1: at(crop[1], width),
            y0: at(crop[2], height),
            y1: at(crop[3], height),
        }
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.x1.saturating_sub(self.x0)
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.y1.saturating_sub(self.y0)
    }

    /// Whether it holds no pixel.
    pub fn is_empty(&self) -> bool {
        self.width() == 0 || self.height() == 0
    }

    /// Whether every pixel of `self` is one of `other`'s.
    pub fn within(&self, other: &PixelBounds) -> bool {
        self.x0 >= other.x0 && self.x1 <= other.x1 && self.y0 >= other.y0 && self.y1 <= other.y1
    }

    /// Whether the two share a pixel.
    pub fn overlaps(&self, other: &PixelBounds) -> bool {
        self.x0.max(other.x0) < self.x1.min(other.x1) && self.y0.max(other.y0) < self.y1.min(other.y1)
    }
}

impl std::fmt::Display for PixelBounds {
    /// As `--pixel-bounds` takes it: `x0,x1,y0,y1`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.x1, self.y0, self.y1)
    }
}

/// A rendered image, or a part of one: a rectangle of its pixels, with some of the samples of
/// each.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels (of the part).
    pub width: usize,
    /// Height in pixels (of the part).
    pub height: usize,
    /// Where the part lies in the full image.
    pub bounds: PixelBounds,
    /// The full image's width and height.
    pub full: (usize, usize),
    /// The sample indices each pixel took (of `0..spp`); the values are their mean.
    pub samples: std::ops::Range<u32>,
    /// CIE XYZ per pixel, rows from the top.
    pub xyz: Vec<[f32; 3]>,
    /// Spectral radiance per pixel and band, when bands were asked for.
    pub spectral: Option<(Bands, Vec<f32>)>,
    /// Which pixels were rendered, row-major, when a render was stopped before its end
    /// (`None` when every pixel was); the others are 0.
    pub finished: Option<Vec<bool>>,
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
    /// The image of the pixels `bounds` of a `full` image from their sums (row-major) over
    /// the samples `samples`.
    pub fn from_sums(
        bounds: PixelBounds,
        full: (usize, usize),
        sums: &[PixelSum],
        samples: std::ops::Range<u32>,
    ) -> Self {
        let k = 1.0 / f64::from(samples.len().max(1) as u32);
        let xyz = sums.iter().map(|s| s.xyz.map(|v| (v * k) as f32)).collect();
        let bands = sums.first().and_then(|s| s.band_layout);
        let spectral = bands.map(|b| {
            let data = sums.iter().flat_map(|s| s.bands.iter().map(move |v| (v * k) as f32)).collect();
            (b, data)
        });
        Image {
            width: bounds.width(),
            height: bounds.height(),
            bounds,
            full,
            samples,
            xyz,
            spectral,
            finished: None,
        }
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
