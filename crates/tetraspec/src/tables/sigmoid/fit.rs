//! Fitting sigmoid-polynomial coefficients to one colour.
//!
//! The unknowns are the normalised coefficients `p = (a, b, c)` of `x(t) = a t^2 + b t + c`,
//! `t_i = (lambda_i - 380) / 400 = i / 80` on the canonical grid. With the colorimeter's weights
//! divided by its white, `w_ki = W_ki / white_k`, the white-relative tristimulus values of the
//! spectrum `S_i = sigma(x(t_i))` are
//!
//! ```text
//! q_k(p) = sum_i w_ki S_i,                    k = X, Y, Z
//! dq_k / dp_j = sum_i w_ki sigma'(x_i) t_i^(2 - j),   sigma'(x) = 1 / (2 (1 + x^2)^(3/2))
//! ```
//!
//! and CIELAB follows from `q` as in [`crate::color::Lab`]:
//!
//! ```text
//! L = 116 f(q_Y) - 16,   a* = 500 (f(q_X) - f(q_Y)),   b* = 200 (f(q_Y) - f(q_Z))
//! f'(u) = u^(1/3) / (3 u) if u > eps,   kappa / 116 otherwise
//! ```
//!
//! The residual is `r(p) = Lab(q(p)) - Lab(target)` and its Jacobian `J = (dLab/dq) (dq/dp)`,
//! both exact (no finite differences). Three equations in three unknowns: Gauss-Newton is
//! Newton's method here, and it is damped as Levenberg-Marquardt does, each step solving
//!
//! ```text
//! (J^T J + mu D) delta = -J^T r,   D = diag(max(J^T J_jj, 1e-12 trace(J^T J)))
//! ```
//!
//! A step is kept only if it lowers `|r|^2`; then `mu` shrinks tenfold (down to 1e-12, where the
//! step is Newton's), otherwise `mu` grows tenfold and the step is retried. The iteration stops
//! when `|r| < 1e-5` (CIELAB units), after 100 steps, or when no damping helps.
//!
//! Near white the fit would run the polynomial off towards infinity (`S = 1` needs `x = inf`),
//! and such outlying nodes spoil the interpolation of their cells. So, in the spirit of
//! rgb2spec's bound on the coefficients, a trial point whose polynomial exceeds 200 somewhere on
//! `0 <= t <= 1` is scaled, `p <- p 200 / max_t x(t)`, back onto that bound (`sigma(200)` is
//! within 6.25e-6 of 1, a CIELAB error of 2.5e-4 for white). The bound is on `x` itself, not on
//! the coefficients as in rgb2spec: near black, polynomials such as `-200 t^2 + 200 t - 100`
//! stay far below zero, and bounding their coefficients would stop those fits short. A capped
//! trial that does not lower `|r|` from a point already on the bound ends the iteration, since
//! shorter steps would be scaled back onto the same point.

use super::SigmoidCoeffs;
use crate::cie::Colorimeter;
use crate::color::{CIE_EPSILON, CIE_KAPPA, Xyz, delta_e2000};
use crate::spectrum::SAMPLES;

/// The residual norm (CIELAB units) at which the iteration stops.
const TOLERANCE: f64 = 1e-5;
/// The most damped steps per fit; warm-started table nodes need a handful.
const MAX_ITERATIONS: usize = 100;
/// The largest value the polynomial may take on the visible range (`sigma(200) = 1 - 6.2e-6`).
const MAX_X: f64 = 200.0;
const MU_START: f64 = 1e-6;
const MU_MIN: f64 = 1e-12;
const MU_MAX: f64 = 1e12;

/// The result of fitting a sigmoid polynomial to a colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    /// The fitted coefficients (nm).
    pub coeffs: SigmoidCoeffs,
    /// CIEDE2000 between the target and the colour of `coeffs.to_spectrum()`.
    pub delta_e2000: f64,
}

