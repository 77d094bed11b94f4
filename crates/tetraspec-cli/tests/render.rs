//! Integration tests of `tetraspec render`: outputs (PNG, EXR, spectral EXR, JSON) and the
//! error contract for bad scene files (exit code 2, one line naming the line and the field).

mod common;

use std::fs;
use std::path::Path;

use common::{assert_bad_input, describe, tetraspec};

const CORNELL: &str = "../../scenes/cornell-box.toml";

fn p(path: &Path) -> &str {
    path.to_str().expect("UTF-8 path")
}

#[test]
fn render_writes_png_exr_spectral_exr_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let (png, exr, sexr) =
        (dir.path().join("c.png"), dir.path().join("c.exr"), dir.path().join("c-spectral.exr"));
    let args = [
        "render",
        CORNELL,
        "--resolution",
        "32x24",
        "--spp",
        "4",
        "--threads",
        "2",
        "-o",
        p(&png),
        "--exr",
        p(&exr),
        "--spectral-exr",
        p(&sexr),
        "--bands",
        "20",
        "--json",
    ];
    let out = tetraspec(&args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&args, &out));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    for key in ["wall_s", "samples_per_s", "spp", "width", "height", "mean_linear_srgb"] {
        assert!(j.get(key).is_some(), "no {key} in {j}");
    }
    assert_eq!((j["width"].as_u64(), j["height"].as_u64(), j["spp"].as_u64()), (Some(32), Some(24), Some(4)));
    let mean: Vec<f64> =
        j["mean_linear_srgb"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    // The Cornell box is reddish on average (red wall, orange light), and lit.
    assert!(mean[0] > mean[1] && mean[1] > mean[2] && mean[2] > 0.0, "{mean:?}");

    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (32, 24));

    let meta = exr::meta::MetaData::read_from_file(&exr, false).unwrap();
    let names: Vec<String> = meta.headers[0].channels.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["B", "G", "R"]);

    let meta = exr::meta::MetaData::read_from_file(&sexr, false).unwrap();
    let h = &meta.headers[0];
    let bands: Vec<String> =
        h.channels.list.iter().map(|c| c.name.to_string()).filter(|n| n.starts_with("S0.")).collect();
    assert_eq!(bands.len(), 20);
    assert!(bands.contains(&"S0.390,000000nm".to_string()), "{bands:?}");
    let attr = |k: &str| h.own_attributes.other.get(&exr::meta::attribute::Text::from(k)).cloned();
    assert!(attr("emissiveUnits").is_some() && attr("spectralLayoutVersion").is_some());
}

#[test]
fn render_refuses_to_overwrite_and_needs_an_output() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("keep.png");
    fs::write(&png, b"mine").unwrap();
    let args = ["render", CORNELL, "--spp", "1", "--resolution", "8x8", "-o", p(&png)];
    let out = tetraspec(&args);
    assert_bad_input(&args, &out, &["exists", "--force"]);
    assert_eq!(fs::read(&png).unwrap(), b"mine");
    let args = ["render", CORNELL];
    assert_bad_input(&args, &tetraspec(&args), &["nothing to write"]);
    let args = ["render", CORNELL, "--json", "--resolution", "16000x16000"];
    assert_bad_input(&args, &tetraspec(&args), &["pixels"]);
    let args = ["render", CORNELL, "--json", "--exposure", "nan"];
    assert_bad_input(&args, &tetraspec(&args), &["--exposure"]);
    let args = ["render", CORNELL, "--json", "--resolution", "12"];
    assert_eq!(tetraspec(&args).status.code(), Some(2));
}

/// Writes `text` as a scene in a temporary folder and requires `render` to refuse it naming
/// every one of `needles`.
fn bad_scene(text: &str, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    fs::write(&scene, text).unwrap();
    let png = dir.path().join("out.png");
    let args = ["render", p(&scene), "-o", p(&png)];
    let out = tetraspec(&args);
    assert_bad_input(&args, &out, needles);
    assert!(!png.exists(), "an output was written");
}

const HEAD: &str = "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n";

