//! Wavelength sampling and spectra as the renderer evaluates them.
//!
//! # Hero wavelengths
//!
//! Every camera path carries four wavelengths (Wilkie, Nawaz, Droske, Weidlich and Hanika,
//! "Hero Wavelength Spectral Sampling", EGSR 2014): a hero `lambda_0` uniform in
//! [380, 780) nm and three more at fixed offsets of 100 nm, wrapped into the range, so that
//! the four stratify the visible range. With uniform sampling every rotation of the four has
//! the same density, so the balance heuristic over the four hero choices gives each wavelength
//! the weight 1/4. When a wavelength-dependent direction is chosen (a diffraction order other
//! than 0), the three secondary wavelengths are terminated: only the hero's own strategy could
//! have produced the rest of the path, so from there on the hero's weight is 1 instead of 1/4.
//! The integrator applies that factor 4 to the hero's throughput at the termination
//! ([`Wavelengths::terminate_secondary`]), not to the film weight: light the path gathered
//! before the termination keeps its weight 1/4 at every wavelength. (Scaling the film weight at
//! the end instead, as pbrt-v4 does, would weight that earlier light by how likely a later
//! termination was at the hero wavelength: a colour bias when that depends on the wavelength,
//! as a grating's efficiencies do.)
//!
//! # Spectra
//!
//! [`Spd`] holds a spectrum on tetraspec's canonical grid (380-780 nm every 5 nm) in `f32`
//! and interpolates linearly between samples, as every part of tetraspec does.
//! Named illuminants and blackbodies are normalised to luminance 1 (Y of the radiance with the
//! CIE 1931 `ybar` integral as unit, the convention of Mitsuba 3 and pbrt-v4) before the scene's
//! scale ([`Spd::normalised`]); see `docs/scenes.md` for RGB and CSV emission.

use glam::Vec4;
use tetraspec::cie::{Illuminant, Observer};
use tetraspec::spectrum::{LAMBDA_MAX, LAMBDA_MIN, LAMBDA_STEP, SAMPLES, Spectrum};

/// Shortest sampled wavelength, nm.
pub const LAMBDA_LO: f32 = LAMBDA_MIN as f32;
/// Longest sampled wavelength, nm.
pub const LAMBDA_HI: f32 = LAMBDA_MAX as f32;
/// Wavelengths per path.
pub const N_LAMBDA: usize = 4;

/// Values at a path's four wavelengths (SIMD lanes).
pub type Sampled = Vec4;

/// The four wavelengths of one path and which of them are still alive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Wavelengths {
    /// The wavelengths, nm; `lambda[0]` is the hero.
    pub lambda: [f32; N_LAMBDA],
    /// Whether the secondary wavelengths were terminated.
    pub secondary_terminated: bool,
    /// Grid interval of each wavelength and the fraction into it, for [`Spd::sample`].
    index: [usize; N_LAMBDA],
    fraction: Vec4,
}

impl Wavelengths {
    /// The four wavelengths for a uniform number `u` in [0, 1).
    pub fn sample(u: f32) -> Self {
        let span = LAMBDA_HI - LAMBDA_LO;
        let step = span / N_LAMBDA as f32;
        let hero = u * span;
        let mut lambda = [0.0; N_LAMBDA];
        for (k, l) in lambda.iter_mut().enumerate() {
            let mut o = hero + k as f32 * step;
            if o >= span {
                o -= span;
            }
            *l = LAMBDA_LO + o;
        }
        let pos = lambda.map(grid_position);
        Wavelengths {
            lambda,
            secondary_terminated: false,
            index: pos.map(|p| p.0),
            fraction: Vec4::from_array(pos.map(|p| p.1)),
        }
    }

    /// Keeps only the hero wavelength from here on. Returns the factor the hero's throughput
    /// takes (4 the first time, 1 once terminated): its MIS weight for the rest of the path.
    #[must_use]
    pub fn terminate_secondary(&mut self) -> f32 {
        if std::mem::replace(&mut self.secondary_terminated, true) { 1.0 } else { N_LAMBDA as f32 }
    }

