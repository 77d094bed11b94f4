//! `tetraspec bench`: speed figures outside cargo, for scripts.

use crate::output::outln;
use std::hint::black_box;
use std::time::Instant;

use anyhow::Result;
use clap::{Args as ClapArgs, Subcommand};
use serde_json::json;
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::{Search, Upsampler};
use tetraspec::maxent::{Maxent, Options as MaxentOptions};
use tetraspec::methods::Method;

#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Subcommand)]
enum What {
    /// Table lookups (grid against the sigmoid table) on the same random linear sRGB inputs,
    /// one thread, plus bake times and sizes.
    Lookup {
        /// Number of random colours.
        #[arg(long, default_value_t = 200_000, value_parser = crate::common::count_in(1000..=10_000_000))]
        queries: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Rendering the Cornell box (scenes/cornell-box.toml at 256 x 256): samples per second
    /// with 1 and 2 threads (best of three runs each), against the same render without the BVH
    /// (every primitive tested for every ray), measured in the same run.
    Render {
        /// Samples per pixel of the timed renders (the baseline uses an eighth of them).
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(8..=4096))]
        spp: u32,
        /// The scene (default: the Cornell box, run from the repository root).
        #[arg(long, default_value = "scenes/cornell-box.toml")]
        scene: std::path::PathBuf,
        /// The integrator of the timed renders, `path` or `bdpt` (default: the scene's).
        #[arg(long, value_parser = crate::render::parse_integrator)]
        integrator: Option<tetraspec_render::integrator::Integrator>,
        /// Instead: compare the integrators at equal render time. A reference rendered with
        /// `bdpt` at 16x `--spp`, then `bdpt` at `--spp` and `path` at as many samples as fit
        /// in the time `bdpt` took (all on every worker thread, at `--resolution`): the mean
        /// squared error of each against the reference over the whole image, its efficiency
        /// 1 / (MSE x seconds), and the RMSE over the pixels that see a sphere.
        #[arg(long)]
        compare: bool,
        /// Image size WIDTHxHEIGHT of `--compare`.
        #[arg(long, default_value = "200x150", value_parser = crate::render::parse_resolution)]
        resolution: (u32, u32),
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Direct constructions per query on one thread, best of five interleaved rounds: the
    /// paper's through its spatial index against a brute-force octant scan, and the
    /// maximum-entropy blend; on colours inside the measured hull and across the sRGB cube.
    Construct {
        /// Number of random in-hull colours (the criterion bench's 4096 by default).
        #[arg(long, default_value_t = 4096, value_parser = crate::common::count_in(100..=10_000_000))]
        queries: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        maxent: crate::method::MaxentArgs,
    },
    /// Converting an image to a spectral OpenEXR as `convert` does (lookups, encoding, writing
    /// a file in a temporary folder, 81 bands), then reading it back: texels per second and
    /// bytes per texel for each method (the default float ZIP layout) and, with the grid, for
    /// float and half samples under every compression, all in the same run on every
    /// worker thread. The test image is half smooth gradient, half noise.
    Convert {
        /// Side of the square test image of the table methods (grid, sigmoid) and the layouts.
        #[arg(long, default_value_t = 512, value_parser = crate::common::count_in(16..=4096))]
        size: usize,
        /// Side of the smaller square image of the direct methods (tetra, maxent).
        #[arg(long, default_value_t = 128, value_parser = crate::common::count_in(16..=4096))]
        direct_size: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(args: Args) -> Result<()> {
    match args.what {
        What::Construct { queries, json, maxent } => construct(queries, json, maxent.options()?),
        What::Lookup { queries, json } => lookup(queries, json),
        What::Render { spp, scene, integrator, compare: true, resolution, json } => {
            compare_integrators(&scene, spp, integrator, resolution, json)
        }
        What::Render { spp, scene, integrator, compare: false, json, .. } => {
            render(&scene, spp, integrator, json)
        }
        What::Convert { size, direct_size, json } => convert(size, direct_size, json),
    }
}

fn construct(n: usize, as_json: bool, options: MaxentOptions) -> Result<()> {
    let up = std::sync::Arc::new(Upsampler::default_d65());
    let maxent = Maxent::new(std::sync::Arc::clone(&up), options)?;
    // The same colours as the criterion bench (`cargo bench -p tetraspec --bench construct`).
    let colours = tetraspec::construct::random_in_hull_colours(&up, n, 7);
    // Uniform random colours of the linear sRGB cube: the fallback steps included.
    let mut rng = tetraspec::random::SplitMix64::new(11);
    let uniform: Vec<Xyz> = (0..n)
        .map(|_| up.colorimeter().rgb_to_xyz_color(RgbSpace::Srgb, [0; 3].map(|_| rng.next_f64())))
        .collect();
    // Build the index's candidate cells first, so that the figures are those of a long batch,
    // and report what that costs.
    let start = Instant::now();
    up.prepare();
    let prepare_ms = start.elapsed().as_secs_f64() * 1e3;
    let search = |c| {
        black_box(up.octant_neighbours(c, Search::Index));
    };
    let indexed = |c| {
        black_box(up.upsample_xyz(c).ok());
    };
    let scan = |c| {
        black_box(up.upsample_xyz_with(c, Search::Scan).ok());
    };
    let blend = |c| {
        black_box(maxent.answer_xyz(c).ok());
    };
    let [search, fast, slow, maxent_ns] = interleaved_best(&colours, [&search, &indexed, &scan, &blend]);
    let [fast_uniform, maxent_uniform] = interleaved_best(&uniform, [&indexed, &blend]);
    let blend_size = |set: &[Xyz]| {
        let total: usize = set.iter().map(|&c| maxent.answer_xyz(c).map_or(0, |a| a.blend.len())).sum();
        total as f64 / set.len() as f64
    };
    let (blend_in, blend_uniform) = (blend_size(&colours), blend_size(&uniform));
    if as_json {
        let v = json!({
            "construct_ns_per_query": fast,
            "bruteforce_ns_per_query": slow,
            "octant_search_ns_per_query": search,
            "construct_uniform_ns_per_query": fast_uniform,
            "maxent_ns_per_query": maxent_ns,
            "maxent_uniform_ns_per_query": maxent_uniform,
            "maxent_mean_blend": blend_in,
            "maxent_uniform_mean_blend": blend_uniform,
            "index_prepare_ms": prepare_ms,
            "speedup": slow / fast,
            "queries": n,
            "base_size": up.base().len(),
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "default base set: {} spectra (measured, Bouguer, surface); {} random colours inside the measured hull and {} of the linear sRGB cube, one thread",
            up.base().len(),
            n,
            n
        );
        outln!("                             {:>10} {:>10}", "in hull", "sRGB cube");
        outln!("construction (index)         {fast:>10.0} {fast_uniform:>10.0} ns/query");
        outln!("  of which octant search     {search:>10.0}");
        outln!("brute-force octant scan      {slow:>10.0}");
        outln!("maximum-entropy blend        {maxent_ns:>10.0} {maxent_uniform:>10.0} ns/query");
        outln!("  spectra blended, mean      {blend_in:>10.1} {blend_uniform:>10.1}");
        outln!("index cells built in         {prepare_ms:>10.0} ms (once, before the timings)");
        outln!("speed-up of the index        {:>10.1}x", slow / fast);
    }
    Ok(())
}

/// Nanoseconds per item of each of `methods` over `items`, on one thread (the figure is per
/// core): after a warm-up pass, five rounds in which the methods take turns, each running
/// whole passes over `items` for at least 50 ms; the best round of each. Taking turns exposes
/// every method to the same drifts in the machine's speed, so their ratio holds.
fn interleaved_best<T: Copy, const N: usize>(items: &[T], methods: [&dyn Fn(T); N]) -> [f64; N] {
    let pass = |f: &dyn Fn(T)| {
        for &item in items {
            f(item);
        }
    };
    methods.iter().for_each(|f| pass(*f));
    let mut best = [f64::INFINITY; N];
    for _ in 0..5 {
        for (f, best) in methods.iter().zip(&mut best) {
            let (start, mut passes) = (Instant::now(), 0);
            while passes == 0 || start.elapsed().as_millis() < 50 {
                pass(*f);
                passes += 1;
            }
            let ns = start.elapsed().as_secs_f64() * 1e9 / (passes * items.len()) as f64;
            *best = best.min(ns);
        }
    }
    best
}

/// Nanoseconds per call of `f` over `items`, best of three passes (the first warms caches).
fn per_item<T>(items: &[T], f: &dyn Fn(&T) -> f32) -> f64 {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            let mut acc = 0.0f32;
            for item in items {
                acc += f(item);
            }
            black_box(acc);
            start.elapsed().as_secs_f64() * 1e9 / items.len() as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn lookup(n: usize, as_json: bool) -> Result<()> {
    use tetraspec::color::RgbSpace;
    use tetraspec::methods::RgbToSpectrum;
    use tetraspec::spectrum::SAMPLES;
    use tetraspec::tables::grid::DEFAULT_RESOLUTION;
    use tetraspec::tables::{Grid, SigmoidTable};

    let up = Upsampler::default_d65();
    let start = Instant::now();
    let grid = Grid::bake(&up, RgbSpace::Srgb, DEFAULT_RESOLUTION, &|_, _| {})?;
    let grid_bake = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let sigmoid =
        SigmoidTable::bake(up.colorimeter(), RgbSpace::Srgb, SigmoidTable::DEFAULT_RESOLUTION, &|_, _| {})?;
    let sigmoid_bake = start.elapsed().as_secs_f64();
    let mut grid_bytes = Vec::new();
    grid.write(&mut grid_bytes)?;
    let mut sigmoid_bytes = Vec::new();
    sigmoid.write(&mut sigmoid_bytes)?;

    // The same inputs for both tables: random RGB and random hero wavelengths.
    let mut rng = tetraspec::random::SplitMix64::new(7);
    let inputs: Vec<([f32; 3], [f32; 4])> = (0..n)
        .map(|_| {
            let rgb = [0; 3].map(|_| rng.next_f64() as f32);
            let base = 380.0 + 100.0 * rng.next_f64() as f32;
            (rgb, [base, base + 100.0, base + 200.0, base + 300.0])
        })
        .collect();
    let one = |t: &dyn RgbToSpectrum| per_item(&inputs, &|(rgb, l)| t.value(*rgb, l[0]));
    let four = |t: &dyn RgbToSpectrum| {
        per_item(&inputs, &|(rgb, l)| {
            let mut out = [0f32; 4];
            t.values(*rgb, l, &mut out);
            out[0] + out[3]
        })
    };
    let full = |t: &dyn RgbToSpectrum| {
        per_item(&inputs, &|(rgb, _)| {
            let mut out = [0f32; SAMPLES];
            t.spectrum(*rgb, &mut out);
            out[0] + out[80]
        })
    };
    let (g1, s1) = (one(&grid), one(&sigmoid));
    let (g4, s4) = (four(&grid), four(&sigmoid));
    let (gs, ss) = (full(&grid), full(&sigmoid));
    if as_json {
        let v = json!({
            "grid_ns_1wl": g1, "sigmoid_ns_1wl": s1,
            "grid_ns_4wl": g4, "sigmoid_ns_4wl": s4,
            "grid_ns_spectrum": gs, "sigmoid_ns_spectrum": ss,
            "grid_bake_s": grid_bake, "sigmoid_bake_s": sigmoid_bake,
            "grid_bytes": grid_bytes.len(), "sigmoid_bytes": sigmoid_bytes.len(),
            "grid_resolution": grid.resolution(), "sigmoid_resolution": sigmoid.resolution(),
            "queries": n,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "{n} random linear sRGB colours, one thread; grid {}^3, sigmoid 3 x {}^3",
            grid.resolution(),
            sigmoid.resolution()
        );
        outln!("{:<26} {:>10} {:>10} {:>8}", "ns per lookup", "grid", "sigmoid", "ratio");
        for (name, g, s) in
            [("one wavelength", g1, s1), ("four wavelengths", g4, s4), ("81-sample spectrum", gs, ss)]
        {
            outln!("{name:<26} {g:>10.1} {s:>10.1} {:>8.2}", g / s);
        }
        outln!("{:<26} {grid_bake:>10.2} {sigmoid_bake:>10.2}", "bake, s");
        outln!("{:<26} {:>10} {:>10}", "file bytes", grid_bytes.len(), sigmoid_bytes.len());
    }
    Ok(())
}

fn render(
    path: &std::path::Path,
    spp: u32,
    integrator: Option<tetraspec_render::integrator::Integrator>,
    as_json: bool,
) -> Result<()> {
    let mut scene = tetraspec_render::scene::file::read(path)?;
    if let Some(i) = integrator {
        scene.settings_mut().integrator = i;
    }
    let integrator = scene.settings().integrator;
    let pixels = f64::from(scene.camera().width() * scene.camera().height());
    // Best of three runs after a warm-up: the figure of the machine, not of a moment's noise.
    let time = |scene: &tetraspec_render::scene::Scene, threads: usize| -> Result<f64> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
        let mut warm = scene.clone();
        warm.settings_mut().spp = 1;
        black_box(pool.install(|| tetraspec_render::render::render(&warm, None, &|_| {})));
        let mut best = 0f64;
        for _ in 0..3 {
            let start = Instant::now();
            black_box(pool.install(|| tetraspec_render::render::render(scene, None, &|_| {})));
            best = best.max(pixels * f64::from(scene.settings().spp) / start.elapsed().as_secs_f64());
        }
        Ok(best)
    };
    scene.settings_mut().spp = spp;
    let one = time(&scene, 1)?;
    let two = time(&scene, 2)?;
    let mut brute = scene.clone();
    brute.set_brute_force(true);
    brute.settings_mut().spp = (spp / 8).max(1);
    let baseline = time(&brute, 1)?;
    let per_cpu_two = two / 2.0;
    if as_json {
        outln!(
            "{}",
            json!({
                "spp": spp,
                "integrator": integrator.name(),
                "samples_per_s_1_thread": one,
                "samples_per_s_2_threads": two,
                "samples_per_cpu_s_2_threads": per_cpu_two,
                "brute_force_samples_per_s_1_thread": baseline,
                "speedup_over_brute_force": one / baseline,
            })
        );
    } else {
        outln!("{}: {spp} spp, integrator {integrator}", path.display());
        outln!("  1 thread:  {:>10.0} samples/s", one);
        outln!("  2 threads: {:>10.0} samples/s ({:.0} per CPU-second)", two, per_cpu_two);
        outln!(
            "  baseline, no BVH, 1 thread: {:.0} samples/s; the BVH is {:.1}x faster",
            baseline,
            one / baseline
        );
        // Against Mitsuba 3 only in one run with it: tools/render_vs_mitsuba.py (Python).
        outln!("  against Mitsuba 3 in the same run: python3 tools/render_vs_mitsuba.py");
    }
    Ok(())
}

/// One timed render of `bench render --compare`.
struct Compared {
    spp: u32,
    seconds: f64,
    mse: f64,
    sphere_rmse: f64,
}

impl Compared {
    fn efficiency(&self) -> f64 {
        1.0 / (self.mse * self.seconds)
    }
}

fn compare_integrators(
    file: &std::path::Path,
    spp: u32,
    integrator: Option<tetraspec_render::integrator::Integrator>,
    (width, height): (u32, u32),
    as_json: bool,
) -> Result<()> {
    use tetraspec_render::geometry::Shape;
    use tetraspec_render::integrator::Integrator;
    use tetraspec_render::scene::{Accelerated, Trace};

    if integrator.is_some() {
        anyhow::bail!("--compare renders with both integrators; leave out --integrator");
    }
    let mut scene = tetraspec_render::scene::file::read(file)?;
    scene.set_camera(scene.camera().with_resolution(width, height));
    let pixels = (width * height) as usize;
    // The fixed mask: the pixels whose centre ray first meets a sphere.
    let sphere: Vec<bool> = (0..pixels)
        .map(|i| {
            let p = glam::Vec2::new((i % width as usize) as f32 + 0.5, (i / width as usize) as f32 + 0.5);
            Accelerated::intersect(&scene, &scene.camera().ray(p))
                .is_some_and(|h| matches!(scene.primitive(h.shape).shape, Shape::Sphere(_)))
        })
        .collect();
    let sphere_pixels = sphere.iter().filter(|&&s| s).count();
    let run = |integrator: Integrator, spp: u32, seed: u64| {
        let mut s = scene.clone();
        let settings = s.settings_mut();
        settings.integrator = integrator;
        settings.spp = spp;
        settings.seed = seed;
        let start = Instant::now();
        let image = tetraspec_render::render::render(&s, None, &|_| {});
        (image, start.elapsed().as_secs_f64())
    };
    let (reference, reference_s) = run(Integrator::Bdpt, 16 * spp, 1);
    let errors = |image: &tetraspec_render::film::Image| {
        let sq = |i: usize| -> f64 {
            (0..3).map(|c| (f64::from(image.xyz[i][c]) - f64::from(reference.xyz[i][c])).powi(2)).sum::<f64>()
                / 3.0
        };
        let mse = (0..pixels).map(sq).sum::<f64>() / pixels as f64;
        let masked = (0..pixels).filter(|&i| sphere[i]).map(sq).sum::<f64>() / sphere_pixels.max(1) as f64;
        (mse, masked.sqrt())
    };
    let compared = |integrator, spp| {
        let (image, seconds) = run(integrator, spp, 0);
        let (mse, sphere_rmse) = errors(&image);
        Compared { spp, seconds, mse, sphere_rmse }
    };
    let bdpt = compared(Integrator::Bdpt, spp);
    // Path tracing's samples per second from a short run, then as many samples as fit in the
    // time bdpt took.
    let pilot_spp = (spp / 4).max(1);
    let (_, pilot_s) = run(Integrator::Path, pilot_spp, 2);
    let path_spp = ((bdpt.seconds / pilot_s * f64::from(pilot_spp)).round() as u32).max(1);
    let path = compared(Integrator::Path, path_spp);
    let efficiency_ratio = bdpt.efficiency() / path.efficiency();
    let sphere_ratio = path.sphere_rmse / bdpt.sphere_rmse;
    let threads = rayon::current_num_threads();
    if as_json {
        let row = |c: &Compared| {
            json!({
                "spp": c.spp,
                "seconds": c.seconds,
                "mse": c.mse,
                "efficiency": c.efficiency(),
                "sphere_rmse": c.sphere_rmse,
            })
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "scene": file.display().to_string(),
                "resolution": [width, height],
                "threads": threads,
                "reference": { "integrator": "bdpt", "spp": 16 * spp, "seconds": reference_s },
                "sphere_pixels": sphere_pixels,
                "path": row(&path),
                "bdpt": row(&bdpt),
                "efficiency_ratio_bdpt_over_path": efficiency_ratio,
                "sphere_rmse_ratio_path_over_bdpt": sphere_ratio,
            }))?
        );
    } else {
        outln!(
            "{}: {width}x{height}, {threads} threads; reference: bdpt at {} spp ({reference_s:.1} s); sphere mask: {sphere_pixels} pixels",
            file.display(),
            16 * spp
        );
        outln!("integrator   spp   seconds        MSE   efficiency  sphere RMSE");
        for (name, c) in [("path", &path), ("bdpt", &bdpt)] {
            outln!(
                "{name:<10} {:>5} {:>9.2} {:>10.3e} {:>12.4e} {:>12.3e}",
                c.spp,
                c.seconds,
                c.mse,
                c.efficiency(),
                c.sphere_rmse
            );
        }
        outln!("bdpt / path efficiency: {efficiency_ratio:.2}x; path / bdpt sphere RMSE: {sphere_ratio:.2}x");
    }
    Ok(())
}

/// A `size` x `size` test image of linear sRGB: the upper half a smooth gradient over the cube,
/// the lower half uniform noise (what compresses well and what does not).
fn test_image(size: usize) -> tetraspec_render::texture::RgbaImage {
    let mut rng = tetraspec::random::SplitMix64::new(5);
    let last = (size - 1).max(1) as f32;
    let pixels = (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f32 / last, (i / size) as f32 / last);
            if i / size < size / 2 {
                [x, (2.0 * y).min(1.0), 0.5 * (x + y), 1.0]
            } else {
                let mut v = || rng.next_f64() as f32;
                [v(), v(), v(), 1.0]
            }
        })
        .collect();
    let encoding = tetraspec_render::texture::ColorEncoding {
        space: RgbSpace::Srgb,
        transfer: tetraspec_render::texture::Transfer::Linear,
        source: "generated".into(),
    };
    tetraspec_render::texture::RgbaImage {
        width: size,
        height: size,
        alpha: false,
        pixels,
        encoding,
        overridden: None,
    }
}

