//! `tetraspec render`: spectral path tracing of a TOML scene (docs/scenes.md).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use tetraspec::color::{RgbSpace, srgb_encode};
use tetraspec_render::film::{Bands, Image, PixelBounds};
use tetraspec_render::integrator::Integrator;
use tetraspec_render::render::Part;
use tetraspec_render::scene::file;

use crate::output::{WriteFailure, check_writable, outln, write_file_atomically};
use crate::spectral_exr::{self, Layout, Window};

/// Render a scene spectrally (path tracing, four wavelengths per path).
#[derive(Parser, Debug)]
pub struct Args {
    /// The scene file (TOML; see docs/scenes.md).
    pub scene: PathBuf,
    /// Output PNG (sRGB-encoded, 8 bits per channel).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Also write an OpenEXR image of linear sRGB.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Also write a spectral OpenEXR of the emissive layout of Fichet et al. 2021.
    #[arg(long)]
    pub spectral_exr: Option<PathBuf>,
    /// Number of bands of the spectral OpenEXR over 380-780 nm.
    #[arg(long, default_value_t = 40, value_parser = clap::value_parser!(u32).range(1..=400))]
    pub bands: u32,
    /// Samples per pixel (default: the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub spp: Option<u32>,
    /// Image size WIDTHxHEIGHT (default: the scene's).
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Longest path in segments: 1 sees emitters, 2 adds direct light (default: the scene's).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub max_depth: Option<u32>,
    /// Seed of the random numbers (default: the scene's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// The light-transport estimator, `path` or `bdpt` (default: the scene's
    /// `[render] integrator`, else `path`).
    #[arg(long, value_parser = parse_integrator)]
    pub integrator: Option<Integrator>,
    /// Exposure of the PNG in stops (the linear values times 2^exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Render only a crop window X0,X1,Y0,Y1 of the image, as fractions of its width and
    /// height from the top left (each edge rounded up to a pixel, as pbrt-v4 rounds
    /// --cropwindow): a tile that `tetraspec merge` assembles with the others.
    #[arg(long, value_parser = parse_crop, conflicts_with = "pixel_bounds", allow_negative_numbers = true)]
    pub crop: Option<[f64; 4]>,
    /// Render only the pixels X0,X1,Y0,Y1 (columns X0..X1 and rows Y0..Y1 from the top left,
    /// ends excluded).
    #[arg(long, value_parser = parse_pixel_bounds)]
    pub pixel_bounds: Option<[usize; 4]>,
    /// Render only the samples START:END (of 0:spp) of every pixel: a pass that `tetraspec
    /// merge` averages with the others, weighted by their sample counts.
    #[arg(long, value_parser = parse_sample_range)]
    pub sample_range: Option<(u32, u32)>,
    /// On SIGINT or SIGTERM, finish the tiles under way and write the finished pixels to
    /// files named like each output with `.partial` before the extension (never to the
    /// outputs asked for), then exit 130 or 143.
    #[arg(long)]
    pub write_partial: bool,
    /// Print the timing and the image's mean linear sRGB as JSON on stdout when done.
    #[arg(long)]
    pub json: bool,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

pub(crate) fn parse_resolution(s: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) =
        s.split_once(['x', 'X']).ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, like 512x384"))?;
    let n =
        |v: &str| {
            v.trim().parse::<u32>().ok().filter(|&v| (1..=file::MAX_RESOLUTION).contains(&v)).ok_or_else(
                || format!("`{s}`: sides must be whole numbers from 1 to {}", file::MAX_RESOLUTION),
            )
        };
    Ok((n(w)?, n(h)?))
}

fn parse_numbers<T: std::str::FromStr>(s: &str, what: &str) -> std::result::Result<[T; 4], String> {
    let values: Vec<T> = s
        .split(',')
        .map(|v| v.trim().parse::<T>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| format!("`{s}`: expected four {what} X0,X1,Y0,Y1"))?;
    values.try_into().map_err(|_| format!("`{s}`: expected four {what} X0,X1,Y0,Y1"))
}

pub(crate) fn parse_integrator(s: &str) -> std::result::Result<Integrator, String> {
    Integrator::from_name(s).ok_or_else(|| format!("unknown integrator `{s}` (known: path, bdpt)"))
}

fn parse_crop(s: &str) -> std::result::Result<[f64; 4], String> {
    let c: [f64; 4] = parse_numbers(s, "fractions")?;
    if c.iter().any(|v| !(0.0..=1.0).contains(v)) || c[0] >= c[1] || c[2] >= c[3] {
        return Err(format!("`{s}`: fractions from 0 to 1 with X0 < X1 and Y0 < Y1"));
    }
    Ok(c)
}

fn parse_pixel_bounds(s: &str) -> std::result::Result<[usize; 4], String> {
    let b: [usize; 4] = parse_numbers(s, "whole numbers")?;
    if b[0] >= b[1] || b[2] >= b[3] {
        return Err(format!("`{s}`: X0 < X1 and Y0 < Y1 (the ends are excluded)"));
    }
    Ok(b)
}

fn parse_sample_range(s: &str) -> std::result::Result<(u32, u32), String> {
    let bad = || format!("`{s}`: expected START:END, sample indices with START < END, like 0:16");
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b) = (a.trim().parse::<u32>().map_err(|_| bad())?, b.trim().parse::<u32>().map_err(|_| bad())?);
    if a >= b {
        return Err(bad());
    }
    Ok((a, b))
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    if !(args.exposure.is_finite() && args.exposure.abs() <= 64.0) {
        bail!("--exposure {}: give a number of stops between -64 and 64", args.exposure);
    }
    let outputs = [&args.output, &args.exr, &args.spectral_exr];
    if outputs.iter().all(|o| o.is_none()) && !args.json {
        bail!("nothing to write: give -o FILE.png, --exr FILE.exr, --spectral-exr FILE.exr or --json");
    }
    if args.write_partial && outputs.iter().all(|o| o.is_none()) {
        bail!("--write-partial: give an output file (-o, --exr or --spectral-exr) for the finished pixels");
    }
    let outputs = check_outputs(&args)?;
    refuse_inputs(&outputs, std::slice::from_ref(&args.scene))?;
    let mut scene = file::read(&args.scene)?;
    refuse_inputs(&outputs, scene.inputs())?;
    for w in scene.warnings() {
        eprintln!("tetraspec: warning: {}: {w}", args.scene.display());
    }
    let s = scene.settings_mut();
    if let Some(v) = args.spp {
        s.spp = v;
    }
    if let Some(v) = args.max_depth {
        s.max_depth = v;
    }
    if let Some(v) = args.seed {
        s.seed = v;
    }
    if let Some(v) = args.integrator {
        s.integrator = v;
    }
    if let Some((w, h)) = args.resolution {
        let c = scene.camera();
        let c = c.with_resolution(w, h);
        scene.set_camera(c);
    }
    let (w, h) = (scene.camera().width() as usize, scene.camera().height() as usize);
    if (w * h) as u64 > file::MAX_PIXELS {
        bail!("{w}x{h} is {} pixels; at most {} can be rendered", w * h, file::MAX_PIXELS);
    }
    let part = part_of(&args, &scene)?;
    let pixels = part.pixels.width() * part.pixels.height();
    let bands = args.spectral_exr.as_ref().map(|_| Bands { count: args.bands as usize });
    // The film keeps every band of every pixel in f64 until the end.
    const MAX_BAND_VALUES: u64 = 1 << 28;
    if bands.is_some() && pixels as u64 * u64::from(args.bands) > MAX_BAND_VALUES {
        bail!(
            "{pixels} pixels x {} bands is too much for the spectral film (at most {MAX_BAND_VALUES} values); use fewer --bands or pixels",
            args.bands
        );
    }
    let provenance = provenance(&scene)?;

