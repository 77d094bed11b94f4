//! A scene ready to render: geometry in a BVH, materials, emitters, camera and settings.
//! [`file`](mod@file) reads one from the TOML format of `docs/scenes.md`.

pub mod file;

use std::path::PathBuf;

use glam::{Vec2, Vec3A};

use crate::camera::Camera;
use crate::geometry::{Bvh, Hit, Primitive, Ray};
use crate::integrator::Integrator;
use crate::material::Material;
use crate::spectral::Spd;

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Samples per pixel.
    pub spp: u32,
    /// Longest path, in segments: 1 sees emitters only, 2 adds direct light, and so on
    /// (Mitsuba 3's `max_depth`).
    pub max_depth: u32,
    /// Paths longer than this many segments are continued with Russian roulette.
    pub rr_depth: u32,
    /// Seed of the random numbers.
    pub seed: u64,
    /// The light-transport estimator.
    pub integrator: Integrator,
}

impl Default for Settings {
    fn default() -> Self {
        Settings { spp: 64, max_depth: 8, rr_depth: 5, seed: 0, integrator: Integrator::Path }
    }
}

/// The largest probability with which bidirectional path tracing samples the background when
/// the scene also has area emitters.
pub const BACKGROUND_PROBABILITY_CAP: f32 = 0.1;

/// A light-emitting primitive.
#[derive(Clone, Debug)]
pub struct Emitter {
    /// Its primitive, as the BVH orders them.
    pub primitive: u32,
    /// Emitted radiance.
    pub radiance: Spd,
    /// Whether it emits from both sides (otherwise along its normal only).
    pub two_sided: bool,
    area: f32,
}

impl Emitter {
    /// Its area.
    pub fn area(&self) -> f32 {
        self.area
    }
}

/// A light a bidirectional light subpath starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightChoice {
    /// The uniform background, as an environment light around the scene.
    Background,
    /// An area emitter.
    Emitter(u32),
}

/// A point sampled on an emitter, seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point to the light point.
    pub wi: Vec3A,
    /// Distance to it.
    pub distance: f32,
    /// Density of the sample per solid angle at the shading point.
    pub pdf: f32,
    /// The emitter.
    pub emitter: u32,
}

/// A scene.
#[derive(Clone, Debug)]
pub struct Scene {
    bvh: Bvh,
    materials: Vec<Material>,
    emitters: Vec<Emitter>,
    /// Cumulative selection probabilities of the emitters (by emitted power).
    light_cdf: Vec<f32>,
    background: Option<Spd>,
    /// Probability that a bidirectional light sample is the background.
    background_probability: f32,
    /// Centre and radius of a sphere around every shape.
    sphere: (Vec3A, f32),
    camera: Camera,
    settings: Settings,
    epsilon: f32,
    brute_force: bool,
    inputs: Vec<PathBuf>,
    warnings: Vec<String>,
}

/// An emitter before the BVH is built: index into the primitive list given to [`Scene::new`].
#[derive(Clone, Debug)]
pub struct EmitterSpec {
    /// Index of the primitive in the list.
    pub primitive: usize,
    /// Emitted radiance.
    pub radiance: Spd,
    /// Emits from both sides.
    pub two_sided: bool,
}

