//! Spatial index of base colours: the nearest point in each of the 8 octants around a query,
//! and the k nearest points.
//!
//! A k-d tree over the points (median splits on the widest axis, leaves of up to
//! [`LEAF_SIZE`] points) whose nodes keep their bounding boxes. One traversal serves all eight
//! octants at once: for a box and a query P, the squared distance from P to the part of the box
//! inside octant `o` is a sum of three per-axis terms (0 when the box reaches P's plane on the
//! octant's side, the gap otherwise), so a node is entered only while some octant could still
//! find a nearer point in it. Octant `o` has bit 0 set for `x >= P.x`, bit 1 for `y >= P.y`,
//! bit 2 for `z >= P.z` (the paper's `+` is "coordinate at least P's").
//!
//! On [`OctantIndex::prepare`] the index also builds candidate cells (module `cells`): a
//! partition of the points' box whose cells list every point that can answer a query inside
//! them, nearest the cell first. A query then scans one short list instead of walking the
//! tree, two to three times as fast; the cells take about 0.4 s to build on two cores for the
//! default base (16 MB), which pays only over long batches, so no query builds them. Both
//! give the same answers as a scan of every point (tested against brute force, also on cell
//! borders).
//!
//! The index keeps its points in its own (tree) order; [`OctantIndex::octant_nearest_positions`]
//! answers with positions in that order, so that a caller keeping per-point data in the same
//! order ([`OctantIndex::original_index`]) saves a dependent read per answer.

use glam::DVec3;

mod cells;
use cells::CandidateCells;

/// Points per leaf.
pub const LEAF_SIZE: usize = 64;

/// The nearest point found in one octant: its index and squared distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctantHit {
    /// Index of the point in the order the index was built from.
    pub index: u32,
    /// Squared Euclidean distance to the query.
    pub dist2: f64,
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug)]
struct Aabb {
    min: DVec3,
    max: DVec3,
}

/// A reference to a child: an inner node (`index`) or, with [`LEAF_BIT`] set, a leaf.
type ChildRef = u32;
const LEAF_BIT: u32 = 1 << 31;

/// An inner node keeps its children's boxes, so that a child is tested without loading it.
#[derive(Clone, Debug)]
struct Node {
    boxes: [Aabb; 2],
    children: [ChildRef; 2],
    /// The split axis and coordinate (left child below, right child at or above).
    axis: u8,
    split: f64,
}

/// A leaf: the range `[start, end)` of the tree-ordered points, and their box.
#[derive(Clone, Debug)]
struct Leaf {
    bounds: Aabb,
    start: u32,
    end: u32,
}

/// A k-d tree answering octant-nearest and k-nearest queries.
#[derive(Clone, Debug)]
pub struct OctantIndex {
    nodes: Vec<Node>,
    leaves: Vec<Leaf>,
    root: ChildRef,
    bounds: Aabb,
    /// The points in tree order (their *positions*); queries work on positions and map them
    /// to original indices last.
    points: Vec<DVec3>,
    /// The original index of the point at each position.
    order: Vec<u32>,
    seeds: Option<SeedGrid>,
    /// The candidate cells, once [`OctantIndex::prepare`] built them (`None` inside for an
    /// index too small to need them).
    cells: std::sync::OnceLock<Option<CandidateCells>>,
}

/// Starting bounds for octant queries: a regular grid of cells over the points' bounding box,
/// each holding, per octant, a point that lies in that octant of *every* point of the cell (the
/// octant-nearest point of the cell's corner in that direction). Its distance bounds the
/// query's answer from the start, so the traversal prunes from its first node.
#[derive(Clone, Debug)]
struct SeedGrid {
    min: DVec3,
    inv_cell: DVec3,
    cells: usize,
    seeds: Vec<[u32; 8]>,
}

/// Cells per axis of the seed grid.
const SEED_CELLS: usize = 16;

/// The octant of `q` relative to `p`.
pub fn octant_of(p: DVec3, q: DVec3) -> usize {
    (q.x >= p.x) as usize | ((q.y >= p.y) as usize) << 1 | ((q.z >= p.z) as usize) << 2
}