#[test]
fn bad_scenes_name_the_line_and_the_field() {
    // Lines 1-4 are the camera.
    bad_scene(
        &format!("{HEAD}[materials.m]\ntype = \"diffuse\"\ncolr = [1, 0, 0]\n"),
        &["s.toml", "line 7", "colr"],
    );
    bad_scene(
        &format!(
            "{HEAD}[materials.m]\ntype = \"diffuse\"\ntexture = \"nowhere.png\"\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n"
        ),
        &["line 5", "materials.m.texture", "nowhere.png"],
    );
    bad_scene(
        &format!(
            "{HEAD}[materials.m]\ntype = \"diffuse\"\nrgb = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = -1\nmaterial = \"m\"\n"
        ),
        &["line 8", "shapes[0].radius", "positive"],
    );
    bad_scene("[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = \"wide\"\n", &["line 4", "fov"]);
    bad_scene(
        &format!(
            "[render]\nspp = 0\n{HEAD}[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n"
        ),
        &["line 1", "render.spp"],
    );
    bad_scene(
        &format!(
            "{HEAD}[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"nope\"\n"
        ),
        &["line 5", "shapes[0].material", "nope"],
    );
    bad_scene(&format!("{HEAD}[[shapes]]\ntype = \"torus\"\n"), &["line 6", "type", "torus"]);
    bad_scene(
        "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 3]\nfov = 40\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nemission = { illuminant = \"D65\" }\n",
        &["line 1", "camera.look_at"],
    );
    bad_scene(
        &format!(
            "{HEAD}[[shapes]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\nemission = {{ illuminant = \"D99\" }}\n"
        ),
        &["line 5", "emission.illuminant", "D99"],
    );
    bad_scene(
        &format!(
            "{HEAD}[[shapes]]\ntype = \"mesh\"\nfile = \"missing.obj\"\nemission = {{ rgb = [1, 1, 1] }}\n"
        ),
        &["line 5", "shapes[0].file", "missing.obj"],
    );
    bad_scene(
        &format!("{HEAD}[materials.m]\ntype = \"diffuse\"\nrgb = [1, 1, 1]\nmetal = \"silver\"\n"),
        &["line 5", "materials.m.metal", "does not apply"],
    );
    bad_scene(
        "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nup = [nan, 1, 0]\nfov = 40\n",
        &["line 1", "camera.up"],
    );
    bad_scene(
        &format!(
            "{HEAD}[[shapes]]\ntype = \"rectangle\"\ntranslate = [nan, 0, 0]\nemission = {{ rgb = [1, 1, 1] }}\n"
        ),
        &["line 5", "shapes[0].translate", "finite"],
    );
    bad_scene(&format!("[render]\nmax_depth = 5000\n{HEAD}"), &["line 1", "render.max_depth", "1000"]);
    bad_scene("[camera\n", &["line 1"]);
}

/// The Cornell box with `extra` lines added to its `[render]` table, written into `dir`.
fn cornell_with(dir: &Path, extra: &str) -> std::path::PathBuf {
    let text = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(CORNELL)).unwrap();
    let scene = dir.join("cornell.toml");
    fs::write(&scene, text.replacen("[render]\n", &format!("[render]\n{extra}\n"), 1)).unwrap();
    scene
}

