//! Unidirectional spectral path tracing (`integrator = "path"`).
//!
//! The integrator knows materials only through their [`Bsdf`](crate::material::Bsdf): at
//! every vertex whose BSDF is not all delta lobes the path takes two samples of the light it
//! receives, a point on an emitter (next-event estimation, with a shadow ray, weighted by
//! [`Bsdf::eval`](crate::material::Bsdf::eval)) and the direction
//! [`Bsdf::sample`](crate::material::Bsdf::sample) draws to continue the path; where the
//! continued path hits an emitter, the two are combined by multiple importance sampling with
//! the power heuristic (Veach 1997) over the light's and the BSDF's densities. Delta lobes
//! (mirror, metal, grating orders) are followed without light sampling; a sample that ends the
//! secondary wavelengths (a grating order other than 0) ends them here. After
//! [`Settings::rr_depth`](crate::scene::Settings) segments, Russian roulette continues a path
//! with probability min(0.95, largest throughput), as Mitsuba 3 does; no path is longer than
//! `max_depth` segments. Rays that leave the scene see the background, if any.

use glam::Vec4;

use crate::geometry::Ray;
use crate::material::ShadingPoint;
use crate::sampler::{Sampler, power_heuristic};
use crate::scene::{Scene, Trace};
use crate::spectral::{Sampled, Wavelengths};

/// Radiance arriving along `ray` at the path's wavelengths, rays traced by `T` (the BVH, or
/// the brute-force reference: chosen once per render, not per ray).
pub fn radiance<T: Trace>(
    scene: &Scene,
    mut ray: Ray,
    wl: &mut Wavelengths,
    sampler: &mut Sampler,
) -> Sampled {
    let settings = scene.settings();
    let eps = scene.epsilon();
    let mut l = Vec4::ZERO;
    let mut beta = Vec4::ONE;
    let mut specular = true;
    let mut bsdf_pdf = 0.0;
    let mut prev = ray.origin;
    for depth in 1..=settings.max_depth {
        let Some(hit) = T::intersect(scene, &ray) else {
            if let Some(bg) = scene.background() {
                l += beta * bg.sample(wl);
            }
            break;
        };
        let prim = scene.primitive(hit.shape);
        let front = hit.normal.dot(ray.direction) < 0.0;
        if let Some(e) = prim.emitter {
            let em = scene.emitter(e);
            if front || em.two_sided {
                let w = if specular {
                    1.0
                } else {
                    power_heuristic(bsdf_pdf, scene.light_pdf(e, prev, &hit, ray.direction))
                };
                l += beta * em.radiance.sample(wl) * w;
            }
        }
        if depth == settings.max_depth {
            break;
        }
        let n = if front { hit.normal } else { -hit.normal };
        let origin = hit.point + eps * n;
        let wo = -ray.direction;
        let at = ShadingPoint { n, tangent: hit.tangent, uv: hit.uv };
        let Some(bsdf) = scene.material(prim.material).bsdf(at, wl) else { break };
        if !bsdf.is_delta()
            && let Some(ls) = scene.sample_light(hit.point, sampler.uniform(), sampler.uniform2())
        {
            let f = bsdf.eval(wo, ls.wi);
            if f.max_element() > 0.0 {
                // Aimed from the offset origin at the light point itself: along `ls.wi` from
                // the offset origin, a light seen at a grazing angle would be crossed short of
                // the point by more than any margin, and shadow itself.
                let to_light = hit.point + ls.distance * ls.wi - origin;
                let d = to_light.length();
                let shadow = Ray { origin, direction: to_light / d, t_max: d * (1.0 - 1e-4) };
                if !T::occluded(scene, &shadow) {
                    let w = power_heuristic(ls.pdf, bsdf.pdf(wo, ls.wi));
                    let le = scene.emitter(ls.emitter).radiance.sample(wl);
                    l += beta * f * le * (w / ls.pdf);
                }
            }
        }
        let Some(s) = bsdf.sample(wo, wl, sampler) else { break };
        if s.terminates_secondary {
            let mis = wl.terminate_secondary();
            beta = Vec4::new(beta.x * s.weight.x * mis, 0.0, 0.0, 0.0);
        } else {
            beta *= s.weight;
        }
        ray = Ray::new(origin, s.wi);
        bsdf_pdf = s.pdf;
        specular = s.delta;
        prev = hit.point;
        if depth >= settings.rr_depth {
            let q = beta.max_element().min(0.95);
            if q.is_nan() || sampler.uniform() >= q {
                break;
            }
            beta /= q;
        }
        if beta.max_element() <= 0.0 {
            break;
        }
    }
    l
}
