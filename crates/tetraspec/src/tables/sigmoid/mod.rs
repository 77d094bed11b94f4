//! Jakob-Hanika 2019 sigmoid-polynomial reflectances ("A Low-Dimensional Function Space for
//! Efficient Spectral Upsampling", EGSR 2019), the reference RGB-to-spectrum method.
//!
//! # The function space
//!
//! A reflectance is a quadratic polynomial in wavelength pushed through a sigmoid:
//!
//! ```text
//! S(lambda) = sigma(x(lambda)),   x(lambda) = c0 lambda^2 + c1 lambda + c2   (lambda in nm)
//! sigma(x)  = 1/2 + x / (2 sqrt(1 + x^2))
//! ```
//!
//! `sigma` maps the real line onto (0, 1), so every coefficient triple is a valid reflectance,
//! and three coefficients give a smooth, energy-conserving spectrum for nearly every colour
//! inside the object-colour solid. The limits `x -> -inf` and `x -> +inf` are the reflectances
//! 0 and 1.
//!
//! `1/2 + x / (2 r)` with `r = sqrt(1 + x^2)` cancels catastrophically for large negative `x`
//! (the dark tails, where colours depend on the small values), and `x / r` is `inf / inf` at
//! infinity. The code evaluates the algebraically equal
//!
//! ```text
//! u = 1 / (2 r (r + |x|)),   sigma(x) = u if x < 0,   1 - u otherwise
//! ```
//!
//! (from `1/2 - |x| / (2r) = (r - |x|) / (2r)` and `(r - |x|)(r + |x|) = 1`), which keeps full
//! relative precision in the tails and gives exactly 0 or 1 for `x = -inf` or `+inf`. Its
//! derivative, used by the fit, is `sigma'(x) = 1 / (2 r^3)`.
//!
//! # Normalised wavelength
//!
//! Fitting in nm coefficients is badly conditioned (`lambda^2` is ~6e5 while `c0` is ~1e-4),
//! so the fit works with `t = (lambda - L0) / W`, `L0 = 380`, `W = 780 - 380 = 400`, and a
//! polynomial `x = a t^2 + b t + c`. Expanding `t` gives the nm coefficients
//! ([`SigmoidCoeffs::from_normalized`]):
//!
//! ```text
//! c0 = a / W^2,   c1 = b / W - 2 a L0 / W^2,   c2 = c - b L0 / W + a L0^2 / W^2
//! ```
//!
//! and, expanding `lambda = L0 + W t`, the inverse ([`SigmoidCoeffs::to_normalized`]):
//!
//! ```text
//! a = c0 W^2,   b = W (2 c0 L0 + c1),   c = c0 L0^2 + c1 L0 + c2
//! ```
//!
//! # Fitting one colour
//!
//! See [`fit`]: a damped Gauss-Newton (Levenberg-Marquardt) iteration on `(a, b, c)` that drives
//! the CIELAB coordinates of the sigmoid spectrum (summed on the canonical 5 nm grid by the
//! colorimeter) onto those of the target.
//!
//! # The table
//!
//! See [`SigmoidTable`]: coefficients fitted once on a grid over the RGB cube of a working
//! space, in the paper's layout (three blocks by largest component, the largest component
//! sampled densely near black and white), and looked up by trilinear interpolation.

mod file;
mod fit;
mod table;

pub use fit::{Fit, fit};
pub use table::SigmoidTable;

use crate::spectrum::{LAMBDA_MAX, LAMBDA_MIN, SAMPLES, Spectrum, wavelength};

/// The start `L0` of the normalised wavelength `t = (lambda - L0) / W`, in nm.
pub const NORMALIZED_ORIGIN_NM: f64 = LAMBDA_MIN;
/// The width `W` of the normalised wavelength `t = (lambda - L0) / W`, in nm.
pub const NORMALIZED_WIDTH_NM: f64 = LAMBDA_MAX - LAMBDA_MIN;

