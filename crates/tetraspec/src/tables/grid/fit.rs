//! The node spectra of a grid, fitted so that the grid's interpolation reproduces its direct
//! method where surface colours lie.
//!
//! Sampling the method at the nodes (`S_n = f(y_n)`, node colour `y_n`) is exact at the nodes
//! only: between them the trilinear blend of eight neighbouring constructions is a wider
//! mixture than the method's own spectrum there. The fit chooses the node spectra `c_n` that
//! minimise, for every wavelength at once,
//!
//! ```text
//! E(c) = (1 - beta) / M  sum_m |sum_n phi_n(x_m) c_n - f(x_m)|^2  +  beta sum_n v_n |c_n - S_n|^2
//! ```
//!
//! where `x_m` are the `M` colours of the base's measured spectra inside the grid's cube (where
//! the colours of real surfaces lie), `phi_n` the trilinear weight of node `n`, `v_n` the
//! node's share of the cube's volume and `beta` [`BETA`]. The second term holds to their
//! samples the nodes that no measured colour reaches. With `w = (1 - beta) / M` and
//! `V = diag(v_n)`, the normal equations
//! `(sum_m w phi phi^T + beta V) c = sum_m w phi f + beta V S` have one symmetric positive
//! definite matrix for all 81 wavelengths, sparse (a node couples with the nodes of the cells
//! it shares with a measured colour); they are solved by conjugate gradients with a diagonal
//! preconditioner, starting from the samples.
//!
//! Colour and bounds: the colour of a reflectance is linear in it (`W c`, with `W` the 3 x 81
//! colour weights), and trilinear weights reproduce a linear function of the colour, so the
//! fitted nodes have their node colours whenever the method's answers are exact. To keep each
//! node's colour exactly (also where an answer was mapped), the change `d = c_n - S_n` is
//! projected off the colour weights, `d' = d - W^T (W W^T)^-1 W d`, and to keep it in [0, 1]
//! it is scaled by the largest `a` in [0, 1] with `S_n + a d'` in [0, 1]: the node is
//! `S_n + a d'`, with exactly the colour of `S_n`.

use rayon::prelude::*;

use crate::base::SourceKind;
use crate::color::RgbSpace;
use crate::error::Result;
use crate::methods::Method;
use crate::spectrum::SAMPLES;

/// The share of the objective that holds the nodes to the method's samples (chosen by
/// cross-validation: `docs/measurements.md`).
pub const BETA: f64 = 0.1;

/// Relative residual at which the conjugate gradients stop, per wavelength: below the f32
/// storage's precision.
const TOLERANCE: f64 = 1e-8;

/// The node positions along an axis: `p_i = (i / (N - 1))^2`.
pub(super) fn positions(n: usize) -> Vec<f64> {
    (0..n).map(|i| (i as f64 / (n - 1) as f64).powi(2)).collect()
}

/// The cell along an axis holding `x` in [0, 1] and the fraction of the way through it.
pub(super) fn locate(positions: &[f64], x: f64) -> (usize, f64) {
    let n = positions.len();
    let i = ((x.clamp(0.0, 1.0).sqrt() * (n - 1) as f64) as usize).min(n - 2);
    (i, ((x - positions[i]) / (positions[i + 1] - positions[i])).clamp(0.0, 1.0))
}

/// The node offsets of a cell's eight corners from its first node in an `n`-per-axis grid
/// (x fastest), in the order of [`trilinear`]'s weights.
#[inline]
pub(super) fn corner_offsets(n: usize) -> [usize; 8] {
    [0, 1, n, n + 1, n * n, n * n + 1, n * n + n, n * n + n + 1]
}

/// The trilinear weights of a cell's corners (x fastest) at fractions `(u, v, w)`.
pub(super) fn trilinear(u: f64, v: f64, w: f64) -> [f64; 8] {
    let (a, b, c) = (1.0 - u, 1.0 - v, 1.0 - w);
    [a * b * c, u * b * c, a * v * c, u * v * c, a * b * w, u * b * w, a * v * w, u * v * w]
}

/// The colours the fit reproduces: the base's measured spectra whose colour lies in `space`'s
/// unit cube, as linear RGB.
fn measured_colours(method: &dyn Method, space: RgbSpace) -> Vec<[f64; 3]> {
    let Some(base) = method.base() else { return Vec::new() };
    let c = method.colorimeter();
    (0..base.len())
        .filter(|&i| base.source(i).kind == SourceKind::Measured)
        .map(|i| c.xyz_to_rgb_color(space, c.xyz(base.spectrum(i))))
        .filter(|rgb| rgb.iter().all(|v| (0.0..=1.0).contains(v)))
        .collect()
}