    let bar =
        if std::io::stderr().is_terminal() { ProgressBar::new(pixels as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering {pos}/{len} pixels [{bar:40}] {eta}")
            .expect("valid template"),
    );
    if args.write_partial {
        crate::output::defer_interruption();
        let names: Vec<String> = outputs.iter().map(|o| partial_path(o.path).display().to_string()).collect();
        eprintln!(
            "tetraspec: rendering; SIGINT or SIGTERM writes the pixels finished to {}",
            names.join(", ")
        );
    }
    let start = Instant::now();
    let image = tetraspec_render::render::render_part(&scene, bands, &part, &crate::output::STOP, &|n| {
        bar.set_position(n)
    });
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let rgb = image.linear_srgb();
    let out = Pixels::of(&image, &rgb);
    let mut attributes = provenance;
    attributes.push((SAMPLES_ATTRIBUTE.into(), format!("{}:{}", part.samples.start, part.samples.end)));
    if let Some(signal) = crate::output::deferred_signal() {
        let done = image.finished.as_ref().map_or(pixels, |f| f.iter().filter(|&&f| f).count());
        attributes.push((FINISHED_ATTRIBUTE.into(), format!("{done} of {pixels} pixels")));
        let mut written = Vec::new();
        for o in &outputs {
            let path = partial_path(o.path);
            write_output(o.option, &path, &out, &attributes, args.exposure, args.force)?;
            written.push(path.display().to_string());
        }
        eprintln!(
            "tetraspec: interrupted; wrote the {done} of {pixels} pixels finished to {}",
            written.join(", ")
        );
        std::process::exit(128 + signal);
    }
    for o in &outputs {
        write_output(o.option, o.path, &out, &attributes, args.exposure, args.force)?;
    }
    if args.json {
        let spp = scene.settings().spp;
        let samples = pixels as f64 * part.samples.len() as f64;
        let b = part.pixels;
        let json = serde_json::json!({
            "wall_s": wall,
            "samples_per_s": samples / wall.max(1e-9),
            "spp": spp,
            "width": w,
            "height": h,
            "pixel_bounds": [b.x0, b.x1, b.y0, b.y1],
            "sample_range": [part.samples.start, part.samples.end],
            "threads": rayon::current_num_threads(),
            "mean_linear_srgb": image.mean_linear_srgb(),
        });
        outln!("{json}");
    }
    Ok(())
}

/// The header attribute of a render's EXR outputs holding the digest of its scene: SHA-256 of
/// the scene file and every file it names, each as its length then its bytes.
pub const SCENE_ATTRIBUTE: &str = "tetraspecScene";
/// The header attribute holding the settings a render's pixels depend on, as `name=value`
/// words (the tetraspec version among them).
pub const SETTINGS_ATTRIBUTE: &str = "tetraspecSettings";
/// The header attribute holding the sample indices `START:END` every pixel took.
pub const SAMPLES_ATTRIBUTE: &str = "tetraspecSamples";
/// The header attribute of an interrupted render's partial outputs: how many pixels are done.
pub const FINISHED_ATTRIBUTE: &str = "tetraspecFinished";

/// The part of the image `--crop`, `--pixel-bounds` and `--sample-range` ask for.
fn part_of(args: &Args, scene: &tetraspec_render::scene::Scene) -> Result<Part> {
    let mut part = Part::whole(scene);
    let (w, h) = (part.pixels.x1, part.pixels.y1);
    let integrator = scene.settings().integrator;
    if !integrator.renders_tiles() && (args.crop.is_some() || args.pixel_bounds.is_some()) {
        let option = if args.crop.is_some() { "--crop" } else { "--pixel-bounds" };
        bail!(
            "{option} cannot be used with integrator `{integrator}`: its light paths add to pixels anywhere in \
             the image, so a tile rendered alone would lack what the rest sends into it; split the render \
             with --sample-range instead, whose passes merge exactly"
        );
    }
    if let Some(c) = args.crop {
        part.pixels = PixelBounds::from_crop(w, h, c);
        if part.pixels.is_empty() {
            bail!(
                "--crop {}: no pixel of the {w}x{h} image is inside (its edges round to {})",
                fmt_list(&c),
                part.pixels
            );
        }
    }
    if let Some([x0, x1, y0, y1]) = args.pixel_bounds {
        part.pixels = PixelBounds { x0, x1, y0, y1 };
        if x1 > w || y1 > h {
            bail!("--pixel-bounds {}: not within the {w}x{h} image", part.pixels);
        }
    }
    if let Some((a, b)) = args.sample_range {
        let spp = scene.settings().spp;
        if b > spp {
            bail!("--sample-range {a}:{b}: not within the {spp} samples per pixel (0:{spp})");
        }
        part.samples = a..b;
    }
    part.check(scene).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(part)
}

fn fmt_list(v: &[f64]) -> String {
    v.iter().map(f64::to_string).collect::<Vec<_>>().join(",")
}

/// What the pixels of a render depend on, as header attributes: the digest of its files and
/// its settings. Pieces of one render have the same; `tetraspec merge` checks it.
fn provenance(scene: &tetraspec_render::scene::Scene) -> Result<Vec<(String, String)>> {
    use sha2::{Digest, Sha256};
    let mut digest = Sha256::new();
    for path in scene.inputs() {
        let bytes =
            std::fs::read(path).with_context(|| format!("{}: cannot read it again", path.display()))?;
        digest.update((bytes.len() as u64).to_le_bytes());
        digest.update(&bytes);
    }
    let hex: String = digest.finalize().iter().map(|b| format!("{b:02x}")).collect();
    let s = scene.settings();
    let c = scene.camera();
    let settings = format!(
        "resolution={}x{} spp={} max_depth={} rr_depth={} seed={} integrator={} tetraspec={}",
        c.width(),
        c.height(),
        s.spp,
        s.max_depth,
        s.rr_depth,
        s.seed,
        s.integrator,
        env!("CARGO_PKG_VERSION")
    );
    Ok(vec![(SCENE_ATTRIBUTE.into(), hex), (SETTINGS_ATTRIBUTE.into(), settings)])
}

/// `out.png` becomes `out.partial.png`: where an interrupted render writes what it finished.
fn partial_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!("{stem}.partial.{ext}"))
}

