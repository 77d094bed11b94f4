//! Integration tests of `tetraspec plot`: every plot is rendered to a file by the real binary
//! and the file is checked (size, PNG dimensions, the series and labels an SVG must hold), and
//! each command refuses bad input with exit code 2, one line on stderr and no output file.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::{assert_bad_input, describe, tetraspec};

const FIXTURE_5: &str = "tests/fixtures/colorchecker_5.csv";
const FIXTURE_10: &str = "tests/fixtures/colorchecker_10.csv";
/// A small sigmoid table keeps the tests fast; the plots do not depend on its resolution.
const FAST: [&str; 2] = ["--sigmoid-resolution", "8"];

/// Runs `tetraspec plot ARGS -o DIR/NAME` and returns the file written.
fn plot(dir: &Path, name: &str, args: &[&str]) -> PathBuf {
    let path = dir.join(name);
    let mut all = vec!["plot"];
    all.extend_from_slice(args);
    let p = path.to_str().expect("UTF-8 path");
    all.extend_from_slice(&["-o", p]);
    let out = tetraspec(&all);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&all, &out));
    let size = fs::metadata(&path).expect("the plot was written").len();
    assert!(size > 2000, "{name}: only {size} bytes");
    path
}

/// The SVG text of a plot, checked to be an SVG holding every one of `needles`.
fn svg(dir: &Path, name: &str, args: &[&str], needles: &[&str]) -> String {
    let text = fs::read_to_string(plot(dir, name, args)).expect("SVG is text");
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"), "{name} is not an SVG");
    for n in needles {
        assert!(text.contains(n), "{name}: no '{n}' in the SVG");
    }
    text
}

/// The dimensions of a PNG plot.
fn png(dir: &Path, name: &str, args: &[&str]) -> (u32, u32) {
    let path = plot(dir, name, args);
    let img = image::open(&path).expect("a readable PNG");
    assert_eq!(image::ImageFormat::from_path(&path).ok(), Some(image::ImageFormat::Png));
    (img.width(), img.height())
}

/// Runs a plot that must fail as bad input: exit 2, one line on stderr naming `needle`, no panic,
/// and nothing left in `dir`.
fn bad(dir: &Path, args: &[&str], needle: &str) {
    let mut all = vec!["plot"];
    all.extend_from_slice(args);
    let out = tetraspec(&all);
    assert_bad_input(&all, &out, &[needle]);
    let left: Vec<_> = fs::read_dir(dir).expect("dir").map(|e| e.expect("entry").file_name()).collect();
    assert!(
        left.iter().all(|n| ["keep.svg", "folder.svg"].contains(&&*n.to_string_lossy())),
        "left behind: {left:?}"
    );
}

fn out_in(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().expect("UTF-8").to_string()
}

#[test]
fn spectrum_svg_names_the_construction_its_vertices_and_the_overlays() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args = vec!["spectrum", "--hex", "#c0392b", "--method", "grid,sigmoid"];
    args.extend(FAST);
    let text = svg(
        dir.path(),
        "s.svg",
        &args,
        &[
            "#c0392b: exact",
            "constructed (tetra, exact)",
            "w=0.",
            "grid (exact)",
            "sigmoid (fitted)",
            "wavelength (nm)",
        ],
    );
    // Four vertex spectra with their weights and source sets.
    assert_eq!(text.matches("w=0.").count() + text.matches("w=1.").count(), 4, "four vertex legends");
    assert!(text.contains("[munsell") || text.contains("[tm30"), "a source set in the legend");
}

#[test]
fn spectrum_png_has_one_panel_per_colour_and_honours_size() {
    let dir = tempfile::tempdir().expect("temp dir");
    let two = ["spectrum", "--hex", "#c0392b", "--rgb", "0.2,0.5,0.3"];
    assert_eq!(png(dir.path(), "two.png", &two), (1000, 1040));
    let sized = ["spectrum", "--xyz", "0.3,0.3,0.3", "--size", "640x400"];
    assert_eq!(png(dir.path(), "sized.png", &sized), (640, 400));
}