impl Scene {
    /// Assembles a scene; `prims[i].emitter` is set from `emitters`.
    pub fn new(
        mut prims: Vec<Primitive>,
        materials: Vec<Material>,
        emitters: Vec<EmitterSpec>,
        background: Option<Spd>,
        camera: Camera,
        settings: Settings,
    ) -> Self {
        for (e, spec) in emitters.iter().enumerate() {
            prims[spec.primitive].emitter = Some(e as u32);
        }
        let areas: Vec<f32> = emitters.iter().map(|e| prims[e.primitive].shape.area()).collect();
        let bvh = Bvh::new(prims);
        let mut where_now = vec![0u32; bvh.primitives().len()];
        for i in 0..bvh.primitives().len() as u32 {
            where_now[bvh.original_index(i) as usize] = i;
        }
        let emitters: Vec<Emitter> = emitters
            .into_iter()
            .zip(areas)
            .map(|(s, area)| Emitter {
                primitive: where_now[s.primitive],
                radiance: s.radiance,
                two_sided: s.two_sided,
                area,
            })
            .collect();
        let power: Vec<f32> = emitters
            .iter()
            .map(|e| e.area * e.radiance.luminance().max(1e-12) * if e.two_sided { 2.0 } else { 1.0 })
            .collect();
        let mut acc = 0.0;
        let mut light_cdf: Vec<f32> = power
            .iter()
            .map(|p| {
                acc += p;
                acc
            })
            .collect();
        // Divided by the sum itself, so that the last entry is exactly 1.
        for c in &mut light_cdf {
            *c /= acc;
        }
        let epsilon = 1e-5 * bvh.bounds().diagonal().max(1.0);
        let b = bvh.bounds();
        let sphere = if b.min.cmple(b.max).all() {
            (b.centre(), (0.5 * b.diagonal()).max(1e-3))
        } else {
            (Vec3A::ZERO, 1.0)
        };
        // Emitted power over pi, as `light_cdf` weighs the emitters: area x luminance per side;
        // the background sends L over the sphere's disc into every direction: 4 pi r^2 L.
        let background_probability = match &background {
            None => 0.0,
            Some(_) if emitters.is_empty() => 1.0,
            Some(bg) => {
                let p_bg = 4.0 * std::f32::consts::PI * sphere.1 * sphere.1 * bg.luminance().max(0.0);
                // Capped at a tenth: the background's power is spread over a disc the size of
                // the scene, most of which lights geometry the camera does not see, and camera
                // subpaths find a uniform background well by themselves, while the area
                // lights are what caustics come from (on Figure 4(c) at 100 x 75 a cap of 1/2
                // gave the sphere's pixels about 1.5 times the error at equal time).
                (p_bg / (p_bg + acc)).min(BACKGROUND_PROBABILITY_CAP)
            }
        };
        Scene {
            bvh,
            materials,
            emitters,
            light_cdf,
            background,
            background_probability,
            sphere,
            camera,
            settings,
            epsilon,
            brute_force: false,
            inputs: Vec::new(),
            warnings: Vec::new(),
        }
    }

    /// The files the scene was read from: the scene file and every file it names (tables,
    /// textures, meshes, spectra), as given or resolved against the scene's folder. Empty for
    /// a scene built in code. An output must never be one of them.
    pub fn inputs(&self) -> &[PathBuf] {
        &self.inputs
    }

    /// Records the files the scene was read from (see [`Scene::inputs`]).
    pub(crate) fn set_inputs(&mut self, inputs: Vec<PathBuf>) {
        self.inputs = inputs;
    }

    /// What the scene file asks for that is rendered otherwise: material colours and texels
    /// that no reflectance has, rendered with the nearest colour one can have (clamped onto a
    /// table's cube, or mapped onto a direct method's hull). The command line prints them as
    /// warnings.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    pub(crate) fn set_warnings(&mut self, warnings: Vec<String>) {
        self.warnings = warnings;
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Changes the settings (from the command line, say).
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    /// Replaces the camera (a new resolution, say).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    /// Offset that keeps rays from hitting the surface they leave.
    pub fn epsilon(&self) -> f32 {
        self.epsilon
    }

    /// Radiance of rays that leave the scene.
    pub fn background(&self) -> Option<&Spd> {
        self.background.as_ref()
    }

    /// Tests every primitive for every ray instead of using the BVH (same image, slower: the
    /// baseline of the render benchmark). Read once per render ([`Scene::brute_force`]).
    pub fn set_brute_force(&mut self, on: bool) {
        self.brute_force = on;
    }

    /// Whether renders trace rays by testing every primitive ([`BruteForce`]) instead of with
    /// the BVH ([`Accelerated`]).
    pub fn brute_force(&self) -> bool {
        self.brute_force
    }

    /// A primitive by the index a [`Hit`] carries.
    #[inline]
    pub fn primitive(&self, index: u32) -> &Primitive {
        &self.bvh.primitives()[index as usize]
    }

    /// A material.
    #[inline]
    pub fn material(&self, index: u32) -> &Material {
        &self.materials[index as usize]
    }

    /// An emitter.
    #[inline]
    pub fn emitter(&self, index: u32) -> &Emitter {
        &self.emitters[index as usize]
    }

    fn selection_probability(&self, e: usize) -> f32 {
        self.light_cdf[e] - if e == 0 { 0.0 } else { self.light_cdf[e - 1] }
    }

