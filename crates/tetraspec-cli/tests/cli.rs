//! Integration tests of the `tetraspec` command line.
//!
//! Every test runs the real binary and checks properties of what it prints: JSON structure and
//! invariants, colorimetry recomputed here from published constants, file handling and the
//! error contract (exit code 2, one line on stderr, no panic, no output file).

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

// ---------------------------------------------------------------------------------------------
// Running the binary
// ---------------------------------------------------------------------------------------------

/// What one run of the binary did.
struct Run {
    args: Vec<String>,
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

impl Run {
    fn describe(&self) -> String {
        format!(
            "tetraspec {:?}\nexit code: {:?}\n--- stdout ---\n{}\n--- stderr ---\n{}",
            self.args,
            self.code,
            truncate(&self.stdout, 3000),
            truncate(&self.stderr, 3000)
        )
    }
}

fn truncate(s: &str, n: usize) -> &str {
    match s.char_indices().nth(n) {
        Some((i, _)) => &s[..i],
        None => s,
    }
}

/// Runs `tetraspec ARGS` in `dir` (the crate folder when `None`).
fn run_in(dir: Option<&Path>, args: &[&str]) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tetraspec"));
    cmd.args(args);
    match dir {
        Some(d) => cmd.current_dir(d),
        None => cmd.current_dir(env!("CARGO_MANIFEST_DIR")),
    };
    let out = cmd.output().expect("the tetraspec binary starts");
    Run {
        args: args.iter().map(|s| s.to_string()).collect(),
        code: out.status.code(),
        stdout: String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    }
}

/// Runs and requires success: exit code 0, no panic, no error on stderr.
fn ok_in(dir: Option<&Path>, args: &[&str]) -> Run {
    let r = run_in(dir, args);
    assert_eq!(r.code, Some(0), "expected success\n{}", r.describe());
    assert!(!r.stderr.contains("panicked"), "panic on stderr\n{}", r.describe());
    assert!(!r.stderr.contains("error"), "error on stderr of a successful run\n{}", r.describe());
    r
}

fn ok(args: &[&str]) -> Run {
    ok_in(None, args)
}

/// Runs and parses stdout as JSON.
fn json(args: &[&str]) -> Value {
    let r = ok(args);
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("stdout is not JSON: {e}\n{}", r.describe()))
}

/// The names of the entries of a folder.
fn listing(dir: &Path) -> BTreeSet<String> {
    fs::read_dir(dir)
        .expect("readable folder")
        .map(|e| e.expect("folder entry").file_name().to_string_lossy().into_owned())
        .collect()
}

/// Runs `tetraspec ARGS` in `dir` and requires a bad-input failure: exit code 2, exactly one
/// line on stderr starting `tetraspec: error:` and containing every needle, no panic, nothing
/// on stdout, and no file created or removed in `dir` (in particular no output file).
fn bad_input_in(dir: &Path, args: &[&str], needles: &[&str]) -> Run {
    let before = listing(dir);
    let r = run_in(Some(dir), args);
    let after = listing(dir);
    assert!(!r.stderr.contains("panicked"), "panic on bad input\n{}", r.describe());
    assert_eq!(r.code, Some(2), "bad input must exit with code 2\n{}", r.describe());
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "bad input must give exactly one line on stderr\n{}", r.describe());
    assert!(
        lines[0].starts_with("tetraspec: error:"),
        "the line must start 'tetraspec: error:'\n{}",
        r.describe()
    );
    for needle in needles {
        assert!(lines[0].contains(needle), "the error line must mention {needle:?}\n{}", r.describe());
    }
    assert!(r.stdout.trim().is_empty(), "nothing belongs on stdout after bad input\n{}", r.describe());
    assert_eq!(before, after, "bad input must not create (or remove) files\n{}", r.describe());
    r
}

/// `bad_input_in` for `upsample ARGS -o out.csv` in a fresh folder; also checks that out.csv
/// was not created.
fn bad_upsample(args: &[&str], needles: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let mut full = vec!["upsample"];
    full.extend_from_slice(args);
    full.extend_from_slice(&["--output", "out.csv"]);
    let r = bad_input_in(dir.path(), &full, needles);
    assert!(!dir.path().join("out.csv").exists(), "output file created after bad input\n{}", r.describe());
    r
}

/// Whether `msg` names column `col` as a whole word (not as part of another word).
fn mentions_column(msg: &str, col: &str) -> bool {
    msg.match_indices(col).any(|(i, _)| {
        let before = msg[..i].chars().next_back();
        let after = msg[i + col.len()..].chars().next();
        let boundary = |c: Option<char>| c.is_none_or(|c| !c.is_alphanumeric() && c != '_');
        boundary(before) && boundary(after)
    })
}

fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name).display().to_string()
}

// ---------------------------------------------------------------------------------------------
// Colorimetry recomputed here from published constants
// ---------------------------------------------------------------------------------------------

/// The sRGB transfer decode (IEC 61966-2-1).
fn srgb_decode(c: f64) -> f64 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear sRGB to XYZ, the matrix published in IEC 61966-2-1.
fn srgb_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mat_mul(&[[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]], rgb)
}

/// Linear Rec. 2020 to XYZ (ITU-R BT.2020 primaries, D65 white).
fn rec2020_to_xyz(rgb: [f64; 3]) -> [f64; 3] {
    mat_mul(
        &[[0.636958, 0.144617, 0.168881], [0.262700, 0.677998, 0.059302], [0.000000, 0.028073, 1.060985]],
        rgb,
    )
}

fn mat_mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn hex_to_linear(hex: &str) -> [f64; 3] {
    let h = hex.trim_start_matches('#');
    assert_eq!(h.len(), 6);
    [0, 2, 4].map(|i| srgb_decode(u8::from_str_radix(&h[i..i + 2], 16).unwrap() as f64 / 255.0))
}

