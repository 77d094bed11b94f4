//! Bidirectional spectral path tracing (`integrator = "bdpt"`; Veach 1997, chapter 10, with
//! the vertex bookkeeping of pbrt-v4's `BDPTIntegrator`).
//!
//! # Subpaths
//!
//! Each sample traces a camera subpath `z_0 .. z_{t-1}` (`z_0` the pinhole, `z_1` where the
//! camera ray lands, then [`Bsdf::sample`]) and a light subpath `y_0 .. y_{s-1}` from the same
//! random stream: `y_0` a light chosen by [`Scene::choose_light`], either a point uniform on an
//! area emitter with a cosine-distributed direction (on either side of a two-sided one), or the
//! background as an environment light: a direction `w` uniform on the sphere and an origin
//! uniform on the disc of the scene's bounding sphere (radius `r`) perpendicular to `w`, as
//! pbrt-v4's `UniformInfiniteLight::SampleLe`; then [`Bsdf::sample_adjoint`]. Every vertex keeps
//! its throughput `beta`, and the densities of being sampled from either side, `p_fwd` (from
//! its own subpath) and `p_rev` (from the other side), per unit area (per solid angle at the
//! background). A camera subpath that leaves the scene ends at a background vertex.
//!
//! # Strategies and their contributions
//!
//! A path of `k = s + t` vertices (`k - 1 <= max_depth` segments) is made by every strategy
//! `(s, t)`, `t >= 1`, except `(1, 1)` (a light seen directly is left to the camera subpath,
//! which has no noise there), that connects the first `s` light vertices to the first `t` camera
//! vertices; delta vertices (mirror, metal, grating order) cannot be connected. With
//! `f~(a, b)` the BSDF times the cosine at the vertex toward the connection (what
//! [`Bsdf::eval`] returns) and `d` the connection's length, the unweighted contribution is
//!
//! - `s = 0`: `beta_z L_e(z_{t-1} -> z_{t-2})`, the camera subpath hitting a light;
//! - `s = 1`: a fresh light sample (point `y` with density `p_A`, or a background direction
//!   with density `p_w`): `beta_z f~_z L_e |cos_y| / (p_A d^2)`, or `beta_z f~_z L_e / p_w`;
//! - `t = 1`: light tracing: `beta_y f~_y W_e cos theta / d^2`, added ("splatted") to the pixel
//!   that `y_{s-1}` projects onto ([`crate::camera`] gives `W_e`); the splat of the sample of
//!   pixel `j` may land on any pixel;
//! - otherwise `beta_y f~_y f~_z beta_z / d^2`,
//!
//! each only when the connection is unoccluded. A pixel's value is (its camera estimates + the
//! splats it received) / the number of samples per pixel rendered: every pixel sends one light
//! subpath per sample, so light tracing, too, has one sample per pixel per sample index, and
//! passes of samples still add up exactly to the whole render; a crop of the image does not
//! (light paths of pixels outside it would splat into it).
//!
//! # Multiple importance sampling
//!
//! The power heuristic over all strategies that could have made the same path: with `p_i` the
//! density of strategy `i` for the path, the weight of `(s, t)` is
//! `1 / sum_i (p_i / p_s)^2`. The ratios follow from the per-vertex densities: moving the
//! connection one vertex toward the camera multiplies the ratio by `p_rev(z_i) / p_fwd(z_i)`,
//! one vertex toward the light by `p_rev(y_i) / p_fwd(y_i)`, with the densities at the
//! connection's ends (and their predecessors) recomputed for this connection. A strategy that
//! would connect at a delta vertex is skipped. A delta vertex is no free variable of the path:
//! its own densities count as 1, and the density of the vertex after it is the one of the last
//! vertex before it that is not a delta vertex, over the unfolded length of the way between
//! them (`p_w cos / (d_1 + d_2)^2`, exact for a flat mirror), so that the two sides of a
//! caustic's mirror or grating are compared as if it were not there. (Taking each segment's
//! own length instead, as pbrt-v4 does, underweights light tracing when the delta vertex is
//! much nearer the diffuse surface than the light: the caustic on the sphere of Figure 4(c)
//! kept the path tracer's speckles.)
//!
//! # Hero wavelengths
//!
//! Both subpaths carry the sample's four wavelengths. A grating order `m != 0` in either
//! subpath sends each wavelength its own way, so only the hero's strategy could have made
//! the path: as in path tracing the subpath's throughput keeps the hero's lane only, times 4
//! (its weight over the four hero choices becomes 1). Each subpath applies the factor 4 once;
//! a connection of two terminated subpaths is divided by 4 so that the full path has it once.
//!
//! Neither subpath uses Russian roulette before [`Settings::rr_depth`](crate::scene::Settings)
//! segments; after, the camera subpath continues with probability `min(0.95, max beta)` and a
//! light subpath with `min(0.95, max beta / max beta_0)`; the MIS weights leave the roulette
//! out (still unbiased: the weights of a path's strategies sum to 1).

