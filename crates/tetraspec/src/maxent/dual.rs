//! The maximum-entropy weights of a blend, found through their convex dual.
//!
//! Given colours `x_i` with prior weights `pi_i > 0` and a target `x`, the blend closest to the
//! prior in relative entropy among those with colour `x`,
//!
//! ```text
//! minimise  sum_i w_i log(w_i / pi_i)   subject to   sum_i w_i = 1,  sum_i w_i x_i = x,
//! ```
//!
//! has the weights `w_i = pi_i exp(lambda . d_i) / Z` with `d_i = x_i - x` and
//! `Z = sum_i pi_i exp(lambda . d_i)`, where `lambda` minimises the convex dual
//!
//! ```text
//! f(lambda) = log sum_i pi_i exp(lambda . d_i),
//! grad f   = sum_i w_i d_i                       (the colour error of the blend),
//! hess f   = sum_i w_i d_i d_i^T - grad grad^T   (the weighted covariance of the d_i).
//! ```
//!
//! A minimiser exists exactly when `x` lies strictly inside the convex hull of the `x_i`;
//! otherwise `f` decreases without bound along a direction that separates `x` from them.
//!
//! Newton's method from `lambda = 0` converges in a few steps: damped by a backtracking
//! (Armijo) line search while the Newton decrement `g^T H^-1 g` is large, with full steps once
//! it is small (there the change of `f` is below its rounding, and a line search on `f` would
//! stall). It stops when the colour error is below the tolerance, so that the blend's colour
//! is exact to rounding, and gives up, reporting no solution, when the Hessian is singular
//! (the colours are coplanar), no step decreases `f` (where the Newton step does not, because
//! rounding left a nearly singular Hessian indefinite or the step is too long for the line
//! search's halvings, the Hessian is shifted by multiples of the identity, `H + mu I` with `mu`
//! from 1e-12 to 1 times its mean diagonal, before giving up), `f` falls below
//! `log min_i pi_i` (impossible with a minimiser: `f(lambda*)` is `log sum pi` less a relative
//! entropy of at most `log (sum pi / min pi)`, so `x` is outside the hull), or the iterations
//! run out.
//!
//! Each step computes `f`, then the gradient and the Hessian from the same exponentials
//! (a line-search trial that fails the Armijo test needs only `f`, and is rejected before its
//! derivatives are taken), with the exponentials shifted by the largest `lambda . d_i` (so
//! that none overflows) and evaluated by [`exp`]'s polynomial (which the compiler vectorises,
//! and which is written out in AVX2 vectors where the CPU has them), accurate to a few units
//! in the last place. The full steps at the end are tiny: there each weight is multiplied by
//! `exp(step . d_i)` from a short Taylor polynomial instead. The weights the solver returns are the ones its
//! colour error was measured with, so the blend's colour is exact whatever the exponential's
//! last bits.

use glam::{DMat3, DVec3};

/// Newton iterations before giving up.
const MAX_ITERATIONS: usize = 60;
/// Halvings of the step in one line search before giving up.
const MAX_HALVINGS: usize = 40;
/// Armijo's sufficient-decrease constant.
const ARMIJO: f64 = 1e-4;
/// Below this Newton decrement, full steps are taken.
const PURE_NEWTON: f64 = 1e-6;

/// The colours of one blend: offsets `d_i = x_i - x` by component, and prior weights.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Problem {
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    prior: Vec<f64>,
}

impl Problem {
    /// Empties the problem, keeping its memory.
    pub fn clear(&mut self) {
        self.truncate(0);
    }

    /// Adds a colour at offset `d` from the target with prior weight `prior` (positive).
    pub fn push(&mut self, d: DVec3, prior: f64) {
        self.dx.push(d.x);
        self.dy.push(d.y);
        self.dz.push(d.z);
        self.prior.push(prior);
    }

    /// Appends the colours of `items`, (tag, offset, prior) as [`Problem::push`] takes them,
    /// leaving out those whose prior is not positive (or NaN); `tags` gets the tag of each
    /// colour kept, in the same order.
    #[inline]
    pub fn extend_positive<T: Copy + Default>(
        &mut self,
        tags: &mut Vec<T>,
        items: impl ExactSizeIterator<Item = (T, DVec3, f64)>,
    ) {
        let (start, tag_start, n) = (self.len(), tags.len(), items.len());
        for v in [&mut self.dx, &mut self.dy, &mut self.dz, &mut self.prior] {
            v.resize(start + n, 0.0);
        }
        tags.resize(tag_start + n, T::default());
        let (dx, dy, dz, prior) =
            (&mut self.dx[start..], &mut self.dy[start..], &mut self.dz[start..], &mut self.prior[start..]);
        let tail = &mut tags[tag_start..];
        let mut len = 0;
        for (tag, d, p) in items.take(n) {
            // Every colour written, the length advanced past those kept: no branch to mispredict.
            (tail[len], dx[len], dy[len], dz[len], prior[len]) = (tag, d.x, d.y, d.z, p);
            len += (p > 0.0) as usize;
        }
        self.truncate(start + len);
        tags.truncate(tag_start + len);
    }

    /// Number of colours.
    pub fn len(&self) -> usize {
        self.prior.len()
    }

    /// Whether there is no colour.
    pub fn is_empty(&self) -> bool {
        self.prior.is_empty()
    }

    /// Keeps the first `n` colours.
    pub fn truncate(&mut self, n: usize) {
        self.dx.truncate(n);
        self.dy.truncate(n);
        self.dz.truncate(n);
        self.prior.truncate(n);
    }

    /// The dual of the first `n` colours and its derivatives at `lambda`; the unnormalised
    /// weights go to `exps`.
    fn evaluate(&self, n: usize, lambda: DVec3, exps: &mut Vec<f64>) -> Point {
        let (f, z) = self.value(n, lambda, f64::INFINITY, exps).expect("no ceiling");
        self.derivatives(lambda, f, z, exps)
    }

