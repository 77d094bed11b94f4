//! Renders split across jobs: tiles (`--crop`, `--pixel-bounds`) and sample passes
//! (`--sample-range`) assembled by `tetraspec merge` into the full render; the cases merge
//! refuses; thread counts; interruption with and without `--write-partial`; the scripts of
//! docs/farm.md.

mod common;

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{assert_bad_input, describe, tetraspec};

const CORNELL: &str = "../../scenes/cornell-box.toml";

fn s(path: &Path) -> &str {
    path.to_str().expect("UTF-8 path")
}

/// Runs `tetraspec render CORNELL` small and quick with `extra` arguments; requires success.
fn render(extra: &[&str]) {
    let mut args = vec!["render", CORNELL, "--resolution", "37x29", "--spp", "8", "--bands", "6"];
    args.extend_from_slice(extra);
    let out = tetraspec(&args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&args, &out));
}

fn merge(pieces: &[PathBuf], output: &Path) -> std::process::Output {
    let mut args = vec!["merge".to_string()];
    args.extend(pieces.iter().map(|p| s(p).to_string()));
    args.extend(["-o".to_string(), s(output).to_string()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    tetraspec(&args)
}

fn merged(pieces: &[PathBuf], output: &Path) {
    let out = merge(pieces, output);
    assert_eq!(out.status.code(), Some(0), "merge {pieces:?}: {}", String::from_utf8_lossy(&out.stderr));
}

/// Every channel of an EXR's first layer, by name, and its data and display windows.
struct Exr {
    channels: std::collections::BTreeMap<String, Vec<f32>>,
    data_origin: (i32, i32),
    data_size: (usize, usize),
    display_size: (usize, usize),
}

fn read_exr(path: &Path) -> Exr {
    let image = common::read_exr(path);
    let layer = &image.layer_data;
    Exr {
        channels: layer
            .channel_data
            .list
            .iter()
            .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
            .collect(),
        data_origin: (layer.attributes.layer_position.x(), layer.attributes.layer_position.y()),
        data_size: (layer.size.width(), layer.size.height()),
        display_size: (
            image.attributes.display_window.size.width(),
            image.attributes.display_window.size.height(),
        ),
    }
}

const QUARTERS: [&str; 4] = ["0,0.5,0,0.5", "0.5,1,0,0.5", "0,0.5,0.5,1", "0.5,1,0.5,1"];

#[test]
fn four_tiles_merge_into_the_full_render_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (png, exr, sexr) = (d.join("full.png"), d.join("full.exr"), d.join("full-s.exr"));
    render(&["-o", s(&png), "--exr", s(&exr), "--spectral-exr", s(&sexr)]);
    let mut tiles = Vec::new();
    let mut spectral_tiles = Vec::new();
    for (i, crop) in QUARTERS.iter().enumerate() {
        let (t, ts) = (d.join(format!("t{i}.exr")), d.join(format!("t{i}-s.exr")));
        render(&["--crop", crop, "--exr", s(&t), "--spectral-exr", s(&ts)]);
        tiles.push(t);
        spectral_tiles.push(ts);
    }
    // Standard EXR tools place a tile by its windows: 37 columns split at ceil(18.5) = 19,
    // 29 rows at ceil(14.5) = 15.
    let t3 = read_exr(&tiles[3]);
    assert_eq!((t3.data_origin, t3.data_size, t3.display_size), ((19, 15), (18, 14), (37, 29)));
    let t0 = read_exr(&spectral_tiles[0]);
    assert_eq!((t0.data_origin, t0.data_size, t0.display_size), ((0, 0), (19, 15), (37, 29)));

    let (m, ms, mpng) = (d.join("m.exr"), d.join("m-s.exr"), d.join("m.png"));
    merged(&tiles, &m);
    merged(&spectral_tiles, &ms);
    merged(&spectral_tiles, &mpng);
    assert_eq!(fs::read(&m).unwrap(), fs::read(&exr).unwrap(), "merged EXR tiles");
    assert_eq!(fs::read(&ms).unwrap(), fs::read(&sexr).unwrap(), "merged spectral EXR tiles");
    assert_eq!(fs::read(&mpng).unwrap(), fs::read(&png).unwrap(), "PNG of merged tiles");

    // Pixel bounds give the same tile as the crop they round to; the order of pieces is free.
    let pb = d.join("pb.exr");
    render(&["--pixel-bounds", "19,37,15,29", "--exr", s(&pb)]);
    assert_eq!(fs::read(&pb).unwrap(), fs::read(&tiles[3]).unwrap());
    let m2 = d.join("m2.exr");
    merged(&[pb, tiles[2].clone(), tiles[0].clone(), tiles[1].clone()], &m2);
    assert_eq!(fs::read(&m2).unwrap(), fs::read(&exr).unwrap());
}

#[test]
fn four_sample_passes_merge_into_the_full_render_to_float_rounding() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let sexr = d.join("full.exr");
    render(&["--spectral-exr", s(&sexr)]);
    let mut passes = Vec::new();
    for (i, range) in ["0:1", "1:4", "4:5", "5:8"].iter().enumerate() {
        let p = d.join(format!("p{i}.exr"));
        render(&["--sample-range", range, "--spectral-exr", s(&p)]);
        passes.push(p);
    }
    let m = d.join("m.exr");
    merged(&passes, &m);
    let (full, got, one) = (read_exr(&sexr), read_exr(&m), read_exr(&passes[1]));
    assert_eq!(full.channels.keys().collect::<Vec<_>>(), got.channels.keys().collect::<Vec<_>>());
    let mut worst = 0f32;
    let mut pass_differs = 0f32;
    for (name, want) in &full.channels {
        for ((w, g), o) in want.iter().zip(&got.channels[name]).zip(&one.channels[name]) {
            worst = worst.max((w - g).abs() / w.abs().max(1e-3));
            pass_differs = pass_differs.max((w - o).abs() / w.abs().max(1e-3));
        }
    }
    assert!(worst < 1e-5, "merged passes differ from the full render by {worst:e} (relative)");
    assert!(pass_differs > 1e-2, "one pass alone is not the full render ({pass_differs:e})");
    // Passes of tiles: tile 0 in two passes, the others whole.
    let mut pieces = Vec::new();
    for (i, crop) in QUARTERS.iter().enumerate() {
        let ranges: &[&str] = if i == 0 { &["0:3", "3:8"] } else { &["0:8"] };
        for (j, r) in ranges.iter().enumerate() {
            let p = d.join(format!("q{i}-{j}.exr"));
            render(&["--crop", crop, "--sample-range", r, "--spectral-exr", s(&p)]);
            pieces.push(p);
        }
    }
    let m2 = d.join("m2.exr");
    merged(&pieces, &m2);
    let got = read_exr(&m2);
    for (name, want) in &full.channels {
        for (w, g) in want.iter().zip(&got.channels[name]) {
            assert!((w - g).abs() <= 1e-5 * w.abs().max(1e-3), "{name}: {w} vs {g}");
        }
    }
}

