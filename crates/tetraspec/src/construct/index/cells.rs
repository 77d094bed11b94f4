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
//! in every witnessed octant: no later point can improve any. An octant with points but no
//! witness (at the border of the points' hull) bounds nothing, so the list holds every point
//! it can hold, first and always scanned, when they are at most `UNBOUNDED_POINTS`; larger
//! such octants, and lists cut at `LIST_LENGTH` points before the scan could stop, are
//! finished by the k-d tree from the bests found so far (0.7% of queries on the default base).
//!
//! The layout serves the scan, which is bound by memory: a leaf node holds where its list
//! starts and how many blocks of `BLOCK` points it has; a list stores only the points'
//! positions (16 bits each when the index has at most 65,536 points), and one distance per
//! block, that of its first point, for the stop test.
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
/// The `axis` of a leaf whose list holds every candidate, and of one whose list was cut at
/// [`LIST_LENGTH`].
const LEAF: u8 = 3;
const CUT_LEAF: u8 = 4;
/// Splits above this depth build their halves in parallel.
const PARALLEL_DEPTH: usize = 4;
/// An octant without a witness is scanned from the cell's list when it can hold at most this
/// many points, else left to the tree.
const UNBOUNDED_POINTS: usize = 128;
/// Points kept per cell list.
const LIST_LENGTH: usize = 384;

/// The cells of an [`super::OctantIndex`].
#[derive(Clone, Debug)]
pub(super) struct CandidateCells {
    bounds: Aabb,
    nodes: Vec<CellNode>,
    /// The lists' points (positions in the index's order), in blocks of [`BLOCK`]: every list
    /// is padded to whole blocks by repeating its last point (scanning a point twice changes
    /// nothing).
    entries: Entries,
    /// Per block of `entries`, the squared distance of its first point to the cell, rounded
    /// down: all the scan needs to know when to stop, in an eighth of the memory.
    block_gaps: Vec<f32>,
}

/// [`CandidateCells`] while they are built, lists in 32 bits: subtrees built apart are
/// grafted into their parent's.
struct Builder {
    nodes: Vec<CellNode>,
    entries: Vec<u32>,
    block_gaps: Vec<f32>,
}

/// Points per block of a list: the scan tests whether it may stop once per block.
const BLOCK: usize = 8;
const _: () = assert!(LIST_LENGTH.div_ceil(BLOCK) <= u8::MAX as usize);

/// An inner cell (`axis < 3`): children `first` (below `split`) and `first + 1`. A leaf
/// (`axis` [`LEAF`] or [`CUT_LEAF`]): its list is the `blocks` blocks from block `first`; the
/// octants in `tree` are answered by the k-d tree. Everything a query needs to find its list
/// is in the node, so that finding it costs no further dependent read.
#[derive(Clone, Copy, Debug)]
struct CellNode {
    split: f64,
    first: u32,
    axis: u8,
    tree: u8,
    /// Octants with a witness: never empty for a query in the cell.
    witnessed: u8,
    blocks: u8,
}

const BLANK: CellNode = CellNode { split: 0.0, first: 0, axis: LEAF, tree: 0, witnessed: 0, blocks: 0 };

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
        let mut built = Builder::new();
        let mut inside: Vec<u32> = (0..points.len() as u32).collect();
        let all = inside.clone();
        built.build_node(points, 0, bounds, &mut inside, &all, 0);
        let Builder { nodes, entries, block_gaps } = built;
        CandidateCells { bounds, nodes, entries: Entries::new(entries, points.len()), block_gaps }
    }
}