use std::f32::consts::PI;

use glam::{Vec2, Vec3A, Vec4};

use crate::film::Splats;
use crate::geometry::{Frame, Ray};
use crate::material::{Bsdf, ShadingPoint};
use crate::sampler::{Sampler, cosine_hemisphere};
use crate::scene::{LightChoice, Scene, Trace};
use crate::spectral::{Cmf, N_LAMBDA, Sampled, Wavelengths};

#[derive(Clone, Copy, Debug)]
enum Kind<'a> {
    /// The pinhole.
    Camera,
    /// A point on an area emitter where a light subpath starts.
    Light { emitter: u32 },
    /// The background, in direction `n` from the scene.
    Background,
    /// A surface point: its BSDF (`None` for black) and its emitter, if it emits.
    Surface { bsdf: Option<Bsdf<'a>>, emitter: Option<u32> },
}

#[derive(Clone, Copy, Debug)]
struct Vertex<'a> {
    kind: Kind<'a>,
    p: Vec3A,
    /// The geometric normal as the shape orients it; for the background, the unit direction
    /// from the scene toward it.
    n: Vec3A,
    /// Unit direction toward the previous vertex of its subpath (the BSDF's `wo`).
    wo: Vec3A,
    beta: Sampled,
    /// Whether its subpath up to here ended the secondary wavelengths.
    terminated: bool,
    /// Whether its subpath left it through a delta lobe.
    delta: bool,
    pdf_fwd: f32,
    pdf_rev: f32,
}

impl<'a> Vertex<'a> {
    fn new(kind: Kind<'a>, p: Vec3A, n: Vec3A, beta: Sampled, pdf_fwd: f32) -> Self {
        Vertex { kind, p, n, wo: Vec3A::ZERO, beta, terminated: false, delta: false, pdf_fwd, pdf_rev: 0.0 }
    }

    /// Whether densities toward it are per area with a cosine (not the pinhole, not at infinity).
    fn on_surface(&self) -> bool {
        matches!(self.kind, Kind::Light { .. } | Kind::Surface { .. })
    }

    /// Whether a connection can end at it.
    fn connectible(&self) -> bool {
        match self.kind {
            Kind::Camera | Kind::Light { .. } => true,
            Kind::Background => false,
            Kind::Surface { bsdf, .. } => bsdf.is_some_and(|b| !b.is_delta()),
        }
    }

    /// The emitter it lies on, if any.
    fn emitter(&self) -> Option<u32> {
        match self.kind {
            Kind::Light { emitter } | Kind::Surface { emitter: Some(emitter), .. } => Some(emitter),
            _ => None,
        }
    }

    /// `f~` toward unit direction `w`: the BSDF times the cosine toward `w` at a surface.
    fn f(&self, w: Vec3A) -> Sampled {
        match self.kind {
            Kind::Surface { bsdf: Some(b), .. } => b.eval(self.wo, w),
            _ => Vec4::ZERO,
        }
    }
}

/// Unit direction from `a` to `b` and the squared distance (1 toward or from the background).
#[inline]
fn direction(a: &Vertex, b: &Vertex) -> (Vec3A, f32) {
    match (a.kind, b.kind) {
        (_, Kind::Background) => (b.n, 1.0),
        (Kind::Background, _) => (-a.n, 1.0),
        _ => {
            let d = b.p - a.p;
            let d2 = d.length_squared();
            (d / d2.sqrt(), d2)
        }
    }
}

