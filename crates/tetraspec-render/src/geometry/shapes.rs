//! The primitives rays are tested against: triangles, spheres, and disks with an optional hole.

use std::f32::consts::PI;

use glam::{Vec2, Vec3A};

use super::{Aabb, Hit, Ray};

/// A triangle with texture coordinates at its corners.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    /// First corner.
    pub p0: Vec3A,
    /// Second corner minus the first.
    pub e1: Vec3A,
    /// Third corner minus the first.
    pub e2: Vec3A,
    /// Texture coordinates of the three corners.
    pub uv: [Vec2; 3],
    /// Unit normal, by the right-hand rule over the corners' order.
    pub n: Vec3A,
}

impl Triangle {
    /// The triangle of three corners.
    pub fn new(p: [Vec3A; 3], uv: [Vec2; 3]) -> Self {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        Triangle { p0: p[0], e1, e2, uv, n: e1.cross(e2).normalize_or_zero() }
    }

    /// Unit normal, by the right-hand rule over the corners' order.
    pub fn normal(&self) -> Vec3A {
        self.n
    }

    /// Area.
    pub fn area(&self) -> f32 {
        0.5 * self.e1.cross(self.e2).length()
    }

    /// Möller-Trumbore: distance and barycentrics of the hit, if any within the ray.
    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<(f32, f32, f32)> {
        let pv = ray.direction.cross(self.e2);
        let det = self.e1.dot(pv);
        if det.abs() < 1e-12 {
            return None;
        }
        let inv = 1.0 / det;
        let tv = ray.origin - self.p0;
        let u = tv.dot(pv) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let qv = tv.cross(self.e1);
        let v = ray.direction.dot(qv) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(qv) * inv;
        (t > 0.0 && t < ray.t_max).then_some((t, u, v))
    }

    fn point_uv(&self, u: f32, v: f32) -> (Vec3A, Vec2) {
        let p = self.p0 + u * self.e1 + v * self.e2;
        let uv = (1.0 - u - v) * self.uv[0] + u * self.uv[1] + v * self.uv[2];
        (p, uv)
    }
}

/// A parallelogram `p0 + u e1 + v e2`, u and v in [0, 1]: a rectangle, or a face of a cube,
/// tested in one go instead of as two triangles.
#[derive(Clone, Copy, Debug)]
pub struct Quad {
    /// The corner at (u, v) = (0, 0).
    pub p0: Vec3A,
    /// The edge along u.
    pub e1: Vec3A,
    /// The edge along v.
    pub e2: Vec3A,
    /// Unit normal `e1 x e2`, normalised.
    pub n: Vec3A,
    /// Dual vectors: `u = (q - p0) . a1`, `v = (q - p0) . a2` for a point q in the plane.
    a1: Vec3A,
    a2: Vec3A,
    /// Texture coordinates at (0, 0), and their change along u and along v.
    uv0: Vec2,
    duv: [Vec2; 2],
}

impl Quad {
    /// The parallelogram with corner `p0` and edges `e1`, `e2`; texture coordinates of the
    /// corners `p0`, `p0 + e1` and `p0 + e2`.
    pub fn new(p0: Vec3A, e1: Vec3A, e2: Vec3A, uv: [Vec2; 3]) -> Self {
        let n = e1.cross(e2).normalize_or_zero();
        let c1 = e2.cross(n);
        let c2 = n.cross(e1);
        Quad {
            p0,
            e1,
            e2,
            n,
            a1: c1 / e1.dot(c1),
            a2: c2 / e2.dot(c2),
            uv0: uv[0],
            duv: [uv[1] - uv[0], uv[2] - uv[0]],
        }
    }

    /// Area.
    pub fn area(&self) -> f32 {
        self.e1.cross(self.e2).length()
    }

    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<(f32, f32, f32)> {
        let denom = ray.direction.dot(self.n);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (self.p0 - ray.origin).dot(self.n) / denom;
        if !(t > 0.0 && t < ray.t_max) {
            return None;
        }
        let q = ray.at(t) - self.p0;
        let u = q.dot(self.a1);
        let v = q.dot(self.a2);
        ((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)).then_some((t, u, v))
    }
}