/// The sigmoid `sigma(x) = 1/2 + x / (2 sqrt(1 + x^2))`, evaluated in its stable form (module
/// docs): 0 at `-inf`, 1 at `+inf`, NaN only for a NaN argument.
pub fn sigmoid(x: f64) -> f64 {
    let r = (1.0 + x * x).sqrt();
    let u = 0.5 / (r * (r + x.abs()));
    if x < 0.0 { u } else { 1.0 - u }
}

/// `S(lambda)` for nm coefficients `[c0, c1, c2]` in single precision, the renderer's inner
/// loop: two multiply-adds for the polynomial, then the stable sigmoid (one square root, one
/// division). Infinite `x` gives exactly 0 or 1.
#[inline]
pub fn eval_f32(coeffs: [f32; 3], lambda_nm: f32) -> f32 {
    // Plain products rather than `mul_add`: without the `fma` target feature the latter is a
    // library call, many times slower.
    let x = (coeffs[0] * lambda_nm + coeffs[1]) * lambda_nm + coeffs[2];
    let r = (x * x + 1.0).sqrt();
    let u = 0.5 / (r * (r + x.abs()));
    if x < 0.0 { u } else { 1.0 - u }
}

/// Coefficients `[c0, c1, c2]` of the polynomial `x(lambda) = c0 lambda^2 + c1 lambda + c2`
/// (lambda in nm) of a sigmoid-polynomial reflectance `S = sigma(x)`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SigmoidCoeffs(pub [f64; 3]);

impl SigmoidCoeffs {
    /// The zero reflectance, as a finite triple: `x = -1e9` everywhere, `S` about 2.5e-19.
    /// (`c2 = -inf` would be exact, but interpolating it with finite neighbours gives NaN.)
    pub const BLACK: SigmoidCoeffs = SigmoidCoeffs([0.0, 0.0, -1e9]);

    /// The polynomial `x(lambda)`.
    pub fn polynomial(&self, lambda_nm: f64) -> f64 {
        let [c0, c1, c2] = self.0;
        (c0 * lambda_nm + c1) * lambda_nm + c2
    }

    /// The reflectance `S(lambda) = sigma(x(lambda))`, in [0, 1].
    ///
    /// An infinite `x` (from an infinite coefficient) gives 0 or 1; only coefficients whose
    /// infinite terms cancel (`+inf` and `-inf` together) give NaN.
    ///
    /// ```
    /// use tetraspec::tables::sigmoid::SigmoidCoeffs;
    /// assert_eq!(SigmoidCoeffs([0.0, 0.0, 0.0]).eval(550.0), 0.5);
    /// assert_eq!(SigmoidCoeffs([0.0, 0.0, f64::NEG_INFINITY]).eval(550.0), 0.0);
    /// assert_eq!(SigmoidCoeffs([0.0, 0.0, f64::INFINITY]).eval(550.0), 1.0);
    /// ```
    pub fn eval(&self, lambda_nm: f64) -> f64 {
        sigmoid(self.polynomial(lambda_nm))
    }

    /// The reflectance sampled on the canonical 380-780 nm / 5 nm grid.
    pub fn to_spectrum(&self) -> Spectrum {
        Spectrum::new(std::array::from_fn::<f64, SAMPLES, _>(|i| self.eval(wavelength(i))))
    }

    /// The nm coefficients of the polynomial `a t^2 + b t + c` in the normalised wavelength
    /// `t = (lambda - 380) / 400` (module docs).
    pub fn from_normalized([a, b, c]: [f64; 3]) -> Self {
        let (l0, s) = (NORMALIZED_ORIGIN_NM, 1.0 / NORMALIZED_WIDTH_NM);
        SigmoidCoeffs([a * s * s, b * s - 2.0 * a * l0 * s * s, c - b * l0 * s + a * l0 * l0 * s * s])
    }

    /// The coefficients `[a, b, c]` of the same polynomial in the normalised wavelength
    /// `t = (lambda - 380) / 400`; the inverse of [`SigmoidCoeffs::from_normalized`].
    pub fn to_normalized(&self) -> [f64; 3] {
        let [c0, c1, c2] = self.0;
        let (l0, w) = (NORMALIZED_ORIGIN_NM, NORMALIZED_WIDTH_NM);
        [c0 * w * w, w * (2.0 * c0 * l0 + c1), (c0 * l0 + c1) * l0 + c2]
    }

