//! `tetraspec merge`: assembles the pieces of a render (tiles from `render --crop` or
//! `--pixel-bounds`, sample passes from `render --sample-range`) into the full image.
//!
//! Every OpenEXR output of `tetraspec render` says what it is a piece of: its data window
//! within the full image's display window, the digest of the scene file and the files it
//! names ([`SCENE_ATTRIBUTE`]), the settings its pixels depend on ([`SETTINGS_ATTRIBUTE`]),
//! and the samples each pixel took ([`SAMPLES_ATTRIBUTE`]). Pieces with the same data window
//! are sample passes of one tile: their sample ranges must not overlap, and the merged value
//! of a pixel is the mean of theirs weighted by their sample counts,
//! `v = sum_i n_i v_i / sum_i n_i`, which is the mean over all their samples (to float
//! rounding). Pieces with different data windows are tiles: they must not overlap, must cover
//! the whole image, and must hold the same samples. A pixel's value depends only on the
//! scene, the settings, the pixel and its sample indices, so the merged image is the full
//! render: exactly for tiles, to float rounding for passes.
//!
//! Pieces from different scenes, settings or channel layouts, partial outputs of interrupted
//! renders, and PNG images (8-bit, rounded) are refused, naming the file and what differs.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow, bail};
use clap::Parser;
use exr::meta::attribute::AttributeValue;
use tetraspec_render::film::PixelBounds;

use crate::output::{check_writable, refuse_inputs};
use crate::render::{FINISHED_ATTRIBUTE, Pixels, SAMPLES_ATTRIBUTE, SCENE_ATTRIBUTE, SETTINGS_ATTRIBUTE};
use crate::spectral_exr;
use crate::spectral_exr::Window;

/// Assemble render tiles and sample passes (OpenEXR outputs of `render`) into the full image.
#[derive(Parser, Debug)]
pub struct Args {
    /// The pieces: OpenEXR files written by `tetraspec render` (all `--exr` or all
    /// `--spectral-exr` outputs of one scene and settings).
    #[arg(required = true)]
    pub pieces: Vec<PathBuf>,
    /// The merged image: OpenEXR (`.exr`, the pieces' channels) or PNG (`.png`, sRGB-encoded,
    /// 8 bits per channel).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Exposure of a PNG output in stops (the linear values times 2^exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Overwrite the output if it exists.
    #[arg(long)]
    pub force: bool,
}

/// What a piece's header says, read before any pixel.
struct Piece {
    path: PathBuf,
    /// Its pixels within the full image.
    bounds: PixelBounds,
    /// The full image's size.
    display: (usize, usize),
    samples: Range<u32>,
    scene: String,
    settings: String,
    /// Channel names, sorted.
    channels: Vec<String>,
}

/// The most pixels a merged image may have: as many as a render may.
const MAX_PIXELS: u64 = tetraspec_render::scene::file::MAX_PIXELS;
/// The most values a piece may hold: a render's spectral film keeps at most 2^28 band values,
/// plus R, G, B (and A) per pixel.
const MAX_VALUES: u64 = (1 << 28) + 4 * MAX_PIXELS;