    /// [`Problem::evaluate`] at `lambda = 0`, where every exponent is 0 and the weights are
    /// the priors themselves: no exponential to compute.
    fn evaluate_at_zero(&self, exps: &mut Vec<f64>) -> Point {
        exps.clear();
        exps.extend_from_slice(&self.prior);
        let z = sum1(exps);
        self.derivatives(DVec3::ZERO, z.ln(), z, exps)
    }

    /// The point `step` away from `p`, whose unnormalised weights are `exps`, where every
    /// `|step . d_i|` is at most [`SMALL_STEP`]: each weight times `exp(step . d_i)` by its
    /// Taylor polynomial ([`tilt`]), in place, a third of the arithmetic of the exponentials
    /// afresh. The weights keep `p`'s shift, which the step moves by at most `SMALL_STEP`.
    fn step_small(&self, p: &Point, step: DVec3, exps: &mut [f64]) -> Point {
        let lambda = p.lambda + step;
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for.
            let z = unsafe { self.tilt_avx2(step, exps) };
            let f = p.f + (z / p.z).ln();
            // SAFETY: as above.
            return unsafe { self.derivatives_avx2(lambda, f, z, exps) };
        }
        let z = self.tilt_with::<false>(step, exps);
        let f = p.f + (z / p.z).ln();
        self.derivatives_with::<false>(lambda, f, z, exps)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn tilt_avx2(&self, step: DVec3, exps: &mut [f64]) -> f64 {
        self.tilt_with::<true>(step, exps)
    }

    /// `e_i <- e_i exp(step . d_i)` for `|step . d_i| <= SMALL_STEP`, and the new sum.
    #[inline(always)]
    fn tilt_with<const FMA: bool>(&self, step: DVec3, exps: &mut [f64]) -> f64 {
        let n = exps.len();
        let (dx, dy, dz) = (&self.dx[..n], &self.dy[..n], &self.dz[..n]);
        for i in 0..n {
            let a = madd::<FMA>(step.x, dx[i], madd::<FMA>(step.y, dy[i], step.z * dz[i]));
            exps[i] *= tilt::<FMA>(a);
        }
        sum1(exps)
    }

    /// The largest `|d_i|` on each axis, which bounds `|step . d_i|` for [`Problem::step_small`].
    fn reach(&self) -> DVec3 {
        DVec3::new(max_abs(&self.dx), max_abs(&self.dy), max_abs(&self.dz))
    }