fn assert_close3(actual: [f64; 3], expected: [f64; 3], tol: f64, what: &str) {
    for k in 0..3 {
        assert!(
            (actual[k] - expected[k]).abs() <= tol,
            "{what}: component {k}: {actual:?} differs from {expected:?} by more than {tol}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Checking results
// ---------------------------------------------------------------------------------------------

fn num(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what} must be a number, is {v}"))
}

fn triple(v: &Value, what: &str) -> [f64; 3] {
    let a = v.as_array().unwrap_or_else(|| panic!("{what} must be an array, is {v}"));
    assert_eq!(a.len(), 3, "{what} must have 3 components: {v}");
    [num(&a[0], what), num(&a[1], what), num(&a[2], what)]
}

fn expected_wavelengths() -> Vec<f64> {
    (0..81).map(|i| 380.0 + 5.0 * i as f64).collect()
}

/// Checks the structure and invariants of one JSON construction and returns its status.
fn check_construction(v: &Value) -> String {
    let obj = v.as_object().unwrap_or_else(|| panic!("a construction is a JSON object: {v}"));
    for key in [
        "wavelengths_nm",
        "reflectance",
        "status",
        "step",
        "method",
        "input_xyz",
        "output_xyz",
        "delta_e2000",
        "blend",
    ] {
        assert!(obj.contains_key(key), "missing key {key:?} in {v}");
    }
    let wl: Vec<f64> = v["wavelengths_nm"].as_array().unwrap().iter().map(|x| num(x, "wavelength")).collect();
    assert_eq!(wl, expected_wavelengths(), "wavelengths_nm must be 380..780 in steps of 5");
    let refl = v["reflectance"].as_array().expect("reflectance is an array");
    assert_eq!(refl.len(), 81, "81 reflectance values");
    for (i, r) in refl.iter().enumerate() {
        let r = num(r, "reflectance");
        assert!((0.0..=1.0).contains(&r), "reflectance[{i}] = {r} is outside [0, 1]");
    }
    let status = v["status"].as_str().expect("status is a string").to_string();
    assert!(["exact", "fallback", "mapped"].contains(&status.as_str()), "unknown status {status:?}");
    let input = triple(&v["input_xyz"], "input_xyz");
    let output = triple(&v["output_xyz"], "output_xyz");
    let de = num(&v["delta_e2000"], "delta_e2000");
    assert!(de.is_finite() && de >= 0.0, "delta_e2000 = {de}");
    for c in output {
        assert!(c.is_finite() && c >= 0.0, "output_xyz {output:?}");
    }
    if status != "mapped" {
        assert_close3(output, input, 1e-9, "output_xyz of an exact construction");
        assert!(de < 1e-6, "an exact construction has round trip dE2000 {de}");
    }
    let vertices = v["blend"].as_array().expect("blend is an array");
    // The paper's construction blends a tetrahedron; the maximum-entropy blend any number.
    let most = if v["method"] == "tetra" { 4 } else { usize::MAX };
    assert!((1..=most).contains(&vertices.len()), "1 to {most} vertices, got {}", vertices.len());
    // The JSON lists the contributions of weight 1e-6 or more, and counts them all.
    let blend_size = v["blend_size"].as_u64().expect("blend_size is a count") as usize;
    assert!(blend_size >= vertices.len(), "{blend_size} < {}", vertices.len());
    let mut sum = 0.0;
    for vert in vertices {
        assert!(vert["index"].is_u64(), "vertex index must be a non-negative integer: {vert}");
        let w = num(&vert["weight"], "vertex weight");
        assert!(w >= 0.0, "vertex weight {w} is negative");
        sum += w;
        let source =
            vert["source"].as_str().unwrap_or_else(|| panic!("vertex source must be a string: {vert}"));
        assert!(!source.is_empty(), "empty vertex source");
    }
    let unlisted = (blend_size - vertices.len()) as f64;
    assert!((sum - 1.0).abs() <= 1e-9 + 1e-6 * unlisted, "vertex weights sum to {sum}, not 1");
    // The spectrum must have the colour reported: recompute it where the tables are at hand.
    if v["illuminant"] == "D65" && v["observer"] == "cie1931" {
        let r: Vec<f64> = refl.iter().map(|x| num(x, "reflectance")).collect();
        assert_close3(xyz_d65_1931(&r), output, 1e-6, "XYZ of the reflectance vs output_xyz");
    }
    status
}

/// One single-colour upsample with `--format json`, checked; returns the JSON.
fn upsample_json(args: &[&str]) -> Value {
    let mut full = vec!["upsample"];
    full.extend_from_slice(args);
    full.extend_from_slice(&["--format", "json"]);
    let v = json(&full);
    check_construction(&v);
    v
}

/// A parsed `upsample` CSV output: header and rows.
struct CsvOut {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl CsvOut {
    fn parse(text: &str) -> CsvOut {
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> =
            lines.next().expect("a header line").split(',').map(str::to_string).collect();
        let rows: Vec<Vec<String>> = lines.map(|l| l.split(',').map(str::to_string).collect()).collect();
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), header.len(), "row {i} has {} fields, the header {}", r.len(), header.len());
        }
        CsvOut { header, rows }
    }

    /// Checks the layout `status,delta_e2000,380,...,780` and the values of every row.
    fn check(&self) {
        let mut expected = vec!["status".to_string(), "delta_e2000".to_string()];
        expected.extend(expected_wavelengths().iter().map(|w| format!("{w}")));
        assert_eq!(self.header, expected, "the CSV header");
        for (i, row) in self.rows.iter().enumerate() {
            assert!(
                ["exact", "fallback", "mapped"].contains(&row[0].as_str()),
                "row {i}: status {:?}",
                row[0]
            );
            let de: f64 = row[1].parse().unwrap_or_else(|_| panic!("row {i}: delta_e2000 {:?}", row[1]));
            assert!(de.is_finite() && de >= 0.0, "row {i}: delta_e2000 {de}");
            if row[0] != "mapped" {
                assert!(de < 1e-6, "row {i}: status {} with dE2000 {de}", row[0]);
            }
            for v in self.spectrum(i) {
                assert!((0.0..=1.0).contains(&v), "row {i}: reflectance {v} outside [0, 1]");
            }
        }
    }

    fn spectrum(&self, row: usize) -> Vec<f64> {
        self.rows[row][2..]
            .iter()
            .map(|c| c.parse::<f64>().unwrap_or_else(|_| panic!("row {row}: {c:?}")))
            .collect()
    }
}

/// Grey levels in a scrambled order: `levels[i]` is the level of input row `i`.
fn scrambled_greys(n: usize) -> Vec<f64> {
    (0..n).map(|i| 0.03 + 0.85 * ((i * 17) % n) as f64 / (n - 1) as f64).collect()
}

/// Reads `wavelength,<columns>` from a CIE table of `data/cie` and returns the named columns at
/// 380, 385, ..., 780 nm.
fn cie_columns(file: &str, names: &[&str]) -> Vec<Vec<f64>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/cie").join(file);
    let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap_or_else(|| panic!("no column {n}")))
        .collect();
    let mut out = vec![Vec::new(); names.len()];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        let w: f64 = cells[0].parse().unwrap();
        if (380.0..=780.0).contains(&w) && (w % 5.0) == 0.0 {
            for (k, &i) in idx.iter().enumerate() {
                out[k].push(cells[i].parse().unwrap());
            }
        }
    }
    for c in &out {
        assert_eq!(c.len(), 81, "{file}: 81 samples from 380 to 780 nm");
    }
    out
}

/// XYZ of a reflectance under D65 for the CIE 1931 observer, white Y = 1, computed here from
/// the CIE tables by a plain 5 nm sum.
fn xyz_d65_1931(reflectance: &[f64]) -> [f64; 3] {
    assert_eq!(reflectance.len(), 81);
    let cmf = cie_columns("cmf_cie1931_2.csv", &["x", "y", "z"]);
    let d65 = &cie_columns("illuminants.csv", &["D65"])[0];
    let norm: f64 = (0..81).map(|i| d65[i] * cmf[1][i]).sum();
    [0, 1, 2].map(|k| (0..81).map(|i| d65[i] * cmf[k][i] * reflectance[i]).sum::<f64>() / norm)
}

/// Checks that output row `i` belongs to input row `i`: the XYZ of each output spectrum,
/// recomputed here, must match the XYZ expected for that input row. The inputs are distinct
/// greys in a scrambled order, so a lost, duplicated or reordered row shows. `tol`: 1e-6 for
/// XYZ inputs (the binary sums the same tables), 1e-3 for RGB inputs (the published sRGB
/// matrix has four decimals).
fn check_rows_match(out: &CsvOut, expected: &[[f64; 3]], tol: f64) {
    assert_eq!(out.rows.len(), expected.len(), "one output row per input row");
    for (i, want) in expected.iter().enumerate() {
        let got = xyz_d65_1931(&out.spectrum(i));
        assert_close3(got, *want, tol, &format!("XYZ of output row {i}"));
    }
}