fn read_piece(path: &Path) -> Result<Piece> {
    let shown = path.display();
    let lower = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if lower.as_deref() == Some("png") {
        bail!("{shown}: a PNG is 8-bit and rounded; merge the --exr or --spectral-exr outputs of the pieces");
    }
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| anyhow!("{shown}: cannot read an OpenEXR header: {e}"))?;
    let [header] = meta.headers.as_slice() else {
        bail!("{shown}: has {} parts; a render's piece has one", meta.headers.len());
    };
    let text = |name: &str| {
        [&header.own_attributes.other, &header.shared_attributes.other].into_iter().find_map(|a| {
            match a.get(&exr::meta::attribute::Text::from(name)) {
                Some(AttributeValue::Text(t)) => Some(t.to_string()),
                _ => None,
            }
        })
    };
    if let Some(done) = text(FINISHED_ATTRIBUTE) {
        bail!("{shown}: the partial output of an interrupted render ({done}); render the piece again");
    }
    let missing = |name: &str| anyhow!("{shown}: not a piece of a tetraspec render (no {name} attribute)");
    let scene = text(SCENE_ATTRIBUTE).ok_or_else(|| missing(SCENE_ATTRIBUTE))?;
    let settings = text(SETTINGS_ATTRIBUTE).ok_or_else(|| missing(SETTINGS_ATTRIBUTE))?;
    let samples = text(SAMPLES_ATTRIBUTE).ok_or_else(|| missing(SAMPLES_ATTRIBUTE))?;
    let samples = samples
        .split_once(':')
        .and_then(|(a, b)| Some(a.parse::<u32>().ok()?..b.parse::<u32>().ok()?))
        .filter(|r| !r.is_empty())
        .ok_or_else(|| anyhow!("{shown}: {SAMPLES_ATTRIBUTE} '{samples}' is not START:END"))?;

    let display = header.shared_attributes.display_window;
    let (dw, dh) = (display.size.width(), display.size.height());
    if display.position.x() != 0 || display.position.y() != 0 || (dw as u64) * (dh as u64) > MAX_PIXELS {
        bail!(
            "{shown}: its display window is not that of a render (from (0, 0), at most {MAX_PIXELS} pixels)"
        );
    }
    let origin = header.own_attributes.layer_position;
    let size = header.layer_size;
    let (Ok(x0), Ok(y0)) = (usize::try_from(origin.x()), usize::try_from(origin.y())) else {
        bail!("{shown}: its data window starts outside the image");
    };
    let bounds = PixelBounds { x0, x1: x0 + size.width(), y0, y1: y0 + size.height() };
    if bounds.is_empty() || !bounds.within(&PixelBounds::full(dw, dh)) {
        bail!("{shown}: its data window {bounds} is not within its {dw}x{dh} display window");
    }
    let mut channels: Vec<String> = header.channels.list.iter().map(|c| c.name.to_string()).collect();
    channels.sort();
    // What reading it allocates, checked before: as much as a render's spectral output holds.
    let values = (bounds.width() * bounds.height()) as u64 * channels.len() as u64;
    if values > MAX_VALUES {
        bail!(
            "{shown}: {} channels of {} x {} pixels is more than a render writes (at most {MAX_VALUES} values)",
            channels.len(),
            bounds.width(),
            bounds.height()
        );
    }
    Ok(Piece { path: path.to_path_buf(), bounds, display: (dw, dh), samples, scene, settings, channels })
}

/// Why `b` is not a piece of the same render as `a`, if it is not.
fn differs(a: &Piece, b: &Piece) -> Option<String> {
    let (pa, pb) = (a.path.display(), b.path.display());
    if a.scene != b.scene {
        return Some(format!(
            "{pb}: made from another scene than {pa} (the scene file or a file it names differs)"
        ));
    }
    if a.settings != b.settings {
        let words = |s: &str| -> BTreeMap<String, String> {
            s.split_whitespace()
                .map(|w| w.split_once('=').map_or((w.into(), String::new()), |(k, v)| (k.into(), v.into())))
                .collect()
        };
        let (wa, wb) = (words(&a.settings), words(&b.settings));
        let keys: std::collections::BTreeSet<&String> = wa.keys().chain(wb.keys()).collect();
        let what: Vec<String> = keys
            .into_iter()
            .filter(|k| wa.get(*k) != wb.get(*k))
            .map(|k| {
                let v = |m: &BTreeMap<String, String>| m.get(k).cloned().unwrap_or_else(|| "none".into());
                format!("{k} {} where {pa} has {}", v(&wb), v(&wa))
            })
            .collect();
        return Some(format!("{pb}: other settings: {}", what.join(", ")));
    }
    if a.display != b.display {
        return Some(format!(
            "{pb}: a piece of a {}x{} image, {pa} of a {}x{} one",
            b.display.0, b.display.1, a.display.0, a.display.1
        ));
    }
    if a.channels != b.channels {
        let only = |x: &Piece, y: &Piece| x.channels.iter().filter(|c| !y.channels.contains(c)).count();
        return Some(format!(
            "{pb}: other channels than {pa} ({} of its {} channels are not in {pa}, {} of {pa}'s not in it): merge --exr outputs with --exr outputs and spectral ones with spectral ones of the same --bands",
            only(b, a),
            b.channels.len(),
            only(a, b)
        ));
    }
    None
}