    /// The dual `f` of the first `n` colours at `lambda` and its normaliser `Z` (shifted by
    /// the largest exponent); the unnormalised weights go to `exps`. With AVX2 and FMA,
    /// detected at run time, four lanes and fused multiply-adds; the SSE2 baseline otherwise
    /// (the last bits of the results may differ between the two).
    ///
    /// A line-search trial is rejected when `f` is above `ceiling`: where the sum of the
    /// exponentials is seen to be past it before the end, the pass stops and says `None`
    /// (a trial that fails, fails by far, and one exponential can settle it).
    fn value(&self, n: usize, lambda: DVec3, ceiling: f64, exps: &mut Vec<f64>) -> Option<(f64, f64)> {
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for.
            return unsafe { self.value_avx2(n, lambda, ceiling, exps) };
        }
        let _ = ceiling;
        Some(self.value_with::<false>(n, lambda, exps))
    }

    /// The point at `lambda` from its value `f`, normaliser `z` and unnormalised weights
    /// `exps` ([`Problem::value`]): the gradient and Hessian, which a rejected line-search
    /// trial never needs.
    fn derivatives(&self, lambda: DVec3, f: f64, z: f64, exps: &[f64]) -> Point {
        #[cfg(target_arch = "x86_64")]
        if has_avx2_fma() {
            // SAFETY: the CPU has the features the function is compiled for.
            return unsafe { self.derivatives_avx2(lambda, f, z, exps) };
        }
        self.derivatives_with::<false>(lambda, f, z, exps)
    }

    /// [`Problem::value_with`] in AVX2 vectors: one pass for the exponents and their
    /// largest, one for the exponentials, the priors and their sum (the same arithmetic
    /// lane by lane, summed in another order).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn value_avx2(
        &self,
        n: usize,
        lambda: DVec3,
        ceiling: f64,
        exps: &mut Vec<f64>,
    ) -> Option<(f64, f64)> {
        use std::arch::x86_64::*;
        let (dx, dy, dz, prior) = (&self.dx[..n], &self.dy[..n], &self.dz[..n], &self.prior[..n]);
        // Whole vectors, the last one padded: its lanes beyond `n` get the exponent -inf,
        // so that they neither raise the largest nor add to the sum.
        let padded = n.div_ceil(4) * 4;
        exps.resize(padded, 0.0);
        let (lx, ly, lz) = (_mm256_set1_pd(lambda.x), _mm256_set1_pd(lambda.y), _mm256_set1_pd(lambda.z));
        let mut top = _mm256_set1_pd(f64::NEG_INFINITY);
        for i in (0..padded).step_by(4) {
            let mask = tail_mask(n - i);
            // SAFETY: lanes at or beyond `n` are masked off, and `exps` holds `padded` values.
            let a = unsafe {
                let (x, y, z) = (load(dx, i, mask), load(dy, i, mask), load(dz, i, mask));
                _mm256_fmadd_pd(lx, x, _mm256_fmadd_pd(ly, y, _mm256_mul_pd(lz, z)))
            };
            let a = _mm256_blendv_pd(_mm256_set1_pd(f64::NEG_INFINITY), a, _mm256_castsi256_pd(mask));
            top = _mm256_max_pd(top, a);
            // SAFETY: as above.
            unsafe { _mm256_storeu_pd(exps.as_mut_ptr().add(i), a) };
        }
        let m = hmax(top);
        let shift = _mm256_set1_pd(m);
        // A lane's partial sum above this puts f above the ceiling, with a margin far over
        // the rounding of the sums, exp and ln (so no trial is rejected that would pass).
        let past = _mm256_set1_pd((ceiling - m).exp() * (1.0 + 1e-9));
        let mut z = _mm256_setzero_pd();
        for i in (0..padded).step_by(4) {
            let mask = tail_mask(n - i);
            // SAFETY: as above.
            unsafe {
                let at = exps.as_mut_ptr().add(i);
                let e = _mm256_mul_pd(exp4(_mm256_sub_pd(_mm256_loadu_pd(at), shift)), load(prior, i, mask));
                z = _mm256_add_pd(z, e);
                _mm256_storeu_pd(at, e);
            }
            if i % 32 == 28 && _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(z, past)) != 0 {
                return None;
            }
        }
        exps.truncate(n);
        let z = hsum(z);
        Some((m + z.ln(), z))
    }

    /// [`Problem::derivatives_with`] in AVX2 vectors, all nine moments in one pass.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn derivatives_avx2(&self, lambda: DVec3, f: f64, z: f64, e: &[f64]) -> Point {
        use std::arch::x86_64::*;
        let n = e.len();
        let (dx, dy, dz) = (&self.dx[..n], &self.dy[..n], &self.dz[..n]);
        let zero = _mm256_setzero_pd();
        let (mut sx, mut sy, mut sz) = (zero, zero, zero);
        let (mut xx, mut yy, mut zz, mut xy, mut xz, mut yz) = (zero, zero, zero, zero, zero, zero);
        for i in (0..n).step_by(4) {
            let mask = tail_mask(n - i);
            // SAFETY: lanes at or beyond `n` are masked off (and read as 0).
            let (w, x, y, zd) =
                unsafe { (load(e, i, mask), load(dx, i, mask), load(dy, i, mask), load(dz, i, mask)) };
            let (wx, wy, wz) = (_mm256_mul_pd(w, x), _mm256_mul_pd(w, y), _mm256_mul_pd(w, zd));
            sx = _mm256_add_pd(sx, wx);
            sy = _mm256_add_pd(sy, wy);
            sz = _mm256_add_pd(sz, wz);
            xx = _mm256_fmadd_pd(wx, x, xx);
            xy = _mm256_fmadd_pd(wx, y, xy);
            xz = _mm256_fmadd_pd(wx, zd, xz);
            yy = _mm256_fmadd_pd(wy, y, yy);
            yz = _mm256_fmadd_pd(wy, zd, yz);
            zz = _mm256_fmadd_pd(wz, zd, zz);
        }
        moments_point(
            lambda,
            f,
            z,
            [hsum(sx), hsum(sy), hsum(sz)],
            [hsum(xx), hsum(yy), hsum(zz), hsum(xy), hsum(xz), hsum(yz)],
        )
    }

    #[inline(always)]
    fn value_with<const FMA: bool>(&self, n: usize, lambda: DVec3, exps: &mut Vec<f64>) -> (f64, f64) {
        let (dx, dy, dz, prior) = (&self.dx[..n], &self.dy[..n], &self.dz[..n], &self.prior[..n]);
        // Plain loops over lanes, no closures: a closure is compiled apart from this
        // function's target features (its `mul_add` would become a library call), and lanes of
        // independent values vectorise.
        exps.resize(n, 0.0);
        for i in 0..n {
            exps[i] = madd::<FMA>(lambda.x, dx[i], madd::<FMA>(lambda.y, dy[i], lambda.z * dz[i]));
        }
        let m = max(exps);
        for e in exps.iter_mut() {
            *e -= m;
        }
        exp_slice::<FMA>(exps);
        for i in 0..n {
            exps[i] *= prior[i];
        }
        let z = sum1(exps);
        (m + z.ln(), z)
    }

    #[inline(always)]
    fn derivatives_with<const FMA: bool>(&self, lambda: DVec3, f: f64, z: f64, e: &[f64]) -> Point {
        let n = e.len();
        let (dx, dy, dz) = (&self.dx[..n], &self.dy[..n], &self.dz[..n]);
        // One simple reduction per moment: each vectorises, where one loop over all ten would
        // run out of registers.
        let (sx, sy, sz) = (sum2::<FMA>(e, dx), sum2::<FMA>(e, dy), sum2::<FMA>(e, dz));
        let (xx, yy, zz) = (sum3::<FMA>(e, dx, dx), sum3::<FMA>(e, dy, dy), sum3::<FMA>(e, dz, dz));
        let (xy, xz, yz) = (sum3::<FMA>(e, dx, dy), sum3::<FMA>(e, dx, dz), sum3::<FMA>(e, dy, dz));
        moments_point(lambda, f, z, [sx, sy, sz], [xx, yy, zz, xy, xz, yz])
    }
}

/// The point from the weighted sums `sum e_i d_i` and `sum e_i d_i d_i^T` (xx, yy, zz, xy,
/// xz, yz) of the unnormalised weights `e_i`, which sum to `z`.
#[inline(always)]
fn moments_point(lambda: DVec3, f: f64, z: f64, s: [f64; 3], [xx, yy, zz, xy, xz, yz]: [f64; 6]) -> Point {
    let inv = 1.0 / z;
    let g = DVec3::from_array(s) * inv;
    let h = DMat3::from_cols(
        DVec3::new(xx, xy, xz) * inv - g * g.x,
        DVec3::new(xy, yy, yz) * inv - g * g.y,
        DVec3::new(xz, yz, zz) * inv - g * g.z,
    );
    Point { lambda, f, z, g, h }
}

/// The lanes of a vector starting `left` values before the end that are in the slice: all
/// ones for those, zero for the rest.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn tail_mask(left: usize) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let left = left.min(4) as i64;
    _mm256_cmpgt_epi64(_mm256_set1_epi64x(left), _mm256_set_epi64x(3, 2, 1, 0))
}

