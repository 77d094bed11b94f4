//! A bounding volume hierarchy over the scene's primitives: a binary tree by the binned
//! surface-area heuristic (Wald 2007, "On fast construction of SAH-based bounding volume
//! hierarchies"), collapsed into a four-wide tree whose nodes hold their children's boxes in
//! SIMD lanes (as Embree does), so one visit tests four boxes at once. Traversal goes nearest
//! child first with a fixed stack (a shadow ray, which stops at any hit, in lane order), and
//! skips what lies beyond the nearest hit so far.

use std::mem::MaybeUninit;

use glam::{Vec2, Vec3A, Vec4};

use super::{Aabb, Primitive, Ray};

const BINS: usize = 16;
/// Sets up to this size become a leaf when the SAH finds no better split.
const MAX_LEAF_SAH: usize = 8;
/// Below this depth splits follow the SAH; deeper, the median (so the depth stays bounded).
const SAH_DEPTH: usize = 40;
/// Entries of the traversal stack. A visit takes one entry and leaves at most four, once per
/// level of the four-wide tree, which is no deeper than the binary one: SAH splits down to
/// [`SAH_DEPTH`], then median splits, at most 27 more levels below [`MAX_PRIMITIVES`]; so
/// `1 + 3 (SAH_DEPTH + 27)` entries always suffice.
const STACK: usize = 3 * (SAH_DEPTH + 27) + 4;
/// Leaf references hold the first primitive in 27 bits.
pub const MAX_PRIMITIVES: usize = 1 << 27;
/// A child reference with this bit set is a leaf: `(first << 4) | count`.
const LEAF: u32 = 1 << 31;

/// A binary node of the build.
#[derive(Clone, Copy, Debug)]
struct Inner {
    min: [Vec3A; 2],
    max: [Vec3A; 2],
    child: [u32; 2],
}

/// A four-wide node: lane k holds child k's box.
#[derive(Clone, Copy, Debug)]
struct Node4 {
    min: [Vec4; 3],
    max: [Vec4; 3],
    child: [u32; 4],
    /// Lanes in use.
    used: u32,
}

/// The hierarchy; primitives are reordered into leaf order when it is built.
#[derive(Clone, Debug)]
pub struct Bvh {
    nodes: Vec<Node4>,
    root: u32,
    bounds: Aabb,
    prims: Vec<Primitive>,
    /// Original index of each reordered primitive.
    order: Vec<u32>,
}

struct Item {
    bounds: Aabb,
    centre: Vec3A,
    index: u32,
}