/// Greys of D65 given as XYZ: the white point scaled.
fn d65_greys(levels: &[f64]) -> Vec<[f64; 3]> {
    levels.iter().map(|&g| [0.95047 * g, g, 1.08883 * g]).collect()
}

/// The XYZ of linear sRGB greys.
fn grey_xyz(levels: &[f64]) -> Vec<[f64; 3]> {
    levels.iter().map(|&g| srgb_to_xyz([g, g, g])).collect()
}

// ---------------------------------------------------------------------------------------------
// 1. One hex colour as JSON
// ---------------------------------------------------------------------------------------------

#[test]
fn hex_json_is_complete_and_colorimetrically_right() {
    let v = upsample_json(&["--hex", "#c0392b"]);
    let status = v["status"].as_str().unwrap();
    assert!(status == "exact" || status == "fallback", "#c0392b is inside the default hull, status {status}");
    let input = triple(&v["input_xyz"], "input_xyz");
    let output = triple(&v["output_xyz"], "output_xyz");
    assert_close3(output, input, 1e-9, "round trip");
    assert!(num(&v["delta_e2000"], "delta_e2000") < 1e-6);
    let expected = srgb_to_xyz(hex_to_linear("#c0392b"));
    assert_close3(input, expected, 2e-3, "XYZ of #c0392b");
    assert_eq!(v["illuminant"], "D65");
    assert_eq!(v["observer"], "cie1931");
}

#[test]
fn short_hex_equals_long_hex() {
    let short = upsample_json(&["--hex", "#c3b"]);
    let long = upsample_json(&["--hex", "#cc33bb"]);
    assert_close3(
        triple(&short["input_xyz"], "short"),
        triple(&long["input_xyz"], "long"),
        1e-12,
        "#c3b vs #cc33bb",
    );
}

#[test]
fn several_colours_give_a_json_array() {
    let v = json(&[
        "upsample",
        "--hex",
        "#ffffff",
        "--rgb",
        "0.1,0.2,0.3",
        "--xyz",
        "0.2,0.2,0.2",
        "--format",
        "json",
    ]);
    let items = v.as_array().expect("several colours give a JSON array");
    assert_eq!(items.len(), 3);
    for item in items {
        check_construction(item);
    }
    assert_close3(triple(&items[2]["input_xyz"], "xyz"), [0.2, 0.2, 0.2], 1e-12, "--xyz passes through");
}

// ---------------------------------------------------------------------------------------------
// 2. Input forms, spaces, viewing conditions and formats
// ---------------------------------------------------------------------------------------------

#[test]
fn linear_rgb_input() {
    let v = upsample_json(&["--rgb", "0.2,0.4,0.6"]);
    assert_close3(triple(&v["input_xyz"], "input_xyz"), srgb_to_xyz([0.2, 0.4, 0.6]), 2e-3, "linear sRGB");
    assert_ne!(v["status"], "mapped");
}

#[test]
fn encoded_rgb_input_is_decoded() {
    let v = upsample_json(&["--rgb", "0.2,0.4,0.6", "--encoded"]);
    let expected = srgb_to_xyz([0.2, 0.4, 0.6].map(srgb_decode));
    assert_close3(triple(&v["input_xyz"], "input_xyz"), expected, 2e-3, "encoded sRGB");
    // Encoded and linear must differ clearly (0.4 decodes to 0.133).
    let linear = upsample_json(&["--rgb", "0.2,0.4,0.6"]);
    let (a, b) = (triple(&v["input_xyz"], "a"), triple(&linear["input_xyz"], "b"));
    assert!((a[1] - b[1]).abs() > 0.1, "--encoded made no difference: {a:?} vs {b:?}");
}

#[test]
fn xyz_input_passes_through() {
    let v = upsample_json(&["--xyz", "0.3,0.3,0.3"]);
    assert_close3(triple(&v["input_xyz"], "input_xyz"), [0.3, 0.3, 0.3], 1e-12, "--xyz");
    assert_ne!(v["status"], "mapped");
}

#[test]
fn rec2020_space() {
    let v = upsample_json(&["--rgb", "0.2,0.4,0.6", "--space", "rec2020"]);
    assert_close3(triple(&v["input_xyz"], "input_xyz"), rec2020_to_xyz([0.2, 0.4, 0.6]), 2e-3, "Rec. 2020");
    let srgb = upsample_json(&["--rgb", "0.2,0.4,0.6"]);
    assert!(
        (num(&v["input_xyz"][0], "x") - num(&srgb["input_xyz"][0], "x")).abs() > 0.01,
        "--space rec2020 made no difference"
    );
}

#[test]
fn illuminant_a() {
    let v = upsample_json(&["--rgb", "1,1,1", "--illuminant", "A"]);
    assert_eq!(v["illuminant"], "A");
    // RGB white is the white of the illuminant: CIE A is X = 1.0985, Z = 0.35585 (2 degrees).
    assert_close3(triple(&v["input_xyz"], "input_xyz"), [1.09850, 1.0, 0.35585], 2e-3, "white under A");
    let grey = upsample_json(&["--rgb", "0.3,0.3,0.3", "--illuminant", "A"]);
    assert_ne!(grey["status"], "mapped");
}

#[test]
fn observer_cie1964() {
    let v = upsample_json(&["--rgb", "1,1,1", "--observer", "cie1964"]);
    assert_eq!(v["observer"], "cie1964");
    // D65 white for the 10 degree observer: X = 0.94811, Z = 1.07304.
    assert_close3(
        triple(&v["input_xyz"], "input_xyz"),
        [0.94811, 1.0, 1.07304],
        2e-3,
        "D65 white, 10 degrees",
    );
    let grey = upsample_json(&["--rgb", "0.3,0.3,0.3", "--observer", "cie1964"]);
    assert_ne!(grey["status"], "mapped");
}

#[test]
fn table_format() {
    let r = ok(&["upsample", "--rgb", "0.2,0.4,0.6", "--format", "table"]);
    assert!(r.stdout.contains("status"), "table without a status line\n{}", r.describe());
    let status_line = r.stdout.lines().find(|l| l.starts_with("status")).unwrap();
    assert!(status_line.contains("exact") || status_line.contains("fallback"), "{status_line}");
    let lines: Vec<&str> = r.stdout.lines().collect();
    let start = lines.iter().position(|l| l.contains("reflectance")).expect("a reflectance section") + 1;
    let spectrum: Vec<(f64, f64)> = lines[start..]
        .iter()
        .take_while(|l| !l.trim().is_empty())
        .map(|l| {
            let mut it = l.split_whitespace();
            let w: f64 = it.next().unwrap().parse().unwrap();
            let v: f64 = it.next().unwrap().parse().unwrap();
            (w, v)
        })
        .collect();
    assert_eq!(spectrum.iter().map(|p| p.0).collect::<Vec<_>>(), expected_wavelengths());
    assert!(spectrum.iter().all(|p| (0.0..=1.0).contains(&p.1)));
    // The default format of a single colour is the table.
    let default = ok(&["upsample", "--rgb", "0.2,0.4,0.6"]);
    assert_eq!(default.stdout, r.stdout, "the default format for --rgb is the table");
}

