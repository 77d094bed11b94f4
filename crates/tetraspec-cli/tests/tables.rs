//! The table commands from the outside: `bake`, `upsample --method grid|sigmoid --grid FILE`,
//! refusal of foreign, truncated and corrupted table files, `bench lookup`.

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetraspec")).args(args).current_dir(dir).output().expect("binary starts")
}

fn ok(dir: &Path, args: &[&str]) -> String {
    let out = run(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    String::from_utf8(out.stdout).unwrap()
}

/// Exit code 2, one line on stderr with every needle, no panic.
fn bad(dir: &Path, args: &[&str], needles: &[&str]) {
    let out = run(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"));
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: {stderr} lacks {n:?}");
    }
}

fn upsample_json(dir: &Path, args: &[&str]) -> Value {
    let mut full = vec!["upsample", "--format", "json"];
    full.extend_from_slice(args);
    serde_json::from_str(&ok(dir, &full)).unwrap()
}

#[test]
fn baked_grid_file_answers_like_the_grid_baked_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--space", "srgb", "--resolution", "8", "-o", "g8.tsgrid"]);
    let size = fs::metadata(d.join("g8.tsgrid")).unwrap().len();
    assert!(size > 8 * 8 * 8 * 81 * 4, "{size} bytes");
    let from_file = upsample_json(d, &["--hex", "#3a7bd5", "--method", "grid", "--grid", "g8.tsgrid"]);
    let in_memory = upsample_json(d, &["--hex", "#3a7bd5", "--method", "grid", "--grid-resolution", "8"]);
    assert_eq!(from_file["reflectance"], in_memory["reflectance"]);
    assert_eq!(from_file["status"], "exact");
    assert!(from_file["delta_e2000"].as_f64().unwrap() < 1e-4);
    // Outside the cube the grid clamps and says so.
    let out = upsample_json(d, &["--rgb", "1.3,0.2,0.1", "--method", "grid", "--grid", "g8.tsgrid"]);
    assert_eq!(out["status"], "mapped");
    assert!(out["delta_e2000"].as_f64().unwrap() > 0.1);
    // The file is not replaced without --force.
    bad(d, &["bake", "--resolution", "4", "-o", "g8.tsgrid"], &["g8.tsgrid", "--force"]);
    assert_eq!(fs::metadata(d.join("g8.tsgrid")).unwrap().len(), size);
}

#[test]
fn a_grid_of_the_smooth_blend_says_so_and_answers_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--method", "maxent", "--resolution", "6", "-o", "m6.tsgrid"]);
    let from_file = upsample_json(d, &["--rgb", "0.3,0.4,0.2", "--table", "m6.tsgrid"]);
    let in_memory = upsample_json(
        d,
        &[
            "--rgb",
            "0.3,0.4,0.2",
            "--method",
            "grid",
            "--grid-construction",
            "maxent",
            "--grid-resolution",
            "6",
        ],
    );
    assert_eq!(from_file["reflectance"], in_memory["reflectance"]);
    assert_eq!(from_file["method"], "grid");
    assert_eq!(from_file["status"], "exact");
    assert!(from_file["delta_e2000"].as_f64().unwrap() < 1e-4);
    // The default grid holds the paper's constructions, which differ.
    let tetra = upsample_json(d, &["--rgb", "0.3,0.4,0.2", "--method", "grid", "--grid-resolution", "6"]);
    assert_ne!(tetra["reflectance"], from_file["reflectance"]);
    // The header names the construction; a contradicting request is refused.
    let bytes = fs::read(d.join("m6.tsgrid")).unwrap();
    assert!(String::from_utf8_lossy(&bytes[..4096.min(bytes.len())]).contains("\"construction\":\"maxent\""));
    bad(d, &["upsample", "--hex", "#888888", "--method", "sigmoid", "--table", "m6.tsgrid"], &["grid"]);
}

#[test]
fn sigmoid_tables_bake_and_answer_close_to_the_colour() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--method", "sigmoid", "--resolution", "16", "-o", "s16.tsgrid"]);
    let v = upsample_json(d, &["--rgb", "0.3,0.4,0.2", "--method", "sigmoid", "--grid", "s16.tsgrid"]);
    assert_eq!(v["status"], "fitted");
    assert!(v["delta_e2000"].as_f64().unwrap() < 1.0);
    assert!(v["reflectance"].as_array().unwrap().iter().all(|x| (0.0..=1.0).contains(&x.as_f64().unwrap())));
    // A sigmoid file is not a grid.
    bad(
        d,
        &["upsample", "--hex", "#888", "--method", "grid", "--grid", "s16.tsgrid"],
        &["sigmoid", "--method sigmoid"],
    );
}

