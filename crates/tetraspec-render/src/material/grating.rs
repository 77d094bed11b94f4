//! The compact disc as a reflection grating.
//!
//! # Geometry: the grating equation
//!
//! A CD's track is a spiral so tight that, locally, it is a set of straight parallel grooves
//! with pitch `d` (1.6 um for a CD, 0.74 um for a DVD), running around the disc centre: the
//! grating vector at a point is the radial direction `r` in the disc's plane. For an incoming
//! direction `w_in` (travelling toward the surface) with tangential part `t_in`, order `m`
//! leaves along the direction whose tangential part is
//!
//! `t_m = t_in + (m lambda / d) r`, and normal part `sqrt(1 - |t_m|^2)` (away from the surface).
//!
//! In the plane of `r` and the normal this is the grating equation
//! `d (sin theta_m - sin theta_in) = m lambda`. Orders with `|t_m| > 1` are evanescent and carry
//! nothing; order 0 is the mirror reflection, the same for every wavelength.
//!
//! # Efficiencies: scalar diffraction by the pit profile
//!
//! In the scalar (Kirchhoff) approximation a reflection grating multiplies the reflected
//! field by its reflectance profile. A CD's data layer is lands and pits: per period, a pit
//! occupies the fraction `a` (the duty) and lies `h` deeper, so light reflected in a pit is
//! delayed by the phase `phi = 2 pi h (cos theta_in + cos theta_m) / lambda` (the two legs of the
//! path, `h` the optical depth). The Fourier series of that binary phase profile gives the
//! share of the reflected power in each order:
//!
//! - `eta_0 = 1 - 2 a (1 - a) (1 - cos phi)`,
//! - `eta_m = 2 (1 - cos phi) sin^2(pi m a) / (pi m)^2` for `m != 0`,
//!
//! which sum to 1 over all orders (Parseval) when they share one phase (an order's own exit
//! angle changes its phase a little, so the sum can differ from 1 by a few per cent at large
//! angles); the shares of evanescent orders are lost. The
//! reflected power itself is the Fresnel reflectance of the metal layer (aluminium by default).
//! Defaults: `h` = 130 nm, a = 0.35 (pits about 0.5-0.6 um wide on a 1.6 um pitch; an optical
//! depth near a quarter of a green wavelength makes the first orders bright across the visible
//! range, as real discs look). The polycarbonate cover's refraction is not modelled.
//!
//! # Sampling
//!
//! The orders are delta lobes. One is chosen with probability proportional to its efficiency
//! at the hero wavelength. Order 0 keeps every wavelength (each weighted by its own
//! efficiency over the hero's probability); any other order bends each wavelength its own way,
//! so the secondary wavelengths are terminated.

use std::f32::consts::PI;

use glam::{Vec3A, Vec4};

use super::bsdf::BsdfSample;
use super::conductor::Metal;
use crate::spectral::Wavelengths;

/// The largest pitch accepted, nm: it keeps every propagating order within [`MAX_ORDER`].
pub const MAX_PITCH_NM: f32 = 5000.0;
/// The largest order number that can propagate at the largest pitch and the shortest
/// wavelength (`|m| lambda / d < 2`, at grazing incidence).
pub const MAX_ORDER: i32 = 27;
/// Room for every order `-MAX_ORDER..=MAX_ORDER`.
pub const ORDERS: usize = 2 * MAX_ORDER as usize + 1;

/// A reflection grating whose tracks run across the grating vector of each point (the radial
/// direction of a disc: concentric tracks).
#[derive(Clone, Debug, PartialEq)]
pub struct Grating {
    /// Track pitch, nm.
    pub pitch_nm: f32,
    /// Optical depth of the pits, nm.
    pub pit_depth_nm: f32,
    /// Fraction of a period the pit occupies, in (0, 1).
    pub duty: f32,
    /// The reflecting layer.
    pub metal: Metal,
}

/// One diffraction order leaving a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Order {
    /// The order number.
    pub m: i32,
    /// Unit outgoing direction.
    pub direction: Vec3A,
    /// Share of the reflected power in it (before the metal's reflectance).
    pub efficiency: f32,
}

impl Grating {
    /// A CD: 1.6 um pitch, aluminium, the default pit model.
    pub fn cd() -> Self {
        Grating {
            pitch_nm: 1600.0,
            pit_depth_nm: 130.0,
            duty: 0.35,
            metal: Metal::named("aluminium").expect("built in"),
        }
    }

    /// The direction of order `m` at `lambda` for incoming direction `w_in` at a point whose
    /// facing normal is `n` and radial direction `r` (unit, in the plane); `None` if evanescent.
    #[inline]
    pub fn order_direction(&self, w_in: Vec3A, n: Vec3A, r: Vec3A, m: i32, lambda: f32) -> Option<Vec3A> {
        let t = w_in - w_in.dot(n) * n + (m as f32 * lambda / self.pitch_nm) * r;
        let t2 = t.length_squared();
        (t2 < 1.0).then(|| t + (1.0 - t2).sqrt() * n)
    }

    /// Share of the reflected power in order `m` for the incidence and exit cosines.
    #[inline]
    pub fn efficiency(&self, m: i32, lambda: f32, cos_in: f32, cos_out: f32) -> f32 {
        let phi = 2.0 * PI * self.pit_depth_nm * (cos_in + cos_out) / lambda;
        let a = self.duty;
        let c = 1.0 - phi.cos();
        if m == 0 {
            1.0 - 2.0 * a * (1.0 - a) * c
        } else {
            let s = (PI * m as f32 * a).sin() / (PI * m as f32);
            2.0 * c * s * s
        }
    }

