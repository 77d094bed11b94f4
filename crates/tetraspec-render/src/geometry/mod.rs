//! Rays, shapes and the bounding volume hierarchy that finds what a ray hits.

mod bvh;
mod shapes;

pub use bvh::Bvh;
pub use shapes::{Disk, Primitive, Quad, Shape, Sphere, Triangle};

use glam::{Vec2, Vec3A};

/// A ray `origin + t direction` for `t` in (0, `t_max`).
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Where it starts.
    pub origin: Vec3A,
    /// Its direction, unit length.
    pub direction: Vec3A,
    /// The farthest distance that counts.
    pub t_max: f32,
}

impl Ray {
    /// A ray of unlimited length.
    pub fn new(origin: Vec3A, direction: Vec3A) -> Self {
        Ray { origin, direction, t_max: f32::INFINITY }
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec3A {
        self.origin + t * self.direction
    }
}

/// Where a ray met a surface.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f32,
    /// The point.
    pub point: Vec3A,
    /// The surface's geometric normal as the shape orients it (outward, or the side that emits).
    pub normal: Vec3A,
    /// A tangent in the surface at the point, of any length (normalised by what needs it, so
    /// that a hit costs nothing more for the materials that do not): for a disk the radial
    /// direction from its centre (a CD's grating vector, across its tracks; zero at the centre
    /// itself), for a triangle or a parallelogram its first edge, for a sphere a direction
    /// orthogonal to the normal.
    pub tangent: Vec3A,
    /// Texture coordinates.
    pub uv: Vec2,
    /// Index of the primitive, in the BVH's order ([`crate::scene::Scene::primitive`]).
    pub shape: u32,
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3A,
    /// Upper corner.
    pub max: Vec3A,
}

impl Aabb {
    /// The empty box.
    pub const EMPTY: Aabb = Aabb { min: Vec3A::splat(f32::INFINITY), max: Vec3A::splat(f32::NEG_INFINITY) };

    /// The smallest box holding both.
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }

    /// The smallest box holding this one and `p`.
    pub fn grow(self, p: Vec3A) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }

    /// Its centre.
    pub fn centre(&self) -> Vec3A {
        0.5 * (self.min + self.max)
    }

    /// Half its surface area (the SAH cost needs only ratios).
    pub fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3A::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    /// The length of its diagonal.
    pub fn diagonal(&self) -> f32 {
        (self.max - self.min).max(Vec3A::ZERO).length()
    }
}

/// An orthonormal frame around a unit normal.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// First tangent.
    pub s: Vec3A,
    /// Second tangent.
    pub t: Vec3A,
    /// The normal.
    pub n: Vec3A,
}

impl Frame {
    /// A frame around `n` (Duff et al. 2017, "Building an orthonormal basis, revisited").
    pub fn new(n: Vec3A) -> Self {
        let sign = 1f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3A::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3A::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }

    /// A local direction in world space.
    pub fn to_world(&self, v: Vec3A) -> Vec3A {
        v.x * self.s + v.y * self.t + v.z * self.n
    }
}