impl OctantIndex {
    /// Builds the tree over `points` (which must be finite).
    pub fn new(points: Vec<DVec3>) -> Self {
        Self::with_leaf_size(points, LEAF_SIZE)
    }

    /// Builds the tree over `points` with leaves of up to `leaf_size` points (at least 1):
    /// [`LEAF_SIZE`] suits the octant queries, smaller leaves the radius queries
    /// ([`OctantIndex::within`]), which scan fewer points outside the radius.
    pub fn with_leaf_size(points: Vec<DVec3>, leaf_size: usize) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut tree = Tree { nodes: Vec::new(), leaves: Vec::new(), leaf_size: leaf_size.max(1) };
        let (root, bounds) = if points.is_empty() {
            (LEAF_BIT, Aabb { min: DVec3::ZERO, max: DVec3::ZERO })
        } else {
            tree.build(&points, &mut order, 0, points.len())
        };
        // Store the points in tree order so that a leaf's points are contiguous in memory.
        let sorted = order.iter().map(|&i| points[i as usize]).collect();
        let Tree { nodes, leaves, .. } = tree;
        let mut index = OctantIndex {
            nodes,
            leaves,
            root,
            bounds,
            points: sorted,
            order,
            seeds: None,
            cells: std::sync::OnceLock::new(),
        };
        if index.len() > 4 * LEAF_SIZE {
            index.seeds = Some(index.seed_grid());
        }
        index
    }

    fn seed_grid(&self) -> SeedGrid {
        let root = self.bounds;
        let n = SEED_CELLS;
        let extent = (root.max - root.min).max(DVec3::splat(1e-12));
        let cell = extent / n as f64;
        let mut seeds = vec![[u32::MAX; 8]; n * n * n];
        for i in 0..=n {
            for j in 0..=n {
                for k in 0..=n {
                    let corner = root.min + cell * DVec3::new(i as f64, j as f64, k as f64);
                    let hits = self.tree_octant_nearest(corner);
                    for (o, hit) in hits.iter().enumerate() {
                        let c = [i, j, k];
                        // The cell whose corner in direction `o` is this grid vertex.
                        let cell_of = |a: usize| c[a].checked_sub(o >> a & 1).filter(|&v| v < n);
                        if let (Some(x), Some(y), Some(z), Some(h)) =
                            (cell_of(0), cell_of(1), cell_of(2), hit)
                        {
                            seeds[(z * n + y) * n + x][o] = h.index;
                        }
                    }
                }
            }
        }
        SeedGrid { min: root.min, inv_cell: DVec3::ONE / cell, cells: n, seeds }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the index holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The nearest point in each octant around `p`; `None` for an empty octant.
    pub fn octant_nearest(&self, p: DVec3) -> [Option<OctantHit>; 8] {
        self.octant_nearest_positions(p)
            .map(|h| h.map(|h| OctantHit { index: self.order[h.index as usize], ..h }))
    }

    /// As [`OctantIndex::octant_nearest`], with each hit's `index` the point's *position*: the
    /// index stores its points in its own order, and [`OctantIndex::original_index`] maps a
    /// position back. A caller that keeps per-point data in position order reads it without
    /// that extra indirection.
    pub fn octant_nearest_positions(&self, p: DVec3) -> [Option<OctantHit>; 8] {
        if let Some(scan) = self.cells.get().and_then(Option::as_ref).and_then(|c| c.scan(&self.points, p)) {
            if scan.tree == 0 {
                return hits(&scan.best, &scan.point);
            }
            return self.search_tree(p, scan.best, scan.point);
        }
        self.tree_octant_nearest(p)
    }

    /// The original index (in the order the index was built from) of the point at `position`.
    pub fn original_index(&self, position: u32) -> u32 {
        self.order[position as usize]
    }

    /// Builds the candidate cells, if they are not built yet: for callers that know a long
    /// batch follows (and benchmarks). Other threads go on with the tree meanwhile.
    pub fn prepare(&self) {
        self.cells.get_or_init(|| {
            (self.len() > 4 * LEAF_SIZE).then(|| CandidateCells::build(&self.points, self.bounds))
        });
    }

    fn tree_octant_nearest(&self, p: DVec3) -> [Option<OctantHit>; 8] {
        self.search_tree(p, [f64::INFINITY; 8], [u32::MAX; 8])
    }

    /// The tree search from bests already known (`index` holds positions).
    fn search_tree(&self, p: DVec3, mut best: [f64; 8], mut index: [u32; 8]) -> [Option<OctantHit>; 8] {
        if let Some(grid) = &self.seeds {
            let c = ((p - grid.min) * grid.inv_cell).floor();
            let at = |v: f64| (v.max(0.0) as usize).min(grid.cells - 1);
            let cell = &grid.seeds[(at(c.z) * grid.cells + at(c.y)) * grid.cells + at(c.x)];
            for (o, &i) in cell.iter().enumerate() {
                // Rounding at cell borders (and queries outside the grid) can put a seed in
                // another octant of P: such seeds are skipped, never trusted.
                if i != u32::MAX && octant_of(p, self.points[i as usize]) == o {
                    let d2 = p.distance_squared(self.points[i as usize]);
                    if d2 < best[o] {
                        best[o] = d2;
                        index[o] = i;
                    }
                }
            }
        }
        if self.points.is_empty() || !could_improve(&self.bounds, p, &best) {
            return hits(&best, &index);
        }
        let mut stack = [0u32; 64];
        stack[0] = self.root;
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let child = stack[top];
            if child & LEAF_BIT != 0 {
                let leaf = &self.leaves[(child & !LEAF_BIT) as usize];
                // Bests may have shrunk since the leaf was pushed.
                if !could_improve(&leaf.bounds, p, &best) {
                    continue;
                }
                let (start, end) = (leaf.start as usize, leaf.end as usize);
                for (k, q) in self.points[start..end].iter().enumerate() {
                    let o = octant_of(p, *q);
                    let d2 = p.distance_squared(*q);
                    if d2 < best[o] {
                        best[o] = d2;
                        index[o] = (start + k) as u32;
                    }
                }
                continue;
            }
            let node = &self.nodes[child as usize];
            // Push the far child first so that the child on P's side is visited first.
            let near = (p[node.axis as usize] >= node.split) as usize;
            for side in [1 - near, near] {
                if could_improve(&node.boxes[side], p, &best) {
                    stack[top] = node.children[side];
                    top += 1;
                }
            }
        }
        hits(&best, &index)
    }

    /// The `k` nearest points to `p`, nearest first, as (index, squared distance).
    pub fn nearest(&self, p: DVec3, k: usize) -> Vec<(u32, f64)> {
        let mut found: Vec<(u32, f64)> = Vec::with_capacity(k + 1);
        if k == 0 || self.points.is_empty() {
            return found;
        }
        let worst = |f: &Vec<(u32, f64)>| {
            if f.len() < k { f64::INFINITY } else { f[f.len() - 1].1 }
        };
        let mut stack = vec![self.root];
        while let Some(child) = stack.pop() {
            if child & LEAF_BIT != 0 {
                let leaf = &self.leaves[(child & !LEAF_BIT) as usize];
                if box_dist2(&leaf.bounds, p) >= worst(&found) {
                    continue;
                }
                for j in leaf.start..leaf.end {
                    let d2 = p.distance_squared(self.points[j as usize]);
                    if d2 < worst(&found) {
                        let at = found.partition_point(|e| e.1 <= d2);
                        found.insert(at, (self.order[j as usize], d2));
                        found.truncate(k);
                    }
                }
                continue;
            }
            let node = &self.nodes[child as usize];
            let d = node.boxes.map(|b| box_dist2(&b, p));
            let order = if d[0] <= d[1] { [1, 0] } else { [0, 1] };
            for side in order {
                if d[side] < worst(&found) {
                    stack.push(node.children[side]);
                }
            }
        }
        found
    }
}

