//! `tetraspec convert` from the command line: the sample types and compressions of the output,
//! batches of inputs (`--output-dir`): what a bad input, colliding outputs and existing files
//! do to the rest of the batch; and `bench convert`.

mod common;

use std::fs;
use std::path::Path;

use common::{assert_bad_input, describe, ok_in as ok, tetraspec_in as run};

/// The names in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// A small RGB PNG whose colours depend on `seed`.
fn png(path: &Path, seed: u32) {
    image::RgbImage::from_fn(9, 6, |x, y| {
        image::Rgb([(30 + x * 20 + seed) as u8, (40 + y * 30) as u8, (200 - x * 10 - seed) as u8])
    })
    .save(path)
    .unwrap();
}

/// Every channel of an OpenEXR file as f32, by name, with its sample type and the file's
/// compression.
struct Channels {
    compression: exr::prelude::Compression,
    list: Vec<(String, exr::prelude::SampleType, Vec<f32>)>,
}

fn channels(path: &Path) -> Channels {
    let image = common::read_exr(path);
    let meta = exr::meta::MetaData::read_from_file(path, false).unwrap();
    let list = image
        .layer_data
        .channel_data
        .list
        .iter()
        .zip(&meta.headers[0].channels.list)
        .map(|(c, d)| (c.name.to_string(), d.sample_type, c.sample_data.values_as_f32().collect()))
        .collect();
    Channels { compression: meta.headers[0].compression, list }
}

#[test]
fn half_output_reads_back_within_half_precision_of_the_float_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png(&d.join("in.png"), 0);
    ok(d, &["convert", "in.png", "-o", "float.exr"]);
    ok(d, &["convert", "in.png", "-o", "half.exr", "--half"]);
    let (f, h) = (channels(&d.join("float.exr")), channels(&d.join("half.exr")));
    assert_eq!(f.list.len(), 81 + 3);
    assert_eq!(f.list.len(), h.list.len());
    let mut differ = 0;
    for ((fname, ftype, fv), (hname, htype, hv)) in f.list.iter().zip(&h.list) {
        assert_eq!(fname, hname);
        assert_eq!(*ftype, exr::prelude::SampleType::F32, "{fname}");
        assert_eq!(*htype, exr::prelude::SampleType::F16, "{hname}");
        for (a, b) in fv.iter().zip(hv) {
            // Round to nearest: within half an ulp of an 11-bit significand.
            assert!((a - b).abs() <= a.abs() * 2f32.powi(-11) + 2f32.powi(-25), "{fname}: {a} vs {b}");
            differ += usize::from(a != b);
        }
    }
    assert!(differ > 0, "the half file holds the very float values");
    let (fs_, hs) =
        (fs::metadata(d.join("float.exr")).unwrap().len(), fs::metadata(d.join("half.exr")).unwrap().len());
    assert!(hs < fs_, "half {hs} bytes, float {fs_}");
}

#[test]
fn each_compression_is_written_as_named_and_lossless_ones_read_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png(&d.join("in.png"), 3);
    ok(d, &["convert", "in.png", "-o", "none.exr", "--compression", "none"]);
    let reference = channels(&d.join("none.exr"));
    assert_eq!(reference.compression, exr::prelude::Compression::Uncompressed);
    use exr::prelude::Compression::*;
    for (name, want, lossless) in [
        ("rle", RLE, true),
        ("zip1", ZIP1, true),
        ("zips", ZIP1, true),
        ("zip16", ZIP16, true),
        ("zip", ZIP16, true),
        ("piz", PIZ, true),
        ("pxr24", PXR24, false),
        ("b44", B44, true),
        ("b44a", B44A, true),
    ] {
        let out = format!("{name}.exr");
        ok(d, &["convert", "in.png", "-o", &out, "--compression", name]);
        let got = channels(&d.join(&out));
        assert_eq!(got.compression, want, "{name}");
        for ((cname, _, a), (_, _, b)) in reference.list.iter().zip(&got.list) {
            for (x, y) in a.iter().zip(b) {
                // pxr24 keeps 24 of a float's 32 bits; b44 leaves floats as they are.
                let bound = if lossless { 0.0 } else { x.abs() * 2f32.powi(-15) };
                assert!((x - y).abs() <= bound, "{name} {cname}: {x} vs {y}");
            }
        }
    }
    let default = channels(&{
        ok(d, &["convert", "in.png", "-o", "default.exr"]);
        d.join("default.exr")
    });
    assert_eq!(default.compression, ZIP16);
    let args = ["convert", "in.png", "-o", "x.exr", "--compression", "lzma"];
    assert_bad_input(&args, &run(d, &args), &["--compression", "lzma", "zip16", "piz"]);
    assert!(!d.join("x.exr").exists());
}

