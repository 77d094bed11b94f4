//! What the integrator asks of a surface: sample a direction, evaluate a pair of directions,
//! and give the density of a sampled direction, as pbrt-v4 splits `BSDF::Sample_f`, `f` and
//! `PDF` from the integrator.
//!
//! A [`Material`](super::Material) at a hit, its textures looked up at the path's
//! wavelengths, is a [`Bsdf`]. Directions point away from the surface: `wo` toward where the
//! path came from, `wi` toward where it goes, both unit length; `n` is the normal on the side
//! `wo` is on.
//!
//! - [`Bsdf::sample`] draws `wi` with density `p(wi)` and returns the weight
//!   `f(wo, wi) |cos theta_i| / p(wi)` at each wavelength. A delta lobe (a mirror, a smooth
//!   metal, a grating's diffraction order) has no density: its `pdf` is 0 and `delta` is set,
//!   and the weight is the lobe's reflectance over the probability of choosing it.
//! - [`Bsdf::eval`] is `f(wo, wi) |cos theta_i|` at each wavelength, 0 for delta lobes (a given
//!   direction never lies in one); [`Bsdf::pdf`] is the density [`Bsdf::sample`] has for `wi`,
//!   0 for delta lobes. The two are what light sampling and bidirectional connections need.
//! - A sample may end the secondary wavelengths (a grating order other than 0 sends each
//!   wavelength its own way): its weight then holds the hero's value only, and the integrator
//!   terminates the others ([`crate::spectral::Wavelengths::terminate_secondary`]).

use std::f32::consts::PI;

use glam::{Vec2, Vec3A, Vec4};

use super::{Grating, Metal};
use crate::geometry::Frame;
use crate::sampler::{Sampler, cosine_hemisphere};
use crate::spectral::{Sampled, Wavelengths};

/// The surface point a material is evaluated at.
#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint {
    /// The unit normal on the side the path arrives from.
    pub n: Vec3A,
    /// A tangent in the surface, of any length, zero where the surface has none (a grating's
    /// vector across its tracks; normalised where it is used).
    pub tangent: Vec3A,
    /// Texture coordinates.
    pub uv: Vec2,
}

/// A sampled direction.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// The direction the path continues in.
    pub wi: Vec3A,
    /// `f |cos theta_i| / p` at each wavelength (the hero's only, if `terminates_secondary`).
    pub weight: Sampled,
    /// The solid-angle density of `wi`; 0 for a delta lobe.
    pub pdf: f32,
    /// Whether `wi` was chosen from a delta lobe.
    pub delta: bool,
    /// Whether the secondary wavelengths end here.
    pub terminates_secondary: bool,
}

/// A material at one surface point, for the path's wavelengths.
#[derive(Clone, Copy, Debug)]
pub enum Bsdf<'a> {
    /// Lambertian: `f = R / pi`, directions sampled with density `cos theta / pi`.
    Diffuse {
        /// The shading point.
        at: ShadingPoint,
        /// Reflectance at the path's wavelengths.
        r: Sampled,
    },
    /// A perfect mirror of reflectance `r`.
    Mirror {
        /// The shading point.
        at: ShadingPoint,
        /// Reflectance at the path's wavelengths.
        r: Sampled,
    },
    /// A smooth metal: mirror reflection weighted by the Fresnel reflectance.
    Conductor {
        /// The shading point.
        at: ShadingPoint,
        /// The metal.
        metal: &'a Metal,
    },
    /// A CD's diffraction orders, around the point's tangent.
    Grating {
        /// The shading point.
        at: ShadingPoint,
        /// The grating.
        grating: &'a Grating,
    },
}

