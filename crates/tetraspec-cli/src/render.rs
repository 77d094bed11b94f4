//! `tetraspec render`: spectral path tracing of a TOML scene (docs/scenes.md).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use tetraspec::color::{RgbSpace, srgb_encode};
use tetraspec_render::film::{Bands, Image};
use tetraspec_render::scene::file;

use crate::output::{WriteFailure, check_writable, outln, write_file_atomically};
use crate::spectral_exr::{self, Layout};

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
    /// Exposure of the PNG in stops (the linear values times 2^exposure).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Print the timing and the image's mean linear sRGB as JSON on stdout when done.
    #[arg(long)]
    pub json: bool,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
}

fn parse_resolution(s: &str) -> std::result::Result<(u32, u32), String> {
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

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    if !(args.exposure.is_finite() && args.exposure.abs() <= 64.0) {
        bail!("--exposure {}: give a number of stops between -64 and 64", args.exposure);
    }
    let outputs = [&args.output, &args.exr, &args.spectral_exr];
    if outputs.iter().all(|o| o.is_none()) && !args.json {
        bail!("nothing to write: give -o FILE.png, --exr FILE.exr, --spectral-exr FILE.exr or --json");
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
    if let Some((w, h)) = args.resolution {
        let c = scene.camera();
        let c = c.with_resolution(w, h);
        scene.set_camera(c);
    }
    let (w, h) = (scene.camera().width() as usize, scene.camera().height() as usize);
    if (w * h) as u64 > file::MAX_PIXELS {
        bail!("{w}x{h} is {} pixels; at most {} can be rendered", w * h, file::MAX_PIXELS);
    }
    let bands = args.spectral_exr.as_ref().map(|_| Bands { count: args.bands as usize });
    // The film keeps every band of every pixel in f64 until the end.
    const MAX_BAND_VALUES: u64 = 1 << 28;
    if bands.is_some() && (w * h) as u64 * u64::from(args.bands) > MAX_BAND_VALUES {
        bail!(
            "{w}x{h} pixels x {} bands is too much for the spectral film (at most {MAX_BAND_VALUES} values); use fewer --bands or pixels",
            args.bands
        );
    }

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(rayon::current_num_threads())
        .build()
        .context("cannot start the worker threads")?;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new((w * h) as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} rendering {pos}/{len} pixels [{bar:40}] {eta}")
            .expect("valid template"),
    );
    let start = Instant::now();
    let image = pool.install(|| tetraspec_render::render::render(&scene, bands, &|n| bar.set_position(n)));
    let wall = start.elapsed().as_secs_f64();
    bar.finish_and_clear();

    if let Some(p) = &args.output {
        write_png(p, &image, args.exposure, args.force)?;
    }
    if let Some(p) = &args.exr {
        write_exr(p, &image, args.force)?;
    }
    if let Some(p) = &args.spectral_exr {
        write_spectral(p, &image, args.force)?;
    }
    if args.json {
        let spp = scene.settings().spp;
        let samples = (w * h) as f64 * f64::from(spp);
        let json = serde_json::json!({
            "wall_s": wall,
            "samples_per_s": samples / wall.max(1e-9),
            "spp": spp,
            "width": w,
            "height": h,
            "threads": pool.current_num_threads(),
            "mean_linear_srgb": image.mean_linear_srgb(),
        });
        outln!("{json}");
    }
    Ok(())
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

fn write_png(path: &std::path::Path, image: &Image, exposure: f32, force: bool) -> Result<()> {
    let k = 2f32.powf(exposure);
    let bytes: Vec<u8> = image
        .linear_srgb()
        .iter()
        .flat_map(|p| p.map(|v| (srgb_encode(f64::from((v * k).clamp(0.0, 1.0))) * 255.0).round() as u8))
        .collect();
    write_file_atomically(path, force, |out| {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(out)
            .write_image(&bytes, image.width as u32, image.height as u32, image::ExtendedColorType::Rgb8)
            .map_err(|e| crate::output::WriteFailure(format!("{}: write failed: {e}", path.display())).into())
    })
}

fn write_exr(path: &std::path::Path, image: &Image, force: bool) -> Result<()> {
    use exr::prelude::{Image as ExrImage, SpecificChannels, WritableImage};
    let rgb = image.linear_srgb();
    let w = image.width;
    let exr_image = ExrImage::from_channels(
        (image.width, image.height),
        SpecificChannels::rgb(|p: exr::math::Vec2<usize>| {
            let v = rgb[p.y() * w + p.x()];
            (v[0], v[1], v[2])
        }),
    );
    write_file_atomically(path, force, |out| {
        exr_image
            .write()
            .to_buffered(out)
            .map_err(|e| crate::output::WriteFailure(format!("{}: write failed: {e}", path.display())).into())
    })
}

fn write_spectral(path: &std::path::Path, image: &Image, force: bool) -> Result<()> {
    let Some((bands, data)) = &image.spectral else { bail!("the render kept no spectral bands") };
    let rgb = image.linear_srgb();
    let layout = Layout {
        width: image.width,
        height: image.height,
        wavelengths_nm: (0..bands.count).map(|i| f64::from(bands.centre(i))).collect(),
        alpha: false,
        rgb_space: Some(RgbSpace::Srgb),
        emissive: true,
        attributes: Vec::new(),
        counts: Vec::new(),
    };
    let n = bands.count;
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
                    o[n..n + 3].copy_from_slice(&rgb[i]);
                }
            }
            Ok(())
        },
        |_| {},
    )
}