#[test]
fn csv_format_single_colour() {
    let r = ok(&["upsample", "--rgb", "0.2,0.4,0.6", "--format", "csv"]);
    let out = CsvOut::parse(&r.stdout);
    out.check();
    assert_eq!(out.rows.len(), 1, "one row for one colour\n{}", r.describe());
    assert_ne!(out.rows[0][0], "mapped");
    // Same spectrum as the JSON output.
    let v = upsample_json(&["--rgb", "0.2,0.4,0.6"]);
    let js: Vec<f64> = v["reflectance"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for (a, b) in out.spectrum(0).iter().zip(&js) {
        assert!((a - b).abs() < 1e-12, "csv and json spectra differ: {a} vs {b}");
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Out-of-gamut linear RGB
// ---------------------------------------------------------------------------------------------

#[test]
fn out_of_range_linear_rgb_is_mapped() {
    let v = upsample_json(&["--rgb", "1.5,-0.2,0.1"]);
    assert_eq!(v["status"], "mapped", "a colour outside the spectral locus must be mapped");
    assert!(num(&v["delta_e2000"], "delta_e2000") > 0.0);
    assert_close3(triple(&v["input_xyz"], "input_xyz"), srgb_to_xyz([1.5, -0.2, 0.1]), 2e-3, "input XYZ");
}

// ---------------------------------------------------------------------------------------------
// 4. Batch CSV input
// ---------------------------------------------------------------------------------------------

#[test]
fn batch_rgb_csv_keeps_rows_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let levels = scrambled_greys(50);
    let mut text = String::from("name,R,G,B\n");
    for (i, g) in levels.iter().enumerate() {
        text.push_str(&format!("grey{i},{g},{g},{g}\n"));
    }
    fs::write(dir.path().join("in.csv"), &text).unwrap();
    let r = ok_in(Some(dir.path()), &["upsample", "--input", "in.csv", "--output", "out.csv"]);
    assert!(r.stdout.trim().is_empty(), "with --output nothing goes to stdout\n{}", r.describe());
    let written = fs::read_to_string(dir.path().join("out.csv")).unwrap();
    let out = CsvOut::parse(&written);
    out.check();
    check_rows_match(&out, &grey_xyz(&levels), 1e-3);
    // Without --output the same CSV goes to stdout.
    let to_stdout = ok_in(Some(dir.path()), &["upsample", "--input", "in.csv"]);
    assert_eq!(to_stdout.stdout, written, "stdout and --output must hold the same CSV");
}

#[test]
fn batch_rgb_csv_mixed_case_header_and_extra_columns() {
    let dir = tempfile::tempdir().unwrap();
    let levels = scrambled_greys(20);
    let mut text = String::from("r,note,G,b,id\n");
    for (i, g) in levels.iter().enumerate() {
        text.push_str(&format!("{g},x{i},{g},{g},{i}\n"));
    }
    fs::write(dir.path().join("in.csv"), &text).unwrap();
    let r = ok_in(Some(dir.path()), &["upsample", "--input", "in.csv"]);
    let out = CsvOut::parse(&r.stdout);
    out.check();
    check_rows_match(&out, &grey_xyz(&levels), 1e-3);
}

#[test]
fn batch_xyz_csv_keeps_rows_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let levels = scrambled_greys(50);
    let mut text = String::from("label,X,Y,Z\n");
    for (i, g) in levels.iter().enumerate() {
        // Greys of D65: the white point scaled.
        text.push_str(&format!("c{i},{},{g},{}\n", 0.95047 * g, 1.08883 * g));
    }
    fs::write(dir.path().join("in.csv"), &text).unwrap();
    ok_in(Some(dir.path()), &["upsample", "--input", "in.csv", "--output", "out.csv"]);
    let out = CsvOut::parse(&fs::read_to_string(dir.path().join("out.csv")).unwrap());
    out.check();
    check_rows_match(&out, &d65_greys(&levels), 1e-6);
}

#[test]
fn batch_xyz_csv_lower_case_header() {
    let dir = tempfile::tempdir().unwrap();
    let levels = scrambled_greys(10);
    let mut text = String::from("x,y,Z\n");
    for g in &levels {
        text.push_str(&format!("{},{g},{}\n", 0.95047 * g, 1.08883 * g));
    }
    fs::write(dir.path().join("in.csv"), &text).unwrap();
    let out = CsvOut::parse(&ok_in(Some(dir.path()), &["upsample", "--input", "in.csv"]).stdout);
    out.check();
    check_rows_match(&out, &d65_greys(&levels), 1e-6);
}

#[test]
fn batch_json_format() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("in.csv"), "R,G,B\n0.1,0.2,0.3\n0.5,0.5,0.5\n0.9,0.1,0.1\n").unwrap();
    let r = ok_in(Some(dir.path()), &["upsample", "--input", "in.csv", "--format", "json"]);
    let v: Value = serde_json::from_str(&r.stdout).expect("JSON");
    let items = v.as_array().expect("an array for several rows");
    assert_eq!(items.len(), 3);
    for (item, rgb) in items.iter().zip([[0.1, 0.2, 0.3], [0.5, 0.5, 0.5], [0.9, 0.1, 0.1]]) {
        check_construction(item);
        assert_close3(triple(&item["input_xyz"], "input_xyz"), srgb_to_xyz(rgb), 2e-3, "row XYZ");
    }
}

// ---------------------------------------------------------------------------------------------
// 5. Existing output files
// ---------------------------------------------------------------------------------------------

#[test]
fn existing_output_needs_force() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    fs::write(&out, "precious data\n").unwrap();
    let r =
        bad_input_in(dir.path(), &["upsample", "--rgb", "0.2,0.4,0.6", "--output", "out.csv"], &["out.csv"]);
    assert!(r.stderr.contains("--force"), "the message should point to --force\n{}", r.describe());
    assert_eq!(fs::read_to_string(&out).unwrap(), "precious data\n", "the existing file was changed");

    ok_in(
        Some(dir.path()),
        &["upsample", "--rgb", "0.2,0.4,0.6", "--output", "out.csv", "--force", "--format", "csv"],
    );
    let written = fs::read_to_string(&out).unwrap();
    let parsed = CsvOut::parse(&written);
    parsed.check();
    assert_eq!(parsed.rows.len(), 1);
    assert_eq!(listing(dir.path()), BTreeSet::from(["out.csv".to_string()]), "no temporary files left");
}

#[test]
fn existing_output_needs_force_for_batch() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("in.csv"), "R,G,B\n0.1,0.2,0.3\n").unwrap();
    fs::write(dir.path().join("out.csv"), "keep\n").unwrap();
    bad_input_in(dir.path(), &["upsample", "--input", "in.csv", "-o", "out.csv"], &["out.csv"]);
    assert_eq!(fs::read_to_string(dir.path().join("out.csv")).unwrap(), "keep\n");
    ok_in(Some(dir.path()), &["upsample", "--input", "in.csv", "-o", "out.csv", "--force"]);
    CsvOut::parse(&fs::read_to_string(dir.path().join("out.csv")).unwrap()).check();
}