impl Bsdf<'_> {
    /// Whether every lobe is a delta lobe (no light can be sampled for it).
    #[inline]
    pub fn is_delta(&self) -> bool {
        !matches!(self, Bsdf::Diffuse { .. })
    }

    /// Samples the direction the path continues in, drawing the random numbers it needs
    /// from `sampler`; `None` when the surface sends no light on.
    // Inlined into the integrators' loops (the diffuse and specular cases are a few
    // instructions; the grating's is a call): a call here costs a tenth of a path tracer's time.
    #[inline(always)]
    pub fn sample(&self, wo: Vec3A, wl: &Wavelengths, sampler: &mut Sampler) -> Option<BsdfSample> {
        let specular = |n: Vec3A, weight: Sampled| BsdfSample {
            wi: reflect(wo, n),
            weight,
            pdf: 0.0,
            delta: true,
            terminates_secondary: false,
        };
        match *self {
            Bsdf::Diffuse { at, r } => {
                let (d, pdf) = cosine_hemisphere(sampler.uniform2());
                let wi = Frame::new(at.n).to_world(d);
                Some(BsdfSample { wi, weight: r, pdf, delta: false, terminates_secondary: false })
            }
            Bsdf::Mirror { at, r } => Some(specular(at.n, r)),
            Bsdf::Conductor { at, metal } => {
                let cos = wo.dot(at.n);
                Some(specular(at.n, Vec4::from_array(wl.lambda.map(|lambda| metal.reflectance(lambda, cos)))))
            }
            Bsdf::Grating { at, grating } => grating.sample(wo, at.n, at.tangent, wl, sampler.uniform()),
        }
    }

    /// Samples the direction light goes on in, for a light subpath that arrived from `wo`
    /// (toward the previous vertex, nearer the light): the adjoint of [`Bsdf::sample`],
    /// whose weight is `f(wi, wo) |cos theta_i| / p(wi)` with the roles of the two directions
    /// swapped, so that a path has the same value traced from either end.
    ///
    /// Diffuse, mirror and metal are symmetric (the metal's Fresnel factor is taken at the
    /// one angle both directions make). A grating order is reciprocal in its geometry (order
    /// `m` from `a` leads to `b` exactly when order `m` from `b` leads to `a`) and in its
    /// efficiency (a function of `cos_in + cos_out`), but the metal's reflectance is taken at
    /// the incidence of the camera-side direction, which is `wi` here: a diffracted sample's
    /// weight is rescaled from `R(cos wo)` to `R(cos wi)`. The order is still chosen by its
    /// efficiency at the hero wavelength, which only changes the variance.
    #[inline]
    pub fn sample_adjoint(&self, wo: Vec3A, wl: &Wavelengths, sampler: &mut Sampler) -> Option<BsdfSample> {
        let mut s = self.sample(wo, wl, sampler)?;
        if let Bsdf::Grating { at, grating } = *self
            && s.terminates_secondary
        {
            let lambda = wl.lambda[0];
            let r_in = grating.metal.reflectance(lambda, wo.dot(at.n));
            let r_out = grating.metal.reflectance(lambda, s.wi.dot(at.n));
            s.weight.x *= if r_in > 0.0 { r_out / r_in } else { 0.0 };
        }
        Some(s)
    }

    /// `f(wo, wi) |cos theta_i|` at the path's wavelengths; 0 for delta lobes.
    #[inline(always)]
    pub fn eval(&self, wo: Vec3A, wi: Vec3A) -> Sampled {
        match *self {
            Bsdf::Diffuse { at, r } if wo.dot(at.n) > 0.0 => r * (wi.dot(at.n).max(0.0) / PI),
            _ => Vec4::ZERO,
        }
    }

    /// The density [`Bsdf::sample`] has for `wi`, per solid angle; 0 for delta lobes.
    #[inline(always)]
    pub fn pdf(&self, wo: Vec3A, wi: Vec3A) -> f32 {
        match *self {
            Bsdf::Diffuse { at, .. } if wo.dot(at.n) > 0.0 => wi.dot(at.n).max(0.0) / PI,
            _ => 0.0,
        }
    }
}

/// The mirror direction of `wo` about `n`.
#[inline]
pub fn reflect(wo: Vec3A, n: Vec3A) -> Vec3A {
    2.0 * wo.dot(n) * n - wo
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at() -> ShadingPoint {
        ShadingPoint { n: Vec3A::Z, tangent: Vec3A::X, uv: Vec2::ZERO }
    }

    #[test]
    fn diffuse_samples_weigh_eval_over_pdf_and_match_them() {
        let bsdf = Bsdf::Diffuse { at: at(), r: Vec4::new(0.2, 0.4, 0.6, 0.8) };
        let wo = Vec3A::new(0.3, -0.2, 0.9).normalize();
        let wl = Wavelengths::sample(0.3);
        let mut sampler = Sampler::for_sample(1, 2, 3);
        for _ in 0..100 {
            let s = bsdf.sample(wo, &wl, &mut sampler).unwrap();
            assert!(!s.delta && s.wi.z > 0.0 && (s.wi.length() - 1.0).abs() < 1e-5);
            assert!((bsdf.pdf(wo, s.wi) - s.pdf).abs() < 1e-5);
            let ratio = bsdf.eval(wo, s.wi) / s.pdf;
            assert!((ratio - s.weight).abs().max_element() < 1e-4, "{ratio} vs {}", s.weight);
        }
        // Below the surface, or seen from below: nothing.
        assert_eq!(bsdf.eval(wo, -Vec3A::Z), Vec4::ZERO);
        assert_eq!(bsdf.pdf(-wo, Vec3A::Z), 0.0);
    }

    #[test]
    fn delta_lobes_have_no_density_and_reflect() {
        let wo = Vec3A::new(0.6, 0.0, 0.8);
        let wl = Wavelengths::sample(0.5);
        let mut sampler = Sampler::for_sample(0, 0, 0);
        let mirror = Bsdf::Mirror { at: at(), r: Vec4::splat(0.9) };
        let s = mirror.sample(wo, &wl, &mut sampler).unwrap();
        assert!(s.delta && s.pdf == 0.0 && (s.wi - Vec3A::new(-0.6, 0.0, 0.8)).length() < 1e-6);
        assert_eq!(s.weight, Vec4::splat(0.9));
        assert!(mirror.is_delta());
        assert_eq!(mirror.eval(wo, s.wi), Vec4::ZERO);
        assert_eq!(mirror.pdf(wo, s.wi), 0.0);
    }
}