/// Fits the sigmoid polynomial whose colour (under `colorimeter`, on the canonical grid) is
/// `target`, starting the iteration from `start` (see the module docs of
/// [`super`] and of this file for the method).
///
/// Colours outside the object-colour solid cannot be matched; the fit then returns the best
/// coefficients it reached, and `delta_e2000` says how far off they are. A non-finite target or
/// start cannot be fitted: the result is `start` with a NaN `delta_e2000` (for a non-finite
/// target), or the fit starts from the flat grey `S = 1/2` (for a non-finite start).
///
/// ```
/// use tetraspec::cie::Colorimeter;
/// use tetraspec::color::RgbSpace;
/// use tetraspec::tables::sigmoid::{SigmoidCoeffs, fit};
/// let c = Colorimeter::default();
/// let target = c.rgb_to_xyz_color(RgbSpace::Srgb, [0.8, 0.3, 0.1]);
/// let f = fit(&c, target, SigmoidCoeffs::default());
/// assert!(f.delta_e2000 < 1e-3);
/// ```
pub fn fit(colorimeter: &Colorimeter, target: Xyz, start: SigmoidCoeffs) -> Fit {
    if !target.is_finite() {
        return Fit { coeffs: start, delta_e2000: f64::NAN };
    }
    let model = Model::new(colorimeter);
    let start = start.to_normalized();
    let start = if start.iter().all(|v| v.is_finite()) { start } else { [0.0; 3] };
    let coeffs = SigmoidCoeffs::from_normalized(model.solve(lab_array(colorimeter, target), start));
    let got = colorimeter.lab(colorimeter.xyz(&coeffs.to_spectrum()));
    Fit { coeffs, delta_e2000: delta_e2000(got, colorimeter.lab(target)) }
}

/// CIELAB of `xyz` under `colorimeter`, as an array.
pub(super) fn lab_array(colorimeter: &Colorimeter, xyz: Xyz) -> [f64; 3] {
    let lab = colorimeter.lab(xyz);
    [lab.l, lab.a, lab.b]
}

/// The colorimeter's weights relative to its white, with the normalised wavelengths: all a fit
/// needs, shared by every node of a bake.
#[derive(Clone, Debug)]
pub(super) struct Model {
    weights: [[f64; 3]; SAMPLES],
    t: [f64; SAMPLES],
}

impl Model {
    pub fn new(colorimeter: &Colorimeter) -> Self {
        let w = colorimeter.weights();
        let white = colorimeter.white().to_array();
        Model {
            weights: std::array::from_fn(|i| std::array::from_fn(|k| w[k][i] / white[k])),
            t: std::array::from_fn(|i| i as f64 / (SAMPLES - 1) as f64),
        }
    }

    /// `q(p)` and `dq/dp` (rows k, columns j) for normalised coefficients `p`.
    fn tristimulus(&self, [a, b, c]: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut q = [0.0; 3];
        let mut dq = [[0.0; 3]; 3];
        for (w, &t) in self.weights.iter().zip(&self.t) {
            let x = (a * t + b) * t + c;
            let r2 = 1.0 + x * x;
            let r = r2.sqrt();
            let u = 0.5 / (r * (r + x.abs()));
            let s = if x < 0.0 { u } else { 1.0 - u };
            let ds = 0.5 / (r2 * r);
            let basis = [ds * t * t, ds * t, ds];
            for k in 0..3 {
                q[k] += w[k] * s;
                for j in 0..3 {
                    dq[k][j] += w[k] * basis[j];
                }
            }
        }
        (q, dq)
    }

    /// `r = Lab(q(p)) - target` and `J = dr/dp` (rows: L, a, b).
    fn residual(&self, p: [f64; 3], target: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let (q, dq) = self.tristimulus(p);
        let (lab, dlab) = lab_from_relative(q);
        let r = std::array::from_fn(|i| lab[i] - target[i]);
        let j = std::array::from_fn(|i| std::array::from_fn(|c| (0..3).map(|k| dlab[i][k] * dq[k][c]).sum()));
        (r, j)
    }

    /// Runs the damped Gauss-Newton iteration of the module docs from `start` towards the
    /// CIELAB colour `target`; the normalised coefficients reached.
    pub fn solve(&self, target: [f64; 3], start: [f64; 3]) -> [f64; 3] {
        let mut p = start;
        let (mut r, mut jac) = self.residual(p, target);
        let mut cost = dot(r, r);
        let mut mu = MU_START;
        let mut iterations = 0;
        while iterations < MAX_ITERATIONS && cost >= TOLERANCE * TOLERANCE {
            iterations += 1;
            let mut h = [[0.0; 3]; 3];
            let mut g = [0.0; 3];
            for i in 0..3 {
                for j in 0..3 {
                    h[i][j] = (0..3).map(|k| jac[k][i] * jac[k][j]).sum();
                }
                g[i] = (0..3).map(|k| jac[k][i] * r[k]).sum();
            }
            let floor = 1e-12 * (h[0][0] + h[1][1] + h[2][2]);
            let mut improved = false;
            while mu <= MU_MAX {
                let mut damped = h;
                for (i, row) in damped.iter_mut().enumerate() {
                    row[i] += mu * h[i][i].max(floor);
                }
                if let Some(step) = solve3(damped, g) {
                    let mut trial = std::array::from_fn(|i| p[i] - step[i]);
                    let capped = cap(&mut trial);
                    let (rt, jt) = self.residual(trial, target);
                    let cost_t = dot(rt, rt);
                    if cost_t < cost {
                        (p, r, jac, cost) = (trial, rt, jt, cost_t);
                        mu = (mu * 0.1).max(MU_MIN);
                        improved = true;
                        break;
                    }
                    if capped && max_on_unit(&p) >= MAX_X * (1.0 - 1e-12) {
                        // Already on the cap and pushing past it (towards white): shorter
                        // steps would only be scaled back onto the same point.
                        break;
                    }
                }
                mu *= 10.0;
            }
            if !improved {
                break;
            }
        }
        p
    }
}

