//! A small dense simplex solver for the convex-combination problems of the construction.
//!
//! Every problem here has four equality rows (three colour coordinates and "weights sum to 1")
//! and many columns, one per candidate base colour:
//!
//! ```text
//! minimise  sum_j c_j w_j   subject to   sum_j a_j w_j = b,   w >= 0,   a_j, b in R^4.
//! ```
//!
//! A basic solution has at most four non-zero weights (Carathéodory's theorem in 3D), so the
//! answer is a tetrahedron (or a triangle, edge or point) of base colours that contains the
//! target: with `c_j` the squared distance of colour `j` to the target, it is the most local such
//! tetrahedron in the sense of the weighted distance. Feasibility alone says whether the target
//! lies in the convex hull of the candidates.
//!
//! The method is the revised simplex method with an explicit 4 x 4 basis inverse: phase 1 from
//! an all-artificial basis, then phase 2. Entering columns by the most negative reduced cost
//! (Dantzig), switching to Bland's smallest-index rule after a run of degenerate pivots so that
//! it cannot cycle. The final weights are re-solved from the basis columns for full precision.
//! Written here rather than taken from an LP crate because the problem is tiny and fixed in
//! shape: a general sparse solver would spend more time building the problem than solving it.

use glam::{DMat4, DVec4};

/// Number of equality rows.
const ROWS: usize = 4;
/// Reduced costs above `-PIVOT_TOL` count as optimal; ratio-test entries below it are ignored.
const PIVOT_TOL: f64 = 1e-11;
/// Phase-1 objective above this means "infeasible".
const FEASIBILITY_TOL: f64 = 1e-9;
/// Pivots before giving up (never reached on the problems here; a guard, not a tuning knob).
const MAX_PIVOTS: usize = 5000;

/// A basic optimal solution: up to four columns and their weights.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// `(column, weight)` for each non-zero weight.
    pub terms: Vec<(usize, f64)>,
}

/// Why no solution came back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LpFailure {
    /// No non-negative combination meets the constraints.
    Infeasible,
    /// The objective has no lower bound.
    Unbounded,
    /// The pivot limit was reached (numerical trouble).
    Stalled,
}

/// Solves `min c.w  s.t.  sum_j w_j columns[j] = b, w >= 0`.
pub fn solve(columns: &[[f64; ROWS]], costs: &[f64], b: [f64; ROWS]) -> Result<Solution, LpFailure> {
    debug_assert_eq!(columns.len(), costs.len());
    let n = columns.len();
    // Rows are flipped so that b >= 0 and the artificial basis starts feasible, and scaled so
    // that |b_r| = 1 (or, where b_r = 0, so that the row's largest entry is 1): the
    // tolerances are then relative, and a colour near black is solved as precisely as a
    // bright one. Row scaling changes neither the feasible set nor the solution.
    let sign: [f64; ROWS] = std::array::from_fn(|r| {
        let size =
            if b[r] != 0.0 { b[r].abs() } else { columns.iter().map(|c| c[r].abs()).fold(0.0, f64::max) };
        let scale = if size > 0.0 && size.is_finite() { 1.0 / size } else { 1.0 };
        if b[r] < 0.0 { -scale } else { scale }
    });
    let col = |j: usize| -> [f64; ROWS] {
        if j < n {
            std::array::from_fn(|r| sign[r] * columns[j][r])
        } else {
            std::array::from_fn(|r| (r == j - n) as u8 as f64)
        }
    };
    let rhs: [f64; ROWS] = std::array::from_fn(|r| sign[r] * b[r]);

    let mut basis: [usize; ROWS] = std::array::from_fn(|r| n + r);
    let mut inv = [[0.0; ROWS]; ROWS];
    for (r, row) in inv.iter_mut().enumerate() {
        row[r] = 1.0;
    }
    let mut x = rhs;

    // Phase 1: minimise the sum of the artificials.
    let phase1_cost = |j: usize| if j >= n { 1.0 } else { 0.0 };
    run(&mut basis, &mut inv, &mut x, n, &col, &phase1_cost, true)?;
    let infeasibility: f64 = (0..ROWS).filter(|&r| basis[r] >= n).map(|r| x[r]).sum();
    if infeasibility > FEASIBILITY_TOL {
        return Err(LpFailure::Infeasible);
    }
    // Drive zero-level artificials out of the basis where some real column can replace them.
    for r in 0..ROWS {
        if basis[r] < n {
            continue;
        }
        if let Some(j) = (0..n).filter(|j| !basis.contains(j)).find(|&j| dot(&inv[r], &col(j)).abs() > 1e-9) {
            let u = mat_vec(&inv, &col(j));
            pivot(&mut inv, &mut x, &u, r);
            basis[r] = j;
        }
    }

    // Phase 2: the real objective; artificials may not re-enter.
    let phase2_cost = |j: usize| if j >= n { 0.0 } else { costs[j] };
    run(&mut basis, &mut inv, &mut x, n, &col, &phase2_cost, false)?;

    // Re-solve the weights from the basis columns for precision.
    let real: Vec<usize> = (0..ROWS).filter(|&r| basis[r] < n).collect();
    let m = DMat4::from_cols_array_2d(&basis.map(col));
    if m.determinant().abs() > 1e-300 {
        let w = m.inverse() * DVec4::from_array(rhs);
        x = w.to_array();
    }
    let mut terms: Vec<(usize, f64)> =
        real.iter().map(|&r| (basis[r], x[r].max(0.0))).filter(|t| t.1 > 0.0).collect();
    let sum: f64 = terms.iter().map(|t| t.1).sum();
    if sum <= 0.0 {
        return Err(LpFailure::Infeasible);
    }
    terms.sort_by_key(|t| t.0);
    Ok(Solution { terms })
}