/// A density with which a vertex sends a subpath on, before it is taken per unit area where
/// the subpath lands.
#[derive(Clone, Copy, Debug)]
enum Density {
    /// Per solid angle at the sending vertex.
    SolidAngle(f32),
    /// Per unit area across the direction (the background's parallel rays from its disc).
    Positional(f32),
}

/// The density `v` has as a light for sending light in unit direction `w`: an emitter's
/// cosine lobe (on either side of a two-sided one) or the background's disc.
fn light_density(scene: &Scene, v: &Vertex, w: Vec3A) -> Density {
    if matches!(v.kind, Kind::Background) {
        let r = scene.bounding_sphere().1;
        return Density::Positional(1.0 / (PI * r * r));
    }
    let Some(e) = v.emitter() else { return Density::SolidAngle(0.0) };
    let cos = w.dot(v.n);
    Density::SolidAngle(if scene.emitter(e).two_sided {
        cos.abs() / (2.0 * PI)
    } else if cos > 0.0 {
        cos / PI
    } else {
        0.0
    })
}

/// The density of `v` (reached from `prev`) sampling unit direction `w`.
fn sample_density(scene: &Scene, v: &Vertex, prev: Option<&Vertex>, w: Vec3A) -> Density {
    match v.kind {
        Kind::Camera => Density::SolidAngle(scene.camera().pdf_direction(w)),
        Kind::Light { .. } | Kind::Background => light_density(scene, v, w),
        Kind::Surface { bsdf, .. } => match (bsdf, prev) {
            (Some(b), Some(prev)) => Density::SolidAngle(b.pdf(direction(v, prev).0, w)),
            _ => Density::SolidAngle(0.0),
        },
    }
}

/// `density`, sent from `from`, per unit area at `to` (per solid angle at the background),
/// `dist` the length of the way there.
#[inline]
fn at_vertex(density: Density, w: Vec3A, dist: f32, to: &Vertex) -> f32 {
    if matches!(to.kind, Kind::Background) {
        return match density {
            Density::SolidAngle(p) => p,
            Density::Positional(_) => 0.0,
        };
    }
    let cos = if to.on_surface() { w.dot(to.n).abs() } else { 1.0 };
    match density {
        Density::SolidAngle(p) => p * cos / (dist * dist),
        Density::Positional(p) => p * cos,
    }
}

/// The density of sampling `next` from `v` (reached from `prev`), per unit area at `next`.
fn pdf(scene: &Scene, v: &Vertex, prev: Option<&Vertex>, next: &Vertex) -> f32 {
    let (w, d2) = direction(v, next);
    at_vertex(sample_density(scene, v, prev, w), w, d2.sqrt(), next)
}

/// Where `density`, sent from `from` toward `get(j)`, lands after passing the delta vertices
/// from `get(j)` down: the first vertex that is not one (its index), and the density per
/// unit area there over the unfolded length of the way (as if the delta vertices were flat
/// mirrors). A delta vertex is no free variable of the path, so the densities of the vertices
/// on either side of it are taken across it: strategies on either side of a caustic's mirror
/// or grating get weights that compare like ones without it.
fn through_deltas<'a>(
    get: &dyn Fn(usize) -> Vertex<'a>,
    from: &Vertex,
    mut j: usize,
    density: Density,
) -> (usize, f32) {
    let mut prev = *from;
    let mut v = get(j);
    let mut dist = direction(&prev, &v).1.sqrt();
    while j > 0 && v.delta {
        prev = v;
        j -= 1;
        v = get(j);
        dist += direction(&prev, &v).1.sqrt();
    }
    (j, at_vertex(density, direction(&prev, &v).0, dist, &v))
}

/// The density of `v` as the start of a light subpath: per unit area on an emitter, per solid
/// angle for the background.
fn pdf_light_origin(scene: &Scene, v: &Vertex) -> f32 {
    if matches!(v.kind, Kind::Background) {
        return scene.background_probability() / (4.0 * PI);
    }
    match v.emitter() {
        Some(e) => scene.emitter_probability(e) / scene.emitter(e).area(),
        None => 0.0,
    }
}

/// A direction uniform on the unit sphere.
#[inline]
fn uniform_sphere(u: Vec2) -> Vec3A {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.y;
    Vec3A::new(r * phi.cos(), r * phi.sin(), z)
}