/// One row of `bench convert`: a method and a layout, timed.
struct ConvertRun {
    method: &'static str,
    half: bool,
    compression: exr::prelude::Compression,
    texels: usize,
    write_s: f64,
    read_s: f64,
    bytes: u64,
}

fn convert(size: usize, direct_size: usize, as_json: bool) -> Result<()> {
    use crate::convert::{Settings, convert_image, provenance_attributes};
    use crate::spectral_exr::{Encoding, compression_name};
    use exr::prelude::Compression;
    use tetraspec::methods::{MethodKind, Recipe};

    let dir = tempfile::tempdir()?;
    let up = std::sync::Arc::new(Upsampler::default_d65());
    let big = test_image(size);
    let small = test_image(direct_size);
    let settings = |half, compression| Settings {
        wavelengths_nm: crate::convert::parse_wavelengths("380:780:5").expect("the default grid"),
        space: None,
        encoding: Encoding { half, compression },
        force: true,
    };
    // Best of two conversions (the first also warms the caches), then the file read back
    // whole by the exr crate, best of two.
    let time = |method: &std::sync::Arc<dyn Method>,
                image: &tetraspec_render::texture::RgbaImage,
                half,
                compression| {
        let path = dir.path().join("bench.exr");
        let lookup = std::sync::Arc::clone(method).lookup(RgbSpace::Srgb)?;
        let attributes = provenance_attributes(method.as_ref(), RgbSpace::Srgb);
        let settings = settings(half, compression);
        method.prepare(image.pixels.len());
        let mut write_s = f64::INFINITY;
        for _ in 0..2 {
            let start = Instant::now();
            convert_image(image, &path, lookup.as_ref(), &settings, &attributes, |_| {})?;
            write_s = write_s.min(start.elapsed().as_secs_f64());
        }
        let bytes = std::fs::metadata(&path)?.len();
        let mut read_s = f64::INFINITY;
        for _ in 0..2 {
            use exr::prelude::{ReadChannels, ReadLayers};
            let start = Instant::now();
            let read = exr::prelude::read()
                .no_deep_data()
                .largest_resolution_level()
                .all_channels()
                .first_valid_layer()
                .all_attributes()
                .from_file(&path)?;
            black_box(read);
            read_s = read_s.min(start.elapsed().as_secs_f64());
        }
        anyhow::Ok((write_s, read_s, bytes))
    };
    let mut runs = Vec::new();
    let mut builds = Vec::new();
    for kind in [MethodKind::Tetra, MethodKind::Maxent, MethodKind::Grid, MethodKind::Sigmoid] {
        let start = Instant::now();
        let recipe = Recipe::new(kind);
        let upsampler = std::sync::Arc::clone(&up);
        let method = recipe.build(up.colorimeter(), move || Ok(upsampler))?;
        builds.push((kind.name(), start.elapsed().as_secs_f64()));
        let image = if kind.is_table() { &big } else { &small };
        let layouts: Vec<(bool, Compression)> = match kind {
            MethodKind::Grid => [false, true]
                .into_iter()
                .flat_map(|half| crate::spectral_exr::COMPRESSIONS.map(|c| (half, c.2)))
                .collect(),
            _ => vec![(false, crate::spectral_exr::DEFAULT_COMPRESSION)],
        };
        for (half, compression) in layouts {
            let (write_s, read_s, bytes) = time(&method, image, half, compression)?;
            let texels = image.pixels.len();
            runs.push(ConvertRun { method: kind.name(), half, compression, texels, write_s, read_s, bytes });
        }
    }
    let threads = rayon::current_num_threads();
    let sample = |half: bool| if half { "half" } else { "float" };
    if as_json {
        let rows: Vec<serde_json::Value> = runs
            .iter()
            .map(|r| {
                json!({
                    "method": r.method,
                    "sample": sample(r.half),
                    "compression": compression_name(r.compression),
                    "texels": r.texels,
                    "texels_per_s": r.texels as f64 / r.write_s,
                    "read_texels_per_s": r.texels as f64 / r.read_s,
                    "bytes_per_texel": r.bytes as f64 / r.texels as f64,
                })
            })
            .collect();
        let build: serde_json::Map<String, serde_json::Value> =
            builds.iter().map(|(k, s)| (k.to_string(), json!(s))).collect();
        let v = json!({
            "size": size,
            "direct_size": direct_size,
            "bands": 81,
            "threads": threads,
            "build_s": build,
            "runs": rows,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        outln!(
            "81 bands, {threads} threads; table methods on {size} x {size}, direct ones on {direct_size} x {direct_size}; half gradient, half noise"
        );
        outln!(
            "{:<8} {:<6} {:<7} {:>14} {:>14} {:>10}",
            "method",
            "sample",
            "compr.",
            "texels/s",
            "read texels/s",
            "bytes/texel"
        );
        for r in &runs {
            outln!(
                "{:<8} {:<6} {:<7} {:>14.0} {:>14.0} {:>10.1}",
                r.method,
                sample(r.half),
                compression_name(r.compression),
                r.texels as f64 / r.write_s,
                r.texels as f64 / r.read_s,
                r.bytes as f64 / r.texels as f64
            );
        }
        let build: Vec<String> = builds.iter().map(|(k, s)| format!("{k} {s:.2} s")).collect();
        outln!("built in (not in the figures): {}", build.join(", "));
    }
    Ok(())
}