fn run(
    basis: &mut [usize; ROWS],
    inv: &mut [[f64; ROWS]; ROWS],
    x: &mut [f64; ROWS],
    n: usize,
    col: &impl Fn(usize) -> [f64; ROWS],
    cost: &impl Fn(usize) -> f64,
    phase1: bool,
) -> Result<(), LpFailure> {
    let mut degenerate_run = 0;
    for _ in 0..MAX_PIVOTS {
        // Duals y = c_B^T B^-1.
        let cb: [f64; ROWS] = basis.map(cost);
        let y: [f64; ROWS] = std::array::from_fn(|k| (0..ROWS).map(|r| cb[r] * inv[r][k]).sum());
        let bland = degenerate_run > 20;
        let mut entering = None;
        let mut best = -PIVOT_TOL;
        let candidates = if phase1 { n + ROWS } else { n };
        for j in 0..candidates {
            if basis.contains(&j) {
                continue;
            }
            let reduced = cost(j) - dot(&y, &col(j));
            if reduced < best {
                entering = Some(j);
                best = reduced;
                if bland {
                    break;
                }
            }
        }
        let Some(j) = entering else { return Ok(()) };
        let u = mat_vec(inv, &col(j));
        let mut leave = None;
        let mut theta = f64::INFINITY;
        for r in 0..ROWS {
            if u[r] > PIVOT_TOL {
                let t = x[r].max(0.0) / u[r];
                if t < theta || (t == theta && leave.is_some_and(|l: usize| basis[r] < basis[l])) {
                    theta = t;
                    leave = Some(r);
                }
            }
        }
        let Some(r) = leave else {
            return Err(LpFailure::Unbounded);
        };
        degenerate_run = if theta <= 0.0 { degenerate_run + 1 } else { 0 };
        pivot(inv, x, &u, r);
        basis[r] = j;
    }
    Err(LpFailure::Stalled)
}

fn pivot(inv: &mut [[f64; ROWS]; ROWS], x: &mut [f64; ROWS], u: &[f64; ROWS], r: usize) {
    let p = u[r];
    inv[r].iter_mut().for_each(|v| *v /= p);
    x[r] /= p;
    let pivot_row = inv[r];
    for i in 0..ROWS {
        if i != r && u[i] != 0.0 {
            let f = u[i];
            inv[i].iter_mut().zip(&pivot_row).for_each(|(v, pr)| *v -= f * pr);
            x[i] -= f * x[r];
        }
    }
}