/// The sample range that the passes of one tile make together, or why they make none.
fn union_of_passes(passes: &[&Piece]) -> Result<Range<u32>> {
    let mut sorted: Vec<&&Piece> = passes.iter().collect();
    sorted.sort_by_key(|p| (p.samples.start, p.samples.end));
    for pair in sorted.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        if b.samples.start < a.samples.end {
            bail!(
                "{} and {}: both hold samples {}:{} of the pixels {} (give each sample once)",
                a.path.display(),
                b.path.display(),
                b.samples.start,
                a.samples.end.min(b.samples.end),
                a.bounds
            );
        }
        if b.samples.start > a.samples.end {
            bail!(
                "the pixels {}: samples {}:{} are in no piece (between {} and {})",
                a.bounds,
                a.samples.end,
                b.samples.start,
                a.path.display(),
                b.path.display()
            );
        }
    }
    Ok(sorted[0].samples.start..sorted[sorted.len() - 1].samples.end)
}

/// Checks that `pieces` make one image: the same render, tiles that neither overlap nor leave
/// holes, and the same samples everywhere. Returns the tiles, each with its passes.
fn plan(pieces: &[Piece]) -> Result<(Vec<Vec<&Piece>>, Range<u32>)> {
    let first = &pieces[0];
    if let Some(why) = pieces[1..].iter().find_map(|p| differs(first, p)) {
        bail!("{why}");
    }
    let mut tiles: Vec<Vec<&Piece>> = Vec::new();
    for p in pieces {
        match tiles.iter_mut().find(|t| t[0].bounds == p.bounds) {
            Some(t) => t.push(p),
            None => tiles.push(vec![p]),
        }
    }
    // Light tracing adds to pixels anywhere in the image, so a bidirectional render has no
    // tiles, only sample passes of the whole image.
    if first.settings.split_whitespace().any(|w| w == "integrator=bdpt") {
        let (w, h) = first.display;
        let full = tetraspec_render::film::PixelBounds::full(w, h);
        if let Some(t) = tiles.iter().find(|t| t[0].bounds != full) {
            bail!(
                "{} holds the pixels {} of a {w}x{h} bdpt render: bdpt renders cannot be split into tiles \
                 (light paths add to pixels anywhere in the image), only into sample passes of the whole image \
                 (--sample-range), which merge exactly",
                t[0].path.display(),
                t[0].bounds
            );
        }
    }
    for (i, a) in tiles.iter().enumerate() {
        for b in &tiles[i + 1..] {
            if a[0].bounds.overlaps(&b[0].bounds) {
                bail!(
                    "{} (pixels {}) and {} (pixels {}) overlap without being the same tile",
                    a[0].path.display(),
                    a[0].bounds,
                    b[0].path.display(),
                    b[0].bounds
                );
            }
        }
    }
    let samples = union_of_passes(&tiles[0])?;
    for t in &tiles[1..] {
        let s = union_of_passes(t)?;
        if s != samples {
            bail!(
                "{} (pixels {}) holds samples {}:{} where {} (pixels {}) holds {}:{}; every pixel needs the same samples",
                t[0].path.display(),
                t[0].bounds,
                s.start,
                s.end,
                tiles[0][0].path.display(),
                tiles[0][0].bounds,
                samples.start,
                samples.end
            );
        }
    }
    let (w, h) = first.display;
    let covered: usize = tiles.iter().map(|t| t[0].bounds.width() * t[0].bounds.height()).sum();
    if covered != w * h {
        // The tiles do not overlap, so some pixel is in none: name the first.
        let hole = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .find(|&(x, y)| {
                !tiles.iter().any(|t| {
                    (t[0].bounds.x0..t[0].bounds.x1).contains(&x)
                        && (t[0].bounds.y0..t[0].bounds.y1).contains(&y)
                })
            })
            .expect("an uncovered pixel");
        bail!(
            "the pieces leave {} of the {w}x{h} pixels uncovered, the first at column {}, row {}",
            w * h - covered,
            hole.0,
            hole.1
        );
    }
    Ok((tiles, samples))
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let ext = args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let png = match ext.as_deref() {
        Some("png") => true,
        Some("exr") => false,
        _ => bail!("-o {}: the merged image must end in .exr or .png", args.output.display()),
    };
    if !(args.exposure.is_finite() && args.exposure.abs() <= 64.0) {
        bail!("--exposure {}: give a number of stops between -64 and 64", args.exposure);
    }
    check_writable(&args.output, args.force)?;
    let inputs: Vec<&Path> = args.pieces.iter().map(PathBuf::as_path).collect();
    refuse_inputs(&args.output, &inputs)?;
    let pieces: Vec<Piece> = args.pieces.iter().map(|p| read_piece(p)).collect::<Result<_>>()?;
    let (tiles, samples) = plan(&pieces)?;

    let first = &pieces[0];
    let (w, h) = first.display;
    let mut merged: Option<Merged> = None;
    for tile in &tiles {
        let total: u32 = tile.iter().map(|p| p.samples.len() as u32).sum();
        for p in tile {
            let image = spectral_exr::read(&p.path)?;
            let m = merged.get_or_insert_with(|| Merged::new(w, h, &image.wavelengths_nm));
            m.add(p, &image, f64::from(p.samples.len() as u32) / f64::from(total));
        }
    }
    let merged = merged.expect("at least one piece");
    let rgb: Vec<[f32; 3]> = merged.rgb.iter().map(|p| p.map(|v| v as f32)).collect();
    let bands: Vec<f32> = merged.bands.iter().map(|&v| v as f32).collect();
    let pixels = Pixels {
        width: w,
        height: h,
        window: Window { display: (w, h), origin: (0, 0) },
        rgb: &rgb,
        bands: (!merged.wavelengths_nm.is_empty()).then(|| (merged.wavelengths_nm.clone(), bands.as_slice())),
        finished: None,
    };
    if png {
        return crate::render::write_png(&args.output, &pixels, args.exposure, args.force);
    }
    let attributes = vec![
        (SCENE_ATTRIBUTE.to_string(), first.scene.clone()),
        (SETTINGS_ATTRIBUTE.to_string(), first.settings.clone()),
        (SAMPLES_ATTRIBUTE.to_string(), format!("{}:{}", samples.start, samples.end)),
    ];
    crate::render::write_exr(&args.output, &pixels, pixels.bands.is_some(), &attributes, args.force)
}