#[test]
fn one_and_two_threads_write_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut files = Vec::new();
    for threads in ["1", "2"] {
        let outs = [
            d.join(format!("{threads}.png")),
            d.join(format!("{threads}.exr")),
            d.join(format!("{threads}-s.exr")),
        ];
        render(&[
            "--threads",
            threads,
            "-o",
            s(&outs[0]),
            "--exr",
            s(&outs[1]),
            "--spectral-exr",
            s(&outs[2]),
        ]);
        files.push(outs.map(|p| fs::read(p).unwrap()));
    }
    for (k, (one, two)) in files[0].iter().zip(&files[1]).enumerate() {
        assert_eq!(one, two, "output {k}");
    }
}

/// Requires `merge pieces` to fail as bad input naming each of `needles`.
fn refused(pieces: &[PathBuf], output: &Path, needles: &[&str]) {
    let out = merge(pieces, output);
    let args: Vec<&str> = pieces.iter().map(|p| s(p)).collect();
    assert_bad_input(&args, &out, needles);
    assert!(!output.exists());
}

#[test]
fn merge_refuses_pieces_that_do_not_make_one_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tile = |i: usize, extra: &[&str]| {
        let p = d.join(format!("t{i}{}.exr", extra.join("").replace([':', ',', '-', '/', '.'], "_")));
        let mut args = vec!["--crop", QUARTERS[i], "--exr", s(&p)];
        args.extend_from_slice(extra);
        render(&args);
        p
    };
    let t: Vec<PathBuf> = (0..4).map(|i| tile(i, &[])).collect();
    let out = d.join("m.exr");

    // Holes: three tiles of four.
    refused(&t[..3], &out, &["leave 252 of the 37x29 pixels uncovered", "column 19, row 15"]);
    // Overlaps: a tile twice as another's part.
    let big = d.join("big.exr");
    render(&["--crop", "0,0.6,0,0.5", "--exr", s(&big)]);
    refused(&[t[0].clone(), big.clone()], &out, &["overlap without being the same tile", "big.exr"]);
    // The same samples twice.
    refused(&[t[0].clone(), t[0].clone(), t[1].clone()], &out, &["both hold samples 0:8"]);
    // Other settings, named.
    let seeded = tile(3, &["--seed", "5"]);
    refused(
        &[t[0].clone(), t[1].clone(), t[2].clone(), seeded],
        &out,
        &["other settings", "seed 5 where", "has 0"],
    );
    let longer = tile(3, &["--max-depth", "3"]);
    refused(&[t[0].clone(), t[1].clone(), t[2].clone(), longer], &out, &["max_depth 3 where"]);
    // Another scene: the same scene file with another colour.
    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(CORNELL)).unwrap();
    let other_scene = d.join("other.toml");
    let changed = text.replacen("[render]", "[render]\n# another file, the same render\n", 1);
    assert_ne!(changed, text);
    fs::write(&other_scene, changed).unwrap();
    let other = d.join("other.exr");
    let args = [
        "render",
        s(&other_scene),
        "--resolution",
        "37x29",
        "--spp",
        "8",
        "--crop",
        QUARTERS[3],
        "--exr",
        s(&other),
    ];
    let o = tetraspec(&args);
    assert_eq!(o.status.code(), Some(0), "{}", describe(&args, &o));
    refused(&[t[0].clone(), t[1].clone(), t[2].clone(), other], &out, &["other.exr", "another scene"]);
    // Spectral and RGB pieces together.
    let spectral = d.join("s3.exr");
    render(&["--crop", QUARTERS[3], "--spectral-exr", s(&spectral)]);
    refused(&[t[0].clone(), t[1].clone(), t[2].clone(), spectral], &out, &["s3.exr", "other channels"]);
    // Tiles with other samples than the rest, and samples missing between passes.
    let half = tile(3, &["--sample-range", "0:4"]);
    refused(&[t[0].clone(), t[1].clone(), t[2].clone(), half.clone()], &out, &["holds samples 0:4", "0:8"]);
    let late = tile(3, &["--sample-range", "6:8"]);
    refused(&[t[0].clone(), t[1].clone(), t[2].clone(), half, late], &out, &["samples 4:6 are in no piece"]);
    // PNG pieces, EXR files that are no piece of a render, missing files.
    let png = d.join("t.png");
    render(&["--crop", QUARTERS[3], "-o", s(&png)]);
    refused(&[t[0].clone(), png], &out, &["t.png", "8-bit"]);
    let foreign = d.join("foreign.exr");
    let pixels =
        exr::prelude::SpecificChannels::rgb(|_p: exr::math::Vec2<usize>| (0.5_f32, 0.5_f32, 0.5_f32));
    exr::prelude::WritableImage::write(&exr::prelude::Image::from_channels((4, 4), pixels))
        .to_file(&foreign)
        .unwrap();
    refused(&[foreign], &out, &["foreign.exr", "not a piece of a tetraspec render"]);
    refused(&[d.join("missing.exr")], &out, &["missing.exr"]);
    // The output is checked first: never one of the pieces, never over a file without --force.
    fs::write(&out, b"keep").unwrap();
    let args = ["merge", s(&t[0]), s(&t[1]), s(&t[2]), s(&t[3]), "-o", s(&out)];
    assert_bad_input(&args, &tetraspec(&args), &["m.exr", "exists", "--force"]);
    assert_eq!(fs::read(&out).unwrap(), b"keep");
    fs::remove_file(&out).unwrap();
    let args = ["merge", s(&t[0]), s(&t[1]), s(&t[2]), s(&t[3]), "-o", s(&t[0]), "--force"];
    assert_bad_input(&args, &tetraspec(&args), &["t0.exr"]);
    let bad_ext = d.join("m.tif");
    refused(&t, &bad_ext, &["m.tif", ".exr or .png"]);
}