#[test]
fn gamut_svg_has_locus_triangles_and_three_kinds_of_base_colour() {
    let dir = tempfile::tempdir().expect("temp dir");
    let needles = [
        "CIE 1931 xy",
        "spectral locus",
        "sRGB",
        "Display P3",
        "Rec.2020",
        "measured (3964)",
        "Bouguer-generated (",
        "synthetic (",
        "illuminant white",
    ];
    svg(dir.path(), "g.svg", &["gamut", "--max-points", "300"], &needles);
    svg(dir.path(), "uv.svg", &["gamut", "--uv", "--max-points", "300"], &["CIE 1976 u&apos;v&apos;"]);
    let own =
        ["gamut", "--base", FIXTURE_10, "--no-default-base", "--bouguer", "none", "--surface-spectra", "0"];
    svg(dir.path(), "own.svg", &own, &["measured (10)", "Bouguer-generated (0)", "synthetic (0)"]);
    assert_eq!(png(dir.path(), "g.png", &["gamut", "--max-points", "300"]), (900, 900));
}

#[test]
fn tetra_shows_p_the_octant_neighbours_and_the_tetrahedron() {
    let dir = tempfile::tempdir().expect("temp dir");
    let needles = [
        "tetrahedron",
        "exact, paper-tetrahedra",
        "octant neighbour A",
        "octant neighbour H",
        "chosen tetrahedron",
    ];
    svg(dir.path(), "t.svg", &["tetra", "--hex", "#c0392b"], &needles);
    assert_eq!(png(dir.path(), "t.png", &["tetra", "--hex", "#c0392b", "--hex", "#3498db"]), (1500, 1000));
    // The axes are the construction space's.
    svg(
        dir.path(),
        "lab.svg",
        &["tetra", "--hex", "#808080", "--construction-space", "lab"],
        &["L*", "a*", "b*"],
    );
}

#[test]
fn eval_box_plots_each_method_and_measure() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args = vec!["eval", "--reference", FIXTURE_5];
    args.extend(FAST);
    let needles = [
        "5 reference spectra",
        "spectral RMSE 400-700 nm",
        "metamerism under A",
        "metamerism under F11",
        "ramp steps under A",
        "tetra",
        "maxent",
        "grid",
        "sigmoid",
    ];
    let mut with_ramps = args.clone();
    with_ramps.extend(["--ramps", "2"]);
    svg(dir.path(), "e.svg", &with_ramps, &needles);
    let text = svg(dir.path(), "e0.svg", &[args.as_slice(), &["--ramps", "0"]].concat(), &needles[..4]);
    assert!(!text.contains("ramp steps"), "--ramps 0 leaves the panel out");
    let only = ["eval", "--reference", FIXTURE_5, "--method", "tetra"];
    assert_eq!(png(dir.path(), "e.png", &only), (1500, 560));
}

#[test]
fn metamers_swatches_under_three_lights() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args = vec!["metamers", "--reference", FIXTURE_10, "--limit", "3"];
    args.extend(FAST);
    let text = svg(
        dir.path(),
        "m.svg",
        &args,
        &["under D65", "under A", "under F11", "measured", "tetra", "grid", "sigmoid", "dE2000 to measured"],
    );
    // 3 rows x 4 sources x 3 lights swatches, besides the white background.
    assert!(text.matches("<rect").count() >= 36, "swatches");
    let (w, h) = png(dir.path(), "m.png", &["metamers", "--hex", "#c0392b", "--method", "tetra"]);
    assert!(w >= 900 && h > 100, "{w}x{h}");
}

