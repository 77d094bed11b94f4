//! `tetraspec convert`: an RGB image to a spectral OpenEXR image of reflectances.
//!
//! Every pixel's linear RGB goes through an [`RgbToSpectrum`] method, and the reflectances at
//! the `--wavelengths` grid are written in the layout of Fichet, Pacanowski and Wilkie 2021
//! (see [`crate::spectral_exr`]), with the input's linear RGB as the `R`, `G`, `B` preview and
//! its alpha, straight, as `A`.
//!
//! Inputs are read by [`tetraspec_render::texture::read_rgba_as`], the reader textures use:
//! PNG or JPEG, 8 or 16 bits, grey or RGB, with or without alpha; OpenEXR, the `R`, `G`, `B`
//! (and `A` if present) channels of the first layer that has them. Each file's colour encoding
//! (PNG `cICP`, `iCCP`, `sRGB`, `gAMA` and `cHRM`; a JPEG's ICC profile; OpenEXR
//! `chromaticities`) says how its values become linear RGB of a space; a file that says
//! nothing is sRGB (sRGB-encoded PNG and JPEG, linear OpenEXR). `--space` overrides: every
//! input's values are then read as that space, as an untagged file's are. Sizes are checked
//! against the input limits before pixels are allocated.
//!
//! The linear RGB is converted (a 3x3 matrix) to the working space, the table's for a table
//! and the image's own for a direct method, and looked up through the method's fast path
//! ([`tetraspec::methods::Method::lookup`]). The header says how the spectra were made:
//! `tetraspecMethod`, `tetraspecIlluminant`, `tetraspecObserver`, `tetraspecRgbSpace` (the
//! working space, also that of the `R`, `G`, `B` preview), `tetraspecInputEncoding` (how the
//! input was read, e.g. `display-p3, sRGB curve (ICC profile 'Display P3')`) and, for
//! methods built from a base set, `tetraspecBaseFingerprint`. The input image is held in
//! memory (16 bytes a pixel); the spectral output is produced and written strip by strip, in
//! bounded memory, as `FLOAT` or (`--half`) `HALF` samples under the `--compression` asked
//! for.
//!
//! One call converts one input (`-o FILE`) or many (`--output-dir DIR`, each written as
//! `DIR/<stem>.exr`). Every output is checked before any work: two inputs writing the same
//! output, an output that is an input, an existing output without `--force` are refused. A
//! batch runs a few images at once (as many as worker threads, each converted in parallel
//! inside), so memory stays that of a few decoded inputs; an input that fails is reported on
//! its own line and the others are still written, each atomically.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use anyhow::{Result, anyhow, bail};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use exr::prelude::Compression;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use tetraspec::color::RgbSpace;
use tetraspec::input::Limits;
use tetraspec::methods::{Method, RgbToSpectrum};
use tetraspec::spectrum::{SAMPLES, wavelength};
use tetraspec_render::texture::{RgbaImage, read_rgba_as};

use crate::output::{WriteFailure, check_writable};
use crate::spectral_exr::{self, COMPRESSIONS, Encoding, Layout, Strip};

/// The lowest wavelength `--wavelengths` accepts, nm.
pub const MIN_NM: f64 = 360.0;
/// The highest wavelength `--wavelengths` accepts, nm.
pub const MAX_NM: f64 = 830.0;
/// The most bands `--wavelengths` may ask for.
pub const MAX_BANDS: usize = 1000;

/// The parser of `--compression`: the names of [`COMPRESSIONS`], OpenEXR's as aliases.
fn compression_parser() -> impl TypedValueParser<Value = Compression> {
    PossibleValuesParser::new(COMPRESSIONS.map(|(name, alias, _, what)| {
        let value = PossibleValue::new(name).help(what);
        if alias == name { value } else { value.alias(alias) }
    }))
    .try_map(|s| spectral_exr::parse_compression(&s))
}