/// Writes the output that `option` names.
fn write_output(
    option: &str,
    path: &Path,
    pixels: &Pixels<'_>,
    attributes: &[(String, String)],
    exposure: f32,
    force: bool,
) -> Result<()> {
    match option {
        "-o" => write_png(path, pixels, exposure, force),
        "--exr" => write_exr(path, pixels, false, attributes, force),
        _ => write_exr(path, pixels, true, attributes, force),
    }
}

/// An output file, checked before any work.
struct Output<'a> {
    /// The option that names it (`-o`, `--exr`, `--spectral-exr`).
    option: &'static str,
    /// The path as given.
    path: &'a Path,
    /// Its canonical folder joined with its file name: the same for every way of naming it.
    canonical: PathBuf,
}

impl Output<'_> {
    fn name(&self) -> String {
        format!("{} {}", self.option, self.path.display())
    }
}

/// Checks every output before the scene is read: an existing folder it can be created in, a
/// file name no other output has, the extension of its format, and no file in its place
/// unless `--force` (as every command checks, through [`check_writable`]).
fn check_outputs(args: &Args) -> Result<Vec<Output<'_>>> {
    let given = [
        ("-o", &args.output, "png"),
        ("--exr", &args.exr, "exr"),
        ("--spectral-exr", &args.spectral_exr, "exr"),
    ];
    let mut outputs: Vec<Output<'_>> = Vec::new();
    for (option, path, ext) in given {
        let Some(path) = path.as_deref() else { continue };
        let shown = || format!("{option} {}", path.display());
        let Some(file_name) = path.file_name() else { bail!("{}: give a file name", shown()) };
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => bail!("{}: {} is not a folder", shown(), dir.display()),
            Err(e) => bail!("{}: no folder {} to write it in ({e})", shown(), dir.display()),
        }
        let canonical = dir
            .canonicalize()
            .with_context(|| format!("{}: cannot resolve its folder {}", shown(), dir.display()))?
            .join(file_name);
        let output = Output { option, path, canonical };
        if let Some(other) = outputs.iter().find(|o| o.canonical == output.canonical) {
            bail!("{} and {}: the same file; give each output its own name", other.name(), output.name());
        }
        let has = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if has.as_deref() != Some(ext) {
            bail!("{}: the file must end in .{ext} (it is written as {})", shown(), ext.to_ascii_uppercase());
        }
        check_writable(path, args.force).with_context(|| option)?;
        // A folder the file cannot be created in is found now, not after the render.
        tempfile::Builder::new().prefix(".tetraspec-").suffix(".tmp").tempfile_in(dir).map_err(|e| {
            WriteFailure(format!("{}: cannot create a file in its folder {}: {e}", shown(), dir.display()))
        })?;
        outputs.push(output);
    }
    if args.write_partial {
        for o in &outputs {
            let partial = partial_path(o.path);
            let canonical = partial_path(&o.canonical);
            if let Some(other) = outputs.iter().find(|p| p.canonical == canonical) {
                bail!("--write-partial: {} would write its partial image over {}", o.name(), other.name());
            }
            check_writable(&partial, args.force)
                .with_context(|| format!("--write-partial for {}", o.name()))?;
        }
    }
    Ok(outputs)
}