impl OctantIndex {
    /// Appends to `out` every point closer to `p` than `sqrt(r2)` (squared distance below
    /// `r2`), as (position, squared distance), in no particular order: positions are the
    /// index's own order ([`OctantIndex::original_index`] maps them back), in which nearby
    /// points lie together, so a caller's data kept in that order is read with few misses.
    pub fn within(&self, p: DVec3, r2: f64, out: &mut Vec<(u32, f64)>) {
        if self.points.is_empty()
            || box_dist2(&self.bounds, p).partial_cmp(&r2) != Some(std::cmp::Ordering::Less)
        {
            return;
        }
        let mut stack = [0u32; 64];
        stack[0] = self.root;
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let child = stack[top];
            if child & LEAF_BIT != 0 {
                self.scan_leaf(&self.leaves[(child & !LEAF_BIT) as usize], p, r2, out);
                continue;
            }
            let node = &self.nodes[child as usize];
            for side in 0..2 {
                if box_dist2(&node.boxes[side], p) < r2 {
                    stack[top] = node.children[side];
                    top += 1;
                }
            }
        }
    }
}

impl OctantIndex {
    /// Appends the points of `leaf` whose squared distance to `p` is below `r2` to `out`, as
    /// (position, squared distance). Without branches: every point is written and the length
    /// advances only past those inside, since whether a point near the radius is inside is
    /// as good as random to a branch predictor.
    #[inline(always)]
    fn scan_leaf(&self, leaf: &Leaf, p: DVec3, r2: f64, out: &mut Vec<(u32, f64)>) {
        let (start, end) = (leaf.start as usize, leaf.end as usize);
        let mut len = out.len();
        out.resize(len + (end - start), (0, 0.0));
        for (j, q) in (start..end).zip(&self.points[start..end]) {
            let d2 = p.distance_squared(*q);
            out[len] = (j as u32, d2);
            len += (d2 < r2) as usize;
        }
        out.truncate(len);
    }