/// Arguments of `tetraspec convert`.
#[derive(clap::Args, Clone, Debug)]
pub struct Args {
    /// The images to convert: PNG or JPEG (8 or 16 bit, grey or RGB, optional alpha) or
    /// OpenEXR (R, G, B and optional A), read in the colour encoding the file gives (see
    /// --space). Several need --output-dir.
    #[arg(required = true, value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,
    /// The spectral OpenEXR file to write, for one input.
    #[arg(short, long, conflicts_with = "output_dir")]
    pub output: Option<PathBuf>,
    /// The existing folder to write each input's spectral OpenEXR into, named after the input
    /// with the extension `.exr` (`photos/a.png` becomes `DIR/a.exr`); inputs are converted in
    /// parallel.
    #[arg(long, value_name = "DIR")]
    pub output_dir: Option<PathBuf>,
    /// The wavelengths of the spectral channels, START:END:STEP in nm, within 360-830 nm and
    /// at most 1000 channels.
    #[arg(long, default_value = "380:780:5")]
    pub wavelengths: String,
    /// Store every channel as a 16-bit float (HALF) instead of a 32-bit one (FLOAT): half the
    /// size, a relative precision of 2^-11.
    #[arg(long)]
    pub half: bool,
    /// The OpenEXR compression of the output.
    #[arg(long, value_name = "NAME", default_value = spectral_exr::compression_name(spectral_exr::DEFAULT_COMPRESSION), value_parser = compression_parser())]
    pub compression: Compression,
    /// Replace the output files that exist.
    #[arg(long)]
    pub force: bool,
    /// Read every input as linear RGB of SPACE (srgb, display-p3, rec2020, acescg, adobe-rgb)
    /// after the sRGB curve (PNG, JPEG) or as it is (OpenEXR), whatever colour encoding the
    /// file gives (a note says when one is replaced).
    /// Without it, each file's own encoding decides: PNG cICP, else iCCP, else sRGB, else gAMA
    /// and cHRM; a JPEG's ICC profile; OpenEXR chromaticities. A file without one is sRGB; an
    /// unsupported one (an unknown ICC profile, PQ, ...) is an error. Also the space of a table
    /// baked in memory (sRGB without it).
    #[arg(long, value_name = "SPACE")]
    pub space: Option<String>,
    #[command(flatten)]
    pub method: crate::method::MethodArgs,
    #[command(flatten)]
    pub viewing: crate::common::ViewingArgs,
    #[command(flatten)]
    pub base: crate::common::BaseArgs,
}

/// One conversion: an input image and the file it becomes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Job {
    /// The image to read.
    pub input: PathBuf,
    /// The spectral OpenEXR file to write.
    pub output: PathBuf,
}

/// How every image of a call is converted.
#[derive(Clone, Debug)]
pub struct Settings {
    /// The band wavelengths, nm.
    pub wavelengths_nm: Vec<f64>,
    /// The space every input is read in, whatever it says (`--space`); `None` to read each
    /// as it says.
    pub space: Option<RgbSpace>,
    /// The sample type and compression of the outputs.
    pub encoding: Encoding,
    /// Whether existing outputs are replaced.
    pub force: bool,
}

impl Settings {
    /// The settings `args` give; fails on bad wavelengths or an unknown space.
    pub fn from_args(args: &Args) -> Result<Settings> {
        Ok(Settings {
            wavelengths_nm: parse_wavelengths(&args.wavelengths)?,
            space: args.space.as_deref().map(str::parse).transpose()?,
            encoding: Encoding { half: args.half, compression: args.compression },
            force: args.force,
        })
    }
}

/// `tetraspec convert`: checks the cheap arguments and every output, builds the method,
/// converts.
pub fn run(args: Args) -> Result<()> {
    let settings = Settings::from_args(&args)?;
    let jobs = plan_jobs(&args)?;
    let colorimeter = args.viewing.colorimeter()?;
    // Inputs are converted to a table's space, whatever they are read in.
    let method =
        args.method.build_in(&colorimeter, &args.base, settings.space.unwrap_or(RgbSpace::Srgb), false)?;
    let attributes = provenance_attributes(method.as_ref(), method.table_space().unwrap_or(RgbSpace::Srgb));
    convert(&jobs, &settings, method, &attributes)
}

