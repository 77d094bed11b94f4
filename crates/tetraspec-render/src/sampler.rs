//! Random numbers for paths: one PCG32 stream per sample of a pixel, keyed by the render's
//! seed, the pixel and the sample's index. Sample `s` of pixel `p` draws the same numbers
//! whichever other samples and pixels are rendered, in whatever order and on whatever
//! thread: a tile or a range of samples rendered alone is exactly that part of the full
//! render. Also the sampling helpers materials and integrators share.

use std::f32::consts::PI;

use glam::{Vec2, Vec3A};
use rand::Rng;
use rand_pcg::Pcg32;
use tetraspec::random::SplitMix64;

/// The generator of one sample of one pixel.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg32,
}

/// SplitMix64's output for `x` (one step from state `x`): nearby inputs give far-apart
/// outputs.
#[inline]
fn mix(x: u64) -> u64 {
    SplitMix64::new(x).next_u64()
}

/// The random streams of one pixel's samples: the pixel's part of the hash taken once, so
/// that each sample's generator costs one mixing step.
#[derive(Clone, Copy, Debug)]
pub struct PixelStreams {
    key: u64,
    pixel: u64,
}

impl PixelStreams {
    /// The streams of pixel `pixel` (its index in the full image, rows from the top) for a
    /// render seed.
    #[inline]
    pub fn new(seed: u64, pixel: u64) -> Self {
        PixelStreams { key: mix(mix(seed) ^ pixel), pixel }
    }

    /// The pixel's shift of its stratified hero wavelengths (a Cranley-Patterson rotation),
    /// in [0, 1): the same for every sample of the pixel, so that the strata of its samples
    /// are those of the full render whichever samples are rendered.
    pub fn shift(&self) -> f32 {
        Sampler { rng: Pcg32::new(mix(self.key ^ u64::MAX), 0xda3e_39cb_94b9_5bdb) }.uniform()
    }

    /// The generator of sample `sample`: [`Sampler::for_sample`] of this pixel.
    #[inline]
    pub fn sample(&self, sample: u64) -> Sampler {
        // The stream (odd increment) from the pixel, the state from seed, pixel and sample.
        Sampler { rng: Pcg32::new(mix(self.key ^ sample), self.pixel.wrapping_mul(2).wrapping_add(1)) }
    }
}

impl Sampler {
    /// The generator of sample `sample` of pixel `pixel` (its index in the full image, rows
    /// from the top) for a render seed. A loop over a pixel's samples takes them from
    /// [`PixelStreams`], which gives the same generators.
    ///
    /// ```
    /// use tetraspec_render::sampler::{PixelStreams, Sampler};
    ///
    /// let mut a = Sampler::for_sample(7, 1000, 3);
    /// let mut b = PixelStreams::new(7, 1000).sample(3);
    /// assert_eq!(a.uniform(), b.uniform());
    /// assert_ne!(Sampler::for_sample(7, 1000, 4).uniform(), Sampler::for_sample(7, 1001, 3).uniform());
    /// ```
    pub fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        PixelStreams::new(seed, pixel).sample(sample)
    }

    /// A uniform number in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        (self.rng.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
    }

    /// Two uniform numbers.
    #[inline]
    pub fn uniform2(&mut self) -> glam::Vec2 {
        glam::Vec2::new(self.uniform(), self.uniform())
    }
}

/// Power heuristic (beta = 2) weight of a strategy of density `a` against one of density `b`.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 > 0.0 { a2 / (a2 + b2) } else { 0.0 }
}

/// `(sin t, cos t)` for `|t| <= pi/4`, by their Taylor polynomials to degree 9 and 10 (error
/// below 3e-9 there, under the rounding of f32).
#[inline]
fn sin_cos_quarter(t: f32) -> (f32, f32) {
    let t2 = t * t;
    let s =
        t * (1.0 + t2 * (-1.0 / 6.0 + t2 * (1.0 / 120.0 + t2 * (-1.0 / 5040.0 + t2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + t2 * (-0.5
            + t2 * (1.0 / 24.0 + t2 * (-1.0 / 720.0 + t2 * (1.0 / 40_320.0 + t2 * (-1.0 / 3_628_800.0)))));
    (s, c)
}

/// Cosine-weighted direction about +z, and its density.
#[inline]
pub fn cosine_hemisphere(u: Vec2) -> (Vec3A, f32) {
    // Concentric map (Shirley and Chiu 1997) of the square to the disk, lifted to the hemisphere.
    // The angle is phi = t or pi/2 - t with |t| <= pi/4, so its sine and cosine are those of t
    // (swapped in the second case): short polynomials, cheaper than the library's sincos.
    let a = 2.0 * u - Vec2::ONE;
    let (x, y) = if a == Vec2::ZERO {
        (0.0, 0.0)
    } else if a.x.abs() > a.y.abs() {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (a.y / a.x));
        (a.x * c, a.x * s)
    } else {
        let (s, c) = sin_cos_quarter(PI / 4.0 * (a.x / a.y));
        (a.y * s, a.y * c)
    };
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    (Vec3A::new(x, y, z), z / PI)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_sine_and_cosine_match_the_library() {
        for k in -1000..=1000 {
            let t = k as f32 / 1000.0 * PI / 4.0;
            let (s, c) = sin_cos_quarter(t);
            assert!((s - t.sin()).abs() < 2e-7 && (c - t.cos()).abs() < 2e-7, "{t}: {s} {c}");
        }
    }

    #[test]
    fn streams_of_neighbouring_samples_and_pixels_are_uncorrelated() {
        // Mean of the product of the first numbers of neighbours: 1/4 if independent.
        let n = 20_000;
        let mut by_sample = 0.0;
        let mut by_pixel = 0.0;
        for i in 0..n {
            let first = |p, s| Sampler::for_sample(1, p, s).uniform() as f64;
            by_sample += first(i, 0) * first(i, 1);
            by_pixel += first(i, 0) * first(i + 1, 0);
        }
        for m in [by_sample / n as f64, by_pixel / n as f64] {
            assert!((m - 0.25).abs() < 0.01, "{m}");
        }
    }

    #[test]
    fn pixel_shifts_are_uniform() {
        let n = 20_000;
        let mean: f64 = (0..n).map(|p| PixelStreams::new(3, p).shift() as f64).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }
}