    /// The squared distance `d_k^2` from `p` to its `k`-th nearest point (the farthest, if
    /// there are fewer), and every point whose squared distance is below `factor d_k^2`
    /// (`factor >= 1`), appended to `out` as (position, squared distance) in no particular
    /// order: what [`OctantIndex::nearest`] and then [`OctantIndex::within`] find, in one
    /// traversal. It prunes at `factor` times the `k`-th distance found so far, which only
    /// shrinks, so no point of the final set is missed. `top` is left holding the `k` smallest
    /// squared distances, ascending.
    pub fn within_factor_of_kth(
        &self,
        p: DVec3,
        k: usize,
        factor: f64,
        out: &mut Vec<(u32, f64)>,
        top: &mut Vec<f64>,
    ) -> f64 {
        let start = out.len();
        let k = k.clamp(1, self.points.len().max(1));
        top.clear();
        if self.points.is_empty() {
            return 0.0;
        }
        let mut limit = f64::INFINITY;
        let mut stack = [0u32; 64];
        stack[0] = self.root;
        let mut size = 1;
        while size > 0 {
            size -= 1;
            let child = stack[size];
            if child & LEAF_BIT != 0 {
                let leaf = &self.leaves[(child & !LEAF_BIT) as usize];
                if box_dist2(&leaf.bounds, p) >= limit {
                    continue;
                }
                let from = out.len();
                self.scan_leaf(leaf, p, limit, out);
                for &(_, d2) in &out[from..] {
                    insert_smallest(top, k, d2);
                }
                if top.len() == k {
                    limit = factor * top[k - 1];
                }
                continue;
            }
            let node = &self.nodes[child as usize];
            let d = node.boxes.map(|b| box_dist2(&b, p));
            // The nearer child on top of the stack, so that the k-th distance shrinks early.
            let order = if d[0] <= d[1] { [1, 0] } else { [0, 1] };
            for side in order {
                if d[side] < limit {
                    stack[size] = node.children[side];
                    size += 1;
                }
            }
        }
        let kth = top.last().copied().unwrap_or(0.0);
        let bound = factor * kth;
        // Without branches, as in a leaf.
        let mut keep = start;
        for i in start..out.len() {
            out[keep] = out[i];
            keep += (out[i].1 < bound) as usize;
        }
        out.truncate(keep);
        kth
    }
}