/// A sphere; its normal points outward.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    /// Centre.
    pub centre: Vec3A,
    /// Radius.
    pub radius: f32,
}

impl Sphere {
    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<f32> {
        // The numerically careful form (Haines et al., Ray Tracing Gems ch. 7).
        let f = ray.origin - self.centre;
        let b = -f.dot(ray.direction);
        let r2 = self.radius * self.radius;
        let l = f + b * ray.direction;
        let disc = r2 - l.length_squared();
        if disc < 0.0 {
            return None;
        }
        let c = f.length_squared() - r2;
        let q = b + disc.sqrt().copysign(b);
        let (t0, t1) = if q == 0.0 { (0.0, 0.0) } else { (c / q, q) };
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        let eps = 1e-5 * self.radius;
        [t0, t1].into_iter().find(|&t| t > eps && t < ray.t_max)
    }

    fn uv(&self, n: Vec3A) -> Vec2 {
        let phi = n.z.atan2(n.x);
        let u = 0.5 + phi / (2.0 * PI);
        let v = 0.5 + n.y.clamp(-1.0, 1.0).asin() / PI;
        Vec2::new(u, v)
    }
}

/// A flat disk, or an annulus when `inner_radius > 0` (a CD with its hole).
#[derive(Clone, Copy, Debug)]
pub struct Disk {
    /// Centre.
    pub centre: Vec3A,
    /// Unit normal (the side that faces it is the front).
    pub normal: Vec3A,
    /// Outer radius.
    pub radius: f32,
    /// Radius of the hole (0 for none).
    pub inner_radius: f32,
}

impl Disk {
    #[inline]
    fn intersect(&self, ray: &Ray) -> Option<f32> {
        let denom = self.normal.dot(ray.direction);
        if denom.abs() < 1e-12 {
            return None;
        }
        let t = (self.centre - ray.origin).dot(self.normal) / denom;
        if !(t > 0.0 && t < ray.t_max) {
            return None;
        }
        let r2 = (ray.at(t) - self.centre).length_squared();
        (r2 <= self.radius * self.radius && r2 >= self.inner_radius * self.inner_radius).then_some(t)
    }

    /// Area.
    pub fn area(&self) -> f32 {
        PI * (self.radius * self.radius - self.inner_radius * self.inner_radius)
    }
}

/// A geometric primitive.
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// A triangle.
    Triangle(Triangle),
    /// A parallelogram.
    Quad(Quad),
    /// A sphere.
    Sphere(Sphere),
    /// A disk or annulus.
    Disk(Disk),
}

impl Shape {
    /// Its bounding box.
    pub fn bounds(&self) -> Aabb {
        match self {
            Shape::Triangle(t) => Aabb::EMPTY.grow(t.p0).grow(t.p0 + t.e1).grow(t.p0 + t.e2),
            Shape::Quad(q) => {
                Aabb::EMPTY.grow(q.p0).grow(q.p0 + q.e1).grow(q.p0 + q.e2).grow(q.p0 + q.e1 + q.e2)
            }
            Shape::Sphere(s) => Aabb { min: s.centre - s.radius, max: s.centre + s.radius },
            Shape::Disk(d) => {
                // Extent of a disk along axis i: r sqrt(1 - n_i^2).
                let e = d.radius
                    * Vec3A::from(
                        (Vec3A::ONE - d.normal * d.normal).max(Vec3A::ZERO).to_array().map(f32::sqrt),
                    );
                Aabb { min: d.centre - e, max: d.centre + e }
            }
        }
    }

    /// Area.
    pub fn area(&self) -> f32 {
        match self {
            Shape::Triangle(t) => t.area(),
            Shape::Quad(q) => q.area(),
            Shape::Sphere(s) => 4.0 * PI * s.radius * s.radius,
            Shape::Disk(d) => d.area(),
        }
    }

