//! Rendering an image, or a part of one: tiles in parallel (rayon), every sample of every
//! pixel with its own random stream ([`PixelStreams`]).
//!
//! A [`Part`] is a rectangle of the image's pixels and a range of sample indices. Pixel `p`'s
//! value is the mean of its samples' estimates, and each estimate depends only on the scene,
//! the seed, `p` and the sample's index, never on which other pixels or samples are rendered
//! or on the threads. So a tile rendered alone has exactly the values of those pixels in the
//! full render, and passes of samples `a..b` and `b..c` averaged with weights `b - a` and
//! `c - b` give the render of `a..c` to float rounding.
//!
//! With [`Integrator::Bdpt`] a sample's light subpath also adds to the pixels it is seen in,
//! anywhere in the image ([`Splats`], summed in fixed point so that the order the threads add
//! in does not matter): a pixel is (its samples' estimates + the splats it received) / the
//! number of samples. Sample passes still add up exactly; a part must then be the whole image,
//! since the light subpaths of the pixels outside a tile would have splatted into it.

use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use glam::Vec2;
use rayon::prelude::*;

use crate::film::{Bands, Image, PixelBounds, PixelSum, Splats};
use crate::integrator::{Integrator, bdpt, radiance};
use crate::sampler::PixelStreams;
use crate::scene::{Accelerated, BruteForce, Scene, Trace};
use crate::spectral::{Cmf, Wavelengths};

/// Side of a square tile, pixels.
pub const TILE: usize = 16;

/// What to render of a scene's image.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    /// The pixels, within the camera's image.
    pub pixels: PixelBounds,
    /// The sample indices of each pixel, within `0..spp`.
    pub samples: Range<u32>,
}

impl Part {
    /// The whole image with every sample.
    pub fn whole(scene: &Scene) -> Self {
        let c = scene.camera();
        Part {
            pixels: PixelBounds::full(c.width() as usize, c.height() as usize),
            samples: 0..scene.settings().spp,
        }
    }

    /// Why `self` is not a part of `scene`'s image, if it is not.
    pub fn check(&self, scene: &Scene) -> Result<(), String> {
        let c = scene.camera();
        let full = PixelBounds::full(c.width() as usize, c.height() as usize);
        if self.pixels.is_empty() {
            return Err(format!("the pixels {} hold no pixel", self.pixels));
        }
        if !scene.settings().integrator.renders_tiles() && self.pixels != full {
            return Err(format!(
                "the pixels {} are not the whole image: with integrator `{}` light paths add to pixels \
                 anywhere, so a tile cannot be rendered alone (a range of samples can)",
                self.pixels,
                scene.settings().integrator
            ));
        }
        if !self.pixels.within(&full) {
            return Err(format!(
                "the pixels {} are not within the {}x{} image",
                self.pixels, full.x1, full.y1
            ));
        }
        let spp = scene.settings().spp;
        if self.samples.is_empty() || self.samples.end > spp {
            return Err(format!(
                "the samples {}:{} are not a range within 0:{spp} (the samples per pixel)",
                self.samples.start, self.samples.end
            ));
        }
        Ok(())
    }
}

/// Renders all of `scene`'s image with its settings on the current rayon pool. `progress` is
/// called with the number of pixels finished so far after each tile (from any thread). The
/// result depends only on the scene and its seed.
pub fn render(scene: &Scene, bands: Option<Bands>, progress: &(dyn Fn(u64) + Sync)) -> Image {
    render_part(scene, bands, &Part::whole(scene), &AtomicBool::new(false), progress)
}

