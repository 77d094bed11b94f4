//! Unidirectional spectral path tracing.
//!
//! At every diffuse vertex the path takes two samples of the light it receives: a point on an
//! emitter (next-event estimation, with a shadow ray) and a cosine-weighted direction that
//! continues the path; where the continued path hits an emitter, the two are combined by
//! multiple importance sampling with the power heuristic (Veach 1997). Mirror, metal and
//! grating vertices are delta lobes, followed without light sampling. After
//! [`Settings::rr_depth`](crate::scene::Settings) segments, Russian roulette continues a path
//! with probability min(0.95, largest throughput), as Mitsuba 3 does; no path is longer than
//! `max_depth` segments. Rays that leave the scene see the background, if any.

use std::f32::consts::PI;

use glam::{Vec3A, Vec4};

use crate::geometry::{Frame, Ray, Shape};
use crate::material::{Grating, Material, grating};
use crate::sampler::Sampler;
use crate::scene::{Scene, cosine_hemisphere, power_heuristic};
use crate::spectral::{Sampled, Wavelengths};

/// Radiance arriving along `ray` at the path's wavelengths.
pub fn radiance(scene: &Scene, mut ray: Ray, wl: &mut Wavelengths, sampler: &mut Sampler) -> Sampled {
    let settings = scene.settings();
    let eps = scene.epsilon();
    let mut l = Vec4::ZERO;
    let mut beta = Vec4::ONE;
    let mut specular = true;
    let mut bsdf_pdf = 0.0;
    let mut prev = ray.origin;
    for depth in 1..=settings.max_depth {
        let Some(hit) = scene.intersect(&ray) else {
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
        match scene.material(prim.material) {
            Material::Diffuse(refl) => {
                let r = refl.sample(hit.uv, wl);
                if let Some(ls) = scene.sample_light(hit.point, sampler.uniform(), sampler.uniform2()) {
                    let cos = n.dot(ls.wi);
                    if cos > 0.0 {
                        let shadow =
                            Ray { origin, direction: ls.wi, t_max: ls.distance * (1.0 - 1e-4) - eps };
                        if !scene.occluded(&shadow) {
                            let p_bsdf = cos / PI;
                            let w = power_heuristic(ls.pdf, p_bsdf);
                            let le = scene.emitter(ls.emitter).radiance.sample(wl);
                            l += beta * r * le * (cos / PI * w / ls.pdf);
                        }
                    }
                }
                let (d, pdf) = cosine_hemisphere(sampler.uniform2());
                ray = Ray::new(origin, Frame::new(n).to_world(d));
                bsdf_pdf = pdf;
                beta *= r;
                specular = false;
            }
            Material::Mirror(s) => {
                beta *= s.sample(wl);
                ray = Ray::new(origin, reflect(ray.direction, n));
                specular = true;
            }
            Material::Conductor(m) => {
                let cos = -ray.direction.dot(n);
                beta *= Vec4::from_array(wl.lambda.map(|lambda| m.reflectance(lambda, cos)));
                ray = Ray::new(origin, reflect(ray.direction, n));
                specular = true;
            }
            Material::Grating(g) => {
                let Shape::Disk(disk) = prim.shape else { break };
                let r = Grating::radial(hit.point, disk.centre, disk.normal);
                let mut orders =
                    [grating::Order { m: 0, direction: Vec3A::ZERO, efficiency: 0.0 }; grating::ORDERS];
                let k = g.orders(ray.direction, n, r, wl.lambda[0], &mut orders);
                let total: f32 = orders[..k].iter().map(|o| o.efficiency).sum();
                if total.is_nan() || total <= 0.0 {
                    break;
                }
                let mut u = sampler.uniform() * total;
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
                let cos_in = -ray.direction.dot(n);
                if chosen.m == 0 {
                    let f = wl.lambda.map(|lambda| {
                        g.efficiency(0, lambda, cos_in, cos_in) * g.metal.reflectance(lambda, cos_in)
                    });
                    beta *= Vec4::from_array(f) / p;
                } else {
                    let mis = wl.terminate_secondary();
                    let f = chosen.efficiency * g.metal.reflectance(wl.lambda[0], cos_in);
                    beta = Vec4::new(beta.x * f / p * mis, 0.0, 0.0, 0.0);
                }
                ray = Ray::new(origin, chosen.direction);
                specular = true;
            }
            Material::Black => break,
        }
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

#[inline]
fn reflect(d: Vec3A, n: Vec3A) -> Vec3A {
    d - 2.0 * d.dot(n) * n
}