/// Whether the segment between `a` and `b` is unoccluded; each end is left along its normal
/// `n` (zero for the pinhole) on the segment's side, and the ray is aimed from the one offset
/// end at the other (along the unoffset direction, a surface seen at a grazing angle would be
/// crossed short of its end).
fn visible<T: Trace>(scene: &Scene, a: Vec3A, na: Vec3A, b: Vec3A, nb: Vec3A) -> bool {
    let eps = scene.epsilon();
    let w = (b - a).normalize();
    let origin = a + eps * na * na.dot(w).signum();
    let end = b - eps * nb * nb.dot(w).signum();
    let d = end - origin;
    let dist = d.length();
    !T::occluded(scene, &Ray { origin, direction: d / dist, t_max: dist * (1.0 - 1e-4) })
}

/// Whether a ray from `a` (left along `na`) in direction `w` leaves the scene.
fn escapes<T: Trace>(scene: &Scene, a: Vec3A, na: Vec3A, w: Vec3A) -> bool {
    let origin = a + scene.epsilon() * na * na.dot(w).signum();
    !T::occluded(scene, &Ray::new(origin, w))
}

/// Continues a subpath from its last vertex along `ray`, sent with `density`, with throughput
/// `beta`, adding at most `max_vertices` vertices. A vertex's `pdf_fwd` is the density of the
/// last vertex before it that is not a delta vertex, taken across the delta vertices between
/// ([`through_deltas`]); a delta vertex's own densities are 0 (they count as 1 in the ratios).
#[allow(clippy::too_many_arguments, reason = "the state of one random walk")]
fn walk<'a, T: Trace>(
    scene: &'a Scene,
    mut ray: Ray,
    wl: &Wavelengths,
    sampler: &mut Sampler,
    mut beta: Sampled,
    mut density: Density,
    max_vertices: u32,
    adjoint: bool,
    path: &mut Vec<Vertex<'a>>,
) {
    let settings = scene.settings();
    let eps = scene.epsilon();
    let beta0 = beta.max_element();
    let mut terminated = false;
    // Length of the way from the last vertex that is not a delta vertex to the last vertex.
    let mut chain = 0.0;
    for bounces in 1..=max_vertices {
        let Some(hit) = T::intersect(scene, &ray) else {
            if !adjoint && scene.background().is_some() {
                let mut v = Vertex::new(Kind::Background, ray.origin, ray.direction, beta, 0.0);
                v.pdf_fwd = at_vertex(density, ray.direction, 1.0, &v);
                v.terminated = terminated;
                path.push(v);
            }
            return;
        };
        let prim = scene.primitive(hit.shape);
        let front = hit.normal.dot(ray.direction) < 0.0;
        let n = if front { hit.normal } else { -hit.normal };
        let wo = -ray.direction;
        let at = ShadingPoint { n, tangent: hit.tangent, uv: hit.uv };
        let bsdf = scene.material(prim.material).bsdf(at, wl);
        let mut v =
            Vertex::new(Kind::Surface { bsdf, emitter: prim.emitter }, hit.point, hit.normal, beta, 0.0);
        v.wo = wo;
        v.terminated = terminated;
        let last = path.last().expect("a subpath starts with a vertex");
        let d = if matches!(last.kind, Kind::Background) { 0.0 } else { (hit.point - last.p).length() };
        chain += d;
        v.pdf_fwd = at_vertex(density, ray.direction, chain, &v);
        path.push(v);
        if bounces == max_vertices {
            return;
        }
        let Some(bsdf) = bsdf else { return };
        let sample =
            if adjoint { bsdf.sample_adjoint(wo, wl, sampler) } else { bsdf.sample(wo, wl, sampler) };
        let Some(s) = sample else { return };
        if s.terminates_secondary {
            let mis = if terminated { 1.0 } else { N_LAMBDA as f32 };
            terminated = true;
            beta = Vec4::new(beta.x * s.weight.x * mis, 0.0, 0.0, 0.0);
        } else {
            beta *= s.weight;
        }
        let k = path.len() - 1;
        if s.delta {
            path[k].delta = true;
            path[k].pdf_fwd = 0.0;
        } else {
            let cur = path[k];
            let (j, rev) = through_deltas(&|i| path[i], &cur, k - 1, Density::SolidAngle(bsdf.pdf(s.wi, wo)));
            path[j].pdf_rev = rev;
            density = Density::SolidAngle(s.pdf);
            chain = 0.0;
        }
        ray = Ray::new(hit.point + eps * n, s.wi);
        if bounces >= settings.rr_depth {
            let q = (beta.max_element() / beta0).min(0.95);
            if q.is_nan() || sampler.uniform() >= q {
                return;
            }
            beta /= q;
        }
        if beta.max_element() <= 0.0 {
            return;
        }
    }
}