#[test]
fn unwritable_output_is_exit_code_1() {
    let dir = tempfile::tempdir().unwrap();
    let r =
        run_in(Some(dir.path()), &["upsample", "--rgb", "0.2,0.4,0.6", "--output", "no-such-folder/out.csv"]);
    assert!(!r.stderr.contains("panicked"), "{}", r.describe());
    assert_eq!(r.code, Some(1), "an output that cannot be written exits with 1\n{}", r.describe());
    assert_eq!(r.stderr.lines().count(), 1, "one line on stderr\n{}", r.describe());
    assert!(r.stderr.contains("out.csv"), "{}", r.describe());
    assert!(listing(dir.path()).is_empty(), "nothing may be created");
}

// ---------------------------------------------------------------------------------------------
// 6. Bad input
// ---------------------------------------------------------------------------------------------

#[test]
fn bad_rgb_values() {
    bad_upsample(&["--rgb", "NaN,0.1,0.2"], &["--rgb", "NaN"]);
    bad_upsample(&["--rgb", "0.1,inf,0.2"], &["--rgb", "inf"]);
    bad_upsample(&["--rgb", "0.1,0.2,-inf"], &["--rgb", "inf"]);
    bad_upsample(&["--rgb", "0.1,zero,0.2"], &["--rgb", "zero"]);
    bad_upsample(&["--rgb", "0.1,0.2"], &["--rgb", "0.1,0.2"]);
    bad_upsample(&["--rgb", "0.1,0.2,0.3,0.4"], &["--rgb", "0.1,0.2,0.3,0.4"]);
}

#[test]
fn bad_xyz_values() {
    bad_upsample(&["--xyz", "0.1,nan,0.2"], &["--xyz", "nan"]);
    bad_upsample(&["--xyz", "inf,0.1,0.2"], &["--xyz", "inf"]);
    bad_upsample(&["--xyz", "-0.1,0.2,0.3"], &["--xyz", "negative"]);
    bad_upsample(&["--xyz", "0.1,0.2"], &["--xyz", "0.1,0.2"]);
}

#[test]
fn bad_hex_values() {
    bad_upsample(&["--hex", "#12345"], &["#12345"]);
    bad_upsample(&["--hex", "#ggg000"], &["#ggg000"]);
    bad_upsample(&["--hex", ""], &["--hex"]);
}

#[test]
fn unknown_names() {
    bad_upsample(&["--rgb", "0.1,0.2,0.3", "--space", "cmyk"], &["cmyk"]);
    bad_upsample(&["--rgb", "0.1,0.2,0.3", "--illuminant", "Q99"], &["Q99"]);
    bad_upsample(&["--rgb", "0.1,0.2,0.3", "--observer", "cie2000"], &["cie2000"]);
}

#[test]
fn no_colour_given() {
    bad_upsample(&[], &["colour"]);
}

#[test]
fn missing_input_file() {
    bad_upsample(&["--input", "does-not-exist.csv"], &["does-not-exist.csv"]);
}

/// Writes `text` to `name` in a fresh folder and runs `upsample --input name -o out.csv` there,
/// requiring a bad-input failure that mentions the needles.
fn bad_csv(name: &str, text: &str, needles: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join(name), text).unwrap();
    let r = bad_input_in(dir.path(), &["upsample", "--input", name, "--output", "out.csv"], needles);
    assert!(!dir.path().join("out.csv").exists());
    r
}

#[test]
fn csv_with_a_non_number_cell() {
    let r = bad_csv(
        "colours.csv",
        "name,R,G,B\na,0.1,0.2,0.3\nb,0.2,0.3,0.4\nc,0.3,abc,0.5\nd,0.4,0.4,0.4\n",
        &["colours.csv", ":4:", "abc"],
    );
    assert!(mentions_column(&r.stderr, "G"), "the message must name column G\n{}", r.describe());
}

#[test]
fn csv_with_a_nan_cell() {
    let r = bad_csv("colours.csv", "X,Y,Z\n0.1,0.1,0.1\n0.2,0.2,NaN\n", &["colours.csv", ":3:"]);
    assert!(mentions_column(&r.stderr, "Z"), "the message must name column Z\n{}", r.describe());
}

#[test]
fn csv_with_an_infinite_or_empty_cell() {
    let r = bad_csv("c.csv", "r,g,b\n0.1,inf,0.1\n", &["c.csv", ":2:"]);
    assert!(mentions_column(&r.stderr, "g"), "{}", r.describe());
    let r = bad_csv("c.csv", "r,g,b\n0.1,0.2,0.3\n0.1,,0.1\n", &["c.csv", ":3:"]);
    assert!(mentions_column(&r.stderr, "g"), "{}", r.describe());
}

#[test]
fn csv_with_negative_xyz() {
    let r = bad_csv("c.csv", "X,Y,Z\n0.1,0.1,0.1\n0.1,-0.1,0.1\n", &["c.csv", ":3:"]);
    assert!(mentions_column(&r.stderr, "Y"), "{}", r.describe());
}

#[test]
fn csv_with_a_short_row() {
    bad_csv("c.csv", "R,G,B\n0.1,0.2,0.3\n0.1,0.2\n", &["c.csv", ":3:"]);
}

#[test]
fn csv_without_colour_columns() {
    bad_csv("colours.csv", "name,red,green,blue\na,0.1,0.2,0.3\n", &["colours.csv", ":1:"]);
    bad_csv("colours.csv", "R,G\n0.1,0.2\n", &["colours.csv", ":1:"]);
}

#[test]
fn csv_with_both_colour_column_sets() {
    bad_csv("colours.csv", "X,Y,Z,R,G,B\n0.1,0.1,0.1,0.1,0.1,0.1\n", &["colours.csv", ":1:"]);
}

#[test]
fn empty_csv() {
    bad_csv("empty.csv", "", &["empty.csv"]);
    bad_csv("header-only.csv", "R,G,B\n", &["header-only.csv"]);
}

#[test]
fn malformed_base_file() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(
        dir.path().join("base.csv"),
        "wavelength,patch_one,patch_two\n400,0.1,0.2\n500,0.1,x\n600,0.2,0.3\n",
    )
    .unwrap();
    let r = bad_input_in(
        dir.path(),
        &["upsample", "--rgb", "0.2,0.2,0.2", "--base", "base.csv", "-o", "out.csv"],
        &["base.csv", ":3:"],
    );
    assert!(mentions_column(&r.stderr, "patch_two"), "{}", r.describe());
    // Wavelengths that do not increase.
    fs::write(dir.path().join("base.csv"), "wavelength,a\n400,0.1\n500,0.2\n450,0.3\n").unwrap();
    bad_input_in(
        dir.path(),
        &["upsample", "--rgb", "0.2,0.2,0.2", "--base", "base.csv", "-o", "out.csv"],
        &["base.csv", ":4:"],
    );
    // A missing base file.
    bad_input_in(
        dir.path(),
        &["upsample", "--rgb", "0.2,0.2,0.2", "--base", "gone.csv", "-o", "out.csv"],
        &["gone.csv"],
    );
}

#[test]
fn empty_base_set() {
    bad_upsample(&["--rgb", "0.2,0.2,0.2", "--no-default-base"], &["base"]);
}