impl Builder {
    fn new() -> Self {
        Builder { nodes: vec![BLANK], entries: Vec::new(), block_gaps: Vec::new() }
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
        let below_count = itertools::partition(inside.iter_mut(), |&i| points[i as usize][axis] < split);
        let first = self.nodes.len();
        self.nodes[node] =
            CellNode { split, first: first as u32, axis: axis as u8, tree: 0, witnessed: 0, blocks: 0 };
        self.nodes.extend([BLANK, BLANK]);
        let (mut below, mut above) = (cell, cell);
        below.max[axis] = split;
        above.min[axis] = split;
        let (inside_below, inside_above) = inside.split_at_mut(below_count);
        if depth < PARALLEL_DEPTH {
            // The halves are independent: build them on two threads, then graft them here.
            let subtree = |cell: Aabb, inside: &mut [u32]| {
                let mut part = Builder::new();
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
    fn graft(&mut self, slot: usize, part: Builder) {
        // Part node k >= 1 lands at node_base + k.
        let node_base = self.nodes.len() as u32 - 1;
        let block_base = (self.entries.len() / BLOCK) as u32;
        let moved: Vec<CellNode> = part
            .nodes
            .iter()
            .map(|n| CellNode { first: n.first + if n.axis >= LEAF { block_base } else { node_base }, ..*n })
            .collect();
        self.nodes[slot] = moved[0];
        self.nodes.extend_from_slice(&moved[1..]);
        self.entries.extend(part.entries);
        self.block_gaps.extend(part.block_gaps);
    }

    fn leaf(&mut self, points: &[DVec3], node: usize, bound: &Bounds, kept: &[u32]) {
        let mut witnessed = 0u8;
        for (o, r) in bound.r2.iter().enumerate() {
            witnessed |= (r.is_finite() as u8) << o;
        }
        // An octant without a witness bounds nothing, so every ancestor kept all the points it
        // can hold: at the hull's border they are few, and scanning them all answers it.
        let mut unbounded = [0usize; 8];
        for &j in kept {
            for o in bound.possible(points[j as usize]).filter(|&o| bound.r2[o].is_infinite()) {
                unbounded[o] += 1;
            }
        }
        let mut tree = 0u8;
        for (o, &n) in unbounded.iter().enumerate() {
            tree |= ((n > UNBOUNDED_POINTS) as u8) << o;
        }
        let mut list = Vec::new();
        for &j in kept {
            let q = points[j as usize];
            let gap = box_dist2(&bound.cell, q);
            let (mut keep, mut always) = (false, false);
            for o in bound.possible(q) {
                if bound.r2[o].is_infinite() {
                    always |= tree >> o & 1 == 0;
                } else {
                    keep |= gap <= bound.r2[o];
                }
            }
            if always {
                // Listed first and never a reason to stop: every query scans it.
                list.push(Candidate { point: j, gap2: 0.0 });
            } else if keep {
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
        let first = (self.entries.len() / BLOCK) as u32;
        for block in list.chunks(BLOCK) {
            self.block_gaps.push(block[0].gap2);
            let last = block[block.len() - 1].point;
            self.entries.extend(block.iter().map(|c| c.point).chain(std::iter::repeat(last)).take(BLOCK));
        }
        let (axis, blocks) = (if complete { LEAF } else { CUT_LEAF }, list.len().div_ceil(BLOCK) as u8);
        self.nodes[node] = CellNode { split: 0.0, first, axis, tree, witnessed, blocks };
    }
}

impl CandidateCells {
    /// The nearest point in each octant of `p` among the list of its cell, or `None` when `p`
    /// is outside the cells.
    #[inline]
    pub(super) fn scan(&self, points: &[DVec3], p: DVec3) -> Option<Scan> {
        if !(p.cmpge(self.bounds.min).all() && p.cmple(self.bounds.max).all()) {
            return None;
        }
        let mut node = self.nodes[0];
        while node.axis < LEAF {
            let up = (p[node.axis as usize] >= node.split) as u32;
            node = self.nodes[(node.first + up) as usize];
        }
        let blocks = node.first as usize..node.first as usize + node.blocks as usize;
        let (start, end) = (blocks.start * BLOCK, blocks.end * BLOCK);
        let gaps = &self.block_gaps[blocks];
        let (best, point, proven) = match &self.entries {
            Entries::Short(e) => scan_list(points, p, &e[start..end], gaps, node.witnessed),
            Entries::Long(e) => scan_list(points, p, &e[start..end], gaps, node.witnessed),
        };
        let tree = if proven || node.axis == LEAF { node.tree } else { 0xff };
        Some(Scan { best, point, tree })
    }
}

/// A list's points: `u16` when the index has at most 65,536 points (half the memory a scan
/// reads), `u32` otherwise.
#[derive(Clone, Debug)]
enum Entries {
    Short(Vec<u16>),
    Long(Vec<u32>),
}

impl Entries {
    fn new(entries: Vec<u32>, points: usize) -> Self {
        if points <= 1 << 16 {
            Entries::Short(entries.into_iter().map(|j| j as u16).collect())
        } else {
            Entries::Long(entries)
        }
    }
}

/// A point's position as a list stores it.
trait Position: Copy {
    fn get(self) -> u32;
}

impl Position for u16 {
    #[inline(always)]
    fn get(self) -> u32 {
        u32::from(self)
    }
}

impl Position for u32 {
    #[inline(always)]
    fn get(self) -> u32 {
        self
    }
}

/// Scans `list` (with the gaps of its blocks) for the nearest point in each octant of `p`:
/// the bests, their points, and whether the scan proved them final. Octants in `open` have a
/// witness, so their bests bound the scan.
#[inline(always)]
fn scan_list<E: Position>(
    points: &[DVec3],
    p: DVec3,
    list: &[E],
    gaps: &[f32],
    open: u8,
) -> ([f64; 8], [u32; 8], bool) {
    let mut best = [f64::INFINITY; 8];
    let mut point = [u32::MAX; 8];
    // Octants without a witness may stay empty: they do not hold the scan back.
    let mut worst = f64::INFINITY;
    // Points come nearest the cell first: once one is farther from the cell than every
    // octant's best is from P, so are all that follow. Checked once per block.
    for (block, &gap2) in list.chunks_exact(BLOCK).zip(gaps) {
        if gap2 as f64 > worst {
            return (best, point, true);
        }
        let mut improved = false;
        for &j in block {
            let j = j.get();
            let q = points[j as usize];
            let o = super::octant_of(p, q);
            let d2 = p.distance_squared(q);
            if d2 < best[o] {
                best[o] = d2;
                point[o] = j;
                improved = true;
            }
        }
        // Most blocks improve nothing: the bound stays. (No NaN here: a plain comparison.)
        if improved {
            worst = (0..8)
                .map(|o| if open >> o & 1 != 0 { best[o] } else { 0.0 })
                .fold(0.0, |a, b| if b > a { b } else { a });
        }
    }
    (best, point, false)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    #[test]
    fn short_and_long_entries_scan_alike_and_exactly() {
        let mut rng = SplitMix64::new(3);
        let points: Vec<DVec3> =
            (0..3000).map(|_| DVec3::new(rng.next_f64(), rng.next_f64(), 0.5 * rng.next_f64())).collect();
        let min = points.iter().fold(DVec3::INFINITY, |m, p| m.min(*p));
        let max = points.iter().fold(DVec3::NEG_INFINITY, |m, p| m.max(*p));
        let short = CandidateCells::build(&points, Aabb { min, max });
        let Entries::Short(e) = &short.entries else { panic!("3000 points take 16-bit entries") };
        let long = CandidateCells {
            entries: Entries::Long(e.iter().map(|&j| u32::from(j)).collect()),
            ..short.clone()
        };
        for _ in 0..2000 {
            let p = min + (max - min) * DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
            let (a, b) = (short.scan(&points, p).unwrap(), long.scan(&points, p).unwrap());
            assert_eq!((a.best, a.point, a.tree), (b.best, b.point, b.tree));
            let exact = super::super::octant_nearest_brute_force(&points, p);
            for o in (0..8).filter(|o| a.tree >> o & 1 == 0) {
                let found = (a.point[o] != u32::MAX).then_some(a.best[o]);
                assert_eq!(found, exact[o].map(|h| h.dist2), "octant {o} at {p}");
            }
        }
    }
}