/// The conversions `args` asks for, checked before any work: an output per input (`-o` for
/// one, `--output-dir` for any number), no two inputs writing the same output, no output
/// replacing an input of the command, none replacing an existing file without `--force`.
pub fn plan_jobs(args: &Args) -> Result<Vec<Job>> {
    let jobs: Vec<Job> = match (&args.output, &args.output_dir) {
        (Some(output), _) => {
            if args.inputs.len() != 1 {
                bail!(
                    "--output {}: names one output file, but {} inputs were given; use --output-dir DIR to convert several",
                    output.display(),
                    args.inputs.len()
                );
            }
            vec![Job { input: args.inputs[0].clone(), output: output.clone() }]
        }
        (None, Some(dir)) => {
            if !dir.is_dir() {
                bail!("--output-dir {}: not an existing folder", dir.display());
            }
            let mut jobs = Vec::with_capacity(args.inputs.len());
            for input in &args.inputs {
                let Some(stem) = input.file_stem().filter(|s| !s.is_empty()) else {
                    bail!("{}: has no file name to name its output after", input.display());
                };
                let mut name = stem.to_os_string();
                name.push(".exr");
                jobs.push(Job { input: input.clone(), output: dir.join(name) });
            }
            jobs
        }
        (None, None) => bail!("no output: give --output FILE for one input, or --output-dir DIR"),
    };
    let mut seen: std::collections::HashMap<&Path, &Path> = std::collections::HashMap::new();
    for job in &jobs {
        if let Some(first) = seen.insert(&job.output, &job.input) {
            bail!(
                "{} and {} would both be written to {}; convert them in separate calls, or rename one",
                first.display(),
                job.input.display(),
                job.output.display()
            );
        }
    }
    let mut inputs = [args.base.files(), args.viewing.files()].concat();
    inputs.extend(args.inputs.iter().map(PathBuf::as_path));
    inputs.extend(args.method.table.as_deref());
    for job in &jobs {
        check_writable(&job.output, args.force)?;
        crate::output::refuse_inputs(&job.output, &inputs)?;
    }
    Ok(jobs)
}

/// The header attributes that say how the spectra of `method` were made.
pub fn provenance_attributes(method: &dyn Method, space: RgbSpace) -> Vec<(String, String)> {
    let c = method.colorimeter();
    let mut attributes = vec![
        ("tetraspecMethod".to_string(), method.kind().name().to_string()),
        ("tetraspecIlluminant".to_string(), c.illuminant().name().to_string()),
        ("tetraspecObserver".to_string(), c.observer().name().to_string()),
        ("tetraspecRgbSpace".to_string(), space.name().to_string()),
    ];
    if let Some(f) = method.base_fingerprint().filter(|f| !f.is_empty()) {
        attributes.push(("tetraspecBaseFingerprint".to_string(), f));
    }
    attributes
}

/// The header attribute saying how the input's values were read: its space, transfer
/// function and what said so.
pub const INPUT_ENCODING_ATTRIBUTE: &str = "tetraspecInputEncoding";

/// The header attribute counting the pixels whose colour no reflectance has: clamped to a
/// table's cube or mapped onto the base's hull before their spectra were made.
pub const MAPPED_ATTRIBUTE: &str = "tetraspecMappedPixels";

/// Longest error line of one input's failure in a batch.
const MAX_MESSAGE: usize = 2000;

