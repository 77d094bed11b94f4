//! Candidate cells: a partition of the points' bounding box whose cells list every point that
//! can be the nearest in some octant of some query inside the cell.
//!
//! The cells split the box at the points' medians (along the cell's longest side) until a cell
//! holds at most `CELL_POINTS` points, so they are small where the points are dense. For a
//! cell and octant `o`, a *witness* is a point in octant `o` of every query in the cell (beyond
//! the cell's corner in direction `o`); for any query P in the cell it is at most `R_o` from P,
//! its distance to the cell's opposite corner, so P's nearest point in octant `o` is within
//! `R_o` of P, hence of the cell. A cell's list holds the points that can lie in some octant
//! `o` of some query in the cell within `R_o` of the cell, sorted by their distance to the
//! cell. A query scans it until the next point is farther from the cell than the query's best
//! in every witnessed octant: no later point can improve any. Octants with points but no
//! witness (at the border of the points' hull), and lists cut at `LIST_LENGTH` points before
//! the scan could stop, are finished by the k-d tree from the bests found so far.
//!
//! The witness of a cell is the best among its parent's candidates (the parent's own witnesses
//! are among them and remain witnesses of a smaller cell), so building needs no tree query.
//! Bounds are widened by a relative 1e-9 and distances to the cell rounded down, so that
//! rounding never drops the answer: the cells give exactly the k-d tree's results.

use glam::DVec3;

use super::{Aabb, box_dist2, select_median};

/// A cell holding at most this many points is not split.
const CELL_POINTS: usize = 2;
/// Split depth limit (the tree of a cell with duplicate points stops splitting here).
const CELL_DEPTH: usize = 48;
const LEAF: u8 = 3;
/// Splits above this depth build their halves in parallel.
const PARALLEL_DEPTH: usize = 4;
/// Points kept per cell list.
const LIST_LENGTH: usize = 256;

/// The cells of an [`super::OctantIndex`].
#[derive(Clone, Debug)]
pub(super) struct CandidateCells {
    bounds: Aabb,
    nodes: Vec<CellNode>,
    /// Per leaf, nine offsets into `entries`: octant `o`'s list is `entries[offsets[k + o]..
    /// offsets[k + o + 1]]`.
    offsets: Vec<u32>,
    entries: Vec<Candidate>,
}

/// An inner cell (`axis < 3`): children `first` (below `split`) and `first + 1`. A leaf
/// (`axis == LEAF`): its lists start at `offsets[first]`; the octants in `tree` are answered
/// by the k-d tree.
#[derive(Clone, Copy, Debug)]
struct CellNode {
    split: f64,
    first: u32,
    axis: u8,
    tree: u8,
    /// Octants with a witness: never empty for a query in the cell.
    witnessed: u8,
    /// Whether the list holds every candidate.
    complete: bool,
}

/// A point of a list (its position in the index's point order) and its squared distance to
/// the cell, rounded down.
#[derive(Clone, Copy, Debug)]
struct Candidate {
    point: u32,
    gap2: f32,
}

/// What a scan of a cell found: per octant the best squared distance and point (`u32::MAX`
/// for none), and the octants still to be asked of the tree.
pub(super) struct Scan {
    pub best: [f64; 8],
    pub point: [u32; 8],
    pub tree: u8,
}

impl CandidateCells {
    /// The cells over `points` (in the index's order), whose bounding box is `bounds`.
    pub(super) fn build(points: &[DVec3], bounds: Aabb) -> Self {
        let blank = CellNode { split: 0.0, first: 0, axis: LEAF, tree: 0, witnessed: 0, complete: true };
        let mut cells =
            CandidateCells { bounds, nodes: vec![blank], offsets: Vec::new(), entries: Vec::new() };
        let mut inside: Vec<u32> = (0..points.len() as u32).collect();
        let all = inside.clone();
        cells.build_node(points, 0, bounds, &mut inside, &all, 0);
        cells
    }

