//! The precomputed coefficient table over the RGB cube of a working space, and its lookup.
//!
//! # Layout (the paper's, and rgb2spec's)
//!
//! For a resolution `res`, the cube is split into three blocks by which component of the
//! (clamped) linear RGB is largest, `l = argmax(r, g, b)`. Within block `l` a colour has the
//! coordinates
//!
//! ```text
//! z = rgb[l],   x = rgb[(l + 1) % 3] / z,   y = rgb[(l + 2) % 3] / z     (x, y in [0, 1])
//! ```
//!
//! and the nodes sit at `x_i = i / (res - 1)`, `y_j = j / (res - 1)` and
//! `z_k = scale[k] = smoothstep(smoothstep(k / (res - 1)))`, `smoothstep(u) = u^2 (3 - 2u)`,
//! which crowds nodes near black and white where the coefficients change fastest. Node
//! `(l, k, j, i)` holds the nm coefficients `[c0, c1, c2]` (f32) fitted to the linear RGB colour
//! with `rgb[l] = z_k`, `rgb[(l + 1) % 3] = x_i z_k`, `rgb[(l + 2) % 3] = y_j z_k`, converted to
//! XYZ with [`Colorimeter::rgb_to_xyz`]. The flat array ([`SigmoidTable::coefficients`]) stores
//! coefficient `c` of that node at
//!
//! ```text
//! (((l * res + k) * res + j) * res + i) * 3 + c
//! ```
//!
//! exactly the order of rgb2spec's `.coeff` files, which a reader can therefore fill directly.
//! The nodes at `k = 0` are black whatever `x, y` ([`SigmoidCoeffs::BLACK`]); the lookup never
//! interpolates them (below).
//!
//! # Bake
//!
//! Every line `(l, j, i)` is fitted independently (in parallel): starting from the flat grey
//! `S = 1/2` at the moderate brightness `k0 = max(res / 5, 1)`, the walk goes up through
//! `k = k0 + 1 .. res - 1` and then down from `k0` to `k = 1`, each node's fit starting from
//! its already fitted neighbour on the line, so that every fit begins close to its answer.
//!
//! # Lookup
//!
//! [`SigmoidTable::fetch`] clamps the RGB to [0, 1], finds the block and `(x, y, z)` as above,
//! the cell `x_i <= x <= x_{i+1}` (and likewise in `y`) directly, and the `z` cell
//! `scale[k] <= z < scale[k + 1]` by binary search, and blends the 8 corner coefficient triples
//! trilinearly with the weights
//!
//! ```text
//! fx = x (res - 1) - i,   fy = y (res - 1) - j,   fz = (z - scale[k]) / (scale[k + 1] - scale[k])
//! ```
//!
//! Ties between the largest components go to the later one (as in rgb2spec); both blocks hold
//! the same colours on their shared face, so the choice does not show. Black (`z = 0`, or below
//! 1e-30) gives [`SigmoidCoeffs::BLACK`]. Below the first fitted brightness (`0 < z < scale[1]`)
//! blending towards the black nodes would give a near-zero spectrum for nearly the whole cell;
//! instead the coefficients blended bilinearly in the `k = 1` slice are all multiplied by
//! `g = sqrt(scale[1] / z)`: deep in the dark tail `sigma(x) ~ 1 / (4 x^2)`, so multiplying the
//! polynomial by `g` scales the whole spectrum, and with it XYZ, by `z / scale[1]`, which is the
//! colour wanted. (`g` is capped at 1e12, by when the reflectance is below 1e-24, to keep the
//! products finite.) This is exact in the limit as long as `scale[1]` is dark, which it is
//! for every useful resolution (`scale[1]` is 5e-4 at `res = 16` and 2e-6 at `res = 64`).

use std::sync::atomic::{AtomicUsize, Ordering};

use glam::{DMat3, DVec3};
use rayon::prelude::*;

use super::fit::{Model, lab_array};
use super::{SigmoidCoeffs, eval_f32};
use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::error::{Error, Result};
use crate::methods::RgbToSpectrum;
use crate::spectrum::{SAMPLES, wavelength};