/// The four values of `a` from `i`, those whose `mask` lane is clear read as 0. A whole
/// vector within `a` is read by a plain load, which is cheaper than a masked one.
///
/// # Safety
/// Every lane of `mask` that is set must be within `a`.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn load(a: &[f64], i: usize, mask: std::arch::x86_64::__m256i) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    if i + 4 <= a.len() {
        // SAFETY: four values within `a`.
        return unsafe { _mm256_loadu_pd(a.as_ptr().add(i)) };
    }
    // SAFETY: the caller's promise; masked-off lanes are not read.
    unsafe { _mm256_maskload_pd(a.as_ptr().wrapping_add(i), mask) }
}

/// The sum of the four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn hsum(v: std::arch::x86_64::__m256d) -> f64 {
    use std::arch::x86_64::*;
    let pair = _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
    _mm_cvtsd_f64(_mm_add_sd(pair, _mm_unpackhi_pd(pair, pair)))
}

/// The largest of the four lanes.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn hmax(v: std::arch::x86_64::__m256d) -> f64 {
    use std::arch::x86_64::*;
    let pair = _mm_max_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v));
    _mm_cvtsd_f64(_mm_max_sd(pair, _mm_unpackhi_pd(pair, pair)))
}

/// [`exp`] of four lanes, step for step as [`exp_lanes`] computes it with FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn exp4(v: std::arch::x86_64::__m256d) -> std::arch::x86_64::__m256d {
    use std::arch::x86_64::*;
    let low = _mm256_set1_pd(-708.0);
    let x = _mm256_max_pd(v, low);
    let shifter = _mm256_set1_pd(SHIFTER);
    let t = _mm256_fmadd_pd(x, _mm256_set1_pd(std::f64::consts::LOG2_E), shifter);
    let k = _mm256_sub_pd(t, shifter);
    let r = _mm256_fnmadd_pd(k, _mm256_set1_pd(LN2_LO), _mm256_fnmadd_pd(k, _mm256_set1_pd(LN2_HI), x));
    // Estrin's scheme, as in `exp_lanes`.
    let c = |j: usize| _mm256_set1_pd(TAYLOR[j]);
    let r2 = _mm256_mul_pd(r, r);
    let r4 = _mm256_mul_pd(r2, r2);
    let r8 = _mm256_mul_pd(r4, r4);
    let q: [_; 7] = std::array::from_fn(|j| _mm256_fmadd_pd(c(2 * j + 1), r, c(2 * j)));
    let s0 = _mm256_fmadd_pd(q[1], r2, q[0]);
    let s1 = _mm256_fmadd_pd(q[3], r2, q[2]);
    let s2 = _mm256_fmadd_pd(q[5], r2, q[4]);
    let t0 = _mm256_fmadd_pd(s1, r4, s0);
    let t1 = _mm256_fmadd_pd(q[6], r4, s2);
    let p = _mm256_fmadd_pd(t1, r8, t0);
    let k = _mm256_sub_epi64(_mm256_castpd_si256(t), _mm256_set1_epi64x(SHIFTER.to_bits() as i64));
    let scale = _mm256_castsi256_pd(_mm256_slli_epi64::<52>(_mm256_add_epi64(k, _mm256_set1_epi64x(1023))));
    // Below -708 the result is 0 (NaN never occurs: the exponents are finite or -inf).
    _mm256_andnot_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(v, low), _mm256_mul_pd(p, scale))
}

/// Whether the CPU has AVX2 and FMA (the standard library caches the answer).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// `a b + c`, fused where the caller is compiled with FMA (without it, `mul_add` would be a
/// library call).
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// The largest of `a` (none NaN), in [`LANES`] interleaved lanes.
#[inline(always)]
fn max(a: &[f64]) -> f64 {
    let mut top = [f64::NEG_INFINITY; LANES];
    let mut chunks = a.chunks_exact(LANES);
    for c in &mut chunks {
        for k in 0..LANES {
            top[k] = if c[k] > top[k] { c[k] } else { top[k] };
        }
    }
    chunks.remainder().iter().chain(&top).copied().fold(f64::NEG_INFINITY, f64::max)
}

/// The largest `|a_i|` (0 for none; the offsets are never NaN), in [`LANES`] interleaved
/// lanes that vectorise, where a fold over `f64::max` would not.
#[inline(always)]
fn max_abs(a: &[f64]) -> f64 {
    let mut top = [0.0f64; LANES];
    let mut chunks = a.chunks_exact(LANES);
    for c in &mut chunks {
        for k in 0..LANES {
            let v = c[k].abs();
            top[k] = if v > top[k] { v } else { top[k] };
        }
    }
    chunks.remainder().iter().map(|v| v.abs()).chain(top).fold(0.0, f64::max)
}

/// The smallest of `a` (infinity for none), or NaN if one is NaN, in [`LANES`] interleaved
/// lanes that vectorise.
#[inline(always)]
fn min_or_nan(a: &[f64]) -> f64 {
    let (mut low, mut nan) = ([f64::INFINITY; LANES], [false; LANES]);
    let mut chunks = a.chunks_exact(LANES);
    for c in &mut chunks {
        for k in 0..LANES {
            low[k] = if c[k] < low[k] { c[k] } else { low[k] };
            nan[k] |= c[k].is_nan();
        }
    }
    let rest = chunks.remainder();
    if nan.iter().any(|b| *b) || rest.iter().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    rest.iter().chain(&low).copied().fold(f64::INFINITY, f64::min)
}

/// `sum_i a_i`, in [`LANES`] interleaved partial sums.
#[inline(always)]
fn sum1(a: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let mut chunks = a.chunks_exact(LANES);
    for c in &mut chunks {
        for k in 0..LANES {
            acc[k] += c[k];
        }
    }
    acc.iter().sum::<f64>() + chunks.remainder().iter().sum::<f64>()
}