#[test]
fn crops_pixel_bounds_and_sample_ranges_are_checked() {
    for (extra, needles) in [
        (&["--crop", "0,0.5,0.5"][..], &["--crop", "four fractions"][..]),
        (&["--crop", "0.5,0.5,0,1"], &["--crop", "X0 < X1"]),
        (&["--crop", "0,1.5,0,1"], &["--crop", "from 0 to 1"]),
        (&["--crop", "0.5,0.51,0,1"], &["--crop", "no pixel"]),
        (&["--pixel-bounds", "0,38,0,29"], &["--pixel-bounds 0,38,0,29", "not within the 37x29 image"]),
        (&["--pixel-bounds", "5,5,0,29"], &["--pixel-bounds", "X0 < X1"]),
        (&["--crop", "0,1,0,1", "--pixel-bounds", "0,1,0,1"], &["--crop", "--pixel-bounds"]),
        (&["--sample-range", "0:9"], &["--sample-range 0:9", "8 samples per pixel"]),
        (&["--sample-range", "4:4"], &["--sample-range", "START < END"]),
        (&["--sample-range", "4"], &["--sample-range", "START:END"]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o.exr");
        let mut args = vec!["render", CORNELL, "--resolution", "37x29", "--spp", "8", "--exr", s(&out)];
        args.extend_from_slice(extra);
        assert_bad_input(&args, &tetraspec(&args), needles);
        assert!(!out.exists());
    }
}

fn listing(dir: &Path) -> BTreeSet<String> {
    fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect()
}

/// Starts a long render in `dir`, waits until `ready` says it is rendering, sends `signal`
/// and returns its exit code and stderr.
fn interrupt_render(
    dir: &Path,
    extra: &[&str],
    signal: &str,
    ready: impl Fn(&str) -> bool,
) -> (Option<i32>, String) {
    use std::io::Read;
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join(CORNELL);
    let mut args = vec!["render", s(&scene), "--resolution", "128x128", "--spp", "2000", "--threads", "2"];
    args.extend_from_slice(extra);
    let mut child = Command::new(env!("CARGO_BIN_EXE_tetraspec"))
        .args(&args)
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = Vec::new();
        let mut buf = [0u8; 256];
        while let Ok(n) = stderr.read(&mut buf) {
            if n == 0 {
                break;
            }
            all.extend_from_slice(&buf[..n]);
            let _ = tx.send(String::from_utf8_lossy(&all).into_owned());
        }
        String::from_utf8_lossy(&all).into_owned()
    });
    let start = std::time::Instant::now();
    let mut seen = String::new();
    while !ready(&seen) {
        assert!(start.elapsed().as_secs() < 60, "the render never got ready: {seen}");
        assert!(child.try_wait().unwrap().is_none(), "the render ended before it was interrupted: {seen}");
        if let Ok(text) = rx.recv_timeout(std::time::Duration::from_millis(20)) {
            seen = text;
        }
    }
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let code = child.wait().unwrap().code();
    (code, reader.join().unwrap())
}