fn mean_of(args: &[&str]) -> Vec<f64> {
    let out = tetraspec(args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(args, &out));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    j["mean_linear_srgb"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

#[test]
fn the_cornell_box_renders_with_a_sigmoid_table_file_or_method() {
    let dir = tempfile::tempdir().unwrap();
    let table = dir.path().join("s.tsgrid");
    let bake = ["bake", "--method", "sigmoid", "--resolution", "16", "-o", p(&table)];
    assert_eq!(tetraspec(&bake).status.code(), Some(0));
    let quick = ["--resolution", "24x24", "--spp", "8", "--json"];
    let render = |scene: &Path| {
        let mut args = vec!["render", p(scene)];
        args.extend(quick);
        mean_of(&args)
    };
    let grid = render(Path::new(CORNELL));
    let sigmoid = render(&cornell_with(dir.path(), "table = \"s.tsgrid\""));
    // Both reproduce the scene's sRGB reflectances; the means differ by noise and metamerism.
    for k in 0..3 {
        assert!((sigmoid[k] / grid[k] - 1.0).abs() < 0.1, "{sigmoid:?} vs {grid:?}");
    }
    assert_ne!(sigmoid, grid);
    for method in ["tetra", "maxent"] {
        let direct = render(&cornell_with(dir.path(), &format!("method = \"{method}\"")));
        for k in 0..3 {
            assert!((direct[k] / grid[k] - 1.0).abs() < 0.1, "{method}: {direct:?} vs {grid:?}");
        }
    }
}

#[test]
fn tables_for_other_conditions_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, flags) in
        [("a.tsgrid", vec!["--illuminant", "A"]), ("p3.tsgrid", vec!["--space", "display-p3"])]
    {
        let path = d.join(name);
        let mut args = vec!["bake", "--resolution", "3", "-o", p(&path)];
        args.extend(flags);
        assert_eq!(tetraspec(&args).status.code(), Some(0));
    }
    for (extra, needles) in [
        ("table = \"a.tsgrid\"", &["line 9", "render.table", "a.tsgrid", "illuminant A, not D65"]),
        (
            "table = \"a.tsgrid\"\nmethod = \"sigmoid\"",
            &["line 9", "render.table", "method grid, not sigmoid", ""],
        ),
        ("method = \"lut\"", &["line 9", "render.method", "unknown method 'lut'", ""]),
    ] {
        let scene = cornell_with(d, extra);
        let args = ["render", p(&scene), "--json"];
        assert_bad_input(&args, &tetraspec(&args), needles);
    }
    // A table of another RGB space makes that the scene's RGB space.
    let scene = cornell_with(d, "table = \"p3.tsgrid\"");
    let args = ["render", p(&scene), "--resolution", "8x8", "--spp", "2", "--json"];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
    // Convert converts its (sRGB) input into the table's space; a table of other conditions is
    // refused by upsample and convert, saying what differs.
    let png = d.join("in.png");
    image::RgbImage::from_pixel(2, 2, image::Rgb([100, 150, 200])).save(&png).unwrap();
    let out = d.join("out.exr");
    let p3 = d.join("p3.tsgrid");
    let args = ["convert", p(&png), "-o", p(&out), "--table", p(&p3)];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
    let meta = exr::meta::MetaData::read_from_file(&out, false).unwrap();
    let space = meta.headers[0].own_attributes.other.get(&exr::prelude::Text::from("tetraspecRgbSpace"));
    assert_eq!(
        space,
        Some(&exr::meta::attribute::AttributeValue::Text(exr::prelude::Text::from("display-p3")))
    );
    let (a_exr, a) = (d.join("a.exr"), d.join("a.tsgrid"));
    let args = ["convert", p(&png), "-o", p(&a_exr), "--table", p(&a)];
    assert_bad_input(&args, &tetraspec(&args), &["a.tsgrid", "illuminant A, not D65", "--illuminant A"]);
    let args = ["upsample", "--hex", "#123456", "--table", p(&a)];
    assert_bad_input(&args, &tetraspec(&args), &["a.tsgrid", "illuminant A, not D65", "--illuminant A"]);
}