/// Converts the `jobs` with `method`'s lookups, each input in the table's space or, for a
/// direct method, its own, writing `attributes` into each header (`tetraspecRgbSpace` set to
/// that space, `tetraspecInputEncoding` added). One input's error is returned as it is; in a
/// batch, each failing input is reported on its own line as it fails, the others are still
/// converted, and the error returned names the failed inputs (a bad input if any input was
/// bad, a [`WriteFailure`] if only outputs failed).
fn convert(
    jobs: &[Job],
    settings: &Settings,
    method: Arc<dyn Method>,
    attributes: &[(String, String)],
) -> Result<()> {
    let table = method.kind().is_table();
    let table_space = method.table_space();
    let bar = if std::io::stderr().is_terminal() { ProgressBar::new(0) } else { ProgressBar::hidden() };
    let template = match jobs.len() {
        1 => "{spinner} converting {pos}/{len} lines [{bar:40}] {eta}",
        _ => "{spinner} converting {msg}, {pos}/{len} lines [{bar:40}] {eta}",
    };
    bar.set_style(ProgressStyle::with_template(template).expect("valid template").progress_chars("=> "));
    let one = |job: &Job| -> Result<()> {
        let mut input = read_input_as(&job.input, settings.space)?;
        let which = if jobs.len() == 1 { String::new() } else { format!("{}: ", job.input.display()) };
        if let (Some(space), Some(tag)) = (settings.space, &input.overridden) {
            bar.suspend(|| {
                eprintln!("tetraspec: note: {which}read as {space} (--space), not as the file says: {tag}")
            });
        }
        let mut attributes = attributes.to_vec();
        attributes.push((INPUT_ENCODING_ATTRIBUTE.to_string(), input.encoding.to_string()));
        let working = table_space.unwrap_or(input.encoding.space);
        input.convert_to(working);
        for (name, value) in &mut attributes {
            if name == "tetraspecRgbSpace" {
                *value = working.name().to_string();
            }
        }
        let lookup = Arc::clone(&method).lookup(working)?;
        method.prepare(input.pixels.len());
        bar.inc_length(input.height as u64);
        let mapped = convert_image(&input, &job.output, lookup.as_ref(), settings, &attributes, |lines| {
            bar.inc(lines as u64)
        })?;
        if mapped > 0 {
            let how = if table { "clamped to the table's cube" } else { "mapped onto the base's hull" };
            bar.suspend(|| {
                eprintln!(
                    "tetraspec: note: {which}{mapped} of {} pixels have colours no reflectance has (outside the unit cube of {}); \
                     their spectra are of the colours {how} ({MAPPED_ATTRIBUTE} in the header)",
                    input.pixels.len(),
                    working
                )
            });
        }
        Ok(())
    };
    if let [job] = jobs {
        let result = one(job);
        bar.finish_and_clear();
        return result;
    }

    // A few images at a time, each converted in parallel inside: memory stays that of a few
    // decoded inputs and their strip buffers, however many inputs there are.
    let workers = rayon::current_num_threads().clamp(1, jobs.len());
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let failures: Mutex<Vec<(usize, bool)>> = Mutex::new(Vec::new());
    bar.set_message(format!("0/{} images", jobs.len()));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    if let Err(e) = one(job) {
                        let message = format!("{e:#}").replace(['\r', '\n'], " ");
                        let message = tetraspec::input::abbreviate(&message, MAX_MESSAGE);
                        bar.suspend(|| eprintln!("tetraspec: error: {message}"));
                        let write_failure = e.downcast_ref::<WriteFailure>().is_some();
                        failures
                            .lock()
                            .unwrap_or_else(std::sync::PoisonError::into_inner)
                            .push((i, write_failure));
                    }
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    bar.set_message(format!("{n}/{} images", jobs.len()));
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut failures = failures.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner);
    if failures.is_empty() {
        return Ok(());
    }
    failures.sort_unstable();
    let names: Vec<String> = failures.iter().map(|&(i, _)| jobs[i].input.display().to_string()).collect();
    let message = format!(
        "{} of {} inputs not converted ({}); the other outputs are written",
        failures.len(),
        jobs.len(),
        names.join(", ")
    );
    if failures.iter().all(|&(_, write_failure)| write_failure) {
        Err(WriteFailure(message).into())
    } else {
        Err(anyhow!(message))
    }
}

/// Converts `input` (linear RGB of `input.encoding.space`, the space `lookup` takes) to a
/// spectral EXR at `output` with `lookup`, strip by strip, writing
/// `attributes` into the header and telling `progress` how many lines each finished strip
/// held; returns how many pixels had colours no reflectance has.
pub fn convert_image(
    input: &InputImage,
    output: &Path,
    lookup: &dyn RgbToSpectrum,
    settings: &Settings,
    attributes: &[(String, String)],
    progress: impl FnMut(usize),
) -> Result<u32> {
    let mapped = Arc::new(AtomicU32::new(0));
    let layout = Layout {
        width: input.width,
        height: input.height,
        wavelengths_nm: settings.wavelengths_nm.clone(),
        alpha: input.alpha,
        rgb_space: Some(input.encoding.space),
        emissive: false,
        attributes: attributes.to_vec(),
        counts: vec![(MAPPED_ATTRIBUTE.to_string(), Arc::clone(&mapped))],
        window: None,
    };
    spectral_exr::write_file_encoded(
        output,
        settings.force,
        &layout,
        settings.encoding,
        |strip| {
            let n = fill_strip(input, &layout, lookup, strip);
            mapped.fetch_add(n, Ordering::Relaxed);
            Ok(())
        },
        progress,
    )?;
    Ok(mapped.load(Ordering::Relaxed))
}

