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
    // The same tables are refused by upsample and convert, saying what differs.
    let png = d.join("in.png");
    image::RgbImage::from_pixel(2, 2, image::Rgb([100, 150, 200])).save(&png).unwrap();
    let out = d.join("out.exr");
    let p3 = d.join("p3.tsgrid");
    let args = ["convert", p(&png), "-o", p(&out), "--table", p(&p3)];
    assert_bad_input(
        &args,
        &tetraspec(&args),
        &["p3.tsgrid", "space display-p3, not srgb", "--space display-p3"],
    );
    assert!(!out.exists());
    let a = d.join("a.tsgrid");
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