#[test]
fn converted_textures_say_how_their_spectra_were_made() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("in.png");
    image::RgbImage::from_pixel(3, 2, image::Rgb([100, 150, 200])).save(&png).unwrap();
    let out = dir.path().join("out.exr");
    let args = ["convert", p(&png), "-o", p(&out), "--method", "grid", "--grid-resolution", "4"];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
    let meta = exr::meta::MetaData::read_from_file(&out, false).unwrap();
    let attrs = &meta.headers[0].own_attributes.other;
    let text = |k: &str| match attrs.get(&exr::meta::attribute::Text::from(k)) {
        Some(exr::meta::attribute::AttributeValue::Text(t)) => t.to_string(),
        other => panic!("{k}: {other:?}"),
    };
    assert_eq!(text("tetraspecMethod"), "grid");
    assert_eq!(text("tetraspecIlluminant"), "D65");
    assert_eq!(text("tetraspecObserver"), "cie1931");
    assert_eq!(text("tetraspecRgbSpace"), "srgb");
    assert_eq!(text("tetraspecBaseFingerprint").len(), 16);
    // The direct smooth blend, likewise.
    let args = ["convert", p(&png), "-o", p(&out), "--force", "--method", "maxent"];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
    let meta = exr::meta::MetaData::read_from_file(&out, false).unwrap();
    let attrs = &meta.headers[0].own_attributes.other;
    let method = attrs.get(&exr::meta::attribute::Text::from("tetraspecMethod"));
    assert!(
        matches!(method, Some(exr::meta::attribute::AttributeValue::Text(t)) if t == "maxent"),
        "{method:?}"
    );
}

/// Runs `render` of a tiny Cornell box with `outputs` and requires it to refuse them naming
/// every one of `needles`, writing nothing (the folder holds only what it held before).
fn bad_outputs(dir: &Path, scene: &Path, outputs: &[&str], needles: &[&str]) {
    let before: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    let mut args = vec!["render", p(scene), "--spp", "1", "--resolution", "8x8"];
    args.extend(outputs);
    assert_bad_input(&args, &tetraspec(&args), needles);
    let after: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(before, after, "render left files behind");
}

#[test]
fn outputs_are_checked_before_the_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = cornell_with(d, "");
    let r = d.join("r.png");
    let x = d.join("x.exr");
    // Two options naming one file, however it is spelt.
    bad_outputs(d, &scene, &["-o", p(&r), "--exr", p(&r)], &["-o", "--exr", "the same file"]);
    let dotted = format!("{}/./x.exr", p(d));
    bad_outputs(
        d,
        &scene,
        &["--exr", p(&x), "--spectral-exr", &dotted, "--force"],
        &["--exr", "--spectral-exr", "the same file"],
    );
    // The extension of each format, even with --force.
    for (option, name, ext) in [
        ("-o", "out.exr", ".png"),
        ("-o", "out.jpg", ".png"),
        ("--exr", "out.png", ".exr"),
        ("--spectral-exr", "out", ".exr"),
    ] {
        let out = d.join(name);
        bad_outputs(d, &scene, &[option, p(&out), "--force"], &[option, name, ext]);
    }
    bad_outputs(d, &scene, &["-o", &format!("{}/R.PNG/..", p(d))], &["-o", "give a file name"]);
    // A folder that is not there, or is a file.
    let nowhere = d.join("nowhere").join("r.png");
    bad_outputs(d, &scene, &["-o", p(&nowhere)], &["-o", "nowhere", "no folder"]);
    let file = d.join("file");
    fs::write(&file, b"").unwrap();
    bad_outputs(d, &scene, &["--exr", &format!("{}/x.exr", p(&file))], &["--exr", "file", "is not a folder"]);
    // An existing file, found before the render and kept.
    fs::write(&x, b"mine").unwrap();
    bad_outputs(d, &scene, &["-o", p(&r), "--exr", p(&x)], &["--exr", "x.exr", "exists", "--force"]);
    assert_eq!(fs::read(&x).unwrap(), b"mine");
    // Upper-case extensions are the same formats.
    let upper = d.join("R.PNG");
    let args = ["render", p(&scene), "--spp", "1", "--resolution", "8x8", "-o", p(&upper)];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
    assert!(upper.exists());
}