/// The normal equations over the nodes they couple: a diagonal plus one 8 x 8 block per cell
/// that holds a measured colour (its corners as indices into the diagonal), and the
/// right-hand sides, node-major (81 per node). A node of no such cell keeps its sample.
struct System {
    diagonal: Vec<f64>,
    blocks: Vec<([usize; 8], [[f64; 8]; 8])>,
    rhs: Vec<f64>,
}

impl System {
    /// `out = A x` for one wavelength's column of node values.
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for ((o, d), v) in out.iter_mut().zip(&self.diagonal).zip(x) {
            *o = d * v;
        }
        for (nodes, block) in &self.blocks {
            let xs = nodes.map(|k| x[k]);
            for (row, &k) in block.iter().zip(nodes) {
                out[k] += row.iter().zip(&xs).map(|(a, b)| a * b).sum::<f64>();
            }
        }
    }

    /// The diagonal of `A`.
    fn preconditioner(&self) -> Vec<f64> {
        let mut d = self.diagonal.clone();
        for (nodes, block) in &self.blocks {
            for (i, &k) in nodes.iter().enumerate() {
                d[k] += block[i][i];
            }
        }
        d
    }
}

/// Preconditioned conjugate gradients for `A x = b`, from `x`.
fn conjugate_gradients(system: &System, jacobi: &[f64], b: &[f64], x: &mut [f64]) {
    let len = b.len();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    let mut r = vec![0.0; len];
    system.apply(x, &mut r);
    for (r, b) in r.iter_mut().zip(b) {
        *r = b - *r;
    }
    let goal = TOLERANCE * dot(b, b).sqrt();
    let mut z: Vec<f64> = r.iter().zip(jacobi).map(|(r, d)| r / d).collect();
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut q = vec![0.0; len];
    for _ in 0..10 * len {
        if dot(&r, &r).sqrt() <= goal {
            break;
        }
        system.apply(&p, &mut q);
        let pq = dot(&p, &q);
        // A zero (or NaN) curvature: the residual is already as small as it gets.
        if pq.is_nan() || pq <= 0.0 {
            break;
        }
        let alpha = rz / pq;
        for i in 0..len {
            x[i] += alpha * p[i];
            r[i] -= alpha * q[i];
        }
        for i in 0..len {
            z[i] = r[i] / jacobi[i];
        }
        let next = dot(&r, &z);
        let beta = next / rz;
        rz = next;
        for i in 0..len {
            p[i] = z[i] + beta * p[i];
        }
    }
}