/// The reflectances, RGB and alpha of one strip, in parallel over its pixels; returns how many
/// of its colours had to be brought onto what a reflectance can have.
fn fill_strip(input: &InputImage, layout: &Layout, method: &dyn RgbToSpectrum, strip: Strip<'_>) -> u32 {
    let n = layout.wavelengths_nm.len();
    let stride = layout.values_per_pixel();
    let canonical = n == SAMPLES
        && layout.wavelengths_nm.iter().enumerate().all(|(i, &w)| (w - wavelength(i)).abs() < 1e-9);
    let lambdas: Vec<f32> = layout.wavelengths_nm.iter().map(|&w| w as f32).collect();
    debug_assert_eq!(strip.values.len(), strip.lines * strip.width * stride);
    let first = strip.first_line * strip.width;
    strip
        .values
        .par_chunks_mut(stride)
        .enumerate()
        .map(|(i, px)| {
            let [r, g, b, a] = input.pixels[first + i];
            let rgb = [r, g, b];
            let mapped = if canonical {
                let mut s = [0.0_f32; SAMPLES];
                let mapped = method.spectrum_mapped(rgb, &mut s);
                px[..n].copy_from_slice(&s);
                mapped
            } else {
                method.values_mapped(rgb, &lambdas, &mut px[..n])
            };
            px[n..n + 3].copy_from_slice(&rgb);
            if layout.alpha {
                px[n + 3] = a;
            }
            u32::from(mapped)
        })
        .sum()
}

/// The wavelengths of `START:END:STEP` (nm): START, START + STEP, ... up to END.
pub fn parse_wavelengths(spec: &str) -> Result<Vec<f64>> {
    let bad = |why: &str| anyhow!("--wavelengths '{spec}': {why}");
    let parts: Vec<&str> = spec.split(':').collect();
    let [start, end, step] = parts[..] else {
        return Err(bad("expected START:END:STEP in nm, e.g. 380:780:5"));
    };
    let number = |s: &str, what: &str| -> Result<f64> {
        s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
            bad(&format!("{what} '{s}' is not a number (expected START:END:STEP in nm, e.g. 380:780:5)"))
        })
    };
    let (start, end, step) = (number(start, "START")?, number(end, "END")?, number(step, "STEP")?);
    if step <= 0.0 {
        return Err(bad("STEP must be positive"));
    }
    if start >= end {
        return Err(bad("START must be below END"));
    }
    if start < MIN_NM || end > MAX_NM {
        return Err(bad(&format!("the range must lie within {MIN_NM}-{MAX_NM} nm")));
    }
    let steps = ((end - start) / step + 1e-9).floor();
    if steps + 1.0 > MAX_BANDS as f64 {
        return Err(bad(&format!("{} channels; at most {MAX_BANDS} are allowed", steps + 1.0)));
    }
    Ok((0..=steps as usize).map(|i| start + i as f64 * step).collect())
}

/// The input image: linear RGB and straight alpha, row-major.
pub type InputImage = RgbaImage;