// ---------------------------------------------------------------------------------------------
// 7. info
// ---------------------------------------------------------------------------------------------

#[test]
fn info_text_and_json() {
    let r = ok(&["info"]);
    for n in ["1269", "4880", "3964"] {
        assert!(r.stdout.contains(n), "info must show {n}\n{}", r.describe());
    }
    let v = json(&["info", "--json"]);
    assert_eq!(v["base"]["munsell"], 1269);
    assert_eq!(v["base"]["tm30"], 4880);
    assert_eq!(v["base"]["measured_unique"], 3964);
    let with_bouguer = v["base"]["with_bouguer"].as_u64().expect("with_bouguer");
    assert!(with_bouguer > 3964);
    assert!(r.stdout.contains(&with_bouguer.to_string()), "text and JSON must agree on {with_bouguer}");
    let illuminants: Vec<&str> =
        v["illuminants"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
    for name in ["D65", "A", "F11"] {
        assert!(illuminants.contains(&name), "illuminant {name} missing from {illuminants:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// 8. eval
// ---------------------------------------------------------------------------------------------

#[test]
fn eval_against_reference_spectra() {
    let reference = fixture("colorchecker_5.csv");
    let r = ok(&["eval", "--reference", &reference]);
    assert!(r.stdout.contains("spectral RMSE"), "{}", r.describe());
    let v = json(&["eval", "--reference", &reference, "--json"]);
    let report = &v["report"];
    assert_eq!(report["count"], 5, "5 spectra in the fixture");
    let median = num(&report["rmse"]["median"], "rmse.median");
    let max = num(&report["rmse"]["max"], "rmse.max");
    assert!(median > 0.0, "reconstructions of measured spectra are never perfect");
    assert!(median <= max && max < 0.5, "rmse median {median}, max {max}");
    assert!(
        num(&report["round_trip_de2000"]["max"], "round trip") < 1e-6,
        "ColorChecker colours lie in the hull"
    );
}

#[test]
fn eval_bad_reference() {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("ref.csv"), "wavelength,s1\n400,0.1\n500,oops\n600,0.3\n").unwrap();
    bad_input_in(dir.path(), &["eval", "--reference", "ref.csv"], &["ref.csv", ":3:", "oops"]);
    bad_input_in(dir.path(), &["eval", "--reference", "missing.csv"], &["missing.csv"]);
}

// ---------------------------------------------------------------------------------------------
// 9. bench
// ---------------------------------------------------------------------------------------------

#[test]
fn bench_construct_json() {
    let v = json(&["bench", "construct", "--json", "--queries", "500"]);
    assert!(num(&v["construct_ns_per_query"], "construct_ns_per_query") > 0.0);
    assert!(num(&v["bruteforce_ns_per_query"], "bruteforce_ns_per_query") > 0.0);
    assert_eq!(v["queries"], 500);
}

#[test]
fn bench_render_compares_the_integrators_at_equal_time() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenes/fig4c-cd-sphere.toml");
    let args =
        ["bench", "render", "--scene", scene, "--compare", "--spp", "8", "--resolution", "24x18", "--json"];
    let v = json(&args);
    assert_eq!(v["reference"]["spp"], 128);
    assert_eq!(v["bdpt"]["spp"], 8);
    assert!(num(&v["sphere_pixels"], "sphere_pixels") > 0.0, "the fig4c sphere covers no pixel");
    for integrator in ["path", "bdpt"] {
        let row = &v[integrator];
        let (mse, seconds) = (num(&row["mse"], "mse"), num(&row["seconds"], "seconds"));
        assert!(mse > 0.0 && seconds > 0.0, "{integrator}: {row}");
        let efficiency = num(&row["efficiency"], "efficiency");
        assert!((efficiency * mse * seconds - 1.0).abs() < 1e-6, "{integrator}: {row}");
    }
    let ratio = num(&v["efficiency_ratio_bdpt_over_path"], "ratio");
    let want = num(&v["bdpt"]["efficiency"], "e") / num(&v["path"]["efficiency"], "e");
    assert!((ratio / want - 1.0).abs() < 1e-9);
    let run = run_in(None, &["bench", "render", "--compare", "--integrator", "bdpt", "--scene", scene]);
    assert_eq!(run.code, Some(2), "{}", run.describe());
    assert!(run.stderr.contains("--integrator"), "{}", run.describe());
}

// ---------------------------------------------------------------------------------------------
// 10. A custom base set
// ---------------------------------------------------------------------------------------------

#[test]
fn custom_base_set() {
    let base = fixture("colorchecker_10.csv");
    // Without the synthetic surface spectra, so that the ten patches alone make the hull.
    let args = ["--no-default-base", "--base", &base, "--surface-spectra", "0"];
    // A mid grey lies inside the hull of the ten patches (they surround the neutral axis).
    let mut inside: Vec<&str> = vec!["--rgb", "0.2,0.2,0.2"];
    inside.extend_from_slice(&args);
    let v = upsample_json(&inside);
    assert_ne!(v["status"], "mapped", "a mid grey is inside the hull of the patches");
    assert!(num(&v["delta_e2000"], "delta_e2000") < 1e-6);
    for vert in v["blend"].as_array().unwrap() {
        let source = vert["source"].as_str().unwrap();
        assert!(
            source.starts_with("colorchecker_10.csv"),
            "vertex from {source:?}, not from the --base file"
        );
    }
    // Rec. 2020 green is far outside the ColorChecker gamut.
    let mut outside: Vec<&str> = vec!["--rgb", "0,1,0", "--space", "rec2020"];
    outside.extend_from_slice(&args);
    let v = upsample_json(&outside);
    assert_eq!(v["status"], "mapped");
    assert!(num(&v["delta_e2000"], "delta_e2000") > 0.0);
    // The default base set reaches further than the ten patches: the same colour gets closer.
    let default = upsample_json(&["--rgb", "0,1,0", "--space", "rec2020"]);
    assert!(num(&default["delta_e2000"], "default") < num(&v["delta_e2000"], "custom"));
}

#[test]
fn maxent_is_exact_blends_many_measured_spectra_and_lists_them() {
    let v = upsample_json(&["--hex", "#c0392b", "--method", "maxent"]);
    assert_eq!(v["method"], "maxent");
    assert_eq!(v["status"], "exact");
    assert_eq!(v["step"], "maxent");
    assert!(v["delta_e2000"].as_f64().unwrap() < 1e-9, "{}", v["delta_e2000"]);
    let blend = v["blend"].as_array().unwrap();
    let size = v["blend_size"].as_u64().unwrap() as usize;
    assert!(size > 20 && blend.len() > 8, "{size} spectra, {} listed", blend.len());
    assert!(
        blend.iter().all(|c| c["weight"].as_f64().unwrap() >= 1e-6),
        "JSON lists weights of 1e-6 or more"
    );
    // Measured spectra carry the blend: the synthetic ones have a tiny prior.
    let measured: f64 =
        blend.iter().filter(|c| c["source"] != "surface").map(|c| c["weight"].as_f64().unwrap()).sum();
    assert!(measured > 0.5, "measured weight {measured}");
    // The table lists the 8 heaviest and counts the rest.
    let r = ok(&["upsample", "--hex", "#c0392b", "--method", "maxent"]);
    assert!(r.stdout.contains("exact (maxent maxent)"), "{}", r.stdout);
    assert!(r.stdout.contains(&format!("blend of    {size} base spectra")), "{}", r.stdout);
    assert!(r.stdout.contains(&format!("... {} more with weight", size - 8)), "{}", r.stdout);
    // Its settings are flags; a bad one is refused as bad input.
    let other =
        upsample_json(&["--hex", "#c0392b", "--method", "maxent", "--neighbours", "12", "--radius", "2"]);
    assert!(other["blend_size"].as_u64().unwrap() as usize > size);
    let dir = tempfile::tempdir().unwrap();
    bad_input_in(
        dir.path(),
        &["upsample", "--hex", "#c0392b", "--method", "maxent", "--radius", "0"],
        &["radius factor 0"],
    );
    bad_input_in(
        dir.path(),
        &["upsample", "--hex", "#c0392b", "--method", "maxent", "--kernel", "box"],
        &["kernel"],
    );
}

#[test]
fn eval_reports_each_methods_smoothness_along_seeded_ramps() {
    let smooth = |method: &str, seed: &str| {
        let v = json(&[
            "eval",
            "--method",
            method,
            "--reference",
            "tests/fixtures/colorchecker_5.csv",
            "--ramps",
            "4",
            "--ramp-steps",
            "100",
            "--ramp-seed",
            seed,
            "--json",
        ]);
        assert!(v["smoothness"]["ramps"].as_str().unwrap().contains("4 segments of 100 steps"), "{v}");
        v["smoothness"]["summary"].clone()
    };
    let tetra = smooth("tetra", "3");
    let maxent = smooth("maxent", "3");
    for s in [&tetra, &maxent] {
        assert_eq!(s["steps"], 400);
        for key in ["a_de2000", "f11_de2000", "own_de2000", "spectral_jump"] {
            let (m, p, x) = (
                s[key]["median"].as_f64().unwrap(),
                s[key]["p99"].as_f64().unwrap(),
                s[key]["max"].as_f64().unwrap(),
            );
            assert!(0.0 <= m && m <= p && p <= x, "{key}: {s}");
        }
        // Both are exact: the steps under the method's own illuminant are the ramp's own.
        assert!(s["own_de2000"]["max"].as_f64().unwrap() < 1.0, "{s}");
    }
    assert_eq!(maxent["switches"], 0, "{maxent}");
    assert_eq!(maxent["answered"]["maxent"], 404, "{maxent}");
    // Same seed, same ramps: the figures repeat; another seed gives other ramps.
    assert_eq!(smooth("maxent", "3"), maxent);
    assert_ne!(smooth("maxent", "4")["a_de2000"], maxent["a_de2000"]);
    // The blend's largest spectral jump between adjacent colours is far below the construction's.
    let jump = |s: &Value| s["spectral_jump"]["max"].as_f64().unwrap();
    assert!(jump(&maxent) < 0.05 && jump(&maxent) < jump(&tetra), "{} vs {}", jump(&maxent), jump(&tetra));
    let none = json(&["eval", "--reference", "tests/fixtures/colorchecker_5.csv", "--ramps", "0", "--json"]);
    assert!(none["smoothness"].is_null());
}

// ---------------------------------------------------------------------------------------------
// Hardening: interruptions, duplicate columns, long echoes, ranges, usage errors, threads
// ---------------------------------------------------------------------------------------------

/// The entries of `dir` that are temporary outputs.
fn temporaries(dir: &Path) -> Vec<String> {
    listing(dir).into_iter().filter(|n| n.starts_with(".tetraspec-")).collect()
}

/// Runs `args` in `dir`, sends `signal` once the command's temporary output exists, and returns
/// the exit code and stderr.
fn interrupted(dir: &Path, args: &[&str], signal: &str) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_tetraspec"))
        .args(args)
        .current_dir(dir)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while temporaries(dir).is_empty() {
        assert!(start.elapsed().as_secs() < 120, "no temporary output appeared");
        assert!(child.try_wait().unwrap().is_none(), "the command ended before it was interrupted");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let status = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Checks that `signal` ended the command with its exit code, one line saying what it removed,
/// and neither `output` nor a temporary file left.
fn assert_interrupted(dir: &Path, args: &[&str], output: &str) {
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let (exit, stderr) = interrupted(dir, args, signal);
        assert_eq!(exit, Some(code), "{signal}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{signal}: {stderr}");
        let said = format!("tetraspec: interrupted; removed the unfinished {output}");
        assert!(stderr.starts_with(&said), "{stderr}");
        assert!(temporaries(dir).is_empty(), "{signal}: {:?}", listing(dir));
        assert!(!dir.join(output).exists());
    }
}

#[test]
fn sigint_and_sigterm_remove_the_unfinished_output() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("R,G,B\n");
    for i in 0..300_000 {
        text +=
            &format!("{},{},{}\n", (i % 97) as f64 / 97.0, (i % 89) as f64 / 89.0, (i % 83) as f64 / 83.0);
    }
    fs::write(dir.path().join("big.csv"), text).unwrap();
    assert_interrupted(dir.path(), &["upsample", "--input", "big.csv", "-o", "out.csv"], "out.csv");
}

#[test]
fn sigint_and_sigterm_remove_an_unfinished_conversion() {
    let dir = tempfile::tempdir().unwrap();
    // The direct construction, a few microseconds a pixel: seconds of work for a 1200 x 800 image.
    let img = image::RgbImage::from_fn(1200, 800, |x, y| {
        image::Rgb([(x % 251) as u8, (y % 241) as u8, ((x + y) % 239) as u8])
    });
    img.save(dir.path().join("big.png")).unwrap();
    assert_interrupted(dir.path(), &["convert", "big.png", "-o", "out.exr", "--method", "tetra"], "out.exr");
}

#[test]
fn sigint_and_sigterm_remove_every_unfinished_conversion_of_a_batch() {
    let dir = tempfile::tempdir().unwrap();
    fs::create_dir(dir.path().join("in")).unwrap();
    let img = image::RgbImage::from_fn(1200, 800, |x, y| {
        image::Rgb([(x % 251) as u8, (y % 241) as u8, ((x + y) % 239) as u8])
    });
    for name in ["a", "b", "c"] {
        img.save(dir.path().join(format!("in/{name}.png"))).unwrap();
    }
    let args = ["convert", "in/a.png", "in/b.png", "in/c.png", "--output-dir", ".", "--method", "tetra"];
    for (signal, code) in [("-INT", 130), ("-TERM", 143)] {
        let (exit, stderr) = interrupted(dir.path(), &args, signal);
        assert_eq!(exit, Some(code), "{signal}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{signal}: {stderr}");
        assert!(stderr.starts_with("tetraspec: interrupted; removed the unfinished "), "{stderr}");
        assert!(stderr.contains(".exr"), "{stderr}");
        assert!(temporaries(dir.path()).is_empty(), "{signal}: {:?}", listing(dir.path()));
        assert_eq!(listing(dir.path()), BTreeSet::from(["in".to_string()]), "{signal}");
    }
}

#[test]
fn csv_with_duplicate_colour_columns() {
    bad_csv("c.csv", "R,G,B,R\n0.1,0.2,0.3,0.4\n", &["c.csv:1", "column R appears 2 times", "1 'R', 4 'R'"]);
    bad_csv("c.csv", "R,G,B,r,g,b\n0.1,0.2,0.3,0.4,0.5,0.6\n", &["c.csv:1", "column R", "4 'r'"]);
    bad_csv("c.csv", "x,X,Y,Z\n0.1,0.2,0.3,0.4\n", &["c.csv:1", "column X appears 2 times"]);
}

#[test]
fn a_huge_xyz_deep_in_a_streamed_batch_is_mapped_in_its_row() {
    // Past the first streamed block of rows: the row says it was mapped, the others are exact.
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("X,Y,Z\n");
    for _ in 0..5000 {
        text += "0.2,0.3,0.4\n";
    }
    text += "1e7,1,1\n";
    fs::write(dir.path().join("c.csv"), text).unwrap();
    ok_in(Some(dir.path()), &["upsample", "--input", "c.csv", "--output", "out.csv"]);
    let out = fs::read_to_string(dir.path().join("out.csv")).unwrap();
    let rows: Vec<&str> = out.lines().skip(1).collect();
    assert_eq!(rows.len(), 5001);
    let header: Vec<&str> = out.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "status").expect("a status column");
    let status_of = |row: &str| row.split(',').nth(col).unwrap_or_default().to_string();
    assert!(rows[..5000].iter().all(|r| status_of(r) == "exact"), "{}", rows[0]);
    assert_eq!(status_of(rows[5000]), "mapped");
}