/// The nearest point in each octant by scanning every point: the reference for tests and
/// benchmarks.
pub fn octant_nearest_brute_force(points: &[DVec3], p: DVec3) -> [Option<OctantHit>; 8] {
    let mut best: [Option<OctantHit>; 8] = [None; 8];
    for (i, &q) in points.iter().enumerate() {
        let o = octant_of(p, q);
        let d2 = p.distance_squared(q);
        if best[o].is_none_or(|b| d2 < b.dist2) {
            best[o] = Some(OctantHit { index: i as u32, dist2: d2 });
        }
    }
    best
}

struct Tree {
    nodes: Vec<Node>,
    leaves: Vec<Leaf>,
    leaf_size: usize,
}

impl Tree {
    /// Builds the subtree over `order[start..end]`; returns its reference and box.
    fn build(&mut self, points: &[DVec3], order: &mut [u32], start: usize, end: usize) -> (ChildRef, Aabb) {
        let slice = &mut order[start..end];
        let (mut min, mut max) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for &i in slice.iter() {
            min = min.min(points[i as usize]);
            max = max.max(points[i as usize]);
        }
        let bounds = Aabb { min, max };
        if end - start <= self.leaf_size {
            self.leaves.push(Leaf { bounds, start: start as u32, end: end as u32 });
            return ((self.leaves.len() - 1) as u32 | LEAF_BIT, bounds);
        }
        let mid = slice.len() / 2;
        let (axis, split) = select_median(points, slice, max - min);
        let id = self.nodes.len();
        self.nodes.push(Node { boxes: [bounds; 2], children: [0; 2], axis: axis as u8, split });
        let (left, left_box) = self.build(points, order, start, start + mid);
        let (right, right_box) = self.build(points, order, start + mid, end);
        self.nodes[id] =
            Node { boxes: [left_box, right_box], children: [left, right], axis: axis as u8, split };
        (id as u32, bounds)
    }
}

/// Per octant, the point found (`u32::MAX` for none) and its squared distance, as hits.
fn hits(best: &[f64; 8], index: &[u32; 8]) -> [Option<OctantHit>; 8] {
    std::array::from_fn(|o| (index[o] != u32::MAX).then(|| OctantHit { index: index[o], dist2: best[o] }))
}

/// Reorders `ids` so that `ids[len / 2]` is their median along the widest axis of `extent`;
/// returns that axis and the median's coordinate.
fn select_median(points: &[DVec3], ids: &mut [u32], extent: DVec3) -> (usize, f64) {
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = ids.len() / 2;
    ids.select_nth_unstable_by(mid, |&a, &b| points[a as usize][axis].total_cmp(&points[b as usize][axis]));
    (axis, points[ids[mid] as usize][axis])
}

fn box_dist2(node: &Aabb, p: DVec3) -> f64 {
    let d = (node.min - p).max(p - node.max).max(DVec3::ZERO);
    d.length_squared()
}

/// Whether some octant could find a point nearer than its best so far inside `node`.
#[inline(always)]
fn could_improve(node: &Aabb, p: DVec3, best: &[f64; 8]) -> bool {
    // Per axis: the squared gap to the part of the box on the `+` side (coordinate >= p) and on
    // the `-` side, or infinity when the box has no part on that side.
    let lo = node.min - p;
    let hi = p - node.max;
    let gap = |g: f64| {
        let g = g.max(0.0);
        g * g
    };
    let side = |empty: bool, g: f64| if empty { f64::INFINITY } else { gap(g) };
    let px = side(hi.x > 0.0, lo.x);
    let mx = side(lo.x >= 0.0, hi.x);
    let py = side(hi.y > 0.0, lo.y);
    let my = side(lo.y >= 0.0, hi.y);
    let pz = side(hi.z > 0.0, lo.z);
    let mz = side(lo.z >= 0.0, hi.z);
    let (mm, pm, mp, pp) = (mx + my, px + my, mx + py, px + py);
    (mm + mz < best[0])
        | (pm + mz < best[1])
        | (mp + mz < best[2])
        | (pp + mz < best[3])
        | (mm + pz < best[4])
        | (pm + pz < best[5])
        | (mp + pz < best[6])
        | (pp + pz < best[7])
}