#[test]
fn foreign_truncated_corrupted_and_mismatched_tables_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--resolution", "4", "-o", "g.tsgrid"]);
    let good = fs::read(d.join("g.tsgrid")).unwrap();
    fs::write(d.join("foreign.tsgrid"), b"\x89PNG\r\n\x1a\n not a table").unwrap();
    fs::write(d.join("short.tsgrid"), &good[..good.len() / 2]).unwrap();
    let mut flipped = good.clone();
    let n = flipped.len();
    flipped[n / 2 + 3] ^= 0x10;
    fs::write(d.join("flipped.tsgrid"), &flipped).unwrap();
    for (file, why) in [
        ("foreign.tsgrid", "not a tetraspec table"),
        ("short.tsgrid", "truncated"),
        ("flipped.tsgrid", "corrupted"),
        ("missing.tsgrid", "No such file"),
    ] {
        bad(d, &["upsample", "--hex", "#888", "--method", "grid", "--grid", file], &[file, why]);
    }
    // Made for D65 / sRGB: other conditions or spaces are refused, not silently used.
    bad(
        d,
        &["upsample", "--hex", "#888", "--method", "grid", "--grid", "g.tsgrid", "--illuminant", "A"],
        &["illuminant D65, not A", "--illuminant D65"],
    );
    bad(
        d,
        &["upsample", "--hex", "#888", "--table", "g.tsgrid", "--observer", "cie1964"],
        &["observer cie1931, not cie1964", "--observer cie1931"],
    );
    bad(
        d,
        &["upsample", "--rgb", "0.5,0.5,0.5", "--space", "rec2020", "--method", "grid", "--grid", "g.tsgrid"],
        &["srgb", "--space"],
    );
    // A table file says what it is: no --method needed, a contradicting one is refused.
    bad(d, &["upsample", "--hex", "#888", "--method", "tetra", "--table", "g.tsgrid"], &["--method tetra"]);
    bad(
        d,
        &["upsample", "--hex", "#888", "--method", "sigmoid", "--table", "g.tsgrid"],
        &["g.tsgrid", "method grid, not sigmoid", "--method grid"],
    );
    // A base set given with a table must be the table's.
    bad(
        d,
        &["upsample", "--hex", "#888", "--table", "g.tsgrid", "--bouguer", "none"],
        &["g.tsgrid", "base set", "bake it again"],
    );
    ok(
        d,
        &[
            "upsample",
            "--hex",
            "#888",
            "--table",
            "g.tsgrid",
            "--bouguer",
            "density",
            "--bouguer-lengths",
            "0.7,2",
        ],
    );
    bad(d, &["bake", "--resolution", "1", "-o", "x.tsgrid"], &["resolution"]);
    assert!(!d.join("x.tsgrid").exists());
}

#[test]
fn batch_upsample_through_a_grid_keeps_rows_and_colours() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rows: Vec<String> = (0..30)
        .map(|i| format!("{},{},{}", (i % 7) as f64 / 7.0, (i % 5) as f64 / 5.0, (i % 3) as f64 / 3.0))
        .collect();
    fs::write(d.join("in.csv"), format!("R,G,B\n{}\n", rows.join("\n"))).unwrap();
    ok(d, &["upsample", "--input", "in.csv", "--output", "out.csv", "--method", "grid"]);
    let text = fs::read_to_string(d.join("out.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 31);
    assert!(lines[0].starts_with("status,delta_e2000,380,385"));
    for line in &lines[1..] {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells[0], "exact", "{line}");
        assert!(cells[1].parse::<f64>().unwrap() < 1e-4, "{line}");
        assert_eq!(cells.len(), 83);
    }
}

#[test]
fn bench_lookup_reports_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let v: Value =
        serde_json::from_str(&ok(dir.path(), &["bench", "lookup", "--json", "--queries", "2000"])).unwrap();
    for key in [
        "grid_ns_1wl",
        "sigmoid_ns_1wl",
        "grid_ns_4wl",
        "sigmoid_ns_4wl",
        "grid_ns_spectrum",
        "sigmoid_ns_spectrum",
        "grid_bake_s",
        "sigmoid_bake_s",
        "grid_bytes",
        "sigmoid_bytes",
    ] {
        assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {}", v[key]);
    }
}

#[test]
fn a_table_is_refused_under_another_spectrum_of_the_same_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rows = |f: &dyn Fn(f64) -> f64| {
        (380..=780).step_by(5).map(|l| format!("{l},{}", f(l as f64))).collect::<Vec<_>>().join("\n")
    };
    fs::write(d.join("a.csv"), format!("wavelength,D65\n{}\n", rows(&|l| (l / 560.0).powi(5)))).unwrap();
    fs::write(d.join("b.csv"), format!("wavelength,D65\n{}\n", rows(&|l| (560.0 / l).powi(5)))).unwrap();
    ok(d, &["bake", "--resolution", "4", "-o", "a.tsgrid", "--illuminant", "a.csv"]);
    bad(
        d,
        &["upsample", "--hex", "#ff8000", "--method", "grid", "--grid", "a.tsgrid", "--illuminant", "b.csv"],
        &["a.tsgrid"],
    );
    // Nor is a grid made under a custom spectrum used under the built-in D65.
    bad(d, &["upsample", "--hex", "#ff8000", "--method", "grid", "--grid", "a.tsgrid"], &["a.tsgrid"]);
    ok(
        d,
        &["upsample", "--hex", "#ff8000", "--method", "grid", "--grid", "a.tsgrid", "--illuminant", "a.csv"],
    );
}