#[test]
fn a_batch_writes_every_output_into_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("out")).unwrap();
    fs::create_dir(d.join("sub")).unwrap();
    png(&d.join("a.png"), 0);
    png(&d.join("sub/b.png"), 10);
    image::RgbImage::from_pixel(8, 8, image::Rgb([90, 120, 200])).save(d.join("c.jpg")).unwrap();
    ok(d, &["convert", "a.png", "sub/b.png", "c.jpg", "--output-dir", "out", "--half"]);
    assert_eq!(names(&d.join("out")), ["a.exr", "b.exr", "c.exr"]);
    // Each output is its own input's: the same as converting it alone.
    ok(d, &["convert", "sub/b.png", "-o", "b-alone.exr", "--half"]);
    let (batch, alone) = (channels(&d.join("out/b.exr")), channels(&d.join("b-alone.exr")));
    assert_eq!(batch.list, alone.list);
    assert_eq!(channels(&d.join("out/c.exr")).list[0].2.len(), 64);
}

#[test]
fn a_bad_input_in_a_batch_is_named_and_the_others_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("out")).unwrap();
    png(&d.join("a.png"), 0);
    fs::write(d.join("broken.png"), "not an image").unwrap();
    png(&d.join("c.png"), 20);
    let args = ["convert", "a.png", "broken.png", "c.png", "missing.png", "--output-dir", "out"];
    let out = run(d, &args);
    assert_eq!(out.status.code(), Some(2), "{}", describe(&args, &out));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{}", describe(&args, &out));
    let lines: Vec<&str> = err.lines().collect();
    assert!(lines.iter().all(|l| l.starts_with("tetraspec: error: ")), "{err}");
    assert!(lines.iter().any(|l| l.contains("broken.png") && l.contains("cannot decode")), "{err}");
    assert!(lines.iter().any(|l| l.contains("missing.png") && l.contains("cannot open")), "{err}");
    let last = lines.last().unwrap();
    assert!(
        last.contains("2 of 4 inputs") && last.contains("broken.png") && last.contains("missing.png"),
        "{err}"
    );
    assert!(!last.contains("a.png") && !last.contains("c.png"), "{err}");
    // The good ones are written whole, nothing else is left behind.
    assert_eq!(names(&d.join("out")), ["a.exr", "c.exr"]);
    assert_eq!(channels(&d.join("out/a.exr")).list[0].2.len(), 54);
    assert_eq!(channels(&d.join("out/c.exr")).list[0].2.len(), 54);
}

#[test]
fn inputs_that_would_write_the_same_output_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("out")).unwrap();
    fs::create_dir(d.join("sub")).unwrap();
    png(&d.join("a.png"), 0);
    png(&d.join("b.png"), 0);
    png(&d.join("sub/a.png"), 5);
    image::RgbImage::new(4, 4).save(d.join("a.jpg")).unwrap();
    for (second, needle) in [("sub/a.png", "sub/a.png"), ("a.jpg", "a.jpg"), ("a.png", "a.png")] {
        let args = ["convert", "b.png", "a.png", second, "--output-dir", "out"];
        assert_bad_input(&args, &run(d, &args), &["a.png", needle, "a.exr", "both"]);
        assert!(names(&d.join("out")).is_empty(), "{second}: {:?}", names(&d.join("out")));
    }
}