/// The full image being assembled, in f64.
struct Merged {
    width: usize,
    wavelengths_nm: Vec<f64>,
    rgb: Vec<[f64; 3]>,
    bands: Vec<f64>,
}

impl Merged {
    fn new(width: usize, height: usize, wavelengths_nm: &[f64]) -> Self {
        Merged {
            width,
            wavelengths_nm: wavelengths_nm.to_vec(),
            rgb: vec![[0.0; 3]; width * height],
            bands: vec![0.0; width * height * wavelengths_nm.len()],
        }
    }

    /// Adds `weight` times the piece's pixels.
    fn add(&mut self, piece: &Piece, image: &spectral_exr::SpectralImage, weight: f64) {
        let b = piece.bounds;
        let n = self.wavelengths_nm.len();
        let rgb = image.rgb.as_deref();
        for y in 0..b.height() {
            for x in 0..b.width() {
                let (i, j) = ((b.y0 + y) * self.width + b.x0 + x, y * b.width() + x);
                if let Some(rgb) = rgb {
                    for (m, v) in self.rgb[i].iter_mut().zip(rgb[j]) {
                        *m += weight * f64::from(v);
                    }
                }
                for k in 0..n {
                    self.bands[i * n + k] += weight * f64::from(image.reflectance[j * n + k]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn piece(name: &str, x0: usize, x1: usize, integrator: &str) -> Piece {
        Piece {
            path: PathBuf::from(name),
            bounds: PixelBounds { x0, x1, y0: 0, y1: 4 },
            display: (8, 4),
            samples: 0..4,
            scene: "digest".into(),
            settings: format!("resolution=8x4 spp=4 integrator={integrator} tetraspec=0"),
            channels: vec!["Y".into()],
        }
    }

    #[test]
    fn tiles_of_a_bdpt_render_are_refused_saying_why() {
        let path_tiles = [piece("a.exr", 0, 4, "path"), piece("b.exr", 4, 8, "path")];
        assert!(plan(&path_tiles).is_ok());
        let bdpt_tiles = [piece("a.exr", 0, 4, "bdpt"), piece("b.exr", 4, 8, "bdpt")];
        let Err(err) = plan(&bdpt_tiles) else { panic!("tiles of a bdpt render were merged") };
        let err = err.to_string();
        for needle in ["a.exr", "0,4,0,4", "bdpt renders cannot be split into tiles", "--sample-range"] {
            assert!(err.contains(needle), "{err}");
        }
    }
}
