//! Random numbers for paths: one PCG32 stream per pixel, so an image depends only on the seed,
//! never on how pixels were shared among threads.

use rand::Rng;
use rand_pcg::Pcg32;

/// A pixel's random number generator.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg32,
}

impl Sampler {
    /// The generator of pixel `index` for a render seed.
    pub fn for_pixel(seed: u64, index: u64) -> Self {
        // Distinct streams per pixel; the state mixed so neighbours do not start alike.
        let state =
            tetraspec::random::SplitMix64::new(seed ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15)).next_u64();
        Sampler { rng: Pcg32::new(state, index.wrapping_mul(2).wrapping_add(1)) }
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