    /// The Monte Carlo weight of each wavelength's radiance for the film: one over the
    /// wavelength density (uniform, 1/400 nm) times its MIS weight over the hero choices (1/4;
    /// a terminated path's later light carries the rest in the hero's throughput).
    pub fn film_weights(&self) -> Sampled {
        Vec4::splat((LAMBDA_HI - LAMBDA_LO) / N_LAMBDA as f32)
    }
}

/// A spectrum on the canonical grid, evaluated at any wavelength by linear interpolation.
#[derive(Clone, Debug, PartialEq)]
pub struct Spd {
    values: [f32; SAMPLES],
}

impl Spd {
    /// From samples on the canonical grid.
    pub fn new(values: [f32; SAMPLES]) -> Self {
        Spd { values }
    }

    /// A constant spectrum.
    pub fn constant(v: f32) -> Self {
        Spd { values: [v; SAMPLES] }
    }

    /// From a tetraspec spectrum.
    pub fn from_spectrum(s: &Spectrum) -> Self {
        Spd { values: s.values().map(|v| v as f32) }
    }

    /// The samples.
    pub fn values(&self) -> &[f32; SAMPLES] {
        &self.values
    }

    /// This spectrum times `k`.
    pub fn scaled(&self, k: f32) -> Self {
        Spd { values: self.values.map(|v| v * k) }
    }

    /// The value at `lambda` nm (held beyond the ends).
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        let (j, f) = grid_position(lambda);
        self.values[j] + f * (self.values[j + 1] - self.values[j])
    }

    /// The values at a path's wavelengths.
    #[inline]
    pub fn sample(&self, wl: &Wavelengths) -> Sampled {
        // The clamp (a no-op: indices are below SAMPLES - 1) lets the compiler drop the
        // eight bounds checks.
        let index = wl.index.map(|j| j.min(SAMPLES - 2));
        let lo = Vec4::from_array(index.map(|j| self.values[j]));
        let hi = Vec4::from_array(index.map(|j| self.values[j + 1]));
        lo + wl.fraction * (hi - lo)
    }

    /// The largest sample.
    pub fn max(&self) -> f32 {
        self.values.iter().copied().fold(0.0, f32::max)
    }

    /// Luminance of this spectrum taken as radiance: `int S ybar / int ybar` (CIE 1931).
    pub fn luminance(&self) -> f32 {
        let y = Observer::Cie1931.cmfs()[1].values();
        let num: f64 = self.values.iter().zip(y).map(|(&s, &y)| f64::from(s) * y).sum();
        let den: f64 = y.iter().sum();
        (num / den) as f32
    }

    /// This spectrum scaled to luminance 1 (unchanged if it has none).
    pub fn normalised(&self) -> Self {
        let y = self.luminance();
        if y > 0.0 { self.scaled(1.0 / y) } else { self.clone() }
    }
}

/// Index of the grid interval holding `lambda` and the fraction into it.
#[inline]
pub fn grid_position(lambda: f32) -> (usize, f32) {
    let t = ((lambda - LAMBDA_LO) / LAMBDA_STEP as f32).clamp(0.0, (SAMPLES - 1) as f32);
    let j = (t as usize).min(SAMPLES - 2);
    (j, t - j as f32)
}

/// A built-in CIE illuminant normalised to luminance 1.
pub fn illuminant(name: &str) -> tetraspec::Result<Spd> {
    Ok(Spd::from_spectrum(Illuminant::named(name)?.spd()).normalised())
}

/// Planck's law for a blackbody at `kelvin`, normalised to luminance 1.
pub fn blackbody(kelvin: f64) -> Spd {
    const H: f64 = 6.626_070_15e-34;
    const C: f64 = 299_792_458.0;
    const KB: f64 = 1.380_649e-23;
    let mut v = [0f32; SAMPLES];
    for (i, o) in v.iter_mut().enumerate() {
        let l = tetraspec::spectrum::wavelength(i) * 1e-9;
        *o = (2.0 * H * C * C / l.powi(5) / ((H * C / (l * KB * kelvin)).exp() - 1.0)) as f32;
    }
    let peak = v.iter().copied().fold(0.0, f32::max);
    Spd::new(v.map(|x| x / peak)).normalised()
}