/// `smoothstep(u) = u^2 (3 - 2u)`, the easing of the brightness axis.
fn smoothstep(u: f64) -> f64 {
    u * u * (3.0 - 2.0 * u)
}

/// The largest ratio `g` by which dark lookups scale the `k = 1` coefficients.
const MAX_DARK_GAIN: f32 = 1e12;
/// The largest component below which a colour is looked up as black.
const MIN_BRIGHTNESS: f32 = 1e-30;

/// A baked Jakob-Hanika coefficient table for one RGB working space (layout and lookup in the
/// module docs).
///
/// The nodes match their colours to about 1e-3 CIEDE2000 or better; between them the trilinear
/// blend of coefficients sets the round-trip error, which falls as `1 / res^2`, largest near
/// the saturated edges of the cube (measured per resolution in `docs/measurements.md`,
/// reference method).
#[derive(Clone)]
pub struct SigmoidTable {
    colorimeter: Colorimeter,
    space: RgbSpace,
    res: usize,
    scale: Vec<f32>,
    coeffs: Vec<f32>,
}

impl std::fmt::Debug for SigmoidTable {
    // The node data runs to megabytes; the shape is what a reader of a debug print needs.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SigmoidTable")
            .field("space", &self.space)
            .field("res", &self.res)
            .field("nodes", &(self.coeffs.len() / 3))
            .finish()
    }
}

/// `9 res^3`, the number of floats of a table, or `None` on overflow.
fn float_count(res: usize) -> Option<usize> {
    res.checked_mul(res)?.checked_mul(res)?.checked_mul(9)
}

impl SigmoidTable {
    /// The resolution the paper and rgb2spec use.
    pub const DEFAULT_RESOLUTION: usize = 64;

    /// The largest resolution [`Self::bake`] accepts (a 600 MB table; 64 is plenty).
    pub const MAX_RESOLUTION: usize = 256;

    /// The brightness nodes `scale[k] = smoothstep(smoothstep(k / (res - 1)))`, `k < res`
    /// (`res >= 2`): 0 first, 1 last.
    pub fn brightness_scale(res: usize) -> Vec<f32> {
        let last = res.saturating_sub(1).max(1) as f64;
        (0..res).map(|k| smoothstep(smoothstep(k as f64 / last)) as f32).collect()
    }

    /// Fits the table of resolution `res` (2 to [`Self::MAX_RESOLUTION`];
    /// [`Self::DEFAULT_RESOLUTION`] is the usual) for linear RGB of `space` seen through `colorimeter`, using rayon's thread pool.
    ///
    /// `progress(done, total)` is called now and then from the worker threads with the number
    /// of fitted lines `(block, y, x)` out of `3 res^2`: first with `done = 0`, about every
    /// half percent, and once with `done == total` (calls from different threads may arrive
    /// out of order).
    ///
    /// Nodes whose colour is outside the object-colour solid (possible in wide-gamut spaces)
    /// hold the best fit found; sRGB is entirely inside.
    pub fn bake(
        colorimeter: &Colorimeter,
        space: RgbSpace,
        res: usize,
        progress: &(dyn Fn(usize, usize) + Sync),
    ) -> Result<SigmoidTable> {
        if !(2..=Self::MAX_RESOLUTION).contains(&res) {
            return Err(Error::InvalidParameter(format!(
                "sigmoid table resolution must be between 2 and {}, got {res}",
                Self::MAX_RESOLUTION
            )));
        }
        let scale = Self::brightness_scale(res);
        let baker = Baker {
            colorimeter,
            model: Model::new(colorimeter),
            to_xyz: colorimeter.rgb_to_xyz(space),
            scale: &scale,
            res,
        };
        let total = 3 * res * res;
        let step = (total / 200).max(1);
        let done = AtomicUsize::new(0);
        progress(0, total);
        let lines: Vec<Vec<[f32; 3]>> = (0..total)
            .into_par_iter()
            .map(|line| {
                let nodes = baker.line(line / (res * res), (line / res) % res, line % res);
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if d % step == 0 || d == total {
                    progress(d, total);
                }
                nodes
            })
            .collect();
        let mut coeffs = vec![0.0f32; 9 * res * res * res];
        for (line, nodes) in lines.iter().enumerate() {
            let (block, y, x) = (line / (res * res), (line / res) % res, line % res);
            for (k, c) in nodes.iter().enumerate() {
                let o = Self::offset(res, block, k, y, x);
                coeffs[o..o + 3].copy_from_slice(c);
            }
        }
        Ok(SigmoidTable { colorimeter: colorimeter.clone(), space, res, scale, coeffs })
    }