    /// A point uniform over the surface and its normal, from two uniform numbers.
    pub fn sample_area(&self, u: Vec2) -> (Vec3A, Vec3A) {
        match self {
            Shape::Triangle(t) => {
                // Heitz 2019, "A low-distortion map between triangle and square".
                let (mut a, mut b) = (0.5 * u.x, 0.5 * u.y);
                let off = b - a;
                if off > 0.0 {
                    b += off;
                } else {
                    a -= off;
                }
                let (p, _) = t.point_uv(a, b);
                (p, t.normal())
            }
            Shape::Quad(q) => (q.p0 + u.x * q.e1 + u.y * q.e2, q.n),
            Shape::Sphere(s) => {
                let z = 1.0 - 2.0 * u.x;
                let r = (1.0 - z * z).max(0.0).sqrt();
                let phi = 2.0 * PI * u.y;
                let n = Vec3A::new(r * phi.cos(), r * phi.sin(), z);
                (s.centre + s.radius * n, n)
            }
            Shape::Disk(d) => {
                let (r0, r1) = (d.inner_radius, d.radius);
                let r = (r0 * r0 + u.x * (r1 * r1 - r0 * r0)).sqrt();
                let phi = 2.0 * PI * u.y;
                let f = super::Frame::new(d.normal);
                (d.centre + r * (phi.cos() * f.s + phi.sin() * f.t), d.normal)
            }
        }
    }
}

/// A shape in the scene's list with the material and light it carries.
#[derive(Clone, Copy, Debug)]
pub struct Primitive {
    /// The geometry.
    pub shape: Shape,
    /// Index of its material.
    pub material: u32,
    /// Index of its emitter, if it emits.
    pub emitter: Option<u32>,
}

impl Primitive {
    /// Distance to the nearest hit within the ray, if any.
    #[inline]
    pub fn intersect_t(&self, ray: &Ray) -> Option<f32> {
        self.intersect_params(ray).map(|h| h.0)
    }

    /// Distance to the nearest hit within the ray and the hit's surface parameters (a
    /// triangle's barycentrics, a parallelogram's edge coordinates; zero for the others), if
    /// any: what [`Primitive::hit`] needs, found by the one test.
    // Inlined into the traversal's leaf loop: as a call it is a tenth of a path's time.
    #[inline(always)]
    pub fn intersect_params(&self, ray: &Ray) -> Option<(f32, Vec2)> {
        match &self.shape {
            Shape::Triangle(t) => t.intersect(ray).map(|h| (h.0, Vec2::new(h.1, h.2))),
            Shape::Quad(q) => q.intersect(ray).map(|h| (h.0, Vec2::new(h.1, h.2))),
            Shape::Sphere(s) => s.intersect(ray).map(|t| (t, Vec2::ZERO)),
            Shape::Disk(d) => d.intersect(ray).map(|t| (t, Vec2::ZERO)),
        }
    }