#[test]
fn an_interrupted_render_writes_nothing_unless_asked_and_then_only_partial_files() {
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // No output exists before the render ends: a second is enough to be rendering.
        let begun = std::time::Instant::now();
        let (exit, stderr) = interrupt_render(d, &["-o", "o.png", "--exr", "o.exr"], signal, |_| {
            begun.elapsed().as_millis() > 1000
        });
        assert_eq!(exit, Some(code), "{signal}: {stderr}");
        assert_eq!(stderr.trim(), "tetraspec: interrupted", "{signal}");
        assert!(listing(d).is_empty(), "{signal}: {:?}", listing(d));

        let begun = std::time::Instant::now();
        let (exit, stderr) = interrupt_render(
            d,
            &[
                "-o",
                "o.png",
                "--exr",
                "o.exr",
                "--spectral-exr",
                "o-s.exr",
                "--bands",
                "4",
                "--write-partial",
            ],
            signal,
            // Rendering, and long enough for the first tiles to be under way.
            |e| e.contains("tetraspec: rendering;") && begun.elapsed().as_millis() > 1500,
        );
        assert_eq!(exit, Some(code), "{signal}: {stderr}");
        assert!(stderr.contains("o.partial.png, o.partial.exr, o-s.partial.exr"), "{stderr}");
        assert!(stderr.contains("tetraspec: interrupted; wrote the "), "{stderr}");
        assert_eq!(
            listing(d),
            BTreeSet::from(["o.partial.png".into(), "o.partial.exr".into(), "o-s.partial.exr".into()]),
            "{signal}: only the partial files, no temporary, not the outputs"
        );
        let png = image::open(d.join("o.partial.png")).unwrap().to_rgba8();
        let alphas: BTreeSet<u8> = png.pixels().map(|p| p.0[3]).collect();
        assert_eq!(alphas, BTreeSet::from([0, 255]), "{signal}: some pixels finished, some not");
        let exr = read_exr(&d.join("o.partial.exr"));
        let a = &exr.channels["A"];
        assert!(a.contains(&1.0) && a.contains(&0.0), "{signal}");
        // A partial file is no piece for merge.
        refused(&[d.join("o.partial.exr")], &d.join("m.exr"), &["partial output of an interrupted render"]);
    }
}