    /// A table from its parts, as read from a file made for `colorimeter`: `scale` must have
    /// `res >= 2` strictly increasing finite entries from 0 to 1, and `coeffs` the `9 res^3`
    /// finite node coefficients in the layout of the module docs.
    pub fn from_parts(
        colorimeter: &Colorimeter,
        space: RgbSpace,
        res: usize,
        scale: Vec<f32>,
        coeffs: Vec<f32>,
    ) -> Result<Self> {
        let bad = |m: String| Err(Error::InvalidParameter(format!("sigmoid table: {m}")));
        let Some(count) = float_count(res).filter(|_| res >= 2) else {
            return bad(format!("resolution {res} is out of range"));
        };
        if scale.len() != res {
            return bad(format!("{} brightness nodes for resolution {res}", scale.len()));
        }
        if scale[0] != 0.0
            || scale[res - 1] != 1.0
            || scale.iter().any(|v| !v.is_finite())
            || scale.windows(2).any(|w| w[0] >= w[1])
        {
            return bad("brightness nodes must increase strictly from 0 to 1".into());
        }
        if coeffs.len() != count {
            return bad(format!("{} coefficients where {count} are needed", coeffs.len()));
        }
        if let Some(i) = coeffs.iter().position(|v| !v.is_finite()) {
            return bad(format!("coefficient {i} is not finite"));
        }
        Ok(SigmoidTable { colorimeter: colorimeter.clone(), space, res, scale, coeffs })
    }

    /// The illuminant and observer the table was fitted for.
    pub fn colorimeter(&self) -> &Colorimeter {
        &self.colorimeter
    }

    /// The index into [`Self::coefficients`] of coefficient 0 of node `(block, k, y, x)` of a
    /// table of resolution `res`: `(((block * res + k) * res + y) * res + x) * 3`.
    pub fn offset(res: usize, block: usize, k: usize, y: usize, x: usize) -> usize {
        (((block * res + k) * res + y) * res + x) * 3
    }

    /// The resolution `res`.
    pub fn resolution(&self) -> usize {
        self.res
    }

    /// The working space whose linear RGB the table takes.
    pub fn space(&self) -> RgbSpace {
        self.space
    }

    /// The `res` brightness nodes `scale[k]`.
    pub fn scale(&self) -> &[f32] {
        &self.scale
    }

    /// The `9 res^3` node coefficients, in the layout of the module docs.
    pub fn coefficients(&self) -> &[f32] {
        &self.coeffs
    }

    /// The nm coefficients `[c0, c1, c2]` for linear `rgb`, interpolated as the module docs
    /// describe (components clamped to [0, 1]; NaN counts as 0). Evaluate them with
    /// [`super::eval_f32`].
    #[inline]
    pub fn fetch(&self, rgb: [f32; 3]) -> [f32; 3] {
        // max/min rather than clamp: they send NaN to 0 instead of propagating it into indices.
        #[allow(clippy::manual_clamp)]
        let rgb = rgb.map(|v| v.max(0.0).min(1.0));
        // Ties go to the later component, as in rgb2spec, so files from it read the same.
        let mut l = usize::from(rgb[1] >= rgb[0]);
        if rgb[2] >= rgb[l] {
            l = 2;
        }
        let z = rgb[l];
        // Below MIN_BRIGHTNESS the reflectance would be under 1e-30 anyway, and `last / z`
        // could overflow.
        if z < MIN_BRIGHTNESS {
            return SigmoidCoeffs::BLACK.to_f32();
        }
        let res = self.res;
        let last = (res - 1) as f32;
        let (o1, o2) = [(1, 2), (2, 0), (0, 1)][l];
        let inv = last / z;
        let x = rgb[o1] * inv;
        let y = rgb[o2] * inv;
        let xi = (x as usize).min(res - 2);
        let yi = (y as usize).min(res - 2);
        let (fx, fy) = (x - xi as f32, y - yi as f32);
        // Cell k holds scale[k] <= z < scale[k + 1]; scale[0] = 0 <= z always.
        let zi = self.scale[1..res - 1].partition_point(|&s| s <= z);
        let base = Self::offset(res, l, zi, yi, xi);
        let dz = 3 * res * res;
        let upper = self.bilinear(base + dz, fx, fy);
        if zi == 0 {
            let gain = (self.scale[1] / z).sqrt().min(MAX_DARK_GAIN);
            return upper.map(|c| c * gain);
        }
        let lower = self.bilinear(base, fx, fy);
        let (s0, s1) = (self.scale[zi], self.scale[zi + 1]);
        let fz = (z - s0) / (s1 - s0);
        std::array::from_fn(|c| lower[c] * (1.0 - fz) + upper[c] * fz)
    }