#[test]
fn outputs_never_replace_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let tex = d.join("tex.png");
    image::RgbImage::from_pixel(2, 2, image::Rgb([100, 150, 200])).save(&tex).unwrap();
    fs::write(d.join("sky.csv"), "wavelength,sky\n380,1\n780,1\n").unwrap();
    fs::write(d.join("tri.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let scene_text = format!(
        "{HEAD}[materials.t]\ntype = \"diffuse\"\ntexture = \"tex.png\"\n[[shapes]]\ntype = \"mesh\"\nfile = \"tri.obj\"\nmaterial = \"t\"\n[[shapes]]\ntype = \"rectangle\"\nemission = {{ spectrum = \"sky.csv\" }}\n"
    );
    // The scene itself, under a name of an output format.
    let scene = d.join("scene.png");
    fs::write(&scene, &scene_text).unwrap();
    let tex_before = fs::read(&tex).unwrap();
    bad_outputs(d, &scene, &["-o", p(&scene), "--force"], &["-o", "scene.png", "input", "--force"]);
    assert_eq!(fs::read_to_string(&scene).unwrap(), scene_text);
    // A texture, named another way.
    let other = format!("{}/./tex.png", p(d));
    bad_outputs(d, &scene, &["-o", &other, "--force"], &["-o", "tex.png", "input"]);
    assert_eq!(fs::read(&tex).unwrap(), tex_before);
    // Meshes and spectra are inputs whatever their names; the same scene renders elsewhere.
    let out = d.join("out.png");
    let args = ["render", p(&scene), "--spp", "1", "--resolution", "8x8", "-o", p(&out)];
    assert_eq!(tetraspec(&args).status.code(), Some(0), "{}", describe(&args, &tetraspec(&args)));
}

/// A scene of one mesh made of `obj`, which `render` must refuse naming every one of `needles`.
fn bad_mesh(obj: impl AsRef<[u8]>, needles: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("m.obj"), obj).unwrap();
    bad_scene_in(
        dir.path(),
        &format!("{HEAD}[[shapes]]\ntype = \"mesh\"\nfile = \"m.obj\"\nemission = {{ rgb = [1, 1, 1] }}\n"),
        needles,
    );
}

/// [`bad_scene`] in a given folder.
fn bad_scene_in(dir: &Path, text: &str, needles: &[&str]) {
    let scene = dir.join("s.toml");
    fs::write(&scene, text).unwrap();
    let png = dir.join("out.png");
    let args = ["render", p(&scene), "-o", p(&png)];
    assert_bad_input(&args, &tetraspec(&args), needles);
    assert!(!png.exists(), "an output was written");
}

#[test]
fn mesh_errors_name_the_file_the_line_and_the_reason() {
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let at = ["line 5", "shapes[0].file", "m.obj"];
    let with = |more: &[&str]| -> Vec<String> { at.iter().chain(more).map(|s| s.to_string()).collect() };
    for (obj, more) in [
        (
            format!("{tri}vt nan nan\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n"),
            vec!["line 4", "vt", "`nan` is not a finite number"],
        ),
        (format!("{tri}vt 0 inf\nf 1 2 3\n"), vec!["line 4", "vt", "finite"]),
        (format!("{tri}vn 0 0 nan\nf 1//1 2//1 3//1\n"), vec!["line 4", "vn", "finite"]),
        ("v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n".into(), vec!["line 2", "`x` is not a number"]),
        ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".into(), vec!["line 1", "finite"]),
        ("v 0 0\n".into(), vec!["line 1", "`v` needs 3 or 4 or 6 numbers"]),
        (format!("# a triangle\n{tri}f 1 2 4\n"), vec!["line 5", "no position 4", "3 given"]),
        (format!("{tri}f 1 2 -4\n"), vec!["line 4", "no position -4"]),
        (format!("{tri}f 1 2 0\n"), vec!["line 4", "no position 0"]),
        (format!("{tri}f 1 2 a\n"), vec!["line 4", "`a` is not a whole number"]),
        (format!("{tri}f 1/1 2 3\n"), vec!["line 4", "no texture coordinate 1"]),
        (format!("{tri}f 1 2\n"), vec!["line 4", "at least 3 vertices"]),
        (format!("{tri}f 1/2/3/4 2 3\n"), vec!["line 4", "v/vt/vn"]),
        (format!("{tri}usemtl\nf 1 2 3\n"), vec!["line 4", "usemtl"]),
        (format!("{tri}v 0 0 0 0\nf 1 2 3\n"), vec!["line 4", "w must not be zero"]),
    ] {
        let needles = with(&more);
        let needles: Vec<&str> = needles.iter().map(String::as_str).collect();
        bad_mesh(&obj, &needles);
    }
    bad_mesh(b"v 0 0 0\nv 1 0 \xff\n", &["line 5", "shapes[0].file", "m.obj", "UTF-8", "line 2"]);
}