#[test]
fn ramp_strips_per_method_under_three_lights() {
    let dir = tempfile::tempdir().expect("temp dir");
    let mut args =
        vec!["ramp", "--from", "#3a5f8a", "--to", "#b08a3c", "--steps", "40", "--method", "tetra,maxent"];
    args.extend(FAST);
    let text = svg(
        dir.path(),
        "r.svg",
        &args,
        &["under D65", "under A", "under F11", "tetra", "maxent", "max step dE"],
    );
    // 41 swatches per strip, 2 methods, 3 lights.
    assert!(text.matches("<rect").count() >= 246, "swatches");
    assert!(!text.contains(">sigmoid<"), "only the methods asked for");
    // Linear RGB of another space, and the default methods.
    let mut linear =
        vec!["ramp", "--from", "0.1,0.2,0.3", "--to", "0.6,0.5,0.2", "--space", "rec2020", "--steps", "20"];
    linear.extend(FAST);
    svg(dir.path(), "l.svg", &linear, &["tetra", "maxent", "grid", "sigmoid", "rec2020"]);
    let empty = tempfile::tempdir().expect("temp dir");
    let d = empty.path();
    let o = out_in(d, "bad.svg");
    bad(d, &["ramp", "--from", "#zz0000", "--to", "#ffffff", "-o", &o], "--from");
    bad(d, &["ramp", "--from", "#000000", "--to", "1,2", "-o", &o], "--to");
    bad(d, &["ramp", "--from", "#000000", "--to", "#ffffff", "--steps", "0", "-o", &o], "--steps");
    // The grid of the blend's constructions, and a grid of a table refused.
    let mut of_maxent = vec!["ramp", "--from", "#3a5f8a", "--to", "#b08a3c", "--steps", "20"];
    of_maxent.extend(["--method", "grid", "--grid-construction", "maxent"]);
    of_maxent.extend(FAST);
    svg(dir.path(), "g.svg", &of_maxent, &["grid", "max step dE"]);
    let grid_of_table =
        ["ramp", "--from", "#000", "--to", "#fff", "--method", "grid", "--grid-construction", "sigmoid"];
    bad(d, &[&grid_of_table[..], &["-o", &o]].concat(), "direct method");
}

#[test]
fn bad_input_is_exit_code_2_with_one_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let o = |n| out_in(d, n);
    bad(d, &["spectrum", "--hex", "#zz0000", "-o", &o("a.svg")], "--hex");
    bad(d, &["spectrum", "--hex", "#c0392b", "-o", &o("a.pdf")], ".svg or .png");
    bad(d, &["gamut", "--base", "no-such-file.csv", "-o", &o("b.svg")], "no-such-file.csv");
    bad(d, &["gamut", "--size", "10x10", "-o", &o("b.png")], "--size");
    bad(d, &["tetra", "-o", &o("c.svg")], "no colour given");
    bad(d, &["eval", "--reference", "no-such-file.csv", "-o", &o("d.svg")], "no-such-file.csv");
    bad(d, &["metamers", "--reference", FIXTURE_5, "--limit", "0", "-o", &o("e.png")], "--limit");
    bad(
        d,
        &["metamers", "--hex", "#808080", "--limit", "3", "-o", &o("e.png")],
        "--limit goes with --reference",
    );
    bad(d, &["tetra", "--hex", "#f00", "--size", "64x64", "-o", &o("f.png")], "at least");
    // An existing file is kept unless --force; a folder is never replaced.
    fs::write(d.join("keep.svg"), "mine").expect("write");
    bad(d, &["gamut", "-o", &o("keep.svg")], "--force");
    assert_eq!(fs::read_to_string(d.join("keep.svg")).expect("read"), "mine");
    fs::create_dir(d.join("folder.svg")).expect("mkdir");
    bad(d, &["gamut", "--force", "-o", &o("folder.svg")], "not a regular file");
    fs::remove_dir(d.join("folder.svg")).expect("rmdir");
}

#[test]
fn the_swatch_is_the_colour_under_any_illuminant() {
    // An sRGB grey is grey, and an sRGB red its own red, under A and F11 as under D65: the
    // swatch is converted with the viewing conditions' own sRGB matrix.
    let dir = tempfile::tempdir().expect("temp dir");
    for (hex, fill, light) in
        [("#808080", "#808080", "A"), ("#c0392b", "#C0392B", "F11"), ("#c0392b", "#C0392B", "D65")]
    {
        let text = fs::read_to_string(plot(
            dir.path(),
            "s.svg",
            &["spectrum", "--hex", hex, "--illuminant", light, "--force"],
        ))
        .expect("SVG");
        assert!(
            text.to_ascii_uppercase().contains(&format!("FILL=\"{fill}\"")),
            "{hex} under {light}: no {fill} swatch"
        );
    }
}