    /// The coefficients blended bilinearly in `x, y` within one brightness slice, from the
    /// node at `o`.
    #[inline(always)]
    fn bilinear(&self, o: usize, fx: f32, fy: f32) -> [f32; 3] {
        let dy = 3 * self.res;
        let cell = &self.coeffs[o..o + dy + 6];
        let (gx, gy) = (1.0 - fx, 1.0 - fy);
        std::array::from_fn(|c| {
            let near = cell[c] * gx + cell[3 + c] * fx;
            let far = cell[dy + c] * gx + cell[dy + 3 + c] * fx;
            near * gy + far * fy
        })
    }
}

impl RgbToSpectrum for SigmoidTable {
    fn space(&self) -> RgbSpace {
        self.space
    }

    #[inline]
    fn value(&self, rgb: [f32; 3], lambda_nm: f32) -> f32 {
        eval_f32(self.fetch(rgb), lambda_nm)
    }

    fn values(&self, rgb: [f32; 3], lambdas_nm: &[f32], out: &mut [f32]) {
        let c = self.fetch(rgb);
        for (o, &l) in out.iter_mut().zip(lambdas_nm) {
            *o = eval_f32(c, l);
        }
    }

    fn spectrum(&self, rgb: [f32; 3], out: &mut [f32; SAMPLES]) {
        let c = self.fetch(rgb);
        for (i, o) in out.iter_mut().enumerate() {
            *o = eval_f32(c, wavelength(i) as f32);
        }
    }
}

/// What every line of a bake shares.
struct Baker<'a> {
    colorimeter: &'a Colorimeter,
    model: Model,
    to_xyz: DMat3,
    scale: &'a [f32],
    res: usize,
}