/// The largest value of `x(t) = a t^2 + b t + c` on `0 <= t <= 1`.
fn max_on_unit(&[a, b, c]: &[f64; 3]) -> f64 {
    let ends = c.max(a + b + c);
    let vertex = -b / (2.0 * a);
    if a < 0.0 && vertex > 0.0 && vertex < 1.0 { ends.max(c - b * b / (4.0 * a)) } else { ends }
}

/// Scales `p` back so that `x(t)` stays at most [`MAX_X`] on the visible range; whether it had
/// to.
fn cap(p: &mut [f64; 3]) -> bool {
    let max = max_on_unit(p);
    if max > MAX_X {
        let s = MAX_X / max;
        for v in p.iter_mut() {
            *v *= s;
        }
        true
    } else {
        false
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Solves `m x = v` by Cramer's rule; `None` when `m` is singular (or nearly so, the result not
/// finite).
fn solve3(m: [[f64; 3]; 3], v: [f64; 3]) -> Option<[f64; 3]> {
    let det3 = |c0: [f64; 3], c1: [f64; 3], c2: [f64; 3]| {
        c0[0] * (c1[1] * c2[2] - c1[2] * c2[1]) - c1[0] * (c0[1] * c2[2] - c0[2] * c2[1])
            + c2[0] * (c0[1] * c1[2] - c0[2] * c1[1])
    };
    // Columns of m.
    let col = |j: usize| [m[0][j], m[1][j], m[2][j]];
    let (a, b, c) = (col(0), col(1), col(2));
    let det = det3(a, b, c);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let x = [det3(v, b, c) / det, det3(a, v, c) / det, det3(a, b, v) / det];
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// CIELAB (`[L, a, b]`) and its derivatives `d Lab_i / d q_k` for white-relative tristimulus
/// values `q` (the same formulas as [`crate::color::Lab::from_xyz`]).
fn lab_from_relative(q: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
    let f = |u: f64| {
        if u > CIE_EPSILON {
            let c = u.cbrt();
            (c, c / (3.0 * u))
        } else {
            ((CIE_KAPPA * u + 16.0) / 116.0, CIE_KAPPA / 116.0)
        }
    };
    let (fx, dx) = f(q[0]);
    let (fy, dy) = f(q[1]);
    let (fz, dz) = f(q[2]);
    (
        [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)],
        [[0.0, 116.0 * dy, 0.0], [500.0 * dx, -500.0 * dy, 0.0], [0.0, 200.0 * dy, -200.0 * dz]],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::{Lab, RgbSpace};
    use crate::spectrum::wavelength;

    #[test]
    fn lab_helper_matches_the_library_and_its_derivative() {
        let white = Xyz::new(0.95, 1.0, 1.09);
        for q in [[0.5, 0.4, 0.3], [0.004, 0.002, 0.0001], [1.0, 1.0, 1.0], [0.02, 0.5, 0.9]] {
            let (lab, d) = lab_from_relative(q);
            let want = Lab::from_xyz(Xyz::new(q[0] * white.x, q[1] * white.y, q[2] * white.z), white);
            for (g, w) in lab.iter().zip([want.l, want.a, want.b]) {
                assert!((g - w).abs() < 1e-10, "{q:?}");
            }
            for k in 0..3 {
                let h = 1e-7 * q[k];
                let mut up = q;
                up[k] += h;
                let mut down = q;
                down[k] -= h;
                let (lu, _) = lab_from_relative(up);
                let (ld, _) = lab_from_relative(down);
                for i in 0..3 {
                    let fd = (lu[i] - ld[i]) / (2.0 * h);
                    assert!((fd - d[i][k]).abs() < 1e-5 * fd.abs().max(1.0), "{q:?} {i} {k}");
                }
            }
        }
    }

    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let model = Model::new(&Colorimeter::default());
        let target = [40.0, 10.0, -5.0];
        for p in [[0.0, 0.0, 0.0], [-30.0, 25.0, -3.0], [12.0, -20.0, 4.0]] {
            let (_, jac) = model.residual(p, target);
            for j in 0..3 {
                let h = 1e-6;
                let mut up = p;
                up[j] += h;
                let mut down = p;
                down[j] -= h;
                let (ru, _) = model.residual(up, target);
                let (rd, _) = model.residual(down, target);
                for i in 0..3 {
                    let fd = (ru[i] - rd[i]) / (2.0 * h);
                    assert!((fd - jac[i][j]).abs() < 1e-5 * fd.abs().max(1.0), "{p:?} {i} {j}");
                }
            }
        }
    }

    #[test]
    fn tristimulus_matches_the_colorimeter() {
        let c = Colorimeter::default();
        let model = Model::new(&c);
        let p = [-30.0, 25.0, -3.0];
        let (q, _) = model.tristimulus(p);
        let xyz = c.xyz(&SigmoidCoeffs::from_normalized(p).to_spectrum());
        let white = c.white();
        for (g, w) in q.iter().zip([xyz.x / white.x, xyz.y / white.y, xyz.z / white.z]) {
            assert!((g - w).abs() < 1e-12);
        }
    }

    #[test]
    fn grey_fits_a_flat_spectrum() {
        let c = Colorimeter::default();
        let f = fit(&c, c.rgb_to_xyz_color(RgbSpace::Srgb, [0.5; 3]), SigmoidCoeffs::default());
        assert!(f.delta_e2000 < 1e-3, "{f:?}");
        let [c0, c1, _] = f.coeffs.0;
        assert!(c0.abs() < 1e-7 && c1.abs() < 1e-5, "{f:?}");
        for i in 0..SAMPLES {
            assert!((f.coeffs.eval(wavelength(i)) - 0.5).abs() < 1e-4);
        }
    }

    #[test]
    fn known_colours_converge() {
        let c = Colorimeter::default();
        let colours = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.9, 0.05, 0.02],
            [0.2, 0.6, 0.9],
            [0.02, 0.01, 0.005],
            [0.18, 0.18, 0.18],
            [1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0],
            [1.0, 0.0, 1.0],
        ];
        for rgb in colours {
            let target = c.rgb_to_xyz_color(RgbSpace::Srgb, rgb);
            let f = fit(&c, target, SigmoidCoeffs::default());
            assert!(f.delta_e2000 < 1e-3, "{rgb:?}: {f:?}");
            let s = f.coeffs.to_spectrum();
            assert!(s.values().iter().all(|v| (0.0..=1.0).contains(v)));
        }
    }

    #[test]
    fn the_bound_on_x_keeps_the_shape() {
        assert_eq!(max_on_unit(&[0.0, 0.0, 5.0]), 5.0);
        assert_eq!(max_on_unit(&[1.0, 2.0, 3.0]), 6.0);
        // A concave polynomial peaks inside: -4 (t - 1/2)^2 + 1.
        assert!((max_on_unit(&[-4.0, 4.0, 0.0]) - 1.0).abs() < 1e-15);
        let mut p = [-800.0, 800.0, 100.0];
        assert!(cap(&mut p));
        assert!((max_on_unit(&p) - MAX_X).abs() < 1e-9, "{p:?}");
        // Dark polynomials with large coefficients are left alone.
        let mut dark = [-200.0, 200.0, -100.0];
        assert!(!cap(&mut dark));
    }

    #[test]
    fn unreachable_and_invalid_targets() {
        let c = Colorimeter::default();
        // Twice the white is outside the object-colour solid: the fit gets as close as it can.
        let w = c.white();
        let f = fit(&c, Xyz::new(2.0 * w.x, 2.0 * w.y, 2.0 * w.z), SigmoidCoeffs::default());
        assert!(f.delta_e2000.is_finite() && f.delta_e2000 > 10.0, "{f:?}");
        assert!(f.coeffs.0.iter().all(|v| v.is_finite()));
        let f = fit(&c, Xyz::new(f64::NAN, 0.5, 0.5), SigmoidCoeffs::default());
        assert!(f.delta_e2000.is_nan());
        let f = fit(&c, c.rgb_to_xyz_color(RgbSpace::Srgb, [0.3; 3]), SigmoidCoeffs([f64::NAN; 3]));
        assert!(f.delta_e2000 < 1e-3, "{f:?}");
    }
}