/// Keeps in `top` the `k` (at least 1) smallest squared distances seen so far, ascending:
/// `d2` goes in if it is among them, after any equal ones (as a `partition_point` on `<=`
/// would put it), by insertion in place, without the calls of `Vec::insert`.
#[inline]
pub(crate) fn insert_smallest(top: &mut Vec<f64>, k: usize, d2: f64) {
    if top.len() == k {
        if d2 >= top[k - 1] {
            return;
        }
        top.pop();
    }
    top.push(d2);
    let mut at = top.len() - 1;
    while at > 0 && top[at - 1] > d2 {
        top[at] = top[at - 1];
        at -= 1;
    }
    top[at] = d2;
}
#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn random_points(n: usize, seed: u64) -> Vec<DVec3> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        // Clustered like real colours: most points near a curved sheet, some spread out.
        (0..n)
            .map(|_| {
                let t: f64 = rng.random();
                let u: f64 = rng.random();
                DVec3::new(t, t * t * 0.8 + 0.1 * u, rng.random::<f64>() * 0.3 + 0.5 * u)
            })
            .collect()
    }

    fn assert_same(index: &OctantIndex, points: &[DVec3], p: DVec3) {
        let fast = index.octant_nearest(p);
        let slow = octant_nearest_brute_force(points, p);
        for o in 0..8 {
            match (fast[o], slow[o]) {
                (None, None) => {}
                (Some(a), Some(b)) => {
                    assert_eq!(a.dist2, b.dist2, "octant {o} at {p}");
                    assert_eq!(octant_of(p, points[a.index as usize]), o);
                }
                other => panic!("octant {o} at {p}: {other:?}"),
            }
        }
    }

    #[test]
    fn octant_nearest_equals_brute_force() {
        let points = random_points(5000, 1);
        // The tree alone, then the candidate cells.
        for prepared in [false, true] {
            let index = OctantIndex::new(points.clone());
            if prepared {
                index.prepare();
                assert!(index.cells.get().is_some_and(Option::is_some));
            }
            let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
            for _ in 0..10_000 {
                let p = DVec3::new(
                    rng.random_range(-0.1..1.1),
                    rng.random_range(-0.1..1.1),
                    rng.random_range(-0.1..1.1),
                );
                assert_same(&index, &points, p);
            }
        }
    }

    #[test]
    fn queries_never_build_the_cells() {
        let points = random_points(2000, 6);
        let index = OctantIndex::new(points.clone());
        for k in 0..10_000 {
            index.octant_nearest(points[k % points.len()] * 0.99);
        }
        assert!(index.cells.get().is_none());
        index.prepare();
        assert!(index.cells.get().is_some_and(Option::is_some));
    }

    #[test]
    fn queries_on_cell_borders() {
        // Cells split at the points' coordinates: queries made of those coordinates sit on
        // the borders of cells, where a query belongs to the upper cell.
        let points = random_points(3000, 7);
        let index = OctantIndex::new(points.clone());
        index.prepare();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(8);
        for _ in 0..5000 {
            let pick = |rng: &mut rand_pcg::Pcg64| points[rng.random_range(0..points.len())];
            let p = DVec3::new(pick(&mut rng).x, pick(&mut rng).y, pick(&mut rng).z);
            assert_same(&index, &points, p);
        }
    }

    #[test]
    fn queries_on_base_points_and_duplicates() {
        let mut points = random_points(300, 3);
        points.extend_from_slice(&points.clone()[..50]);
        let index = OctantIndex::new(points.clone());
        index.prepare();
        for &p in &points[..100] {
            let fast = index.octant_nearest(p);
            let slow = octant_nearest_brute_force(&points, p);
            // A point at P itself falls in the all-plus octant (G) at distance 0.
            assert_eq!(fast[7].unwrap().dist2, 0.0);
            for o in 0..8 {
                assert_eq!(fast[o].map(|h| h.dist2), slow[o].map(|h| h.dist2));
            }
        }
    }

    #[test]
    fn k_nearest_equals_sorting() {
        let points = random_points(2000, 4);
        let index = OctantIndex::new(points.clone());
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        for _ in 0..200 {
            let p = DVec3::new(rng.random(), rng.random(), rng.random());
            let got = index.nearest(p, 17);
            let mut all: Vec<f64> = points.iter().map(|q| p.distance_squared(*q)).collect();
            all.sort_by(f64::total_cmp);
            let d: Vec<f64> = got.iter().map(|e| e.1).collect();
            assert_eq!(d, all[..17]);
        }
    }

    #[test]
    fn points_within_a_radius_equal_a_scan() {
        let points = random_points(3000, 9);
        let index = OctantIndex::new(points.clone());
        let mut rng = rand_pcg::Pcg64::seed_from_u64(10);
        for _ in 0..300 {
            let p = DVec3::new(rng.random(), rng.random(), rng.random());
            let r2 = rng.random_range(0.0..0.05);
            let mut got = Vec::new();
            index.within(p, r2, &mut got);
            got.iter_mut().for_each(|e| e.0 = index.original_index(e.0));
            got.sort_by_key(|e| e.0);
            let want: Vec<(u32, f64)> = points
                .iter()
                .enumerate()
                .map(|(i, q)| (i as u32, p.distance_squared(*q)))
                .filter(|e| e.1 < r2)
                .collect();
            assert_eq!(got, want);
        }
        let mut none = Vec::new();
        index.within(DVec3::splat(9.0), 0.01, &mut none);
        assert!(none.is_empty());
    }

    #[test]
    fn points_within_a_factor_of_the_kth_equal_nearest_then_within() {
        let points = random_points(3000, 11);
        let index = OctantIndex::new(points.clone());
        let mut rng = rand_pcg::Pcg64::seed_from_u64(12);
        for _ in 0..300 {
            let p = DVec3::new(rng.random_range(-0.2..1.2), rng.random(), rng.random());
            let k = rng.random_range(1..40);
            let factor = rng.random_range(1.0..6.0);
            let kth = index.nearest(p, k).last().unwrap().1;
            let (mut want, mut got, mut top) = (Vec::new(), vec![(7, 0.5)], Vec::new());
            index.within(p, factor * kth, &mut want);
            assert_eq!(index.within_factor_of_kth(p, k, factor, &mut got, &mut top), kth);
            assert_eq!(top, index.nearest(p, k).iter().map(|e| e.1).collect::<Vec<_>>());
            assert_eq!(got.remove(0), (7, 0.5));
            got.sort_by_key(|e| e.0);
            want.sort_by_key(|e| e.0);
            assert_eq!(got, want);
        }
        // Fewer points than k: the farthest.
        let few = OctantIndex::new(points[..5].to_vec());
        let mut got = Vec::new();
        let far = points[..5].iter().map(|q| q.distance_squared(DVec3::ZERO)).fold(0.0, f64::max);
        assert_eq!(few.within_factor_of_kth(DVec3::ZERO, 9, 2.0, &mut got, &mut Vec::new()), far);
        assert_eq!(got.len(), 5);
    }

    #[test]
    fn empty_and_tiny_indexes() {
        assert!(OctantIndex::new(vec![]).octant_nearest(DVec3::ZERO).iter().all(Option::is_none));
        let one = OctantIndex::new(vec![DVec3::ONE]);
        let hits = one.octant_nearest(DVec3::ZERO);
        assert_eq!(hits.iter().filter(|h| h.is_some()).count(), 1);
        assert!(hits[7].is_some());
        assert_eq!(one.nearest(DVec3::ZERO, 5).len(), 1);
    }
}