impl Baker<'_> {
    /// CIELAB of node `(block, k, y, x)`.
    fn target(&self, block: usize, k: usize, y: usize, x: usize) -> [f64; 3] {
        let last = (self.res - 1) as f64;
        // The f32 node brightness, so that the lookup's weights see the colour actually fitted.
        let z = f64::from(self.scale[k]);
        let mut rgb = [0.0; 3];
        rgb[block] = z;
        rgb[(block + 1) % 3] = x as f64 / last * z;
        rgb[(block + 2) % 3] = y as f64 / last * z;
        let xyz = Xyz::from(self.to_xyz * DVec3::from_array(rgb));
        lab_array(self.colorimeter, xyz)
    }

    /// The coefficients of the `res` nodes of line `(block, y, x)`, by increasing `k`.
    fn line(&self, block: usize, y: usize, x: usize) -> Vec<[f32; 3]> {
        let res = self.res;
        let mut out = vec![SigmoidCoeffs::BLACK.to_f32(); res];
        let k0 = (res / 5).clamp(1, res - 1);
        // Up from the flat grey S = 1/2 at k0, then down from the fit at k0.
        let mut p = [0.0; 3];
        let mut at_k0 = p;
        for (k, node) in out.iter_mut().enumerate().skip(k0) {
            p = self.model.solve(self.target(block, k, y, x), p);
            if k == k0 {
                at_k0 = p;
            }
            *node = SigmoidCoeffs::from_normalized(p).to_f32();
        }
        p = at_k0;
        for (k, node) in out.iter_mut().enumerate().take(k0).skip(1).rev() {
            p = self.model.solve(self.target(block, k, y, x), p);
            *node = SigmoidCoeffs::from_normalized(p).to_f32();
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::delta_e2000;
    use crate::random::SplitMix64;
    use crate::spectrum::Spectrum;

    fn bake(res: usize) -> SigmoidTable {
        SigmoidTable::bake(&Colorimeter::default(), RgbSpace::Srgb, res, &|_, _| {}).unwrap()
    }

    /// CIEDE2000 between linear sRGB `rgb` and the colour of its looked-up spectrum.
    fn round_trip(table: &SigmoidTable, c: &Colorimeter, rgb: [f32; 3]) -> f64 {
        let mut out = [0.0f32; SAMPLES];
        table.spectrum(rgb, &mut out);
        assert!(out.iter().all(|v| (0.0..=1.0).contains(v)), "{rgb:?}: {out:?}");
        let got = c.lab(c.xyz(&Spectrum::new(out.map(f64::from))));
        let want = c.lab(c.rgb_to_xyz_color(table.space(), rgb.map(f64::from)));
        delta_e2000(got, want)
    }

    fn stats(mut errors: Vec<f64>) -> (f64, f64, f64) {
        errors.sort_by(f64::total_cmp);
        let n = errors.len();
        (errors[n / 2], errors[n * 99 / 100], errors[n - 1])
    }

    #[test]
    fn scale_is_the_double_smoothstep() {
        let s = SigmoidTable::brightness_scale(16);
        assert_eq!((s[0], s[15]), (0.0, 1.0));
        let u = smoothstep(3.0 / 15.0);
        assert!((f64::from(s[3]) - smoothstep(u)).abs() < 1e-7);
        assert!(s.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn nodes_reproduce_their_colours() {
        let c = Colorimeter::default();
        let table = bake(16);
        let res = table.resolution();
        let mut worst: f64 = 0.0;
        for block in 0..3 {
            for k in 1..res {
                for y in 0..res {
                    for x in 0..res {
                        let o = SigmoidTable::offset(res, block, k, y, x);
                        let co = &table.coefficients()[o..o + 3];
                        let s = SigmoidCoeffs(std::array::from_fn(|i| f64::from(co[i])));
                        let z = f64::from(table.scale()[k]);
                        let mut rgb = [0.0; 3];
                        rgb[block] = z;
                        rgb[(block + 1) % 3] = x as f64 / (res - 1) as f64 * z;
                        rgb[(block + 2) % 3] = y as f64 / (res - 1) as f64 * z;
                        let want = c.lab(c.rgb_to_xyz_color(RgbSpace::Srgb, rgb));
                        let got = c.lab(c.xyz(&s.to_spectrum()));
                        worst = worst.max(delta_e2000(got, want));
                    }
                }
            }
        }
        assert!(worst < 1e-3, "worst node error {worst}");
    }

    /// Median, 99th percentile and maximum CIEDE2000 of the round trip over `n` random colours
    /// of the sRGB cube at resolution `res`.
    fn cube_round_trip(res: usize, n: usize) -> (f64, f64, f64) {
        let c = Colorimeter::default();
        let table = bake(res);
        let mut rng = SplitMix64::new(7);
        let colours: Vec<[f32; 3]> = (0..n).map(|_| [(); 3].map(|_| rng.next_f64() as f32)).collect();
        stats(colours.par_iter().map(|&rgb| round_trip(&table, &c, rgb)).collect())
    }

    // The trilinear blend of coefficients, not the fits (see `nodes_reproduce_their_colours`),
    // sets the round-trip error; it falls as 1 / res^2 (measured medians 0.16, 0.038, 0.009 at
    // res 16, 32, 64), so the bounds are a little above the measured values.
    #[test]
    fn round_trip_over_the_srgb_cube_at_res_16() {
        let (median, p99, max) = cube_round_trip(16, 20_000);
        assert!(median < 0.2 && p99 < 1.2 && max < 5.0, "median {median}, p99 {p99}, max {max}");
    }

    #[test]
    fn round_trip_over_the_srgb_cube_at_res_32() {
        let (median, p99, max) = cube_round_trip(32, 20_000);
        assert!(median < 0.05 && p99 < 0.3 && max < 2.0, "median {median}, p99 {p99}, max {max}");
    }

    #[test]
    fn corners_edges_and_dark_colours() {
        let c = Colorimeter::default();
        let table = bake(16);
        let cases = [
            [1.0, 1.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.5, 0.5, 0.5],
            [1e-4, 2e-5, 5e-5],
            [1e-6, 1e-6, 1e-6],
            [3e-4, 0.0, 0.0],
        ];
        for rgb in cases {
            let e = round_trip(&table, &c, rgb);
            assert!(e < 0.5, "{rgb:?}: {e}");
        }
    }

    #[test]
    fn black_clamping_and_nan() {
        let table = bake(8);
        let black = SigmoidCoeffs::BLACK.to_f32();
        assert_eq!(table.fetch([0.0; 3]), black);
        assert_eq!(table.fetch([-1.0, -0.5, 0.0]), black);
        assert_eq!(table.fetch([f32::NAN; 3]), black);
        assert_eq!(table.fetch([2.0, 7.0, 1.5]), table.fetch([1.0; 3]));
        assert_eq!(table.fetch([0.4, f32::NAN, 0.2]), table.fetch([0.4, 0.0, 0.2]));
        for rgb in [[0.0; 3], [1.0; 3], [1e-30, 0.0, 0.0], [f32::MIN_POSITIVE, 0.0, 1e-38]] {
            let c = table.fetch(rgb);
            assert!(c.iter().all(|v| v.is_finite()), "{rgb:?}: {c:?}");
            for i in 0..SAMPLES {
                let v = table.value(rgb, wavelength(i) as f32);
                assert!((0.0..=1.0).contains(&v), "{rgb:?}: {v}");
            }
        }
        assert!(table.value([0.0; 3], 550.0) < 1e-18);
    }

    #[test]
    fn lookups_are_continuous_across_cells_and_blocks() {
        let table = bake(16);
        // Where two components tie, both blocks give the same coefficients.
        let a = table.fetch([0.6, 0.6, 0.2]);
        let b = table.fetch([0.6, 0.6 - 1e-6, 0.2]);
        for (u, v) in a.iter().zip(b) {
            assert!((u - v).abs() < 1e-3 * u.abs().max(1.0), "{a:?} {b:?}");
        }
        // Across the first brightness node the dark extrapolation joins the trilinear blend.
        let s1 = table.scale()[1];
        let lo = table.fetch([s1 * (1.0 - 1e-5), 0.5 * s1, 0.2 * s1]);
        let hi = table.fetch([s1 * (1.0 + 1e-5), 0.5 * s1, 0.2 * s1]);
        for (u, v) in lo.iter().zip(hi) {
            assert!((u - v).abs() < 1e-3 * u.abs().max(1.0), "{lo:?} {hi:?}");
        }
    }

    #[test]
    fn the_trait_methods_agree() {
        let table = bake(8);
        let rgb = [0.3, 0.7, 0.1];
        let mut spec = [0.0; SAMPLES];
        table.spectrum(rgb, &mut spec);
        let lambdas = [400.0, 512.5, 700.0];
        let mut vals = [0.0; 3];
        table.values(rgb, &lambdas, &mut vals);
        for (l, v) in lambdas.iter().zip(vals) {
            assert_eq!(v, table.value(rgb, *l));
        }
        assert_eq!(spec[20], table.value(rgb, 480.0));
        assert_eq!(RgbToSpectrum::space(&table), RgbSpace::Srgb);
    }

    #[test]
    fn parts_round_trip_and_validation() {
        let table = bake(4);
        let res = table.resolution();
        let c0 = Colorimeter::default();
        let again = SigmoidTable::from_parts(
            &c0,
            table.space(),
            res,
            table.scale().to_vec(),
            table.coefficients().to_vec(),
        )
        .unwrap();
        assert_eq!(again.fetch([0.2, 0.5, 0.9]), table.fetch([0.2, 0.5, 0.9]));
        let (s, c) = (table.scale().to_vec(), table.coefficients().to_vec());
        assert!(SigmoidTable::from_parts(&c0, RgbSpace::Srgb, 1, vec![0.0], vec![0.0; 9]).is_err());
        assert!(SigmoidTable::from_parts(&c0, RgbSpace::Srgb, res, s[1..].to_vec(), c.clone()).is_err());
        assert!(SigmoidTable::from_parts(&c0, RgbSpace::Srgb, res, s.clone(), c[3..].to_vec()).is_err());
        let mut flat = s.clone();
        flat[2] = flat[1];
        assert!(SigmoidTable::from_parts(&c0, RgbSpace::Srgb, res, flat, c.clone()).is_err());
        let mut nan = c;
        nan[5] = f32::NAN;
        assert!(SigmoidTable::from_parts(&c0, RgbSpace::Srgb, res, s, nan).is_err());
        for res in [0, 1, SigmoidTable::MAX_RESOLUTION + 1] {
            let baked = SigmoidTable::bake(&Colorimeter::default(), RgbSpace::Srgb, res, &|_, _| {});
            assert!(baked.is_err(), "{res}");
        }
    }

    #[test]
    fn wide_gamut_tables_stay_finite_and_bounded() {
        // Rec. 2020 and ACEScg reach beyond the object-colour solid: those nodes hold the best
        // fit, which must still be a usable reflectance.
        let c = Colorimeter::default();
        for space in [RgbSpace::Rec2020, RgbSpace::AcesCg] {
            let table = SigmoidTable::bake(&c, space, 8, &|_, _| {}).unwrap();
            assert!(table.coefficients().iter().all(|v| v.is_finite()), "{space:?}");
            let mut rng = SplitMix64::new(11);
            for _ in 0..500 {
                let rgb = [(); 3].map(|_| rng.next_f64() as f32);
                let mut out = [0.0f32; SAMPLES];
                table.spectrum(rgb, &mut out);
                assert!(out.iter().all(|v| (0.0..=1.0).contains(v)), "{space:?} {rgb:?}");
            }
            // Well inside the solid the nodes fit as well as in sRGB.
            let s = table.scale()[5];
            let grey = round_trip(&table, &c, [s; 3]);
            assert!(grey < 1e-3, "{space:?}: {grey}");
        }
    }

    #[test]
    fn progress_reaches_the_total() {
        let last = std::sync::Mutex::new((0, 0));
        let calls = AtomicUsize::new(0);
        SigmoidTable::bake(&Colorimeter::default(), RgbSpace::Srgb, 6, &|d, t| {
            calls.fetch_add(1, Ordering::Relaxed);
            let mut l = last.lock().unwrap();
            if d > l.0 {
                *l = (d, t);
            }
        })
        .unwrap();
        assert_eq!(*last.lock().unwrap(), (3 * 36, 3 * 36));
        assert!(calls.load(Ordering::Relaxed) >= 2);
    }

    /// Published behaviour (Jakob and Hanika 2019): at 64^3 the table reproduces colours of
    /// the sRGB cube with a round trip below 0.01 CIEDE2000 for typical colours. Measured here
    /// over 100,000 random colours: median 0.0093, max 0.46 (saturated reds, between nodes).
    #[test]
    fn res_64_round_trip_matches_published_behaviour() {
        let c = Colorimeter::default();
        let table = SigmoidTable::bake(&c, RgbSpace::Srgb, 64, &|_, _| {}).unwrap();
        let mut rng = SplitMix64::new(2019);
        let random: Vec<[f32; 3]> = (0..20_000).map(|_| [(); 3].map(|_| rng.next_f64() as f32)).collect();
        let errors: Vec<f64> = random.par_iter().map(|&rgb| round_trip(&table, &c, rgb)).collect();
        let (median, _p99, max) = stats(errors);
        assert!(median < 0.01 && max < 0.5, "median {median}, max {max}");
    }
}