#[test]
fn a_batch_never_replaces_existing_files_or_inputs_without_being_told() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("out")).unwrap();
    png(&d.join("a.png"), 0);
    png(&d.join("b.png"), 7);
    fs::write(d.join("out/b.exr"), "precious").unwrap();
    let args = ["convert", "a.png", "b.png", "--output-dir", "out"];
    assert_bad_input(&args, &run(d, &args), &["b.exr", "--force"]);
    assert_eq!(names(&d.join("out")), ["b.exr"]);
    assert_eq!(fs::read_to_string(d.join("out/b.exr")).unwrap(), "precious");
    ok(d, &["convert", "a.png", "b.png", "--output-dir", "out", "--force"]);
    assert_eq!(names(&d.join("out")), ["a.exr", "b.exr"]);
    assert_eq!(channels(&d.join("out/b.exr")).list.len(), 84);

    // An input whose output is itself (an EXR in the output folder) is refused, even with
    // --force, and so are two inputs of which one is the other's output.
    let args = ["convert", "a.png", "out/a.exr", "--output-dir", "out", "--force"];
    assert_bad_input(&args, &run(d, &args), &["a.png", "out/a.exr", "both"]);
    let args = ["convert", "out/b.exr", "--output-dir", "out", "--force"];
    let before = fs::read(d.join("out/b.exr")).unwrap();
    assert_bad_input(&args, &run(d, &args), &["out/b.exr", "input"]);
    assert_eq!(fs::read(d.join("out/b.exr")).unwrap(), before);
}

#[test]
fn the_output_forms_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png(&d.join("a.png"), 0);
    png(&d.join("b.png"), 1);
    let cases: [(&[&str], &[&str]); 4] = [
        (&["convert", "a.png", "b.png", "-o", "x.exr"], &["--output", "2 inputs", "--output-dir"]),
        (&["convert", "a.png", "b.png"], &["--output", "--output-dir"]),
        (
            &["convert", "a.png", "--output-dir", "nowhere"],
            &["--output-dir", "nowhere", "not an existing folder"],
        ),
        (&["convert", "a.png", "-o", "x.exr", "--output-dir", "."], &["--output", "--output-dir"]),
    ];
    for (args, needles) in cases {
        assert_bad_input(args, &run(d, args), needles);
    }
    assert_eq!(names(d), ["a.png", "b.png"]);
}

#[test]
fn bench_convert_reports_every_method_and_layout_in_json() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = ["bench", "convert", "--size", "32", "--direct-size", "16", "--json"];
    let out = ok(d, &args);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(v["size"], 32);
    assert_eq!(v["direct_size"], 16);
    assert_eq!(v["bands"], 81);
    let runs = v["runs"].as_array().unwrap();
    let key = |r: &serde_json::Value| {
        format!(
            "{} {} {}",
            r["method"].as_str().unwrap(),
            r["sample"].as_str().unwrap(),
            r["compression"].as_str().unwrap()
        )
    };
    let keys: Vec<String> = runs.iter().map(key).collect();
    for method in ["tetra", "maxent", "sigmoid"] {
        assert!(keys.contains(&format!("{method} float zip16")), "{keys:?}");
    }
    for sample in ["float", "half"] {
        for c in ["none", "rle", "zip1", "zip16", "piz", "pxr24", "b44", "b44a"] {
            assert!(keys.contains(&format!("grid {sample} {c}")), "{keys:?}");
        }
    }
    assert_eq!(runs.len(), 3 + 16);
    let get = |k: &str, field: &str| runs[keys.iter().position(|x| x == k).unwrap()][field].as_f64().unwrap();
    for r in runs {
        let texels = if ["tetra", "maxent"].contains(&r["method"].as_str().unwrap()) { 256 } else { 1024 };
        assert_eq!(r["texels"], texels, "{r}");
        assert!(r["texels_per_s"].as_f64().unwrap() > 0.0, "{r}");
        assert!(r["read_texels_per_s"].as_f64().unwrap() > 0.0, "{r}");
    }
    // Uncompressed: 84 channels of 4 or 2 bytes, plus the header and offsets.
    let (float, half) = (get("grid float none", "bytes_per_texel"), get("grid half none", "bytes_per_texel"));
    assert!((336.0..350.0).contains(&float), "{float}");
    assert!((168.0..182.0).contains(&half), "{half}");
    assert!(get("grid half zip16", "bytes_per_texel") < half);
    assert_eq!(names(d), Vec::<String>::new(), "bench convert leaves files behind");

    for (arg, value) in [("--size", "15"), ("--size", "5000"), ("--direct-size", "0")] {
        let args = ["bench", "convert", arg, value];
        assert_bad_input(&args, &run(d, &args), &[arg, value, "16..=4096"]);
    }
}