/// The camera subpath from the pinhole along `ray`.
fn camera_subpath<'a, T: Trace>(
    scene: &'a Scene,
    ray: Ray,
    wl: &Wavelengths,
    sampler: &mut Sampler,
    path: &mut Vec<Vertex<'a>>,
) {
    let cam = scene.camera();
    path.push(Vertex::new(Kind::Camera, cam.origin(), Vec3A::ZERO, Vec4::ONE, 0.0));
    let density = Density::SolidAngle(cam.pdf_direction(ray.direction));
    walk::<T>(scene, ray, wl, sampler, Vec4::ONE, density, scene.settings().max_depth, false, path);
}

/// A light subpath: a light chosen by [`Scene::choose_light`], then a random walk.
fn light_subpath<'a, T: Trace>(
    scene: &'a Scene,
    wl: &Wavelengths,
    sampler: &mut Sampler,
    path: &mut Vec<Vertex<'a>>,
) {
    let Some((choice, pmf)) = scene.choose_light(sampler.uniform()) else { return };
    let max_vertices = scene.settings().max_depth - 1;
    match choice {
        LightChoice::Emitter(e) => {
            let em = scene.emitter(e);
            let (p, n) = scene.primitive(em.primitive).shape.sample_area(sampler.uniform2());
            let (d, mut pdf_dir) = cosine_hemisphere(sampler.uniform2());
            let mut side = n;
            if em.two_sided {
                pdf_dir *= 0.5;
                if sampler.uniform() < 0.5 {
                    side = -n;
                }
            }
            let w = Frame::new(side).to_world(d);
            let pdf_pos = pmf / em.area();
            let le = em.radiance.sample(wl);
            path.push(Vertex::new(Kind::Light { emitter: e }, p, n, le / pdf_pos, pdf_pos));
            if pdf_dir <= 0.0 || max_vertices == 0 {
                return;
            }
            let beta = le * (w.dot(n).abs() / (pdf_pos * pdf_dir));
            let ray = Ray::new(p + scene.epsilon() * side, w);
            walk::<T>(scene, ray, wl, sampler, beta, Density::SolidAngle(pdf_dir), max_vertices, true, path);
        }
        LightChoice::Background => {
            let Some(bg) = scene.background() else { return };
            let w = uniform_sphere(sampler.uniform2());
            let (c, r) = scene.bounding_sphere();
            // The concentric disc point of the cosine map, on the disc of radius r across w.
            let (disc, _) = cosine_hemisphere(sampler.uniform2());
            let f = Frame::new(w);
            let origin = c + r * (-w + disc.x * f.s + disc.y * f.t);
            let pdf_pos = 1.0 / (PI * r * r);
            let pdf_dir = 1.0 / (4.0 * PI);
            let le = bg.sample(wl);
            let pdf_w = pmf * pdf_dir;
            path.push(Vertex::new(Kind::Background, origin, -w, le / pdf_w, pdf_w));
            if max_vertices == 0 {
                return;
            }
            let beta = le / (pmf * pdf_pos * pdf_dir);
            // The first hit's density is the disc's, projected: not a solid angle at a point.
            let ray = Ray::new(origin, w);
            walk::<T>(scene, ray, wl, sampler, beta, Density::Positional(pdf_pos), max_vertices, true, path);
        }
    }
}