/// `sum_i a_i b_i`, in [`LANES`] interleaved partial sums.
#[inline(always)]
fn sum2<const FMA: bool>(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let mut acc = [0.0; LANES];
    let blocks = n / LANES * LANES;
    for (ca, cb) in a[..blocks].chunks_exact(LANES).zip(b[..blocks].chunks_exact(LANES)) {
        for k in 0..LANES {
            acc[k] = madd::<FMA>(ca[k], cb[k], acc[k]);
        }
    }
    let mut tail = 0.0;
    for i in blocks..n {
        tail += a[i] * b[i];
    }
    acc.iter().sum::<f64>() + tail
}

/// `sum_i a_i b_i c_i`, in [`LANES`] interleaved partial sums.
#[inline(always)]
fn sum3<const FMA: bool>(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let n = a.len().min(b.len()).min(c.len());
    let mut acc = [0.0; LANES];
    let blocks = n / LANES * LANES;
    for ((ca, cb), cc) in a[..blocks]
        .chunks_exact(LANES)
        .zip(b[..blocks].chunks_exact(LANES))
        .zip(c[..blocks].chunks_exact(LANES))
    {
        for k in 0..LANES {
            acc[k] = madd::<FMA>(ca[k] * cb[k], cc[k], acc[k]);
        }
    }
    let mut tail = 0.0;
    for i in blocks..n {
        tail += a[i] * b[i] * c[i];
    }
    acc.iter().sum::<f64>() + tail
}

/// `exp(x)` for `x <= 0` (the shifted exponents), to a few units in the last place:
/// `x = k ln 2 + r` with `|r| <= ln 2 / 2`, `exp(r)` by its Taylor polynomial to degree 13 (the remainder
/// is below 1e-17 relative), and the factor `2^k` put into the exponent bits. Results below
/// 2^-1022 (`x < -708`) are 0: weights that small change no blend. Plain arithmetic without
/// branches or library calls, so that loops over it vectorise.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let mut v = [x; LANES];
    exp_lanes::<false>(&mut v);
    v[0]
}

/// The largest `|step . d_i|` for which [`Problem::step_small`] is used.
const SMALL_STEP: f64 = 1e-3;

/// `exp(a)` for `|a| <= SMALL_STEP` by its Taylor polynomial to degree 5: the remainder,
/// `a^6 / 720`, is below 2e-21, far under the last bit.
#[inline(always)]
fn tilt<const FMA: bool>(a: f64) -> f64 {
    let c = TAYLOR;
    let p = madd::<FMA>(madd::<FMA>(madd::<FMA>(c[5], a, c[4]), a, c[3]), a, c[2]);
    madd::<FMA>(madd::<FMA>(p, a, c[1]), a, c[0])
}

/// Values [`exp_lanes`] computes at once: enough independent chains to hide the latency of
/// the polynomial's dependent steps.
const LANES: usize = 8;

/// `v_i <- exp(v_i)` over a slice, [`LANES`] at a time.
#[inline(always)]
fn exp_slice<const FMA: bool>(values: &mut [f64]) {
    let mut chunks = values.chunks_exact_mut(LANES);
    for c in &mut chunks {
        exp_lanes::<FMA>(c.try_into().expect("a chunk of LANES values"));
    }
    let rest = chunks.into_remainder();
    let mut v = [0.0; LANES];
    v[..rest.len()].copy_from_slice(rest);
    exp_lanes::<FMA>(&mut v);
    let n = rest.len();
    rest.copy_from_slice(&v[..n]);
}

/// [`exp`] of each lane, written lane-wise so that the compiler vectorises each step.
#[inline(always)]
fn exp_lanes<const FMA: bool>(v: &mut [f64; LANES]) {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    let mut t = [0.0; LANES];
    let mut r = [0.0; LANES];
    for k in 0..LANES {
        let x = v[k].max(-708.0);
        t[k] = madd::<FMA>(x, LOG2E, SHIFTER);
        let n = t[k] - SHIFTER;
        r[k] = madd::<FMA>(-n, LN2_LO, madd::<FMA>(-n, LN2_HI, x));
    }
    // Estrin's scheme: pairs of terms, then pairs of those with r^2, r^4 and r^8, a chain of
    // five dependent steps where Horner's has thirteen (the polynomial's latency, not its
    // operations, bounds the loop).
    let c = TAYLOR;
    let mut p = [0.0; LANES];
    for k in 0..LANES {
        let r = r[k];
        let (r2, q0, q1, q2) =
            (r * r, madd::<FMA>(c[1], r, c[0]), madd::<FMA>(c[3], r, c[2]), madd::<FMA>(c[5], r, c[4]));
        let (q3, q4, q5, q6) = (
            madd::<FMA>(c[7], r, c[6]),
            madd::<FMA>(c[9], r, c[8]),
            madd::<FMA>(c[11], r, c[10]),
            madd::<FMA>(c[13], r, c[12]),
        );
        let (r4, s0, s1, s2) =
            (r2 * r2, madd::<FMA>(q1, r2, q0), madd::<FMA>(q3, r2, q2), madd::<FMA>(q5, r2, q4));
        let (t0, t1) = (madd::<FMA>(s1, r4, s0), madd::<FMA>(q6, r4, s2));
        p[k] = madd::<FMA>(t1, r4 * r4, t0);
    }
    for k in 0..LANES {
        // The integer n sits in the low bits of t's mantissa, as an offset from SHIFTER's.
        let n = (t[k].to_bits() as i64).wrapping_sub(SHIFTER.to_bits() as i64);
        let scale = f64::from_bits(((n + 1023) as u64) << 52);
        v[k] = if v[k] < -708.0 { 0.0 } else { p[k] * scale };
    }
}