/// Reads a PNG, JPEG or OpenEXR image in its own colour encoding or, where `space` is given,
/// as that space (see the module docs), within the environment's [`Limits`].
pub fn read_input_as(path: &Path, space: Option<RgbSpace>) -> Result<InputImage> {
    Ok(read_rgba_as(path, &Limits::from_env()?, space)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::WriteFailure;
    use std::sync::Arc;
    use tetraspec::cie::Colorimeter;
    use tetraspec::color::srgb_decode;
    use tetraspec::color::{RgbSpace, Xyz, delta_e2000};
    use tetraspec::construct::Upsampler;
    use tetraspec::spectrum::Spectrum;

    fn upsampler() -> Arc<Upsampler> {
        static UP: std::sync::OnceLock<Arc<Upsampler>> = std::sync::OnceLock::new();
        Arc::clone(UP.get_or_init(|| Arc::new(Upsampler::default_d65())))
    }

    /// Converts with the direct construction, as `tetraspec convert --method tetra` does.
    fn run(args: &Args) -> Result<()> {
        convert(&plan_jobs(args)?, &Settings::from_args(args)?, upsampler(), &[])
    }

    fn args(input: &Path, output: &Path) -> Args {
        use clap::Parser;
        #[derive(Parser)]
        struct Cli {
            #[command(flatten)]
            args: Args,
        }
        let (i, o) = (input.to_str().unwrap(), output.to_str().unwrap());
        Cli::parse_from(["tetraspec-convert", i, "-o", o]).args
    }

    /// Checks every pixel's read-back spectrum against its linear sRGB: the default base covers
    /// the whole sRGB cube, so every pixel's spectrum must have the pixel's colour to
    /// CIEDE2000 < 1e-3 (f32 storage).
    fn check_colours(img: &spectral_exr::SpectralImage, linear: &[[f64; 3]]) {
        let c = Colorimeter::default();
        let m = c.rgb_to_xyz(RgbSpace::Srgb);
        for (p, rgb) in linear.iter().enumerate() {
            let (x, y) = (p % img.width, p / img.width);
            let values: [f64; SAMPLES] = std::array::from_fn(|i| f64::from(img.pixel(x, y)[i]));
            let got = c.lab(c.xyz(&Spectrum::new(values)));
            let want = c.lab(Xyz::from(m * glam::DVec3::from_array(*rgb)));
            let de = delta_e2000(got, want);
            assert!(de < 1e-3, "pixel ({x}, {y}), linear sRGB {rgb:?}: dE2000 {de}");
        }
    }

    fn assert_layout(img: &spectral_exr::SpectralImage, alpha: bool) {
        assert_eq!(img.layout_version.as_deref(), Some(spectral_exr::LAYOUT_VERSION));
        assert_eq!(img.wavelengths_nm.len(), SAMPLES);
        for (i, name) in img.band_names.iter().enumerate() {
            assert_eq!(*name, format!("T.{},000000nm", 380 + 5 * i));
        }
        let mut expected: Vec<String> = img.band_names.clone();
        expected.extend(["B", "G", "R"].map(String::from));
        if alpha {
            expected.push("A".into());
        }
        expected.sort();
        assert_eq!(img.channel_names, expected);
    }

    /// RGBA 8-bit test pixels: a spread of mid-range colours (most inside the base hull),
    /// black, white and the primaries (mapped onto it), alpha from 0 to 255.
    fn rgba8_pixels(w: u32, h: u32) -> Vec<[u8; 4]> {
        let extremes = [[0, 0, 0], [255, 255, 255], [255, 0, 0], [0, 255, 0], [0, 0, 255]];
        (0..w * h)
            .map(|i| {
                let v = |k: u32| (70 + (i * 37 + k * 91) % 110) as u8;
                let rgb = extremes.get(i as usize).copied().unwrap_or([v(0), v(1), v(2)]);
                [rgb[0], rgb[1], rgb[2], (i * 29 % 256) as u8]
            })
            .collect()
    }

    #[test]
    fn png_converts_and_reads_back_with_the_input_colours_and_alpha() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (9_u32, 7_u32);
        let px = rgba8_pixels(w, h);
        let img = image::RgbaImage::from_fn(w, h, |x, y| image::Rgba(px[(y * w + x) as usize]));
        let input = dir.path().join("in.png");
        img.save(&input).unwrap();
        let output = dir.path().join("out.exr");
        run(&args(&input, &output)).unwrap();

        let back = spectral_exr::read(&output).unwrap();
        assert_eq!((back.width, back.height), (w as usize, h as usize));
        assert_layout(&back, true);
        let linear: Vec<[f64; 3]> =
            px.iter().map(|p| [0, 1, 2].map(|k| srgb_decode(f64::from(p[k]) / 255.0))).collect();
        check_colours(&back, &linear);
        let rgb = back.rgb.as_ref().unwrap();
        let alpha = back.alpha.as_ref().unwrap();
        for (p, q) in px.iter().enumerate() {
            for k in 0..3 {
                assert_eq!(rgb[p][k], linear[p][k] as f32);
            }
            assert_eq!(alpha[p], f32::from(q[3]) / 255.0);
        }
    }

    #[test]
    fn sixteen_bit_png_keeps_its_precision() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (6_u32, 5_u32);
        let value = |x: u32, y: u32, k: u32| (10000 + (x * 9973 + y * 15013 + k * 21011) % 40000) as u16;
        let img = image::ImageBuffer::<image::Rgb<u16>, Vec<u16>>::from_fn(w, h, |x, y| {
            image::Rgb([value(x, y, 0), value(x, y, 1), value(x, y, 2)])
        });
        let input = dir.path().join("in16.png");
        img.save(&input).unwrap();
        let output = dir.path().join("out.exr");
        run(&args(&input, &output)).unwrap();

        let back = spectral_exr::read(&output).unwrap();
        assert_layout(&back, false);
        assert!(back.alpha.is_none());
        let linear: Vec<[f64; 3]> = (0..w * h)
            .map(|p| [0, 1, 2].map(|k| srgb_decode(f64::from(value(p % w, p / w, k)) / 65535.0)))
            .collect();
        check_colours(&back, &linear);
        for (p, l) in linear.iter().enumerate() {
            assert_eq!(back.rgb.as_ref().unwrap()[p], l.map(|v| v as f32));
        }
    }

    #[test]
    fn grey_with_alpha_becomes_neutral_rgb_with_alpha() {
        let dir = tempfile::tempdir().unwrap();
        let (w, h) = (8_u32, 4_u32);
        let img = image::GrayAlphaImage::from_fn(w, h, |x, y| {
            image::LumaA([(20 + x * 25 + y * 7) as u8, (255 - x * 20 - y) as u8])
        });
        let input = dir.path().join("grey.png");
        img.save(&input).unwrap();
        let output = dir.path().join("grey.exr");
        run(&args(&input, &output)).unwrap();

        let back = spectral_exr::read(&output).unwrap();
        assert_layout(&back, true);
        let linear: Vec<[f64; 3]> =
            img.pixels().map(|p| [srgb_decode(f64::from(p.0[0]) / 255.0); 3]).collect();
        check_colours(&back, &linear);
        for (p, q) in img.pixels().enumerate() {
            assert_eq!(back.rgb.as_ref().unwrap()[p], linear[p].map(|v| v as f32));
            assert_eq!(back.alpha.as_ref().unwrap()[p], f32::from(q.0[1]) / 255.0);
        }
    }

    #[test]
    fn jpeg_input_converts() {
        let dir = tempfile::tempdir().unwrap();
        let img = image::RgbImage::from_fn(16, 16, |x, y| {
            image::Rgb([(40 + x * 10) as u8, (40 + y * 10) as u8, 128])
        });
        let input = dir.path().join("in.jpg");
        img.save(&input).unwrap();
        let decoded = image::open(&input).unwrap().into_rgb8();
        let output = dir.path().join("out.exr");
        run(&args(&input, &output)).unwrap();
        let back = spectral_exr::read(&output).unwrap();
        assert_layout(&back, false);
        let linear: Vec<[f64; 3]> =
            decoded.pixels().map(|p| p.0.map(|v| srgb_decode(f64::from(v) / 255.0))).collect();
        check_colours(&back, &linear);
    }

    #[test]
    fn exr_input_is_linear_rgba() {
        use exr::prelude::*;
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.exr");
        let (w, h) = (5_usize, 4_usize);
        let pixel =
            |x: usize, y: usize| (0.1 + 0.15 * x as f32, 0.05 + 0.2 * y as f32, 0.3_f32, 0.25 * y as f32);
        let channels = SpecificChannels::rgba(|pos: Vec2<usize>| pixel(pos.x(), pos.y()));
        Image::from_channels((w, h), channels).write().to_file(&input).unwrap();
        let output = dir.path().join("out.exr");
        run(&args(&input, &output)).unwrap();

        let back = spectral_exr::read(&output).unwrap();
        assert_layout(&back, true);
        let linear: Vec<[f64; 3]> = (0..w * h)
            .map(|p| {
                let (r, g, b, _) = pixel(p % w, p / w);
                [r, g, b].map(f64::from)
            })
            .collect();
        check_colours(&back, &linear);
        for p in 0..w * h {
            let (r, g, b, a) = pixel(p % w, p / w);
            assert_eq!(back.rgb.as_ref().unwrap()[p], [r, g, b]);
            assert_eq!(back.alpha.as_ref().unwrap()[p], a);
        }
    }

    #[test]
    fn other_wavelength_grids_are_written_as_asked() {
        let dir = tempfile::tempdir().unwrap();
        let img = image::RgbImage::from_fn(3, 2, |x, y| image::Rgb([(x * 80) as u8, (y * 200) as u8, 60]));
        let input = dir.path().join("in.png");
        img.save(&input).unwrap();
        let output = dir.path().join("out.exr");
        let a = Args { wavelengths: "400:700:2.5".into(), ..args(&input, &output) };
        run(&a).unwrap();
        let back = spectral_exr::read(&output).unwrap();
        assert_eq!(back.wavelengths_nm.len(), 121);
        assert_eq!(back.band_names[1], "T.402,500000nm");
        assert_eq!(back.band_names[120], "T.700,000000nm");
        // Each value is the method's own at that wavelength.
        let m = Arc::clone(&upsampler()).lookup(RgbSpace::Srgb).unwrap();
        let p = img.get_pixel(2, 1).0.map(|v| srgb_decode(f64::from(v) / 255.0) as f32);
        for (i, &l) in back.wavelengths_nm.iter().enumerate() {
            assert_eq!(back.pixel(2, 1)[i], m.value(p, l as f32));
        }
    }

    #[test]
    fn wavelength_grids_parse_and_bad_ones_say_why() {
        assert_eq!(parse_wavelengths("380:780:5").unwrap().len(), 81);
        assert_eq!(parse_wavelengths("360:830:1").unwrap().len(), 471);
        assert_eq!(parse_wavelengths("400:410:3").unwrap(), vec![400.0, 403.0, 406.0, 409.0]);
        let cases = [
            ("380-780-5", "expected START:END:STEP"),
            ("380:780", "expected START:END:STEP"),
            ("380:780:x", "STEP 'x' is not a number"),
            ("380:780:0", "STEP must be positive"),
            ("380:780:-5", "STEP must be positive"),
            ("780:380:5", "START must be below END"),
            ("500:500:5", "START must be below END"),
            ("300:780:5", "within 360-830 nm"),
            ("380:900:5", "within 360-830 nm"),
            ("360:830:0.1", "at most 1000"),
            ("380:780:nan", "not a number"),
        ];
        for (spec, why) in cases {
            let e = format!("{:#}", parse_wavelengths(spec).unwrap_err());
            assert!(e.contains(why) && e.contains(spec) && !e.contains('\n'), "{spec}: {e}");
        }
    }

    #[test]
    fn bad_wavelengths_fail_before_writing_anything() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.png");
        image::RgbImage::new(2, 2).save(&input).unwrap();
        let output = dir.path().join("out.exr");
        let a = Args { wavelengths: "780:380:5".into(), ..args(&input, &output) };
        let e = run(&a).unwrap_err();
        assert!(e.downcast_ref::<WriteFailure>().is_none());
        assert!(!output.exists());
    }

    #[test]
    fn a_missing_or_unreadable_input_is_named_and_leaves_no_output() {
        let dir = tempfile::tempdir().unwrap();
        let output = dir.path().join("out.exr");
        let missing = dir.path().join("nothere.png");
        let e = format!("{:#}", run(&args(&missing, &output)).unwrap_err());
        assert!(e.contains("nothere.png") && e.contains("cannot open"), "{e}");

        let text = dir.path().join("notes.png");
        std::fs::write(&text, "not an image").unwrap();
        let e = format!("{:#}", run(&args(&text, &output)).unwrap_err());
        assert!(e.contains("notes.png") && e.contains("cannot decode as PNG"), "{e}");

        let unknown = dir.path().join("notes.txt");
        std::fs::write(&unknown, "not an image").unwrap();
        let e = format!("{:#}", run(&args(&unknown, &output)).unwrap_err());
        assert!(e.contains("notes.txt") && e.contains("unsupported image format"), "{e}");

        let broken = dir.path().join("broken.png");
        let mut bytes = Vec::new();
        image::RgbImage::new(40, 40)
            .write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        bytes.truncate(bytes.len() / 2);
        std::fs::write(&broken, bytes).unwrap();
        let e = format!("{:#}", run(&args(&broken, &output)).unwrap_err());
        assert!(e.contains("broken.png") && e.contains("cannot decode"), "{e}");

        let fake_exr = dir.path().join("fake.exr");
        std::fs::write(&fake_exr, [0x76, 0x2f, 0x31, 0x01, 0, 0]).unwrap();
        let e = format!("{:#}", run(&args(&fake_exr, &output)).unwrap_err());
        assert!(e.contains("fake.exr"), "{e}");

        let mut left: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["broken.png", "fake.exr", "notes.png", "notes.txt"]);
    }

    #[test]
    fn an_existing_output_is_kept_without_force_and_replaced_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.png");
        image::RgbImage::from_pixel(3, 3, image::Rgb([200, 100, 50])).save(&input).unwrap();
        let output = dir.path().join("out.exr");
        std::fs::write(&output, "precious").unwrap();
        let e = format!("{:#}", run(&args(&input, &output)).unwrap_err());
        assert!(e.contains("exists") && e.contains("--force"), "{e}");
        assert_eq!(std::fs::read_to_string(&output).unwrap(), "precious");

        run(&Args { force: true, ..args(&input, &output) }).unwrap();
        assert_eq!(spectral_exr::read(&output).unwrap().width, 3);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }

    #[test]
    fn an_output_in_a_missing_folder_is_a_write_failure() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.png");
        image::RgbImage::new(2, 2).save(&input).unwrap();
        let output = dir.path().join("no/such/dir/out.exr");
        let e = run(&args(&input, &output)).unwrap_err();
        assert!(e.downcast_ref::<WriteFailure>().is_some(), "{e:#}");
    }
}