#[test]
fn long_headers_and_cells_are_abbreviated_in_errors() {
    let header = vec!["col"; 300_000].join(",");
    let r = bad_csv("c.csv", &format!("{header}\n1\n"), &["c.csv:1", "X,Y,Z or R,G,B"]);
    assert!(r.stderr.len() < 1000, "{}", r.stderr.len());
    let r = bad_csv(
        "c.csv",
        &format!("R,G,B\n0.1,{},0.3\n", "9x".repeat(2_500_000)),
        &["c.csv:2", "not a number"],
    );
    assert!(r.stderr.len() < 1000, "{}", r.stderr.len());
    let long = format!("0.1,0.2,{}", "7".repeat(100_000));
    let r = bad_upsample(&["--rgb", &long], &["--rgb"]);
    assert!(r.stderr.len() < 1000, "{}", r.stderr.len());
    let r = bad_upsample(&["--hex", &"a".repeat(100_000)], &["--hex"]);
    assert!(r.stderr.len() < 2100, "{}", r.stderr.len());
}

#[test]
fn streamed_json_batch_is_the_pretty_array_of_the_single_answers() {
    let colours = ["0.1,0.2,0.3", "0.5,0.5,0.5", "0.9,0.1,0.1"];
    let mut args = vec!["upsample", "--format", "json"];
    for c in &colours {
        args.extend(["--rgb", c]);
    }
    let batch = ok(&args).stdout;
    let singles: Vec<String> = colours
        .iter()
        .map(|c| {
            let one = ok(&["upsample", "--format", "json", "--rgb", c]).stdout;
            one.trim_end().lines().map(|l| format!("  {l}")).collect::<Vec<_>>().join("\n")
        })
        .collect();
    assert_eq!(batch, format!("[\n{}\n]\n", singles.join(",\n")));
    let v: Value = serde_json::from_str(&batch).unwrap();
    assert_eq!(v.as_array().map(Vec::len), Some(3));
}