#[test]
fn built_in_illuminant_names_win_over_files_of_that_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("D65"), "wavelength,a\n380,1\n780,1\n").unwrap();
    let v = upsample_json(d, &["--hex", "#808080", "--illuminant", "D65"]);
    assert_eq!(v["illuminant"], "D65");
}

#[test]
fn outputs_never_replace_devices_or_folders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::create_dir(d.join("folder")).unwrap();
    bad(d, &["bake", "--resolution", "2", "-o", "folder", "--force"], &["folder", "not a regular file"]);
    assert!(d.join("folder").is_dir());
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/null", d.join("null-link")).unwrap();
        bad(d, &["upsample", "--hex", "#888", "-o", "null-link", "--force"], &["not a regular file"]);
    }
}

#[test]
fn unrealistic_inputs_are_refused_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // However bright, a finite colour is mapped onto what a reflectance can have, not refused.
    assert!(ok(d, &["upsample", "--xyz", "1e200,1e200,1e200"]).contains("mapped (tetra mapped-to-hull)"));
    bad(
        d,
        &["upsample", "--hex", "#888", "--surface-spectra", "18446744073709551615"],
        &["--surface-spectra"],
    );
    fs::write(d.join("percent.csv"), "wavelength,a,b,c,d\n400,10,20,30,40\n700,50,60,70,80\n").unwrap();
    bad(
        d,
        &["upsample", "--hex", "#888", "--base", "percent.csv"],
        &["percent.csv", "column 'a'", "percent"],
    );
    fs::write(d.join("micro.csv"), "wavelength,a\n0.38,0.1\n0.78,0.2\n").unwrap();
    bad(d, &["upsample", "--hex", "#888", "--base", "micro.csv"], &["micro.csv", "in nm"]);
    bad(d, &["eval", "--folds", "100000"], &["--folds"]);
    fs::write(d.join("q.csv"), "R,G,B\r\n\r\n0.1,0.1,0.1\r\n\"a\nb\",0.1,0.1\r\n").unwrap();
    bad(d, &["upsample", "--input", "q.csv"], &["q.csv:4:"]);
}

#[test]
fn table_files_alone_choose_the_method() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--resolution", "6", "-o", "g.tsgrid"]);
    ok(d, &["bake", "--method", "sigmoid", "--resolution", "8", "-o", "s.tsgrid"]);
    for (file, method, status) in [("g.tsgrid", "grid", "exact"), ("s.tsgrid", "sigmoid", "fitted")] {
        for flag in ["--table", "--grid"] {
            let v = upsample_json(d, &["--rgb", "0.3,0.4,0.2", flag, file]);
            assert_eq!(
                (v["method"].as_str(), v["status"].as_str()),
                (Some(method), Some(status)),
                "{flag} {file}"
            );
        }
        // The same as naming the method.
        let named = upsample_json(d, &["--rgb", "0.3,0.4,0.2", "--method", method, "--table", file]);
        assert_eq!(
            named["reflectance"],
            upsample_json(d, &["--rgb", "0.3,0.4,0.2", "--table", file])["reflectance"]
        );
    }
}

#[test]
fn tables_of_the_old_format_are_refused_with_the_re_bake_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    ok(d, &["bake", "--resolution", "3", "-o", "g.tsgrid"]);
    let mut bytes = fs::read(d.join("g.tsgrid")).unwrap();
    bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
    fs::write(d.join("old.tsgrid"), &bytes).unwrap();
    bad(
        d,
        &["upsample", "--hex", "#888", "--table", "old.tsgrid"],
        &["old.tsgrid", "version 1", "bake the table again"],
    );
}

#[test]
fn emission_matches_the_renderers_rgb_emitters() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rgb = [3.0f32, 1.2, 0.4];
    let v = upsample_json(d, &["--rgb", "3,1.2,0.4", "--emission", "--method", "grid"]);
    let radiance: Vec<f64> = v["radiance"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((v["emission_scale"].as_f64().unwrap() - 6.0).abs() < 1e-12);
    let renderer = tetraspec_render::scene::file::rgb_emission(rgb, &*tetraspec::tables::grid::DEFAULT_SRGB);
    for (i, (a, b)) in radiance.iter().zip(renderer.values()).enumerate() {
        assert!((a - f64::from(*b)).abs() <= 1e-5 * a.abs().max(1e-3), "{i}: {a} vs {b}");
    }
    // The radiance has the colour asked for, white luminance 1.
    let x: f64 = radiance.iter().sum();
    assert!(x > 0.0);
    let out = v["output_xyz"].as_array().unwrap();
    assert!(out.iter().all(|c| c.as_f64().unwrap() > 0.0));
}