    /// Samples a point on an emitter (chosen by power, then uniform over its area) as seen
    /// from `x`; `None` if there is none or it faces away.
    #[inline]
    pub fn sample_light(&self, x: Vec3A, u_select: f32, u: Vec2) -> Option<LightSample> {
        if self.emitters.is_empty() {
            return None;
        }
        let e = self.light_cdf.partition_point(|&c| c <= u_select).min(self.emitters.len() - 1);
        let em = &self.emitters[e];
        let (p, n) = self.primitive(em.primitive).shape.sample_area(u);
        let d = p - x;
        let dist2 = d.length_squared();
        let distance = dist2.sqrt();
        let wi = d / distance;
        let cos_l = -wi.dot(n);
        if !(cos_l > 1e-7 || (em.two_sided && cos_l < -1e-7)) {
            return None;
        }
        let pdf = self.selection_probability(e) / em.area * dist2 / cos_l.abs();
        Some(LightSample { wi, distance, pdf, emitter: e as u32 })
    }

    /// A sphere (centre, radius) holding every shape: where the background, as an
    /// environment light, sends its light from.
    pub fn bounding_sphere(&self) -> (Vec3A, f32) {
        self.sphere
    }

    /// The probability that a light sample of bidirectional path tracing is the background
    /// (0 without one, 1 without area emitters, else its share of the power, at most
    /// [`BACKGROUND_PROBABILITY_CAP`]); the emitters share the rest by power.
    pub fn background_probability(&self) -> f32 {
        self.background_probability
    }

    /// The probability that a light sample of bidirectional path tracing is emitter `e`.
    #[inline]
    pub fn emitter_probability(&self, e: u32) -> f32 {
        (1.0 - self.background_probability) * self.selection_probability(e as usize)
    }

    /// Chooses the light of a bidirectional light sample from a uniform `u`, and its
    /// probability; `None` when the scene has no light.
    #[inline]
    pub fn choose_light(&self, u: f32) -> Option<(LightChoice, f32)> {
        let p_bg = self.background_probability;
        if u < p_bg {
            return Some((LightChoice::Background, p_bg));
        }
        if self.emitters.is_empty() {
            return None;
        }
        // The rest of u, rescaled to [0, 1), picks an emitter by power.
        let v = ((u - p_bg) / (1.0 - p_bg)).min(1.0 - f32::EPSILON);
        let e = self.light_cdf.partition_point(|&c| c <= v).min(self.emitters.len() - 1) as u32;
        Some((LightChoice::Emitter(e), self.emitter_probability(e)))
    }

    /// The emitters.
    pub fn emitters(&self) -> &[Emitter] {
        &self.emitters
    }

    /// The density [`Scene::sample_light`] has for reaching `hit` on emitter `e` from `x`,
    /// per solid angle.
    #[inline]
    pub fn light_pdf(&self, e: u32, x: Vec3A, hit: &Hit, direction: Vec3A) -> f32 {
        let em = &self.emitters[e as usize];
        let cos_l = direction.dot(hit.normal).abs();
        let dist2 = (hit.point - x).length_squared();
        self.selection_probability(e as usize) / em.area * dist2 / cos_l.max(1e-12)
    }
}

/// How rays find what they hit. The integrator is generic over it, so the choice between the
/// BVH and the brute-force reference is made once per render, not tested on every ray.
pub trait Trace {
    /// The nearest hit along `ray`.
    fn intersect(scene: &Scene, ray: &Ray) -> Option<Hit>;
    /// Whether anything lies between `ray.origin` and distance `ray.t_max`.
    fn occluded(scene: &Scene, ray: &Ray) -> bool;
}

/// Rays traced through the scene's BVH.
pub struct Accelerated;

/// Rays tested against every primitive: the reference the BVH must agree with.
pub struct BruteForce;

impl Trace for Accelerated {
    #[inline(always)]
    fn intersect(scene: &Scene, ray: &Ray) -> Option<Hit> {
        scene
            .bvh
            .intersect(ray)
            .map(|(t, i, params)| scene.bvh.primitives()[i as usize].hit(ray, t, params, i))
    }

    #[inline(always)]
    fn occluded(scene: &Scene, ray: &Ray) -> bool {
        scene.bvh.occluded(ray)
    }
}

impl Trace for BruteForce {
    fn intersect(scene: &Scene, ray: &Ray) -> Option<Hit> {
        scene
            .bvh
            .intersect_brute_force(ray)
            .map(|(t, i, params)| scene.bvh.primitives()[i as usize].hit(ray, t, params, i))
    }

    fn occluded(scene: &Scene, ray: &Ray) -> bool {
        scene.bvh.occluded_brute_force(ray)
    }
}