/// Renders `part` of `scene`'s image. Once `stop` is set no further tile is started; the
/// image then says which pixels were finished ([`Image::finished`]).
///
/// # Panics
/// If `part` is not a part of the image ([`Part::check`] says why).
pub fn render_part(
    scene: &Scene,
    bands: Option<Bands>,
    part: &Part,
    stop: &AtomicBool,
    progress: &(dyn Fn(u64) + Sync),
) -> Image {
    if let Err(e) = part.check(scene) {
        panic!("render_part: {e}");
    }
    let full = (scene.camera().width() as usize, scene.camera().height() as usize);
    let b = part.pixels;
    let tiles_x = b.width().div_ceil(TILE);
    let tiles: Vec<(usize, usize)> =
        (0..b.height().div_ceil(TILE)).flat_map(|ty| (0..tiles_x).map(move |tx| (tx, ty))).collect();
    let cmf = Cmf::cie1931();
    let splats =
        (scene.settings().integrator == Integrator::Bdpt).then(|| Splats::new(full.0, full.1, bands));
    let done = AtomicU64::new(0);
    let rendered: Vec<Option<Vec<PixelSum>>> = tiles
        .par_iter()
        .map(|&(tx, ty)| {
            if stop.load(Ordering::Relaxed) {
                return None;
            }
            let x = b.x0 + tx * TILE..(b.x0 + (tx + 1) * TILE).min(b.x1);
            let y = b.y0 + ty * TILE..(b.y0 + (ty + 1) * TILE).min(b.y1);
            // The tracer and the integrator are chosen here, once per tile, not per sample.
            let s = splats.as_ref();
            let out = match (scene.brute_force(), s.is_some()) {
                (false, false) => {
                    render_tile::<Accelerated, false>(scene, bands, &cmf, s, x, y, &part.samples)
                }
                (false, true) => render_tile::<Accelerated, true>(scene, bands, &cmf, s, x, y, &part.samples),
                (true, false) => render_tile::<BruteForce, false>(scene, bands, &cmf, s, x, y, &part.samples),
                (true, true) => render_tile::<BruteForce, true>(scene, bands, &cmf, s, x, y, &part.samples),
            };
            let n = done.fetch_add(out.len() as u64, Ordering::Relaxed) + out.len() as u64;
            progress(n);
            Some(out)
        })
        .collect();
    let (w, h) = (b.width(), b.height());
    let empty = PixelSum::new(bands);
    let mut sums = vec![empty; w * h];
    let mut finished = vec![false; w * h];
    for (&(tx, ty), tile) in tiles.iter().zip(rendered) {
        let Some(tile) = tile else { continue };
        let xs = tx * TILE..((tx + 1) * TILE).min(w);
        let mut tile = tile.into_iter();
        for y in ty * TILE..((ty + 1) * TILE).min(h) {
            for x in xs.clone() {
                sums[y * w + x] = tile.next().expect("a sum per pixel of the tile");
                finished[y * w + x] = true;
            }
        }
    }
    if let Some(splats) = &splats {
        splats.add_to(b, &mut sums);
    }
    let mut image = Image::from_sums(b, full, &sums, part.samples.clone());
    if finished.iter().any(|f| !f) {
        image.finished = Some(finished);
    }
    image
}

/// The sums of the pixels in columns `xs` and rows `ys` over `samples`, row by row, by path
/// tracing, or with `BDPT` by bidirectional path tracing, whose light tracing's contributions
/// go to `splats` (which it needs).
fn render_tile<T: Trace, const BDPT: bool>(
    scene: &Scene,
    bands: Option<Bands>,
    cmf: &Cmf,
    splats: Option<&Splats>,
    xs: Range<usize>,
    ys: Range<usize>,
    samples: &Range<u32>,
) -> Vec<PixelSum> {
    let width = scene.camera().width() as usize;
    let spp = scene.settings().spp;
    let seed = scene.settings().seed;
    let mut out = Vec::with_capacity(xs.len() * ys.len());
    for y in ys {
        for x in xs.clone() {
            let index = (y * width + x) as u64;
            let streams = PixelStreams::new(seed, index);
            let shift = streams.shift();
            let mut sum = PixelSum::new(bands);
            for s in samples.clone() {
                let mut sampler = streams.sample(u64::from(s));
                // Stratified over all the pixel's samples, rotated by the pixel's shift: the
                // sum is in [0, 2), so its fraction is one subtraction (`fract` would be a
                // library call on the baseline x86-64 target).
                let u = shift + (s as f32 + 0.5) / spp as f32;
                let u = if u >= 1.0 { u - 1.0 } else { u };
                let mut wl = Wavelengths::sample(u);
                let p = Vec2::new(x as f32, y as f32) + sampler.uniform2();
                let ray = scene.camera().ray(p);
                let l = match splats {
                    Some(splats) if BDPT => bdpt::radiance::<T>(scene, ray, &wl, &mut sampler, cmf, splats),
                    _ => radiance::<T>(scene, ray, &mut wl, &mut sampler),
                };
                if l.is_finite() {
                    sum.add(cmf, &wl, l);
                }
            }
            out.push(sum);
        }
    }
    out
}