/// Fails when an output is one of `inputs`, even with `--force`: a render never replaces
/// the files it is made from.
fn refuse_inputs(outputs: &[Output<'_>], inputs: &[PathBuf]) -> Result<()> {
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    for o in outputs {
        crate::output::refuse_inputs(o.path, &inputs).with_context(|| o.option)?;
    }
    Ok(())
}

/// The pixels an output is written from: a render's, or merged pieces'.
pub struct Pixels<'a> {
    /// Width of the part.
    pub width: usize,
    /// Height of the part.
    pub height: usize,
    /// Where the part lies in the full image.
    pub window: Window,
    /// Linear sRGB per pixel, rows from the top.
    pub rgb: &'a [[f32; 3]],
    /// The bands' wavelengths in nm and their values (pixel-major), for a spectral output.
    pub bands: Option<(Vec<f64>, &'a [f32])>,
    /// Which pixels were rendered, when not all were.
    pub finished: Option<&'a [bool]>,
}

impl<'a> Pixels<'a> {
    /// The pixels of a rendered image, whose linear sRGB is `rgb`.
    pub fn of(image: &'a Image, rgb: &'a [[f32; 3]]) -> Self {
        Pixels {
            width: image.width,
            height: image.height,
            window: Window { display: image.full, origin: (image.bounds.x0, image.bounds.y0) },
            rgb,
            bands: image
                .spectral
                .as_ref()
                .map(|(b, d)| ((0..b.count).map(|i| f64::from(b.centre(i))).collect(), d.as_slice())),
            finished: image.finished.as_deref(),
        }
    }
}

/// Writes an 8-bit sRGB PNG; an unfinished render's unrendered pixels are transparent.
pub fn write_png(path: &Path, pixels: &Pixels<'_>, exposure: f32, force: bool) -> Result<()> {
    let k = 2f32.powf(exposure);
    let encode = |v: f32| (srgb_encode(f64::from((v * k).clamp(0.0, 1.0))) * 255.0).round() as u8;
    let (bytes, colour): (Vec<u8>, _) = match pixels.finished {
        None => (pixels.rgb.iter().flat_map(|p| p.map(encode)).collect(), image::ExtendedColorType::Rgb8),
        Some(finished) => (
            pixels
                .rgb
                .iter()
                .zip(finished)
                .flat_map(|(p, &f)| {
                    let [r, g, b] = p.map(encode);
                    [r, g, b, if f { 255 } else { 0 }]
                })
                .collect(),
            image::ExtendedColorType::Rgba8,
        ),
    };
    write_file_atomically(path, force, |out| {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(out)
            .write_image(&bytes, pixels.width as u32, pixels.height as u32, colour)
            .map_err(|e| crate::output::WriteFailure(format!("{}: write failed: {e}", path.display())).into())
    })
}

/// Writes an OpenEXR of linear sRGB, with the spectral bands (emissive, in the layout of
/// [`spectral_exr`]) when `spectral`. A part of a render has the full image's display window
/// and its own data window; an unfinished render's pixels carry alpha, 0 where not rendered.
pub fn write_exr(
    path: &Path,
    pixels: &Pixels<'_>,
    spectral: bool,
    attributes: &[(String, String)],
    force: bool,
) -> Result<()> {
    let (wavelengths, data) = match (&pixels.bands, spectral) {
        (Some((w, d)), true) => (w.clone(), *d),
        (None, true) => bail!("the render kept no spectral bands"),
        (_, false) => (Vec::new(), &[][..]),
    };
    let layout = Layout {
        width: pixels.width,
        height: pixels.height,
        wavelengths_nm: wavelengths,
        alpha: pixels.finished.is_some(),
        rgb_space: Some(RgbSpace::Srgb),
        emissive: true,
        attributes: attributes.to_vec(),
        counts: Vec::new(),
        window: Some(pixels.window),
    };
    let n = layout.wavelengths_nm.len();
    let stride = layout.values_per_pixel();
    spectral_exr::write_file(
        path,
        force,
        &layout,
        |strip| {
            for j in 0..strip.lines {
                for x in 0..strip.width {
                    let i = (strip.first_line + j) * strip.width + x;
                    let o = &mut strip.values[(j * strip.width + x) * stride..][..stride];
                    o[..n].copy_from_slice(&data[i * n..(i + 1) * n]);
                    o[n..n + 3].copy_from_slice(&pixels.rgb[i]);
                    if let Some(f) = pixels.finished {
                        o[n + 3] = if f[i] { 1.0 } else { 0.0 };
                    }
                }
            }
            Ok(())
        },
        |_| {},
    )
}