    fn build_node(
        &mut self,
        points: &[DVec3],
        node: usize,
        cell: Aabb,
        inside: &mut [u32],
        parent: &[u32],
        depth: usize,
    ) {
        let bound = Bounds::new(points, cell, parent);
        let kept: Vec<u32> = parent.iter().copied().filter(|&j| bound.keeps(points[j as usize])).collect();
        let split = (inside.len() > CELL_POINTS && depth < CELL_DEPTH)
            .then(|| median_split(points, cell, inside))
            .flatten();
        let Some((axis, split)) = split else {
            return self.leaf(points, node, &bound, &kept);
        };
        let below_count = partition_in_place(inside, |&i| points[i as usize][axis] < split);
        let first = self.nodes.len();
        self.nodes[node] =
            CellNode { split, first: first as u32, axis: axis as u8, tree: 0, witnessed: 0, complete: true };
        let blank = CellNode { split: 0.0, first: 0, axis: LEAF, tree: 0, witnessed: 0, complete: true };
        self.nodes.extend([blank, blank]);
        let (mut below, mut above) = (cell, cell);
        below.max[axis] = split;
        above.min[axis] = split;
        let (inside_below, inside_above) = inside.split_at_mut(below_count);
        if depth < PARALLEL_DEPTH {
            // The halves are independent: build them on two threads, then graft them here.
            let subtree = |cell: Aabb, inside: &mut [u32]| {
                let mut part = CandidateCells {
                    bounds: cell,
                    nodes: vec![blank],
                    offsets: Vec::new(),
                    entries: Vec::new(),
                };
                part.build_node(points, 0, cell, inside, &kept, depth + 1);
                part
            };
            let (a, b) = rayon::join(|| subtree(below, inside_below), || subtree(above, inside_above));
            self.graft(first, a);
            self.graft(first + 1, b);
        } else {
            self.build_node(points, first, below, inside_below, &kept, depth + 1);
            self.build_node(points, first + 1, above, inside_above, &kept, depth + 1);
        }
    }

    /// Moves the cells of `part` (rooted at its node 0) into this tree, its root at `slot`.
    fn graft(&mut self, slot: usize, part: CandidateCells) {
        // Part node k >= 1 lands at node_base + k.
        let node_base = self.nodes.len() as u32 - 1;
        let (offset_base, entry_base) = (self.offsets.len() as u32, self.entries.len() as u32);
        let moved: Vec<CellNode> = part
            .nodes
            .iter()
            .map(|n| CellNode { first: n.first + if n.axis == LEAF { offset_base } else { node_base }, ..*n })
            .collect();
        self.nodes[slot] = moved[0];
        self.nodes.extend_from_slice(&moved[1..]);
        self.offsets.extend(part.offsets.iter().map(|o| o + entry_base));
        self.entries.extend(part.entries);
    }

    fn leaf(&mut self, points: &[DVec3], node: usize, bound: &Bounds, kept: &[u32]) {
        let (mut tree, mut witnessed) = (0u8, 0u8);
        let mut list = Vec::new();
        for (o, r) in bound.r2.iter().enumerate() {
            witnessed |= (r.is_finite() as u8) << o;
        }
        for &j in kept {
            let q = points[j as usize];
            let gap = box_dist2(&bound.cell, q);
            let mut keep = false;
            for o in bound.possible(q) {
                if bound.r2[o].is_infinite() {
                    tree |= 1 << o;
                } else {
                    keep |= gap <= bound.r2[o];
                }
            }
            if keep {
                let f = gap as f32;
                // Rounded down: f > gap >= 0 here, so the next float below is one bit lower.
                let gap2 = if f as f64 > gap { f32::from_bits(f.to_bits() - 1) } else { f };
                list.push(Candidate { point: j, gap2 });
            }
        }
        list.sort_by(|a, b| a.gap2.total_cmp(&b.gap2));
        // A query rarely reads far into the list: past LIST_LENGTH points the tree takes over
        // (the scan reaching the end means "not proven"), which bounds the memory.
        let complete = list.len() <= LIST_LENGTH;
        list.truncate(LIST_LENGTH);
        let first = self.offsets.len() as u32;
        self.offsets.push(self.entries.len() as u32);
        self.entries.extend(list);
        self.offsets.push(self.entries.len() as u32);
        self.nodes[node] = CellNode { split: 0.0, first, axis: LEAF, tree, witnessed, complete };
    }