/// The CIE 1931 colour-matching functions at any wavelength, for the film.
#[derive(Clone, Debug)]
pub struct Cmf {
    xyz: [[f32; 3]; SAMPLES],
    /// One over `int ybar dlambda` over the grid, 1/nm.
    inv_y_integral: f32,
}

impl Cmf {
    /// The CIE 1931 2 degree observer.
    pub fn cie1931() -> Self {
        let c = Observer::Cie1931.cmfs();
        let mut xyz = [[0f32; 3]; SAMPLES];
        for (i, o) in xyz.iter_mut().enumerate() {
            *o = [0, 1, 2].map(|k| c[k].values()[i] as f32);
        }
        // Trapezoids of the piecewise-linear curve the renderer samples.
        let y = c[1].values();
        let y_integral = (y.iter().sum::<f64>() - 0.5 * (y[0] + y[SAMPLES - 1])) * LAMBDA_STEP;
        Cmf { xyz, inv_y_integral: (1.0 / y_integral) as f32 }
    }

    /// `xbar, ybar, zbar` at `lambda`, divided by the `ybar` integral: a radiance of 1 at
    /// every wavelength has Y = 1.
    #[inline]
    pub fn eval(&self, lambda: f32) -> [f32; 3] {
        let (j, f) = grid_position(lambda);
        let (a, b) = (self.xyz[j], self.xyz[j + 1]);
        [0, 1, 2].map(|c| (a[c] + f * (b[c] - a[c])) * self.inv_y_integral)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hero_wavelengths_stratify_the_range() {
        for u in [0.0, 0.1, 0.5, 0.999] {
            let wl = Wavelengths::sample(u);
            let mut l = wl.lambda;
            l.sort_by(f32::total_cmp);
            assert!(l.iter().all(|&x| (LAMBDA_LO..LAMBDA_HI).contains(&x)));
            for k in 1..4 {
                assert!((l[k] - l[k - 1] - 100.0).abs() < 1e-3);
            }
        }
    }

    #[test]
    fn sampling_at_a_path_equals_evaluating_each_wavelength() {
        let s = illuminant("F11").unwrap();
        let wl = Wavelengths::sample(0.377);
        let v = s.sample(&wl);
        for k in 0..N_LAMBDA {
            assert!((v[k] - s.eval(wl.lambda[k])).abs() < 1e-6 * s.max());
        }
    }

    #[test]
    fn film_weights_integrate_a_constant() {
        // E[sum_k w_k f(l_k)] = int f: for f = 1 the weights sum to the range's width.
        let mut wl = Wavelengths::sample(0.3);
        assert!((wl.film_weights().element_sum() - 400.0).abs() < 1e-3);
        // Terminated, the hero alone carries the path: 4 times its weight, once.
        assert_eq!(wl.terminate_secondary(), 4.0);
        assert_eq!(wl.terminate_secondary(), 1.0);
        assert!((wl.film_weights().x * 4.0 - 400.0).abs() < 1e-3);
    }

    #[test]
    fn normalised_illuminants_have_unit_luminance() {
        assert!((illuminant("D65").unwrap().luminance() - 1.0).abs() < 1e-5);
        assert!((blackbody(2856.0).luminance() - 1.0).abs() < 1e-5);
        // A 2856 K blackbody is CIE illuminant A: same shape.
        let a = illuminant("A").unwrap();
        let b = blackbody(2856.0);
        for i in (0..SAMPLES).step_by(10) {
            assert!((a.values()[i] / b.values()[i] - 1.0).abs() < 0.01, "{i}");
        }
    }

    #[test]
    fn cmf_gives_unit_y_to_unit_radiance() {
        let cmf = Cmf::cie1931();
        let n = 40_000;
        let y: f64 = (0..n)
            .map(|i| {
                let l = LAMBDA_LO + (i as f32 + 0.5) * 400.0 / n as f32;
                f64::from(cmf.eval(l)[1])
            })
            .sum::<f64>()
            * 400.0
            / f64::from(n);
        assert!((y - 1.0).abs() < 1e-4, "{y}");
    }
}