/// The power-heuristic weight of strategy `(s, t)`; `sampled` replaces `light[0]` when
/// `s == 1` and `camera[0]` when `t == 1`.
fn mis_weight(
    scene: &Scene,
    camera: &[Vertex],
    light: &[Vertex],
    sampled: Option<&Vertex>,
    s: usize,
    t: usize,
) -> f32 {
    if s + t == 2 {
        return 1.0;
    }
    let cam =
        |i: usize| if t == 1 && i == 0 { sampled.expect("a sampled camera vertex") } else { &camera[i] };
    let lig = |i: usize| if s == 1 && i == 0 { sampled.expect("a sampled light vertex") } else { &light[i] };
    let pt = cam(t - 1);
    let pt_minus = (t >= 2).then(|| cam(t - 2));
    let qs = (s >= 1).then(|| lig(s - 1));
    let qs_minus = (s >= 2).then(|| lig(s - 2));
    // The reverse densities at the connection's ends, and at the vertices before them (across
    // any delta vertices, which then count as 1), for this connection.
    let pt_rev = match qs {
        Some(qs) => pdf(scene, qs, qs_minus, pt),
        None => pdf_light_origin(scene, pt),
    };
    let cam_back = pt_minus.map(|pm| {
        let w = direction(pt, pm).0;
        let density = match qs {
            Some(qs) => sample_density(scene, pt, Some(qs), w),
            None => light_density(scene, pt, w),
        };
        through_deltas(&|i| *cam(i), pt, t - 2, density)
    });
    let qs_rev = qs.map(|qs| pdf(scene, pt, pt_minus, qs));
    let light_back = qs_minus.map(|qm| {
        let qs = qs.expect("s >= 2");
        through_deltas(&|i| *lig(i), qs, s - 2, sample_density(scene, qs, Some(pt), direction(qs, qm).0))
    });
    let remap = |p: f32| if p != 0.0 { p } else { 1.0 };
    let cam_rev = |i: usize| {
        if i == t - 1 {
            return pt_rev;
        }
        match cam_back {
            Some((j, rev)) if i == j => rev,
            Some((j, _)) if i > j => 0.0,
            _ => cam(i).pdf_rev,
        }
    };
    let cam_delta = |i: usize| i != t - 1 && cam(i).delta;
    let mut sum = 0.0;
    let mut ri = 1.0;
    for i in (1..t).rev() {
        ri *= remap(cam_rev(i)) / remap(cam(i).pdf_fwd);
        if !cam_delta(i) && !cam_delta(i - 1) {
            sum += ri * ri;
        }
    }
    let light_rev = |i: usize| {
        if i + 1 == s {
            return qs_rev.expect("s >= 1");
        }
        match light_back {
            Some((j, rev)) if i == j => rev,
            Some((j, _)) if i > j => 0.0,
            _ => lig(i).pdf_rev,
        }
    };
    let light_delta = |i: usize| i + 1 != s && lig(i).delta;
    ri = 1.0;
    for i in (0..s).rev() {
        ri *= remap(light_rev(i)) / remap(lig(i).pdf_fwd);
        let after_delta = i > 0 && light_delta(i - 1);
        if !light_delta(i) && !after_delta {
            sum += ri * ri;
        }
    }
    1.0 / (1.0 + sum)
}

