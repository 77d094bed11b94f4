//! A pinhole camera.
//!
//! For light tracing the camera is also a sensor with an importance: its film lies at distance
//! 1 along the view direction, with area `A = 4 |right| |up|` (the half-extents of the image
//! plane). A camera ray through a uniform point of the film has the solid-angle density
//! `p(w) = 1 / (A cos^3 theta)` (`cos theta` between `w` and the view direction), and the
//! importance `W_e(w) = 1 / (A cos^4 theta)` makes `W_e cos theta / p = 1`: a camera path's
//! estimate is the radiance it brings back. A point `x` seen from the camera at distance `d`
//! adds `f L W_e cos theta / d^2 = f L / (A cos^3 theta d^2)` to the pixel it projects onto
//! (pbrt-v4's `PerspectiveCamera::We`, `PDF_We` and `SampleWi` for a pinhole).

use glam::{Vec2, Vec3A};

use crate::geometry::Ray;

/// A pinhole camera: position, a point it looks at, an up direction, and the field of view
/// across the image's smaller side (as Mitsuba 3's `fov_axis = "smaller"` and pbrt-v4 do).
#[derive(Clone, Debug)]
pub struct Camera {
    origin: Vec3A,
    /// Image-plane vectors at distance 1: right and up scaled by the half-extent, and forward.
    right: Vec3A,
    up: Vec3A,
    forward: Vec3A,
    up_dir: Vec3A,
    fov_deg: f32,
    width: u32,
    height: u32,
}

impl Camera {
    /// A camera for a `width` x `height` image; `fov_deg` in (0, 180).
    pub fn new(position: Vec3A, look_at: Vec3A, up: Vec3A, fov_deg: f32, width: u32, height: u32) -> Self {
        let forward = (look_at - position).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        let half = (0.5 * fov_deg.to_radians()).tan();
        let (w, h) = (width as f32, height as f32);
        let (sx, sy) = if w <= h { (half, half * h / w) } else { (half * w / h, half) };
        Camera {
            origin: position,
            right: right * sx,
            up: up * sy,
            forward,
            up_dir: up,
            fov_deg,
            width,
            height,
        }
    }

    /// The same camera for another image size (the field of view stays on the smaller side).
    pub fn with_resolution(&self, width: u32, height: u32) -> Self {
        Camera::new(self.origin, self.origin + self.forward, self.up_dir, self.fov_deg, width, height)
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Where the camera is.
    pub fn origin(&self) -> Vec3A {
        self.origin
    }

    /// Area of the film at distance 1.
    pub fn film_area(&self) -> f32 {
        4.0 * self.right.length() * self.up.length()
    }

    /// The film position (pixels) that direction `w` (unit, from the camera) passes through and
    /// `cos theta` with the view direction; `None` if it misses the film.
    #[inline]
    pub fn raster(&self, w: Vec3A) -> Option<(Vec2, f32)> {
        let cos = w.dot(self.forward);
        if cos <= 1e-7 {
            return None;
        }
        let q = w / cos - self.forward;
        let ndc_x = q.dot(self.right) / self.right.length_squared();
        let ndc_y = q.dot(self.up) / self.up.length_squared();
        let p = Vec2::new(0.5 * (ndc_x + 1.0) * self.width as f32, 0.5 * (1.0 - ndc_y) * self.height as f32);
        let inside = p.x >= 0.0 && p.y >= 0.0 && p.x < self.width as f32 && p.y < self.height as f32;
        inside.then_some((p, cos))
    }

    /// The solid-angle density of a camera ray along `w` (unit), uniform over the film; 0
    /// outside it.
    #[inline]
    pub fn pdf_direction(&self, w: Vec3A) -> f32 {
        match self.raster(w) {
            Some((_, cos)) => 1.0 / (self.film_area() * cos * cos * cos),
            None => 0.0,
        }
    }

    /// The ray through film position `p` in pixels (x right, y down from the top-left corner).
    #[inline]
    pub fn ray(&self, p: Vec2) -> Ray {
        let ndc_x = 2.0 * p.x / self.width as f32 - 1.0;
        let ndc_y = 1.0 - 2.0 * p.y / self.height as f32;
        let d = self.forward + ndc_x * self.right + ndc_y * self.up;
        Ray::new(self.origin, d.normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_ray_looks_at_the_target_and_fov_spans_the_smaller_side() {
        let cam = Camera::new(Vec3A::new(0.0, 0.0, 3.9), Vec3A::ZERO, Vec3A::Y, 90.0, 200, 100);
        let c = cam.ray(Vec2::new(100.0, 50.0));
        assert!((c.direction - Vec3A::NEG_Z).length() < 1e-6);
        // Top edge centre: 45 degrees up (the vertical side is the smaller one).
        let top = cam.ray(Vec2::new(100.0, 0.0));
        assert!((top.direction.y - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-5);
        // Looking down -z with y up, the image's right is +x (Mitsuba's Cornell box: red wall left).
        let right = cam.ray(Vec2::new(200.0, 50.0));
        assert!(right.direction.x > 0.0);
    }

    #[test]
    fn raster_inverts_ray_and_the_direction_density_integrates_to_one() {
        let cam = Camera::new(Vec3A::new(0.3, 0.1, 2.0), Vec3A::ZERO, Vec3A::Y, 50.0, 64, 48);
        for p in [Vec2::new(0.5, 0.5), Vec2::new(63.2, 10.0), Vec2::new(31.0, 47.9)] {
            let (q, _) = cam.raster(cam.ray(p).direction).unwrap();
            assert!((q - p).length() < 1e-3, "{q} vs {p}");
        }
        assert!(cam.raster(-cam.ray(Vec2::new(5.0, 5.0)).direction).is_none());
        // Uniform directions on the sphere: the mean of pdf / (1 / 4 pi) is 1.
        let n = 200_000;
        let mut sum = 0.0f64;
        let mut rng = crate::sampler::Sampler::for_sample(1, 2, 3);
        for _ in 0..n {
            let u = rng.uniform2();
            let z = 1.0 - 2.0 * u.x;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = 2.0 * std::f32::consts::PI * u.y;
            let w = Vec3A::new(r * phi.cos(), r * phi.sin(), z);
            sum += f64::from(cam.pdf_direction(w)) * 4.0 * std::f64::consts::PI;
        }
        let mean = sum / n as f64;
        assert!((mean - 1.0).abs() < 0.03, "{mean}");
    }
}
