//! Rendering an image: tiles in parallel (rayon), each pixel with its own random stream.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec2;
use rayon::prelude::*;

use crate::film::{Bands, Image, PixelSum};
use crate::integrator::radiance;
use crate::sampler::Sampler;
use crate::scene::Scene;
use crate::spectral::{Cmf, Wavelengths};

/// Side of a square tile, pixels.
pub const TILE: usize = 16;

/// Renders `scene` with its settings on the current rayon pool. `progress` is called with the
/// number of pixels finished so far after each tile (from any thread). The result depends only
/// on the scene and its seed.
pub fn render(scene: &Scene, bands: Option<Bands>, progress: &(dyn Fn(u64) + Sync)) -> Image {
    let (w, h) = (scene.camera().width() as usize, scene.camera().height() as usize);
    let tiles_x = w.div_ceil(TILE);
    let tiles: Vec<(usize, usize)> =
        (0..h.div_ceil(TILE)).flat_map(|ty| (0..tiles_x).map(move |tx| (tx, ty))).collect();
    let cmf = Cmf::cie1931();
    let done = AtomicU64::new(0);
    let spp = scene.settings().spp;
    let seed = scene.settings().seed;
    let rendered: Vec<Vec<(usize, PixelSum)>> = tiles
        .par_iter()
        .map(|&(tx, ty)| {
            let mut out = Vec::with_capacity(TILE * TILE);
            for y in ty * TILE..((ty + 1) * TILE).min(h) {
                for x in tx * TILE..((tx + 1) * TILE).min(w) {
                    let index = y * w + x;
                    let mut sampler = Sampler::for_pixel(seed, index as u64);
                    let mut sum = PixelSum::new(bands);
                    // Cranley-Patterson rotation of a stratified sequence over the pixel's samples.
                    let shift = sampler.uniform();
                    for s in 0..spp {
                        let u = (shift + (s as f32 + 0.5) / spp as f32).fract();
                        let mut wl = Wavelengths::sample(u);
                        let p = Vec2::new(x as f32, y as f32) + sampler.uniform2();
                        let ray = scene.camera().ray(p);
                        let l = radiance(scene, ray, &mut wl, &mut sampler);
                        if l.is_finite() {
                            sum.add(&cmf, &wl, l);
                        }
                    }
                    out.push((index, sum));
                }
            }
            let n = done.fetch_add(out.len() as u64, Ordering::Relaxed) + out.len() as u64;
            progress(n);
            out
        })
        .collect();
    // Every pixel comes once: in index order they are the image, moved, not copied.
    let mut sums: Vec<(usize, PixelSum)> = rendered.into_iter().flatten().collect();
    sums.sort_unstable_by_key(|(i, _)| *i);
    let sums: Vec<PixelSum> = sums.into_iter().map(|(_, s)| s).collect();
    Image::from_sums(w, h, &sums, spp)
}