// ln 2 split so that k * LN2_HI is exact for the k that occur.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
// 1.5 * 2^52: adding it rounds to an integer, held in the low bits of the mantissa.
const SHIFTER: f64 = 6_755_399_441_055_744.0;
// exp(r) = sum_j r^j / j!, lowest degree first.
const TAYLOR: [f64; 14] = [
    1.0,
    1.0,
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// The weights found, and how they were reached.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The weights `w_i`, summing to 1.
    pub weights: Vec<f64>,
    /// The colour error `sum w_i x_i - x` at the end.
    pub residual: DVec3,
    /// Newton steps taken.
    pub iterations: usize,
}

/// The state of the dual at one `lambda`.
struct Point {
    lambda: DVec3,
    f: f64,
    z: f64,
    g: DVec3,
    h: DMat3,
}

/// The maximum-entropy weights of `problem`, or `None` when the target is not strictly inside
/// the hull of its colours (to the tolerance). `tolerance` is the largest colour error
/// accepted, per component.
pub fn solve(problem: &Problem, tolerance: f64) -> Option<Solution> {
    let mut work = Workspace::default();
    let end = solve_from(problem, tolerance, DVec3::ZERO, &mut work)?;
    Some(Solution {
        weights: std::mem::take(&mut work.exps),
        residual: end.residual,
        iterations: end.iterations,
    })
}

/// The buffers of [`solve_from`], kept between solves so that a query allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    exps: Vec<f64>,
    trial: Vec<f64>,
}

impl Workspace {
    /// The weights of the last successful [`solve_from`], summing to 1.
    pub fn weights(&self) -> &[f64] {
        &self.exps
    }
}

/// How a [`solve_from`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct End {
    /// The multiplier `lambda` of the weights.
    pub lambda: DVec3,
    /// The colour error `sum w_i x_i - x` at the end.
    pub residual: DVec3,
    /// Newton steps taken.
    pub iterations: usize,
}