/// What the connection of strategy `(s, t)` brings (MIS-weighted), and the film position it
/// goes to if it is a light-tracing splat (`t == 1`) rather than the sample's own pixel.
fn connect<T: Trace>(
    scene: &Scene,
    camera: &[Vertex],
    light: &[Vertex],
    s: usize,
    t: usize,
    wl: &Wavelengths,
    sampler: &mut Sampler,
) -> Option<(Sampled, Option<Vec2>)> {
    let mut sampled = None;
    let mut raster = None;
    let l = if s == 0 {
        let pt = &camera[t - 1];
        match pt.kind {
            Kind::Background => pt.beta * scene.background()?.sample(wl),
            Kind::Surface { emitter: Some(e), .. } => {
                let em = scene.emitter(e);
                if !(em.two_sided || pt.wo.dot(pt.n) > 0.0) {
                    return None;
                }
                pt.beta * em.radiance.sample(wl)
            }
            _ => return None,
        }
    } else if t == 1 {
        let qs = &light[s - 1];
        if !qs.connectible() {
            return None;
        }
        let cam = scene.camera();
        let d = cam.origin() - qs.p;
        let d2 = d.length_squared();
        let w = d / d2.sqrt();
        let (p, cos) = cam.raster(-w)?;
        let importance = 1.0 / (cam.film_area() * cos * cos * cos * d2);
        let f = match qs.kind {
            Kind::Light { emitter } => {
                let cos_l = w.dot(qs.n);
                if !(cos_l > 0.0 || scene.emitter(emitter).two_sided) {
                    return None;
                }
                Vec4::splat(cos_l.abs())
            }
            _ => qs.f(w),
        };
        let l = qs.beta * f * importance;
        if l.max_element() <= 0.0 || !visible::<T>(scene, qs.p, qs.n, cam.origin(), Vec3A::ZERO) {
            return None;
        }
        sampled = Some(Vertex::new(Kind::Camera, cam.origin(), Vec3A::ZERO, Vec4::splat(importance), 0.0));
        raster = Some(p);
        l
    } else if s == 1 {
        let pt = &camera[t - 1];
        if !pt.connectible() {
            return None;
        }
        let (choice, pmf) = scene.choose_light(sampler.uniform())?;
        let u = sampler.uniform2();
        match choice {
            LightChoice::Emitter(e) => {
                let em = scene.emitter(e);
                let (p, n) = scene.primitive(em.primitive).shape.sample_area(u);
                let d = p - pt.p;
                let d2 = d.length_squared();
                let w = d / d2.sqrt();
                let cos_l = -w.dot(n);
                if !(cos_l > 0.0 || (em.two_sided && cos_l < 0.0)) {
                    return None;
                }
                let pdf_pos = pmf / em.area();
                let le = em.radiance.sample(wl);
                let l = pt.beta * pt.f(w) * le * (cos_l.abs() / (pdf_pos * d2));
                if l.max_element() <= 0.0 || !visible::<T>(scene, pt.p, pt.n, p, n) {
                    return None;
                }
                sampled = Some(Vertex::new(Kind::Light { emitter: e }, p, n, le / pdf_pos, pdf_pos));
                l
            }
            LightChoice::Background => {
                let w = uniform_sphere(u);
                let pdf_w = pmf / (4.0 * PI);
                let le = scene.background()?.sample(wl);
                let l = pt.beta * pt.f(w) * le / pdf_w;
                if l.max_element() <= 0.0 || !escapes::<T>(scene, pt.p, pt.n, w) {
                    return None;
                }
                sampled = Some(Vertex::new(Kind::Background, pt.p, w, le / pdf_w, pdf_w));
                l
            }
        }
    } else {
        let (qs, pt) = (&light[s - 1], &camera[t - 1]);
        if !qs.connectible() || !pt.connectible() {
            return None;
        }
        let d = qs.p - pt.p;
        let d2 = d.length_squared();
        let w = d / d2.sqrt();
        let l = qs.beta * qs.f(-w) * pt.f(w) * pt.beta / d2;
        if l.max_element() <= 0.0 || !visible::<T>(scene, pt.p, pt.n, qs.p, qs.n) {
            return None;
        }
        l
    };
    let both_terminated = camera[t - 1].terminated && s >= 2 && light[s - 1].terminated;
    let l = if both_terminated { l / N_LAMBDA as f32 } else { l };
    let weight = mis_weight(scene, camera, light, sampled.as_ref(), s, t);
    Some((l * weight, raster))
}

/// Radiance arriving along the camera `ray` at the sample's wavelengths by bidirectional path
/// tracing, rays traced by `T`. Light-tracing contributions go to `splats` (any pixel); the
/// return value is what the sample's own pixel gets.
pub fn radiance<T: Trace>(
    scene: &Scene,
    ray: Ray,
    wl: &Wavelengths,
    sampler: &mut Sampler,
    cmf: &Cmf,
    splats: &Splats,
) -> Sampled {
    let max_depth = scene.settings().max_depth as usize;
    let mut camera = Vec::with_capacity(max_depth + 2);
    let mut light = Vec::with_capacity(max_depth + 1);
    camera_subpath::<T>(scene, ray, wl, sampler, &mut camera);
    light_subpath::<T>(scene, wl, sampler, &mut light);
    let mut l = Vec4::ZERO;
    for t in 1..=camera.len() {
        for s in 0..=light.len() {
            // (1, 1) would light-trace what the camera sees of the lights directly: left to
            // (0, 2), which has no noise there.
            if s + t < 2 || s + t - 1 > max_depth || (s == 1 && t == 1) {
                continue;
            }
            let Some((c, raster)) = connect::<T>(scene, &camera, &light, s, t, wl, sampler) else { continue };
            match raster {
                Some(p) => splats.add(cmf, p.x as usize, p.y as usize, wl, c),
                None => l += c,
            }
        }
    }
    l
}