    /// The hit at distance `t` along `ray`, with the surface parameters
    /// [`Primitive::intersect_params`] found (`ray` must meet this primitive there).
    pub fn hit(&self, ray: &Ray, t: f32, params: Vec2, index: u32) -> Hit {
        let point = ray.at(t);
        let (u, v) = (params.x, params.y);
        let (normal, tangent, uv, point) = match &self.shape {
            Shape::Triangle(tri) => {
                let (p, uv) = tri.point_uv(u, v);
                (tri.normal(), tri.e1, uv, p)
            }
            Shape::Quad(q) => (q.n, q.e1, q.uv0 + u * q.duv[0] + v * q.duv[1], q.p0 + u * q.e1 + v * q.e2),
            Shape::Sphere(s) => {
                let n = (point - s.centre).normalize_or_zero();
                (n, n.any_orthogonal_vector(), s.uv(n), s.centre + s.radius * n)
            }
            Shape::Disk(d) => {
                let f = super::Frame::new(d.normal);
                let q = point - d.centre;
                let (x, y) = (q.dot(f.s), q.dot(f.t));
                let r = (x * x + y * y).sqrt() / d.radius;
                let uv = Vec2::new(0.5 + y.atan2(x) / (2.0 * PI), r);
                // In the plane, away from the centre (zero at the centre itself).
                (d.normal, q - q.dot(d.normal) * d.normal, uv, point)
            }
        };
        Hit { t, point, normal, tangent, uv, shape: index }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn prim(shape: Shape) -> Primitive {
        Primitive { shape, material: 0, emitter: None }
    }

    #[test]
    fn rays_hit_each_shape_where_expected() {
        let down = Ray::new(Vec3A::new(0.2, 5.0, 0.1), Vec3A::NEG_Y);
        let tri = Triangle::new(
            [Vec3A::new(-1.0, 0.0, -1.0), Vec3A::new(1.0, 0.0, -1.0), Vec3A::new(0.0, 0.0, 1.0)],
            [Vec2::ZERO, Vec2::X, Vec2::Y],
        );
        assert!((prim(Shape::Triangle(tri)).intersect_t(&down).unwrap() - 5.0).abs() < 1e-5);
        let s = Sphere { centre: Vec3A::ZERO, radius: 1.0 };
        let t = prim(Shape::Sphere(s)).intersect_t(&down).unwrap();
        assert!((t - (5.0 - (1.0f32 - 0.05).sqrt())).abs() < 1e-5);
        // From inside, the far side.
        let inside = Ray::new(Vec3A::ZERO, Vec3A::X);
        assert!((prim(Shape::Sphere(s)).intersect_t(&inside).unwrap() - 1.0).abs() < 1e-5);
        let cd = Disk { centre: Vec3A::ZERO, normal: Vec3A::Y, radius: 1.0, inner_radius: 0.3 };
        assert!(prim(Shape::Disk(cd)).intersect_t(&down).is_none(), "through the hole");
        let off = Ray::new(Vec3A::new(0.5, 5.0, 0.0), Vec3A::NEG_Y);
        assert!((prim(Shape::Disk(cd)).intersect_t(&off).unwrap() - 5.0).abs() < 1e-5);
        let far = Ray { t_max: 4.0, ..off };
        assert!(prim(Shape::Disk(cd)).intersect_t(&far).is_none(), "beyond t_max");
    }

    #[test]
    fn area_samples_lie_on_the_shape_and_bounds_hold_them() {
        let shapes = [
            Shape::Triangle(Triangle::new(
                [Vec3A::ZERO, Vec3A::X, Vec3A::new(0.0, 2.0, 1.0)],
                [Vec2::ZERO; 3],
            )),
            Shape::Quad(Quad::new(
                Vec3A::ONE,
                Vec3A::new(2.0, 0.0, 0.5),
                Vec3A::new(0.5, 1.0, 0.0),
                [Vec2::ZERO; 3],
            )),
            Shape::Sphere(Sphere { centre: Vec3A::new(1.0, 2.0, 3.0), radius: 0.5 }),
            Shape::Disk(Disk {
                centre: Vec3A::ONE,
                normal: Vec3A::new(1.0, 1.0, 0.0).normalize(),
                radius: 2.0,
                inner_radius: 0.5,
            }),
        ];
        let mut rng = tetraspec::random::SplitMix64::new(3);
        for s in shapes {
            let b = s.bounds();
            for _ in 0..200 {
                let u = Vec2::new(rng.next_f64() as f32, rng.next_f64() as f32);
                let (p, n) = s.sample_area(u);
                assert!((n.length() - 1.0).abs() < 1e-4);
                assert!(p.cmpge(b.min - 1e-4).all() && p.cmple(b.max + 1e-4).all(), "{s:?} {p}");
                // A ray toward the sampled point along -n from outside finds it.
                let ray = Ray::new(p + n * 0.01, -n);
                let t = prim(s).intersect_t(&ray).expect("hit");
                assert!((t - 0.01).abs() < 1e-3, "{t}");
            }
        }
    }
}