/// [`solve`] from the multiplier `start` (any start converges: the dual is convex and every
/// step is damped until it decreases it), with the weights left in `work`
/// ([`Workspace::weights`]).
pub fn solve_from(problem: &Problem, tolerance: f64, start: DVec3, work: &mut Workspace) -> Option<End> {
    let n = problem.len();
    // The smallest prior, NaN if any is NaN: every prior must be positive.
    let least = min_or_nan(&problem.prior);
    if n == 0 || !start.is_finite() || least.is_nan() || least <= 0.0 {
        return None;
    }
    let Workspace { exps, trial } = work;
    let mut p =
        if start == DVec3::ZERO { problem.evaluate_at_zero(exps) } else { problem.evaluate(n, start, exps) };
    // f never falls below log min pi while a minimiser exists.
    let floor = least.ln();
    let mut reach = None;
    for iterations in 0..MAX_ITERATIONS {
        if p.g.abs().max_element() <= tolerance {
            let inv = 1.0 / p.z;
            exps.iter_mut().for_each(|w| *w *= inv);
            return Some(End { lambda: p.lambda, residual: p.g, iterations });
        }
        if p.h.determinant().abs() <= 1e-300 {
            return None;
        }
        let newton = -(p.h.inverse() * p.g);
        let slope = p.g.dot(newton);
        if newton.is_finite() && slope < 0.0 && -slope < PURE_NEWTON {
            // Near the end the steps are tiny: the weights are tilted, not computed afresh.
            let reach = *reach.get_or_insert_with(|| problem.reach());
            p = if newton.abs().dot(reach) <= SMALL_STEP {
                problem.step_small(&p, newton, exps)
            } else {
                problem.evaluate(n, p.lambda + newton, exps)
            };
            continue;
        }
        // The Newton step, damped by the line search. A direction only colours of tiny prior
        // reach (surface spectra, prior 1e-8) can make the Hessian so ill-conditioned that
        // rounding leaves it indefinite (the step climbs) or the step so long that no halving
        // descends: then the Hessian is shifted toward a multiple of the identity, more each
        // time, until a step descends.
        let scale = (p.h.x_axis.x + p.h.y_axis.y + p.h.z_axis.z) / 3.0;
        let mut shift = 0.0;
        let q = loop {
            let step = if shift == 0.0 {
                newton
            } else {
                -((p.h + DMat3::from_diagonal(DVec3::splat(shift))).inverse() * p.g)
            };
            let slope = p.g.dot(step);
            let mut next = None;
            if step.is_finite() && slope < 0.0 {
                let mut t = 1.0;
                for _ in 0..MAX_HALVINGS {
                    let lambda = p.lambda + t * step;
                    let ceiling = p.f + ARMIJO * t * slope;
                    if let Some((f, z)) = problem.value(n, lambda, ceiling, trial)
                        && f <= ceiling
                    {
                        next = Some(problem.derivatives(lambda, f, z, trial));
                        break;
                    }
                    t *= 0.5;
                }
            }
            if let Some(q) = next {
                break q;
            }
            shift = if shift == 0.0 { 1e-12 * scale } else { shift * 100.0 };
            // A NaN scale ends it too.
            if shift > scale || shift.is_nan() {
                return None;
            }
        };
        // The trial's weights become the point's; the old buffer is reused.
        std::mem::swap(exps, trial);
        p = q;
        if p.f < floor - 1e-9 * floor.abs().max(1.0) {
            return None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> Vec<DVec3> {
        (0..8).map(|i| DVec3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64)).collect()
    }

    fn problem(points: &[DVec3], prior: &[f64], x: DVec3) -> Problem {
        let mut p = Problem::default();
        for (q, w) in points.iter().zip(prior) {
            p.push(*q - x, *w);
        }
        p
    }

    fn check(points: &[DVec3], prior: &[f64], x: DVec3) -> Solution {
        let s = solve(&problem(points, prior, x), 1e-14).expect("x is inside");
        let sum: f64 = s.weights.iter().sum();
        assert!((sum - 1.0).abs() < 1e-14);
        let back: DVec3 = s.weights.iter().zip(points).map(|(w, p)| *w * *p).sum();
        assert!((back - x).abs().max_element() < 1e-14, "{back} vs {x}");
        assert!(s.weights.iter().all(|w| *w > 0.0));
        s
    }

    #[test]
    fn the_exponential_is_accurate_to_a_few_ulps() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let x = -(i as f64) * 0.0035;
            let (got, want) = (exp(x), x.exp());
            if want > 1e-300 {
                worst = worst.max(((got - want) / want).abs());
            }
        }
        assert!(worst < 1e-15, "relative error {worst}");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-1000.0), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        // Monotone across the points where k changes.
        let l2 = std::f64::consts::LN_2;
        for k in 1..50 {
            let at = -(k as f64 + 0.5) * l2;
            assert!(exp(at - 1e-12) <= exp(at) && exp(at) <= exp(at + 1e-12));
        }
    }

    #[test]
    fn the_vector_dual_agrees_with_the_portable_one() {
        // Sizes around the vectors' width, so that every tail length occurs.
        let mut rng = crate::random::SplitMix64::new(3);
        for n in 1..40 {
            let mut p = Problem::default();
            for _ in 0..n {
                let d = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) - 0.5;
                p.push(d, 0.1 + rng.next_f64());
            }
            let lambda = DVec3::new(3.0, -20.0, 7.5);
            let (mut e1, mut e2) = (Vec::new(), Vec::new());
            let (f1, z1) = p.value_with::<false>(n, lambda, &mut e1);
            let (f2, z2) = p.value(n, lambda, f64::INFINITY, &mut e2).unwrap();
            assert_eq!(e1.len(), n);
            assert_eq!(e2.len(), n);
            assert!((f1 - f2).abs() < 1e-13 && (z1 / z2 - 1.0).abs() < 1e-13, "{n}: {f1} {f2}");
            for (a, b) in e1.iter().zip(&e2) {
                assert!((a / b - 1.0).abs() < 1e-14, "{n}: {a} vs {b}");
            }
            let (a, b) =
                (p.derivatives_with::<false>(lambda, f1, z1, &e1), p.derivatives(lambda, f2, z2, &e2));
            assert!((a.g - b.g).abs().max_element() < 1e-13, "{n}: {} vs {}", a.g, b.g);
            assert!(a.h.abs_diff_eq(b.h, 1e-13), "{n}: {} vs {}", a.h, b.h);
        }
    }

    #[test]
    fn a_small_step_tilts_the_weights_as_computing_them_afresh_would() {
        let mut rng = crate::random::SplitMix64::new(5);
        for n in [1, 7, 40] {
            let mut p = Problem::default();
            for _ in 0..n {
                let d = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) - 0.5;
                p.push(d, 0.1 + rng.next_f64());
            }
            let lambda = DVec3::new(3.0, -20.0, 7.5);
            let mut e = Vec::new();
            let start = p.evaluate(n, lambda, &mut e);
            let step = DVec3::new(1e-3, -5e-4, 2e-4);
            assert!(step.abs().dot(p.reach()) <= SMALL_STEP);
            let tilted = p.step_small(&start, step, &mut e);
            let fresh = p.evaluate(n, lambda + step, &mut Vec::new());
            assert!((tilted.f - fresh.f).abs() < 1e-14, "{n}: {} vs {}", tilted.f, fresh.f);
            assert!((tilted.g - fresh.g).abs().max_element() < 1e-14, "{n}: {} vs {}", tilted.g, fresh.g);
            assert!(tilted.h.abs_diff_eq(fresh.h, 1e-14), "{n}");
        }
    }

    #[test]
    fn the_centre_of_a_cube_takes_the_prior_and_other_points_the_exponential_tilt() {
        let c = cube();
        let s = check(&c, &[1.0; 8], DVec3::splat(0.5));
        assert!(s.weights.iter().all(|w| (w - 0.125).abs() < 1e-15));
        assert_eq!(s.iterations, 0);
        // Off centre the weights factor over the axes: w = prod_k (x_k if bit k else 1 - x_k),
        // the maximum-entropy (independent) distribution with those means.
        let x = DVec3::new(0.2, 0.7, 0.9);
        let s = check(&c, &[1.0; 8], x);
        for (i, w) in s.weights.iter().enumerate() {
            let want: f64 = (0..3).map(|k| if i >> k & 1 == 1 { x[k] } else { 1.0 - x[k] }).product();
            assert!((w - want).abs() < 1e-12, "{i}: {w} vs {want}");
        }
        assert!(s.iterations < 12, "{} iterations", s.iterations);
    }

    #[test]
    fn a_prior_that_already_has_the_colour_is_kept() {
        let c = cube();
        let prior = [4.0, 1.0, 1.0, 2.0, 3.0, 1.0, 5.0, 2.0];
        let total: f64 = prior.iter().sum();
        let x: DVec3 = c.iter().zip(prior).map(|(p, w)| *p * (w / total)).sum();
        let s = check(&c, &prior, x);
        for (w, p) in s.weights.iter().zip(prior) {
            assert!((w - p / total).abs() < 1e-14);
        }
    }

    #[test]
    fn points_outside_or_on_the_hull_and_flat_sets_have_no_solution() {
        let c = cube();
        let one = [1.0; 8];
        assert!(solve(&problem(&c, &one, DVec3::new(1.2, 0.5, 0.5)), 1e-14).is_none());
        // On a face the weights of the other corners fall below the tolerance: a blend of the
        // face's corners with the exact colour.
        check(&c, &one, DVec3::new(1.0, 0.5, 0.5));
        assert!(solve(&problem(&c, &one, DVec3::splat(-0.1)), 1e-14).is_none());
        let flat: Vec<DVec3> = c.iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect();
        assert!(solve(&problem(&flat, &one, DVec3::new(0.3, 0.4, 0.0)), 1e-14).is_none());
        assert!(solve(&Problem::default(), 1e-14).is_none());
        assert!(solve(&problem(&c, &[0.0; 8], DVec3::splat(0.5)), 1e-14).is_none());
        // Close to a face, still inside: many steps, but an exact answer.
        let s = check(&c, &one, DVec3::new(0.999_999, 0.5, 0.5));
        assert!(s.weights.iter().step_by(2).all(|w| *w < 1e-5));
    }

    #[test]
    fn weights_move_smoothly_with_the_target() {
        let c = cube();
        let prior = [1.0, 2.0, 1.0, 0.5, 1.0, 1.0, 3.0, 1.0];
        let mut last: Option<Vec<f64>> = None;
        for k in 0..=200 {
            let x = DVec3::new(0.3 + 0.002 * k as f64, 0.4, 0.6);
            let s = check(&c, &prior, x);
            if let Some(l) = &last {
                let jump = l.iter().zip(&s.weights).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(jump < 0.01, "step {k}: {jump}");
            }
            last = Some(s.weights);
        }
    }

    /// The reference the solver is held to: Newton's method on the dual as the module docs
    /// state it, every weight from the library's `exp` at every step, the 3x3 system solved
    /// densely, a plain backtracking line search; none of the solver's shortcuts (vector
    /// passes, early-stopped trials, the first point without exponentials, tilted weights).
    fn reference_weights(points: &[DVec3], prior: &[f64], x: DVec3) -> Option<Vec<f64>> {
        let d: Vec<DVec3> = points.iter().map(|p| *p - x).collect();
        let at = |lambda: DVec3| {
            let m = d.iter().map(|d| lambda.dot(*d)).fold(f64::NEG_INFINITY, f64::max);
            let e: Vec<f64> = d.iter().zip(prior).map(|(d, p)| p * (lambda.dot(*d) - m).exp()).collect();
            let z: f64 = e.iter().sum();
            (m + z.ln(), e.iter().map(|e| e / z).collect::<Vec<f64>>())
        };
        let mut lambda = DVec3::ZERO;
        for _ in 0..2000 {
            let (f, w) = at(lambda);
            let g: DVec3 = w.iter().zip(&d).map(|(w, d)| *w * *d).sum();
            if g.abs().max_element() < 1e-13 {
                return Some(w);
            }
            let mut h = DMat3::ZERO;
            for (w, d) in w.iter().zip(&d) {
                h += DMat3::from_cols(*d * d.x, *d * d.y, *d * d.z) * *w;
            }
            h -= DMat3::from_cols(g * g.x, g * g.y, g * g.z);
            let mut step = -(h.inverse() * g);
            let mut slope = g.dot(step);
            if !(step.is_finite() && slope < 0.0) {
                // Rounding left the Hessian indefinite: steepest descent instead.
                step = -g;
                slope = -g.length_squared();
            }
            let mut t = 1.0;
            // Near the end the decrease is below f's rounding: full steps there.
            while -slope > 1e-12 && at(lambda + t * step).0 > f + 1e-4 * t * slope && t > 1e-12 {
                t *= 0.5;
            }
            lambda += t * step;
        }
        None
    }

    #[test]
    fn the_solver_agrees_with_a_plain_reference_newton_method() {
        let mut rng = crate::random::SplitMix64::new(41);
        for n in [4, 5, 9, 17, 64, 173, 347] {
            for _ in 0..20 {
                let points: Vec<DVec3> =
                    (0..n).map(|_| DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64())).collect();
                // Priors as the blend makes them: kernel values in (0, 1], and a quarter at the
                // surface tier's tiny factor.
                let prior: Vec<f64> = (0..n)
                    .map(|i| {
                        let k = (1.0 - rng.next_f64().powi(2)).powi(3).max(1e-6);
                        if i % 4 == 3 { 1e-8 * k } else { k }
                    })
                    .collect();
                // Inside the hull (every barycentric weight at least about 1 / (20 n)): a random
                // convex blend of the points, pulled toward some of them so that targets lie where
                // the weights are far from the prior.
                let raw: Vec<f64> = (0..n).map(|_| 0.05 + rng.next_f64().powi(4)).collect();
                let total: f64 = raw.iter().sum();
                let x: DVec3 = raw.iter().zip(&points).map(|(r, p)| *p * (*r / total)).sum();
                assert!(compare(&points, &prior, x), "the reference converges");
            }
        }
        // Targets the tiny priors must carry (as the surface spectra carry a colour outside the
        // measured ones' hull): the Hessian at the start is nearly singular.
        let mut answered = 0;
        for n in [4, 5, 6] {
            for _ in 0..300 {
                let points: Vec<DVec3> =
                    (0..n).map(|_| DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64())).collect();
                let prior: Vec<f64> =
                    (0..n)
                        .map(|i| {
                            if i % 2 == 1 {
                                1e-8 * rng.next_f64().max(1e-3)
                            } else {
                                rng.next_f64().max(1e-3)
                            }
                        })
                        .collect();
                let raw: Vec<f64> = (0..n).map(|_| 0.02 + rng.next_f64()).collect();
                let total: f64 = raw.iter().sum();
                let x: DVec3 = raw.iter().zip(&points).map(|(r, p)| *p * (*r / total)).sum();
                answered += compare(&points, &prior, x) as usize;
            }
        }
        // The plain reference stalls on some (near-flat sets need a huge lambda).
        assert!(answered > 800, "{answered}");
    }

    /// Whether the reference answers; where it does, the solver must answer the same.
    fn compare(points: &[DVec3], prior: &[f64], x: DVec3) -> bool {
        let Some(reference) = reference_weights(points, prior, x) else { return false };
        let fast = check(points, prior, x);
        let worst = fast.weights.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "{} colours: weights differ by {worst:e}", points.len());
        true
    }
}
