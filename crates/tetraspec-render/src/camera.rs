//! A pinhole camera.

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
}