#[test]
fn numeric_arguments_are_range_checked() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bad_input_in(
        d,
        &["bench", "lookup", "--queries", "18446744073709551615"],
        &["--queries", "1000..=10000000"],
    );
    bad_input_in(d, &["bench", "construct", "--queries", "1000000000000"], &["--queries", "100..=10000000"]);
    bad_input_in(d, &["bench", "construct", "--queries", "0"], &["--queries", "100..=10000000"]);
    bad_input_in(d, &["bench", "lookup", "--queries", "0"], &["--queries", "1000..=10000000"]);
    bad_input_in(
        d,
        &["upsample", "--hex", "#fff", "--grid-resolution", "1000"],
        &["--grid-resolution", "2..=128"],
    );
    bad_input_in(d, &["upsample", "--hex", "#fff", "--sigmoid-resolution", "1"], &["2..=256"]);
    bad_input_in(d, &["upsample", "--hex", "#fff", "--neighbours", "0"], &["--neighbours", "1..=1024"]);
    bad_input_in(d, &["upsample", "--hex", "#fff", "--surface-spectra", "1000000"], &["0..=100000"]);
    bad_input_in(d, &["eval", "--folds", "1"], &["--folds", "2..=100000"]);
    bad_input_in(d, &["eval", "--ramp-steps", "0"], &["--ramp-steps", "1..=100000"]);
    bad_input_in(d, &["bake", "-o", "t.bin", "--resolution", "100000"], &["--resolution", "2..=256"]);
    bad_input_in(
        d,
        &["plot", "ramp", "--from", "#000", "--to", "#fff", "-o", "r.svg", "--steps", "0"],
        &["--steps"],
    );
    bad_input_in(d, &["upsample", "--hex", "#fff", "--threads", "5000"], &["--threads", "0..=1024"]);
    bad_input_in(d, &["render", "x.toml", "--spp", "0"], &["--spp", "1..=1000000"]);
    bad_input_in(d, &["render", "x.toml", "--max-depth", "0"], &["--max-depth"]);
}

#[test]
fn usage_errors_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = bad_input_in(d, &["upsample", "--hex", "#fff", "--format", "xml"], &["'xml'", "--format"]);
    assert!(!r.stderr.contains("error: error") && !r.stderr.contains("Usage"), "{}", r.stderr);
    bad_input_in(d, &["upsample", "--hex", "#fff", "--grid-resolution", "-1"], &["-1"]);
    bad_input_in(d, &["upsample", "--bogus"], &["--bogus"]);
    bad_input_in(d, &["convert", "in.png"], &["--output"]);
    bad_input_in(d, &["frobnicate"], &["frobnicate"]);
    bad_input_in(d, &[], &["subcommand"]);
    bad_input_in(d, &["bench", "lookup", "--queries", &"9".repeat(5000)], &["--queries"]);
    let help = run_in(Some(d), &["upsample", "--help"]);
    assert_eq!(help.code, Some(0));
    assert!(help.stdout.contains("Usage:") && help.stdout.contains("--threads"), "{}", help.stdout);
    let version = run_in(Some(d), &["--version"]);
    assert_eq!(version.code, Some(0));
    assert!(version.stdout.starts_with("tetraspec "), "{}", version.stdout);
}

#[test]
fn threads_is_one_global_option() {
    let a = ok(&["upsample", "--threads", "1", "--rgb", "0.2,0.4,0.6", "--format", "csv"]);
    let b = ok(&["--threads", "2", "upsample", "--rgb", "0.2,0.4,0.6", "--format", "csv"]);
    let c = ok(&["upsample", "--threads", "0", "--rgb", "0.2,0.4,0.6", "--format", "csv"]);
    assert_eq!(a.stdout, b.stdout);
    assert_eq!(a.stdout, c.stdout);
    let v = json(&["bench", "construct", "--threads", "1", "--json", "--queries", "100"]);
    assert!(v.is_object(), "{v}");
}