/// Fits the node spectra of an `n`-per-axis grid over `space`'s cube in place: `nodes` holds
/// the method's samples at the nodes (node-major, 81 per node) and gets the fitted spectra.
pub(super) fn fit(method: &dyn Method, space: RgbSpace, n: usize, nodes: &mut [f32]) -> Result<()> {
    let positions = positions(n);
    let colours = measured_colours(method, space);
    let answers: Vec<Vec<f64>> = colours
        .par_iter()
        .map(|&rgb| Ok(method.answer_rgb(space, rgb)?.spectrum.values().to_vec()))
        .collect::<Result<_>>()?;
    let corner_offsets = corner_offsets(n);
    let w = if colours.is_empty() { 0.0 } else { (1.0 - BETA) / colours.len() as f64 };
    let mut cells = std::collections::BTreeMap::<usize, ([[f64; 8]; 8], Vec<(usize, [f64; 8])>)>::new();
    for (m, rgb) in colours.iter().enumerate() {
        let [(i, u), (j, v), (k, t)] = rgb.map(|x| locate(&positions, x));
        let phi = trilinear(u, v, t);
        let (block, members) = cells.entry((k * n + j) * n + i).or_insert(([[0.0; 8]; 8], Vec::new()));
        for a in 0..8 {
            for b in 0..8 {
                block[a][b] += w * phi[a] * phi[b];
            }
        }
        members.push((m, phi));
    }
    // The nodes the colours couple, numbered in order.
    let touched: std::collections::BTreeSet<usize> =
        cells.keys().flat_map(|first| corner_offsets.map(|o| first + o)).collect();
    let touched: Vec<usize> = touched.into_iter().collect();
    let local = |node: usize| touched.binary_search(&node).expect("a touched node");
    let share = |i: usize| {
        let lo = if i > 0 { positions[i] - positions[i - 1] } else { 0.0 };
        let hi = if i + 1 < n { positions[i + 1] - positions[i] } else { 0.0 };
        0.5 * (lo + hi)
    };
    let mut system = System {
        diagonal: Vec::with_capacity(touched.len()),
        blocks: Vec::with_capacity(cells.len()),
        rhs: vec![0.0; touched.len() * SAMPLES],
    };
    for (t, &node) in touched.iter().enumerate() {
        let v = BETA * share(node % n) * share(node / n % n) * share(node / (n * n));
        system.diagonal.push(v);
        for (r, s) in system.rhs[t * SAMPLES..(t + 1) * SAMPLES].iter_mut().zip(&nodes[node * SAMPLES..]) {
            *r = v * f64::from(*s);
        }
    }
    for (first, (block, members)) in &cells {
        let corners = corner_offsets.map(|o| local(first + o));
        for (m, phi) in members {
            for (a, &c) in corners.iter().enumerate() {
                for (r, s) in system.rhs[c * SAMPLES..(c + 1) * SAMPLES].iter_mut().zip(&answers[*m]) {
                    *r += w * phi[a] * s;
                }
            }
        }
        system.blocks.push((corners, *block));
    }
    let jacobi = system.preconditioner();
    // One system per wavelength, the same matrix, from the samples.
    let columns: Vec<Vec<f64>> = (0..SAMPLES)
        .into_par_iter()
        .map(|l| {
            let b: Vec<f64> = (0..touched.len()).map(|t| system.rhs[t * SAMPLES + l]).collect();
            let mut x: Vec<f64> = touched.iter().map(|&node| f64::from(nodes[node * SAMPLES + l])).collect();
            conjugate_gradients(&system, &jacobi, &b, &mut x);
            x
        })
        .collect();
    let weights = method.colorimeter().weights();
    let gram = glam::DMat3::from_cols_array_2d(
        &[0, 1, 2]
            .map(|r| [0, 1, 2].map(|c| (0..SAMPLES).map(|i| weights[r][i] * weights[c][i]).sum::<f64>())),
    );
    let gram_inverse = gram.inverse();
    for (t, &node) in touched.iter().enumerate() {
        let out = &mut nodes[node * SAMPLES..(node + 1) * SAMPLES];
        let s: Vec<f64> = out.iter().map(|&v| f64::from(v)).collect();
        let mut d: Vec<f64> = (0..SAMPLES).map(|l| columns[l][t] - s[l]).collect();
        let wd = glam::DVec3::from_array([0, 1, 2].map(|r| (0..SAMPLES).map(|l| weights[r][l] * d[l]).sum()));
        let y = gram_inverse * wd;
        for (l, d) in d.iter_mut().enumerate() {
            *d -= y.x * weights[0][l] + y.y * weights[1][l] + y.z * weights[2][l];
        }
        let mut a: f64 = 1.0;
        for (d, s) in d.iter().zip(&s) {
            if *d > 0.0 {
                a = a.min((1.0 - s) / d);
            } else if *d < 0.0 {
                a = a.min(-s / d);
            }
        }
        let a = a.max(0.0);
        for (o, (d, s)) in out.iter_mut().zip(d.iter().zip(&s)) {
            *o = ((s + a * d) as f32).clamp(0.0, 1.0);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::Upsampler;
    use crate::random::SplitMix64;
    use crate::spectrum::Spectrum;

    /// A system over a 3^3 grid with random colours, as `fit` builds it.
    fn random_system(rng: &mut SplitMix64) -> System {
        let n = 3;
        let positions = positions(n);
        let mut system = System { diagonal: vec![0.0; 27], blocks: Vec::new(), rhs: Vec::new() };
        for d in &mut system.diagonal {
            *d = 0.01 * (0.5 + rng.next_f64());
        }
        let mut blocks = std::collections::BTreeMap::<usize, [[f64; 8]; 8]>::new();
        for _ in 0..12 {
            let rgb = [0; 3].map(|_| rng.next_f64());
            let [(i, u), (j, v), (k, t)] = rgb.map(|x| locate(&positions, x));
            let phi = trilinear(u, v, t);
            let block = blocks.entry((k * n + j) * n + i).or_insert([[0.0; 8]; 8]);
            for a in 0..8 {
                for b in 0..8 {
                    block[a][b] += phi[a] * phi[b];
                }
            }
        }
        system.blocks =
            blocks.into_iter().map(|(first, b)| (corner_offsets(n).map(|o| first + o), b)).collect();
        system
    }

    /// The dense matrix of a system, and Gaussian elimination with partial pivoting: the
    /// reference the conjugate gradients are checked against.
    fn dense_solve(system: &System, b: &[f64]) -> Vec<f64> {
        let len = b.len();
        let mut a = vec![vec![0.0; len + 1]; len];
        for col in 0..len {
            let mut e = vec![0.0; len];
            e[col] = 1.0;
            let mut out = vec![0.0; len];
            system.apply(&e, &mut out);
            for row in 0..len {
                a[row][col] = out[row];
            }
        }
        for (row, v) in b.iter().enumerate() {
            a[row][len] = *v;
        }
        for c in 0..len {
            let p = (c..len).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap();
            a.swap(c, p);
            let pivot = a[c].clone();
            for (r, row) in a.iter_mut().enumerate() {
                if r != c {
                    let f = row[c] / pivot[c];
                    for (x, p) in row[c..].iter_mut().zip(&pivot[c..]) {
                        *x -= f * p;
                    }
                }
            }
        }
        (0..len).map(|r| a[r][len] / a[r][r]).collect()
    }

    #[test]
    fn conjugate_gradients_agree_with_elimination() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..5 {
            let system = random_system(&mut rng);
            let b: Vec<f64> = (0..27).map(|_| rng.next_f64() - 0.5).collect();
            let want = dense_solve(&system, &b);
            let mut x = vec![0.0; 27];
            conjugate_gradients(&system, &system.preconditioner(), &b, &mut x);
            for (x, w) in x.iter().zip(&want) {
                assert!((x - w).abs() < 1e-6 * w.abs().max(1.0), "{x} vs {w}");
            }
        }
    }

    #[test]
    fn locate_finds_the_cell_and_fraction() {
        let p = positions(5);
        assert_eq!(p, vec![0.0, 1.0 / 16.0, 0.25, 9.0 / 16.0, 1.0]);
        assert_eq!(locate(&p, 0.0), (0, 0.0));
        assert_eq!(locate(&p, 1.0), (3, 1.0));
        let (i, u) = locate(&p, 0.4);
        assert_eq!(i, 2);
        assert!((u - (0.4 - 0.25) / (9.0 / 16.0 - 0.25)).abs() < 1e-12);
    }

    #[test]
    fn fitted_nodes_keep_their_colours_stay_bounded_and_follow_the_method_closer() {
        let up = Upsampler::default_d65();
        let c = up.colorimeter();
        let n = 5;
        let p = positions(n);
        let sampled: Vec<f32> = (0..n * n * n)
            .flat_map(|node| {
                let rgb = [node % n, node / n % n, node / (n * n)].map(|i| p[i]);
                up.upsample_rgb(RgbSpace::Srgb, rgb).unwrap().spectrum.values().map(|v| v as f32)
            })
            .collect();
        let mut fitted = sampled.clone();
        fit(&up, RgbSpace::Srgb, n, &mut fitted).unwrap();
        let fitted: Vec<f64> = fitted.into_iter().map(f64::from).collect();
        let sampled: Vec<f64> = sampled.into_iter().map(f64::from).collect();
        let colour = |s: &[f64]| c.xyz(&Spectrum::new(s.try_into().unwrap())).to_vec3();
        for node in 0..n * n * n {
            let (f, s) = (&fitted[node * SAMPLES..][..SAMPLES], &sampled[node * SAMPLES..][..SAMPLES]);
            assert!(f.iter().all(|v| (0.0..=1.0).contains(v)));
            // f32 storage: the colours agree to its rounding.
            assert!(colour(f).distance(colour(s)) < 1e-6, "node {node}");
        }
        // At the measured colours the fitted grid is closer to the method than the sampled one.
        let interpolate = |nodes: &[f64], rgb: [f64; 3]| {
            let [(i, u), (j, v), (k, t)] = rgb.map(|x| locate(&p, x));
            let first = (k * n + j) * n + i;
            let corners = corner_offsets(n);
            let w = trilinear(u, v, t);
            (0..SAMPLES)
                .map(|l| (0..8).map(|a| w[a] * nodes[(first + corners[a]) * SAMPLES + l]).sum::<f64>())
                .collect::<Vec<f64>>()
        };
        let (mut e_fit, mut e_sample) = (0.0, 0.0);
        for rgb in measured_colours(&up, RgbSpace::Srgb) {
            let f = up.upsample_rgb(RgbSpace::Srgb, rgb).unwrap().spectrum;
            let err = |nodes: &[f64]| {
                interpolate(nodes, rgb).iter().zip(f.values()).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
            };
            e_fit += err(&fitted);
            e_sample += err(&sampled);
        }
        assert!(e_fit < 0.9 * e_sample, "fitted {e_fit}, sampled {e_sample}");
    }
}