    /// The nearest point in each octant of `p` among the list of its cell, or `None` when `p`
    /// is outside the cells.
    #[inline]
    pub(super) fn scan(&self, points: &[DVec3], p: DVec3) -> Option<Scan> {
        if !(p.cmpge(self.bounds.min).all() && p.cmple(self.bounds.max).all()) {
            return None;
        }
        let mut node = self.nodes[0];
        while node.axis != LEAF {
            let up = (p[node.axis as usize] >= node.split) as u32;
            node = self.nodes[(node.first + up) as usize];
        }
        let list = &self.entries
            [self.offsets[node.first as usize] as usize..self.offsets[node.first as usize + 1] as usize];
        let mut best = [f64::INFINITY; 8];
        let mut point = [u32::MAX; 8];
        // Octants without a witness may stay empty: they do not hold the scan back.
        let open = node.witnessed;
        let mut worst = f64::INFINITY;
        let mut proven = false;
        // Points come nearest the cell first: once one is farther from the cell than every
        // octant's best is from P, so are all that follow. Checked once per block of eight.
        for block in list.chunks(8) {
            if block[0].gap2 as f64 > worst {
                proven = true;
                break;
            }
            for c in block {
                let q = points[c.point as usize];
                let o = super::octant_of(p, q);
                let d2 = p.distance_squared(q);
                if d2 < best[o] {
                    best[o] = d2;
                    point[o] = c.point;
                }
            }
            worst = (0..8).filter(|o| open >> o & 1 != 0).map(|o| best[o]).fold(0.0, f64::max);
        }
        let tree = if proven || node.complete { node.tree } else { 0xff };
        Some(Scan { best, point, tree })
    }
}

/// Per-octant bounds of a cell, from the best witness among the candidates of its parent (the
/// parent's witnesses are among them, and stay witnesses of a smaller cell).
struct Bounds {
    cell: Aabb,
    r2: [f64; 8],
    /// For each pair of `plus` and `minus` side masks (see `sides`), the largest bound over the
    /// octants they allow.
    reach: [f64; 64],
}

impl Bounds {
    fn new(points: &[DVec3], cell: Aabb, parent: &[u32]) -> Self {
        let mut r2 = [f64::INFINITY; 8];
        for &j in parent {
            let q = points[j as usize];
            let plus = q.cmpge(cell.max).bitmask() as usize;
            let minus = q.cmplt(cell.min).bitmask() as usize;
            if plus | minus == 7 {
                let far = corner(plus, cell.min, cell.max);
                r2[plus] = r2[plus].min(far.distance_squared(q));
            }
        }
        let r2 = r2.map(|r| r * (1.0 + 1e-9));
        let reach = std::array::from_fn(|k| {
            let (plus, minus) = (k & 7, k >> 3);
            (0..8).filter(|&o| allowed(o, plus, minus)).map(|o| r2[o]).fold(f64::NEG_INFINITY, f64::max)
        });
        Bounds { cell, r2, reach }
    }

    /// Per axis, whether `q` is at or above some query of the cell (`plus`) and below some
    /// (`minus`).
    fn sides(&self, q: DVec3) -> (usize, usize) {
        (q.cmpge(self.cell.min).bitmask() as usize, q.cmplt(self.cell.max).bitmask() as usize)
    }

    /// The octants `q` lies in for some query in the cell.
    fn possible(&self, q: DVec3) -> impl Iterator<Item = usize> + use<> {
        let (plus, minus) = self.sides(q);
        (0..8).filter(move |&o| allowed(o, plus, minus))
    }

    /// Whether `q` can be the answer of some octant for some query in the cell (an octant
    /// without a witness keeps every point it can hold).
    fn keeps(&self, q: DVec3) -> bool {
        let (plus, minus) = self.sides(q);
        box_dist2(&self.cell, q) <= self.reach[plus | minus << 3]
    }
}

/// Whether octant `o` is allowed by the side masks of [`Bounds::sides`].
fn allowed(o: usize, plus: usize, minus: usize) -> bool {
    (o & !plus) == 0 && (!o & 7 & !minus) == 0
}

/// The corner of a box in octant direction `o`: `plus` on the octant's `+` axes, `minus` on
/// the others.
fn corner(o: usize, plus: DVec3, minus: DVec3) -> DVec3 {
    DVec3::new(
        if o & 1 != 0 { plus.x } else { minus.x },
        if o & 2 != 0 { plus.y } else { minus.y },
        if o & 4 != 0 { plus.z } else { minus.z },
    )
}

/// The median of `inside` along the cell's longest side, when it splits the cell.
fn median_split(points: &[DVec3], cell: Aabb, inside: &mut [u32]) -> Option<(usize, f64)> {
    let (axis, split) = select_median(points, inside, cell.max - cell.min);
    (split > cell.min[axis] && split < cell.max[axis]).then_some((axis, split))
}

/// Moves the items satisfying `below` to the front; returns how many there are.
fn partition_in_place<T>(items: &mut [T], below: impl Fn(&T) -> bool) -> usize {
    let mut n = 0;
    for i in 0..items.len() {
        if below(&items[i]) {
            items.swap(n, i);
            n += 1;
        }
    }
    n
}