fn dot(a: &[f64; ROWS], b: &[f64; ROWS]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

fn mat_vec(m: &[[f64; ROWS]; ROWS], v: &[f64; ROWS]) -> [f64; ROWS] {
    m.map(|row| dot(&row, v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn point_columns(points: &[[f64; 3]]) -> Vec<[f64; 4]> {
        points.iter().map(|p| [p[0], p[1], p[2], 1.0]).collect()
    }

    #[test]
    fn finds_a_containing_tetrahedron_with_exact_weights() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let points: Vec<[f64; 3]> = (0..500).map(|_| [rng.random(), rng.random(), rng.random()]).collect();
        let cols = point_columns(&points);
        for _ in 0..200 {
            let p = [rng.random_range(0.2..0.8), rng.random_range(0.2..0.8), rng.random_range(0.2..0.8)];
            let costs: Vec<f64> =
                points.iter().map(|q| (0..3).map(|k| (q[k] - p[k]).powi(2)).sum()).collect();
            let sol = solve(&cols, &costs, [p[0], p[1], p[2], 1.0]).unwrap();
            assert!(sol.terms.len() <= 4);
            let mut back = [0.0; 3];
            let mut sum = 0.0;
            for &(j, w) in &sol.terms {
                assert!(w >= 0.0);
                sum += w;
                for k in 0..3 {
                    back[k] += w * points[j][k];
                }
            }
            assert!((sum - 1.0).abs() < 1e-12);
            for k in 0..3 {
                assert!((back[k] - p[k]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn reports_points_outside_the_hull() {
        let cube: Vec<[f64; 3]> =
            (0..8).map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64]).collect();
        let cols = point_columns(&cube);
        let costs = vec![0.0; 8];
        assert_eq!(solve(&cols, &costs, [1.2, 0.5, 0.5, 1.0]).unwrap_err(), LpFailure::Infeasible);
        assert_eq!(solve(&cols, &costs, [-0.5, -0.5, -0.5, 1.0]).unwrap_err(), LpFailure::Infeasible);
        // A point on a face and a vertex are inside.
        assert!(solve(&cols, &costs, [1.0, 0.5, 0.5, 1.0]).is_ok());
        let vertex = solve(&cols, &costs, [1.0, 1.0, 1.0, 1.0]).unwrap();
        assert_eq!(vertex.terms, vec![(7, 1.0)]);
    }

    #[test]
    fn maximises_along_a_ray() {
        // max t s.t. sum w q = n + t d: the ray from the centre along +x leaves the cube at 0.5.
        let cube: Vec<[f64; 3]> =
            (0..8).map(|i| [(i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64]).collect();
        let mut cols = point_columns(&cube);
        cols.push([-1.0, 0.0, 0.0, 0.0]);
        let mut costs = vec![0.0; 8];
        costs.push(-1.0);
        let sol = solve(&cols, &costs, [0.5, 0.5, 0.5, 1.0]).unwrap();
        let t = sol.terms.iter().find(|t| t.0 == 8).unwrap().1;
        assert!((t - 0.5).abs() < 1e-12);
    }

    #[test]
    fn degenerate_inputs() {
        // All candidates coplanar: points in the plane are reachable, others not.
        let flat: Vec<[f64; 3]> = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]];
        let cols = point_columns(&flat);
        let costs = vec![1.0; 4];
        assert!(solve(&cols, &costs, [0.3, 0.3, 0.0, 1.0]).is_ok());
        assert_eq!(solve(&cols, &costs, [0.3, 0.3, 0.1, 1.0]).unwrap_err(), LpFailure::Infeasible);
        // Many duplicates of the same points.
        let dup: Vec<[f64; 4]> = cols.iter().cycle().take(64).copied().collect();
        assert!(solve(&dup, &vec![0.5; 64], [0.5, 0.5, 0.0, 1.0]).is_ok());
        assert_eq!(solve(&[], &[], [0.5, 0.5, 0.0, 1.0]).unwrap_err(), LpFailure::Infeasible);
    }
}