impl Bvh {
    /// Builds the hierarchy over `prims`.
    ///
    /// # Panics
    /// With more than [`MAX_PRIMITIVES`] primitives (scene files are refused before that).
    pub fn new(prims: Vec<Primitive>) -> Self {
        assert!(prims.len() <= MAX_PRIMITIVES, "a BVH holds at most {MAX_PRIMITIVES} primitives");
        let mut items: Vec<Item> = prims
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let b = p.shape.bounds();
                Item { bounds: b, centre: b.centre(), index: i as u32 }
            })
            .collect();
        let mut inner = Vec::with_capacity(items.len());
        let (root, bounds) =
            if items.is_empty() { (LEAF, Aabb::EMPTY) } else { build(&mut items, 0, 0, &mut inner) };
        let mut nodes = Vec::with_capacity(inner.len() / 2 + 1);
        let root = if root & LEAF != 0 { root } else { collapse(&inner, root, &mut nodes) };
        let order: Vec<u32> = items.iter().map(|i| i.index).collect();
        let prims = order.iter().map(|&i| prims[i as usize]).collect();
        Bvh { nodes, root, bounds, prims, order }
    }

    /// The primitives in leaf order.
    pub fn primitives(&self) -> &[Primitive] {
        &self.prims
    }

    /// The original index (in the list given to [`Bvh::new`]) of reordered primitive `i`.
    pub fn original_index(&self, i: u32) -> u32 {
        self.order[i as usize]
    }

    /// The bounds of everything.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The nearest hit: distance, reordered primitive index and the hit's surface parameters
    /// ([`Primitive::intersect_params`]).
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray) -> Option<(f32, u32, Vec2)> {
        self.traverse::<false>(ray)
    }

    /// Whether anything lies within the ray (a shadow ray).
    #[inline(always)]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.traverse::<true>(ray).is_some()
    }

    /// The nearest hit by testing every primitive: the baseline the hierarchy is measured and
    /// tested against.
    pub fn intersect_brute_force(&self, ray: &Ray) -> Option<(f32, u32, Vec2)> {
        let mut ray = *ray;
        let mut best = None;
        for (i, p) in self.prims.iter().enumerate() {
            if let Some((t, params)) = p.intersect_params(&ray) {
                ray.t_max = t;
                best = Some((t, i as u32, params));
            }
        }
        best
    }

    /// [`Bvh::occluded`] by testing every primitive.
    pub fn occluded_brute_force(&self, ray: &Ray) -> bool {
        self.prims.iter().any(|p| p.intersect_t(ray).is_some())
    }

    /// Tests the primitives of every leaf whose box the ray enters before its end (or before
    /// the nearest hit so far), nearer boxes first. `ANY`: stop at the first hit.
    // Inlined into the integrators' loops, where it is most of the time: as a call, it and the
    // thread-local stack's access cost a fifth more per path.
    #[inline(always)]
    fn traverse<const ANY: bool>(&self, ray: &Ray) -> Option<(f32, u32, Vec2)> {
        let mut ray = *ray;
        let mut best = None;
        // Tests a leaf's primitives; true when the traversal may stop.
        let mut leaf = |ray: &mut Ray, code: u32| {
            let first = ((code & !LEAF) >> 4) as usize;
            let count = (code & 15) as usize;
            for i in first..first + count {
                if let Some((t, params)) = self.prims[i].intersect_params(ray) {
                    ray.t_max = t;
                    best = Some((t, i as u32, params));
                    if ANY {
                        return true;
                    }
                }
            }
            false
        };
        if self.root & LEAF != 0 {
            leaf(&mut ray, self.root);
            return best;
        }
        // A zero direction component would make 0 * inf = NaN in the slab tests, which SIMD
        // min/max treat differently across targets: a huge finite reciprocal instead.
        let inv = ray.direction.recip().clamp(Vec3A::splat(-1e30), Vec3A::splat(1e30));
        let (ix, iy, iz) = (Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z));
        let (ox, oy, oz) = (
            Vec4::splat(ray.origin.x * inv.x),
            Vec4::splat(ray.origin.y * inv.y),
            Vec4::splat(ray.origin.z * inv.z),
        );
        // Left uninitialised, so that no 1.6 kB are cleared for every ray (nor a thread-local
        // reached through a call): an entry is read only below `sp`, after it was pushed.
        let mut stack = [MaybeUninit::<(u32, f32)>::uninit(); STACK];
        'traversal: {
            let mut sp = 0;
            let mut node = self.root;
            loop {
                let n = &self.nodes[node as usize];
                let (ax, bx) = (n.min[0] * ix - ox, n.max[0] * ix - ox);
                let (ay, by) = (n.min[1] * iy - oy, n.max[1] * iy - oy);
                let (az, bz) = (n.min[2] * iz - oz, n.max[2] * iz - oz);
                let near = ax.min(bx).max(ay.min(by)).max(az.min(bz).max(Vec4::ZERO));
                let far = ax.max(bx).min(ay.max(by)).min(az.max(bz).min(Vec4::splat(ray.t_max)));
                let mask = near.cmple(far).bitmask() & n.used;
                // The hit children, nearest last, onto the stack; then go on with the top.
                let mut hits = [(0u32, 0f32); 4];
                let mut k = 0;
                for lane in 0..4 {
                    if mask & (1 << lane) != 0 {
                        let entry = (n.child[lane], near[lane]);
                        let mut j = k;
                        // A shadow ray stops at any hit: the order of the boxes does not pay.
                        while !ANY && j > 0 && hits[j - 1].1 < entry.1 {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = entry;
                        k += 1;
                    }
                }
                for &h in &hits[..k] {
                    stack[sp] = MaybeUninit::new(h);
                    sp += 1;
                }
                node = loop {
                    if sp == 0 {
                        break 'traversal;
                    }
                    sp -= 1;
                    // SAFETY: `sp` counts the entries pushed; each was written before.
                    let (c, t) = unsafe { stack[sp].assume_init() };
                    if t > ray.t_max {
                        continue;
                    }
                    if c & LEAF == 0 {
                        break c;
                    }
                    if leaf(&mut ray, c) {
                        break 'traversal;
                    }
                };
            }
        }
        best
    }
}