    /// The coefficients rounded to single precision, as the table stores them.
    pub fn to_f32(&self) -> [f32; 3] {
        self.0.map(|v| v as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigmoid_matches_the_textbook_form_and_its_limits() {
        for i in -200..=200 {
            let x = f64::from(i) * 0.1;
            let naive = 0.5 + x / (2.0 * (1.0 + x * x).sqrt());
            assert!((sigmoid(x) - naive).abs() < 1e-15, "{x}");
            assert!((0.0..=1.0).contains(&sigmoid(x)));
        }
        assert_eq!(sigmoid(0.0), 0.5);
        assert_eq!(sigmoid(f64::INFINITY), 1.0);
        assert_eq!(sigmoid(f64::NEG_INFINITY), 0.0);
        assert_eq!(sigmoid(1e300), 1.0);
        assert_eq!(sigmoid(-1e300), 0.0);
        // The tail keeps its relative precision: sigma(x) ~ 1 / (4 x^2) for large negative x.
        let x = -1e6;
        assert!((sigmoid(x) * 4.0 * x * x - 1.0).abs() < 1e-9);
        // Symmetry sigma(-x) = 1 - sigma(x).
        for x in [0.3, 2.0, 17.0] {
            assert!((sigmoid(-x) + sigmoid(x) - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn single_precision_agrees_and_never_leaves_the_unit_interval() {
        let cases = [
            [0.0, 0.0, 0.0],
            [1e-4, -0.11, 30.0],
            [-3e-3, 3.3, -900.0],
            [0.0, 0.0, SigmoidCoeffs::BLACK.0[2]],
            [0.0, 0.0, f64::INFINITY],
            [0.0, 0.0, f64::NEG_INFINITY],
            [1e30, 0.0, 0.0],
            [-1e30, 0.0, 0.0],
        ];
        for c in cases {
            let s = SigmoidCoeffs(c);
            for i in 0..SAMPLES {
                let l = wavelength(i);
                let v32 = eval_f32(s.to_f32(), l as f32);
                let v64 = s.eval(l);
                assert!((0.0..=1.0).contains(&v32) && (0.0..=1.0).contains(&v64), "{c:?}");
                assert!((f64::from(v32) - v64).abs() < 1e-4, "{c:?} at {l}: {v32} {v64}");
            }
        }
        assert_eq!(eval_f32([0.0, 0.0, f32::NEG_INFINITY], 500.0), 0.0);
        assert_eq!(eval_f32([0.0, 0.0, f32::INFINITY], 500.0), 1.0);
        assert!(eval_f32(SigmoidCoeffs::BLACK.to_f32(), 500.0) < 1e-18);
    }

    #[test]
    fn normalized_coefficients_describe_the_same_polynomial() {
        let t_coeffs = [-37.0, 41.5, -9.25];
        let nm = SigmoidCoeffs::from_normalized(t_coeffs);
        for i in 0..SAMPLES {
            let l = wavelength(i);
            let t = (l - NORMALIZED_ORIGIN_NM) / NORMALIZED_WIDTH_NM;
            let want = (t_coeffs[0] * t + t_coeffs[1]) * t + t_coeffs[2];
            assert!((nm.polynomial(l) - want).abs() < 1e-11, "{l}");
        }
        let back = nm.to_normalized();
        for (b, a) in back.iter().zip(t_coeffs) {
            assert!((b - a).abs() < 1e-11, "{back:?}");
        }
    }

    #[test]
    fn spectrum_samples_the_canonical_grid() {
        let s = SigmoidCoeffs([2e-4, -0.2, 45.0]);
        let spec = s.to_spectrum();
        for (i, v) in spec.values().iter().enumerate() {
            assert_eq!(*v, s.eval(wavelength(i)));
        }
        assert!(SigmoidCoeffs::BLACK.to_spectrum().values().iter().all(|v| *v < 1e-18));
    }
}