#[test]
fn huge_numbers_are_refused_with_the_range() {
    let sphere = |field: &str| {
        format!(
            "{HEAD}[materials.m]\ntype = \"diffuse\"\nrgb = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n{field}\n"
        )
    };
    bad_scene(
        &sphere("").replace("radius = 1", "radius = 1e300"),
        &["line 8", "shapes[0].radius", "positive number at most 1e6"],
    );
    bad_scene(
        &sphere("").replace("center = [0, 0, 0]", "center = [0, 1e7, 0]"),
        &["shapes[0].center", "-1e6 to 1e6"],
    );
    bad_scene(
        &sphere("").replace("position = [0, 0, 3]", "position = [0, 0, 1e300]"),
        &["line 1", "camera.position", "-1e6 to 1e6"],
    );
    let rect = |field: &str| {
        format!("{HEAD}[[shapes]]\ntype = \"rectangle\"\n{field}\nemission = {{ rgb = [1, 1, 1] }}\n")
    };
    for (field, range) in [
        ("scale = 1e300", "-1e6 to 1e6"),
        ("scale = [1, 1e300, 1]", "-1e6 to 1e6"),
        ("translate = [0, 1e300, 0]", "-1e6 to 1e6"),
        ("rotate_x = 1e300", "-360 to 360 degrees"),
        ("rotate_z = -400", "-360 to 360 degrees"),
        ("to_world = [[1e300, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]", "-1e6 to 1e6"),
        ("scale = 1e-5", "determinant"),
    ] {
        let name = field.split(' ').next().unwrap();
        bad_scene(&rect(field), &["line 5", &format!("shapes[0].{name}"), range]);
    }
    bad_scene(
        &rect("").replace("rgb = [1, 1, 1]", "rgb = [1, 1e300, 1]"),
        &["line 5", "emission.rgb", "from 0 to 1e6"],
    );
    bad_scene(
        &rect("").replace("rgb = [1, 1, 1] }", "rgb = [1, 1, 1], scale = 1e300 }"),
        &["line 5", "emission.scale", "from 0 to 1e12"],
    );
    bad_scene(
        &format!("[render]\nrr_depth = 5000\n{HEAD}"),
        &["line 1", "render.rr_depth", "from 0 to 1000"],
    );
}

#[test]
fn the_integrator_comes_from_the_scene_or_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let small = ["--resolution", "12x12", "--spp", "4", "--json"];
    let bdpt_scene = cornell_with(d, "integrator = \"bdpt\"");
    let plain = Path::new(env!("CARGO_MANIFEST_DIR")).join(CORNELL);
    let from_scene = mean_of(&[&["render", p(&bdpt_scene)][..], &small].concat());
    let from_flag = mean_of(&[&["render", p(&plain), "--integrator", "bdpt"][..], &small].concat());
    let path = mean_of(&[&["render", p(&plain)][..], &small].concat());
    let overridden = mean_of(&[&["render", p(&bdpt_scene), "--integrator", "path"][..], &small].concat());
    assert_eq!(from_scene, from_flag, "the scene's bdpt and --integrator bdpt");
    assert_eq!(path, overridden, "--integrator path over the scene's bdpt");
    assert_ne!(path, from_scene, "path and bdpt rendered the same numbers");
    let scene = cornell_with(d, "integrator = \"photons\"");
    let args = ["render", p(&scene), "--json"];
    assert_bad_input(
        &args,
        &tetraspec(&args),
        &["line 9", "render.integrator", "unknown integrator `photons`", "path, bdpt"],
    );
    let args = ["render", p(&plain), "--integrator", "photons", "--json"];
    assert_bad_input(&args, &tetraspec(&args), &["--integrator", "photons"]);
}