/// Builds the subtree over `items` (which start at primitive `start`): its child reference and
/// bounds.
fn build(items: &mut [Item], start: usize, depth: usize, inner: &mut Vec<Inner>) -> (u32, Aabb) {
    let bounds = items.iter().fold(Aabb::EMPTY, |b, i| b.union(i.bounds));
    if items.len() == 1 {
        return (LEAF | ((start as u32) << 4) | items.len() as u32, bounds);
    }
    let mid = if depth < SAH_DEPTH { best_split(items, bounds) } else { None };
    let mid = match mid {
        Some(m) => m,
        // A small set no split helps stays one leaf.
        None if depth < SAH_DEPTH && items.len() <= MAX_LEAF_SAH => {
            return (LEAF | ((start as u32) << 4) | items.len() as u32, bounds);
        }
        None => median_split(items),
    };
    let index = inner.len();
    inner.push(Inner { min: [Vec3A::ZERO; 2], max: [Vec3A::ZERO; 2], child: [0; 2] });
    let (left, right) = items.split_at_mut(mid);
    let (c0, b0) = build(left, start, depth + 1, inner);
    let (c1, b1) = build(right, start + mid, depth + 1, inner);
    inner[index] = Inner { min: [b0.min, b1.min], max: [b0.max, b1.max], child: [c0, c1] };
    (index as u32, bounds)
}

/// Four-wide nodes from the binary tree: each takes the children of a binary node, then
/// opens its largest inner child until it has four or only leaves. Returns the node's index.
fn collapse(inner: &[Inner], node: u32, out: &mut Vec<Node4>) -> u32 {
    let b = &inner[node as usize];
    let mut kids: Vec<(u32, Vec3A, Vec3A)> = (0..2).map(|i| (b.child[i], b.min[i], b.max[i])).collect();
    while kids.len() < 4 {
        let area = |k: &(u32, Vec3A, Vec3A)| Aabb { min: k.1, max: k.2 }.half_area();
        let Some(open) = (0..kids.len())
            .filter(|&i| kids[i].0 & LEAF == 0)
            .max_by(|&i, &j| area(&kids[i]).total_cmp(&area(&kids[j])))
        else {
            break;
        };
        let c = &inner[kids[open].0 as usize];
        kids[open] = (c.child[0], c.min[0], c.max[0]);
        kids.push((c.child[1], c.min[1], c.max[1]));
    }
    let index = out.len();
    out.push(Node4 { min: [Vec4::ZERO; 3], max: [Vec4::ZERO; 3], child: [LEAF; 4], used: 0 });
    let mut n = Node4 { min: [Vec4::ZERO; 3], max: [Vec4::ZERO; 3], child: [LEAF; 4], used: 0 };
    for (lane, &(child, min, max)) in kids.iter().enumerate() {
        n.child[lane] = if child & LEAF != 0 { child } else { collapse(inner, child, out) };
        for a in 0..3 {
            n.min[a][lane] = min[a];
            n.max[a][lane] = max[a];
        }
        n.used |= 1 << lane;
    }
    out[index] = n;
    index as u32
}

fn median_split(items: &mut [Item]) -> usize {
    let cb = items.iter().fold(Aabb::EMPTY, |b, i| b.grow(i.centre));
    let axis = (cb.max - cb.min).max_position();
    items.sort_by(|a, b| a.centre[axis].total_cmp(&b.centre[axis]));
    items.len() / 2
}

