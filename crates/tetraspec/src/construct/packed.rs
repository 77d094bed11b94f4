//! The base spectra as the construction blends them: single-precision samples, half the bytes
//! of `f64`.
//!
//! A query blends base spectra that are rarely in cache, so reading them is a good share of
//! its time; single precision halves the bytes and keeps 24 significant bits (relative 6e-8),
//! far finer than the measurements' 4 decimals. The upsampler rounds its base
//! set to these values once ([`crate::base::BaseSet::round_to_single_precision`]), so its base
//! colours, the spectra it reports and the blends agree exactly and the colour round trip stays
//! exact to rounding.

use crate::base::BaseSet;
use crate::methods::Contribution;
use crate::spectrum::SAMPLES;

/// The spectra of a base set at single precision, for blending.
#[derive(Clone, Debug)]
pub(crate) struct PackedSpectra {
    spectra: Vec<[f32; SAMPLES]>,
}

impl PackedSpectra {
    /// The spectra of `base`, which must already be rounded to single precision (so that the
    /// packing loses nothing).
    pub(crate) fn new(base: &BaseSet) -> Self {
        PackedSpectra { spectra: base.spectra().iter().map(|s| s.values().map(|v| v as f32)).collect() }
    }

    /// `out = sum_j w_j R_j` over `blend`, in double precision, clamped to [0, 1] (the weights
    /// sum to 1 only to rounding; the clamp absorbs the last ulp).
    #[inline]
    pub(crate) fn blend_into(&self, blend: &[Contribution], out: &mut [f64; SAMPLES]) {
        // The spectra are rarely in cache: ask for all their lines at once, so that the misses
        // overlap instead of coming one spectrum after the other. (A blend of many, a hundred
        // or so, prefetches a few spectra ahead as it goes.)
        if blend.len() <= 8 {
            for v in blend {
                prefetch(&self.spectra[v.index]);
            }
        } else {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                // SAFETY: the CPU has the features the function is compiled for.
                unsafe { self.sum_avx2(blend, out) };
                return clamp(out);
            }
        }
        self.sum(blend, out);
        clamp(out);
    }

    /// `out = sum_j w_j R_j`.
    #[inline(always)]
    fn sum(&self, blend: &[Contribution], out: &mut [f64; SAMPLES]) {
        out.fill(0.0);
        for v in blend {
            let spectrum = &self.spectra[v.index];
            for i in 0..SAMPLES {
                out[i] += v.weight * f64::from(spectrum[i]);
            }
        }
    }

    /// [`PackedSpectra::sum`] with four lanes and fused multiply-adds, for the large blends
    /// of the maximum-entropy construction (the last bits may differ from the plain sum's).
    /// The sums of [`BLOCK`] samples at a time stay in registers over a group of spectra, so
    /// that `out` is not loaded and stored again for every spectrum; each sample still sums
    /// the spectra in the blend's order.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn sum_avx2(&self, blend: &[Contribution], out: &mut [f64; SAMPLES]) {
        use std::arch::x86_64::*;
        out.fill(0.0);
        // Groups small enough that their spectra stay in the first-level cache between the
        // passes over their blocks of samples.
        for (g, group) in blend.chunks(32).enumerate() {
            for from in (0..SAMPLES - BLOCK + 1).step_by(BLOCK) {
                let block: &mut [f64; BLOCK] = (&mut out[from..from + BLOCK]).try_into().expect("a block");
                // SAFETY: each load reads BLOCK / 4 values within `block`.
                let mut acc: [__m256d; BLOCK / 4] =
                    std::array::from_fn(|k| unsafe { _mm256_loadu_pd(block.as_ptr().add(4 * k)) });
                for (j, v) in group.iter().enumerate() {
                    // The hardware cannot guess the next spectrum's address: ask for the one a
                    // few ahead, so that its misses overlap this one's sums.
                    if from == 0
                        && let Some(ahead) = blend.get(32 * g + j + PREFETCH_AHEAD)
                    {
                        prefetch(&self.spectra[ahead.index]);
                    }
                    let w = _mm256_set1_pd(v.weight);
                    let spectrum: &[f32; BLOCK] =
                        self.spectra[v.index][from..from + BLOCK].try_into().expect("a block");
                    for k in 0..BLOCK / 8 {
                        // SAFETY: eight values within `spectrum`.
                        let f = unsafe { _mm256_loadu_ps(spectrum.as_ptr().add(8 * k)) };
                        let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(f));
                        let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(f));
                        acc[2 * k] = _mm256_fmadd_pd(w, lo, acc[2 * k]);
                        acc[2 * k + 1] = _mm256_fmadd_pd(w, hi, acc[2 * k + 1]);
                    }
                }
                for (k, a) in acc.iter().enumerate() {
                    // SAFETY: four values within `block`.
                    unsafe { _mm256_storeu_pd(block.as_mut_ptr().add(4 * k), *a) };
                }
            }
            let rest = SAMPLES / BLOCK * BLOCK;
            for (i, o) in out.iter_mut().enumerate().skip(rest) {
                for v in group {
                    *o = v.weight.mul_add(f64::from(self.spectra[v.index][i]), *o);
                }
            }
        }
    }
}

/// Samples [`PackedSpectra::sum_avx2`] sums at once: ten vectors of four, with the weight and
/// the values loaded, within the sixteen registers.
#[cfg(target_arch = "x86_64")]
const BLOCK: usize = 40;

/// How many spectra ahead [`PackedSpectra::sum_avx2`] prefetches.
#[cfg(target_arch = "x86_64")]
const PREFETCH_AHEAD: usize = 8;

/// Clamps a blend to [0, 1]: its weights sum to 1 only to rounding, and the clamp absorbs the
/// last ulp.
fn clamp(out: &mut [f64; SAMPLES]) {
    for o in out.iter_mut() {
        *o = o.clamp(0.0, 1.0);
    }
}

/// Hints the CPU to load `values` into cache.
#[inline(always)]
fn prefetch(values: &[f32]) {
    #[cfg(target_arch = "x86_64")]
    for line in values.chunks(16) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: SSE is part of the x86-64 baseline, and a prefetch never faults.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(line.as_ptr().cast()) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = values;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::Spectrum;

    fn blend(packed: &PackedSpectra, blend: &[Contribution]) -> Spectrum {
        let mut out = Spectrum::constant(0.5);
        packed.blend_into(blend, out.values_mut());
        out
    }

    #[test]
    fn packing_a_rounded_base_loses_nothing() {
        let mut base = BaseSet::munsell();
        base.round_to_single_precision();
        let packed = PackedSpectra::new(&base);
        for i in [0, 1, 500, base.len() - 1] {
            let one = Contribution { index: i, weight: 1.0, corner: None };
            assert_eq!(blend(&packed, &[one]), *base.spectrum(i));
        }
        let half = |index| Contribution { index, weight: 0.5, corner: None };
        let mixed = blend(&packed, &[half(3), half(7)]);
        let expected = Spectrum::blend([(0.5, base.spectrum(3)), (0.5, base.spectrum(7))]);
        assert_eq!(mixed, expected);
    }
}