    /// Every propagating order at `lambda`, written into `out`; returns how many.
    pub fn orders(&self, w_in: Vec3A, n: Vec3A, r: Vec3A, lambda: f32, out: &mut [Order; ORDERS]) -> usize {
        let cos_in = -w_in.dot(n);
        // |t + x r| < 1 for x = m lambda / d between the roots of x^2 + 2 b x + c - 1 = 0.
        let t = w_in - w_in.dot(n) * n;
        let (b, c) = (t.dot(r), t.length_squared());
        let root = (b * b - c + 1.0).max(0.0).sqrt();
        let k = self.pitch_nm / lambda;
        let lo = (((-b - root) * k).floor() as i32).max(-MAX_ORDER);
        let hi = (((-b + root) * k).ceil() as i32).min(MAX_ORDER);
        let mut count = 0;
        for m in lo..=hi {
            if let Some(direction) = self.order_direction(w_in, n, r, m, lambda) {
                let efficiency = self.efficiency(m, lambda, cos_in, direction.dot(n));
                out[count] = Order { m, direction, efficiency };
                count += 1;
            }
        }
        count
    }

    /// Chooses an order for the hero wavelength with probability proportional to its
    /// efficiency (`u` uniform in [0, 1)), for a path leaving along `wo` from a point whose
    /// facing normal is `n` and grating vector along `r` (any length; see [the module](self) and
    /// [`BsdfSample`]). `None` when no order carries light.
    #[inline(never)]
    pub fn sample(&self, wo: Vec3A, n: Vec3A, r: Vec3A, wl: &Wavelengths, u: f32) -> Option<BsdfSample> {
        let w_in = -wo;
        // The hit's tangent has any length, and none at a disc's centre, where any in-plane
        // direction will do.
        let r = (r - r.dot(n) * n).try_normalize().unwrap_or_else(|| crate::geometry::Frame::new(n).s);
        let mut orders = [Order { m: 0, direction: Vec3A::ZERO, efficiency: 0.0 }; ORDERS];
        let k = self.orders(w_in, n, r, wl.lambda[0], &mut orders);
        let total: f32 = orders[..k].iter().map(|o| o.efficiency).sum();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        let mut u = u * total;
        let chosen = orders[..k]
            .iter()
            .find(|o| {
                u -= o.efficiency;
                u < 0.0
            })
            // Rounding can leave u >= 0 past the last order: the last that carries light.
            .or_else(|| orders[..k].iter().rev().find(|o| o.efficiency > 0.0))
            .expect("total > 0, so some order carries light");
        let p = chosen.efficiency / total;
        let cos_in = wo.dot(n);
        let (weight, terminates_secondary) = if chosen.m == 0 {
            let f = wl.lambda.map(|lambda| {
                self.efficiency(0, lambda, cos_in, cos_in) * self.metal.reflectance(lambda, cos_in)
            });
            (Vec4::from_array(f) / p, false)
        } else {
            let f = chosen.efficiency * self.metal.reflectance(wl.lambda[0], cos_in);
            (Vec4::new(f / p, 0.0, 0.0, 0.0), true)
        };
        Some(BsdfSample { wi: chosen.direction, weight, pdf: 0.0, delta: true, terminates_secondary })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Grating, Vec3A, Vec3A) {
        (Grating::cd(), Vec3A::Z, Vec3A::X)
    }

    #[test]
    fn orders_obey_the_grating_equation() {
        let (g, n, r) = setup();
        // 30 degrees incidence in the x-z plane.
        let theta_i = 30f32.to_radians();
        let w_in = Vec3A::new(theta_i.sin(), 0.0, -theta_i.cos());
        for lambda in [400.0, 532.0, 700.0] {
            let mut buf = [Order { m: 0, direction: Vec3A::ZERO, efficiency: 0.0 }; ORDERS];
            let k = g.orders(w_in, n, r, lambda, &mut buf);
            assert!(k >= 3);
            for o in &buf[..k] {
                let sin_o = o.direction.dot(r);
                let lhs = g.pitch_nm * (sin_o - theta_i.sin());
                assert!((lhs - o.m as f32 * lambda).abs() < 1e-2, "m {} {lhs}", o.m);
                assert!((o.direction.length() - 1.0).abs() < 1e-5 && o.direction.dot(n) > 0.0);
            }
            // Order 0 is the mirror direction.
            let zero = buf[..k].iter().find(|o| o.m == 0).unwrap();
            assert!((zero.direction - (w_in - 2.0 * w_in.dot(n) * n)).length() < 1e-5);
            // Evanescent orders are exactly those with |sin| > 1.
            let expected = (-MAX_ORDER..=MAX_ORDER)
                .filter(|&m| (theta_i.sin() + m as f32 * lambda / g.pitch_nm).abs() < 1.0)
                .count();
            assert_eq!(k, expected);
        }
    }

    #[test]
    fn efficiencies_conserve_power_over_all_orders() {
        let (g, _, _) = setup();
        for lambda in [400.0, 550.0, 700.0] {
            // Sum over many orders (evanescent included) of the scalar model is 1.
            let total: f32 = (-2000..=2000).map(|m| g.efficiency(m, lambda, 1.0, 1.0)).sum();
            assert!((total - 1.0).abs() < 1e-3, "{total}");
            let first = g.efficiency(1, lambda, 1.0, 1.0);
            assert!(first > 0.05 && first < 0.5, "{lambda}: {first}");
        }
    }
}