/// The fenced code block that follows the line `<!-- NAME -->` in docs/farm.md.
fn farm_script(name: &str) -> String {
    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/farm.md")).unwrap();
    let marker = format!("<!-- {name} -->");
    let after = &text[text.find(&marker).unwrap_or_else(|| panic!("no {marker} in docs/farm.md"))..];
    let body = &after[after.find("```").unwrap()..];
    let body = &body[body.find('\n').unwrap() + 1..];
    body[..body.find("```").unwrap()].to_string()
}

#[test]
fn the_scripts_of_the_farm_guide_run_or_parse() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = Path::new(env!("CARGO_BIN_EXE_tetraspec")).parent().unwrap().to_path_buf();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join(CORNELL);
    // The one-machine form, run as written with a smaller image.
    fs::write(d.join("local.sh"), farm_script("local")).unwrap();
    let out = Command::new("bash")
        .arg("local.sh")
        .current_dir(d)
        .env("PATH", &path)
        .env("SCENE", &scene)
        .env("RENDER_ARGS", "--resolution 40x30 --spp 4")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let merged = d.join("cornell-box.exr");
    assert!(merged.exists(), "{:?}", listing(d));
    // The same render in one go gives the same bytes.
    let whole = d.join("whole.exr");
    let args = ["render", s(&scene), "--resolution", "40x30", "--spp", "4", "--exr", s(&whole)];
    assert_eq!(tetraspec(&args).status.code(), Some(0));
    assert_eq!(fs::read(&merged).unwrap(), fs::read(&whole).unwrap());
    // The Slurm scripts: shell syntax only (no scheduler here).
    for name in ["slurm-render", "slurm-submit"] {
        let file = d.join(format!("{name}.sh"));
        fs::write(&file, farm_script(name)).unwrap();
        let out = Command::new("bash").arg("-n").arg(&file).output().unwrap();
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn bdpt_passes_merge_exactly_threads_do_not_matter_and_tiles_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bdpt = ["--integrator", "bdpt"];
    // The whole render with 1 and 2 threads: the same bytes (splats are summed in fixed point).
    let mut bytes = Vec::new();
    for threads in ["1", "2"] {
        let p = d.join(format!("full{threads}.exr"));
        render(&[&bdpt[..], &["--threads", threads, "--spectral-exr", s(&p)]].concat());
        bytes.push(fs::read(&p).unwrap());
    }
    assert!(bytes[0] == bytes[1], "bdpt with 1 and 2 threads wrote different files");
    let full = read_exr(&d.join("full1.exr"));
    // Sample passes merge into it.
    let mut passes = Vec::new();
    for (i, range) in ["0:3", "3:8"].iter().enumerate() {
        let p = d.join(format!("p{i}.exr"));
        render(&[&bdpt[..], &["--sample-range", range, "--spectral-exr", s(&p)]].concat());
        passes.push(p);
    }
    let m = d.join("m.exr");
    merged(&passes, &m);
    let got = read_exr(&m);
    for (name, want) in &full.channels {
        for (w, g) in want.iter().zip(&got.channels[name]) {
            assert!((w - g).abs() <= 1e-5 * w.abs().max(1e-3), "{name}: {w} vs {g}");
        }
    }
    // A path-traced pass does not merge with a bidirectional one.
    let path_pass = d.join("path.exr");
    render(&["--sample-range", "3:8", "--spectral-exr", s(&path_pass)]);
    refused(&[passes[0].clone(), path_pass], &d.join("x.exr"), &["integrator path where", "has bdpt"]);
    // Tiles of a bdpt render cannot be made.
    for option in [&["--crop", "0,0.5,0,1"][..], &["--pixel-bounds", "0,10,0,29"]] {
        let out = d.join("t.exr");
        let mut args = vec!["render", CORNELL, "--resolution", "37x29", "--spp", "8", "--exr", s(&out)];
        args.extend_from_slice(&bdpt);
        args.extend_from_slice(option);
        assert_bad_input(&args, &tetraspec(&args), &[option[0], "bdpt", "--sample-range"]);
        assert!(!out.exists());
    }
}