/// The SAH split, if one beats a leaf: the number of items that go left (items are partitioned).
fn best_split(items: &mut [Item], bounds: Aabb) -> Option<usize> {
    let cb = items.iter().fold(Aabb::EMPTY, |b, i| b.grow(i.centre));
    let extent = cb.max - cb.min;
    let leaf_cost = items.len() as f32;
    let mut best: Option<(f32, usize, f32)> = None;
    for axis in 0..3 {
        if extent[axis] <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / extent[axis];
        let bin_of = |c: Vec3A| (((c[axis] - cb.min[axis]) * scale) as usize).min(BINS - 1);
        let mut counts = [0usize; BINS];
        let mut boxes = [Aabb::EMPTY; BINS];
        for it in items.iter() {
            let b = bin_of(it.centre);
            counts[b] += 1;
            boxes[b] = boxes[b].union(it.bounds);
        }
        let mut right_area = [0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(boxes[b]);
            n += counts[b];
            right_area[b] = acc.half_area();
            right_count[b] = n;
        }
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in 1..BINS {
            acc = acc.union(boxes[b - 1]);
            n += counts[b - 1];
            if n == 0 || right_count[b] == 0 {
                continue;
            }
            let cost = 0.125
                + (n as f32 * acc.half_area() + right_count[b] as f32 * right_area[b])
                    / bounds.half_area().max(1e-30);
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, cb.min[axis] + b as f32 / scale));
            }
        }
    }
    let (cost, axis, at) = best?;
    if cost >= leaf_cost && items.len() <= MAX_LEAF_SAH {
        return None;
    }
    let mid = itertools::partition(items.iter_mut(), |it| it.centre[axis] < at);
    (mid > 0 && mid < items.len()).then_some(mid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Shape, Sphere};
    use tetraspec::random::SplitMix64;

    #[test]
    fn axis_parallel_rays_along_box_planes_still_hit() {
        // Direction components of exactly 0 from origins on the boxes' planes: 0 * inf would be
        // NaN in the slab test.
        use crate::geometry::Quad;
        use glam::Vec2;
        let quad = |corner: Vec3A, size: f32| Primitive {
            shape: Shape::Quad(Quad::new(corner, Vec3A::X * size, Vec3A::Y * size, [Vec2::ZERO; 3])),
            material: 0,
            emitter: None,
        };
        let mut quads: Vec<Primitive> =
            (0..6).map(|i| quad(Vec3A::new(-1.0, -1.0, -(i as f32)), 2.0)).collect();
        quads.extend((0..6).map(|i| quad(Vec3A::new(0.0, 0.0, -0.5 - i as f32), 1.0)));
        let bvh = Bvh::new(quads);
        // Origins on other boxes' planes (x = 0 and y = 0 below), inside the quads.
        for origin in [Vec3A::new(-0.999, 0.5, 1.0), Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(0.5, 0.0, 1.0)] {
            let ray = Ray::new(origin, Vec3A::NEG_Z);
            let hit = bvh.intersect(&ray).map(|h| h.0);
            assert_eq!(hit, Some(1.0), "from {origin}");
            assert!(bvh.occluded(&ray));
        }
    }

    #[test]
    fn finds_the_same_nearest_hit_as_a_linear_scan() {
        let mut rng = SplitMix64::new(11);
        let mut r = || rng.next_f64() as f32;
        let prims: Vec<Primitive> = (0..500)
            .map(|_| Primitive {
                shape: Shape::Sphere(Sphere {
                    centre: Vec3A::new(r() * 10.0, r() * 10.0, r() * 10.0),
                    radius: 0.05 + 0.3 * r(),
                }),
                material: 0,
                emitter: None,
            })
            .collect();
        let bvh = Bvh::new(prims.clone());
        let mut rng = SplitMix64::new(5);
        let mut r = || rng.next_f64() as f32;
        for _ in 0..2000 {
            let o = Vec3A::new(r() * 12.0 - 1.0, r() * 12.0 - 1.0, r() * 12.0 - 1.0);
            let d = Vec3A::new(r() - 0.5, r() - 0.5, r() - 0.5).normalize();
            let ray = Ray::new(o, d);
            let linear = bvh.intersect_brute_force(&ray).map(|(t, ..)| t);
            let got = bvh.intersect(&ray).map(|(t, ..)| t);
            assert_eq!(got.is_some(), linear.is_some());
            if let (Some(a), Some(b)) = (got, linear) {
                assert!((a - b).abs() < 1e-5);
            }
            assert_eq!(bvh.occluded(&ray), linear.is_some());
            assert_eq!(bvh.occluded_brute_force(&ray), linear.is_some());
        }
    }
}
