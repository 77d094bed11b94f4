//! Hostile inputs: crafted images, devices and oversized files given where a file is expected.
//! Each must end with exit code 2 and one line naming the file and the problem, before anything
//! large is allocated, and leave no output behind.

mod common;

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

use common::{assert_bad_input, describe};

/// Runs `tetraspec ARGS` in `dir` with the environment variables `env`.
fn run(dir: &Path, env: &[(&str, &str)], args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_tetraspec"));
    cmd.args(args).current_dir(dir);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("the binary starts")
}

/// Requires bad input (exit 2, one line with every needle) and an unchanged folder.
fn refused(dir: &Path, env: &[(&str, &str)], args: &[&str], needles: &[&str]) {
    let before: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    let out = run(dir, env, args);
    assert_bad_input(args, &out, needles);
    let after: Vec<_> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(before.len(), after.len(), "files left: {after:?}");
}

/// A valid PNG of `w` x `h` pixels whose header then claims `claim_w` x `claim_h`, with the
/// header's checksum mended so that only the size is a lie.
fn png_claiming(path: &Path, claim_w: u32, claim_h: u32) {
    image::RgbImage::from_pixel(2, 2, image::Rgb([90, 120, 200])).save(path).unwrap();
    let mut bytes = fs::read(path).unwrap();
    // Signature (8), IHDR length (4), "IHDR" (4), width (4), height (4), ... CRC after 13 bytes.
    assert_eq!(&bytes[12..16], b"IHDR");
    bytes[16..20].copy_from_slice(&claim_w.to_be_bytes());
    bytes[20..24].copy_from_slice(&claim_h.to_be_bytes());
    let crc = crc32fast::hash(&bytes[12..29]);
    bytes[29..33].copy_from_slice(&crc.to_be_bytes());
    fs::write(path, bytes).unwrap();
}

/// A valid 1 x 1 uncompressed OpenEXR whose data and display windows then claim `side` x
/// `side` pixels: a few hundred bytes that a reader trusting the header would allocate
/// gigabytes for.
fn exr_claiming(path: &Path, side: i32) {
    use exr::prelude::*;
    let layer = Layer::new(
        (1, 1),
        LayerAttributes::named("rgb"),
        Encoding::UNCOMPRESSED,
        SpecificChannels::rgb(|_: Vec2<usize>| (0.5_f32, 0.25_f32, 0.125_f32)),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
    let mut bytes = fs::read(path).unwrap();
    for name in [&b"dataWindow\0box2i\0"[..], &b"displayWindow\0box2i\0"[..]] {
        let at =
            bytes.windows(name.len()).position(|w| w == name).expect("window attribute") + name.len() + 4;
        bytes[at + 8..at + 12].copy_from_slice(&(side - 1).to_le_bytes());
        bytes[at + 12..at + 16].copy_from_slice(&(side - 1).to_le_bytes());
    }
    fs::write(path, bytes).unwrap();
}

#[test]
fn crafted_image_headers_are_refused_before_decoding_naming_the_size() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_claiming(&d.join("huge.png"), 20_000, 20_000);
    exr_claiming(&d.join("huge.exr"), 100_000);
    exr_claiming(&d.join("big.exr"), 40_001);
    for (input, size) in
        [("huge.png", "20000 x 20000"), ("huge.exr", "100000 x 100000"), ("big.exr", "40001 x 40001")]
    {
        refused(d, &[], &["convert", input, "-o", "out.exr"], &[input, size, "TETRASPEC_MAX_PIXELS"]);
    }
    // The limit is the user's: lowered, a small image is refused; raised, it is converted.
    image::RgbImage::from_pixel(4, 4, image::Rgb([90, 120, 200])).save(d.join("small.png")).unwrap();
    refused(
        d,
        &[("TETRASPEC_MAX_PIXELS", "15")],
        &["convert", "small.png", "-o", "out.exr"],
        &["4 x 4 pixels"],
    );
    let out = run(d, &[("TETRASPEC_MAX_PIXELS", "16")], &["convert", "small.png", "-o", "out.exr"]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&["convert"], &out));
    fs::remove_file(d.join("out.exr")).unwrap();
    refused(
        d,
        &[("TETRASPEC_MAX_PIXELS", "lots")],
        &["convert", "small.png", "-o", "out.exr"],
        &["TETRASPEC_MAX_PIXELS=lots"],
    );
}

#[test]
fn a_crafted_texture_is_refused_naming_the_texture() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_claiming(&d.join("huge.png"), 20_000, 20_000);
    let scene =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.toml"))
            .unwrap();
    let scene = scene.replacen(
        "[materials.",
        "[materials.crafted]\ntype = \"diffuse\"\ntexture = \"huge.png\"\n\n[materials.",
        1,
    );
    fs::write(d.join("s.toml"), scene).unwrap();
    refused(d, &[], &["render", "s.toml", "-o", "r.png"], &["huge.png", "20000 x 20000"]);
}

#[cfg(unix)]
#[test]
fn devices_and_folders_given_as_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let not_file = ["not a regular file"];
    refused(d, &[], &["upsample", "--input", "/dev/zero", "-o", "o.csv"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["upsample", "--hex", "#808080", "--base", "/dev/zero"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["eval", "--reference", "/dev/zero"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["upsample", "--hex", "#808080", "--illuminant", "/dev/zero"], &["/dev/zero"]);
    refused(d, &[], &["upsample", "--hex", "#808080", "--table", "/dev/zero"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["convert", "/dev/zero", "-o", "o.exr"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["render", "/dev/zero", "-o", "r.png"], &["/dev/zero", not_file[0]]);
    refused(d, &[], &["eval", "--reference", "."], &["a folder"]);
    let scene =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.toml"))
            .unwrap();
    let with_mesh =
        format!("{scene}\n[[shapes]]\ntype = \"mesh\"\nfile = \"/dev/zero\"\nmaterial = \"white\"\n");
    fs::write(d.join("mesh.toml"), with_mesh).unwrap();
    refused(d, &[], &["render", "mesh.toml", "-o", "r.png"], &["/dev/zero", not_file[0]]);
}

#[test]
fn files_over_the_size_limit_are_refused_unless_the_limit_is_raised() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let rows: String = (0..100).map(|i| format!("{},0.2,0.3\n", f64::from(i) / 100.0)).collect();
    fs::write(d.join("in.csv"), format!("R,G,B\n{rows}")).unwrap();
    let limit = [("TETRASPEC_MAX_FILE_BYTES", "1000")];
    refused(
        d,
        &limit,
        &["upsample", "--input", "in.csv", "-o", "o.csv"],
        &["in.csv", "more than the limit of 1000", "TETRASPEC_MAX_FILE_BYTES"],
    );
    let out =
        run(d, &[("TETRASPEC_MAX_FILE_BYTES", "100000")], &["upsample", "--input", "in.csv", "-o", "o.csv"]);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&["upsample"], &out));
}

#[test]
fn text_inputs_that_are_not_utf8_name_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("latin1.csv"), b"wavelength,caf\xe9\n400,0.5\n700,0.5\n").unwrap();
    refused(
        d,
        &[],
        &["eval", "--reference", "latin1.csv"],
        &["latin1.csv", "not UTF-8", "line 1, column 15"],
    );
    refused(d, &[], &["upsample", "--hex", "#808080", "--base", "latin1.csv"], &["latin1.csv", "not UTF-8"]);
    fs::write(d.join("s.toml"), b"[render]\nwidth = 8 # \xff\n").unwrap();
    refused(d, &[], &["render", "s.toml", "-o", "r.png"], &["s.toml", "not UTF-8", "line 2"]);
}

/// An uncompressed OpenEXR of one row with these linear RGB pixels.
fn exr_row(path: &Path, pixels: &[[f32; 3]]) {
    use exr::prelude::*;
    let pixels = pixels.to_vec();
    let layer = Layer::new(
        (pixels.len(), 1),
        LayerAttributes::named("rgb"),
        Encoding::UNCOMPRESSED,
        SpecificChannels::rgb(move |p: Vec2<usize>| {
            let [r, g, b] = pixels[p.x()];
            (r, g, b)
        }),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

/// The reflectance bands of each pixel of a spectral EXR, and its count of mapped pixels.
fn spectral_pixels(path: &Path) -> (Vec<Vec<f32>>, i32) {
    use exr::prelude::*;
    let image = read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    let bands: Vec<&FlatSamples> = layer
        .channel_data
        .list
        .iter()
        .filter(|c| c.name.to_string().starts_with("T."))
        .map(|c| &c.sample_data)
        .collect();
    let n = layer.size.area();
    let pixels = (0..n)
        .map(|i| {
            bands
                .iter()
                .map(|s| match s {
                    FlatSamples::F32(v) => v[i],
                    other => panic!("bands are f32, not {other:?}"),
                })
                .collect()
        })
        .collect();
    let count = match layer.attributes.other.get(&Text::from("tetraspecMappedPixels")) {
        Some(AttributeValue::I32(v)) => *v,
        other => panic!("tetraspecMappedPixels: {other:?}"),
    };
    (pixels, count)
}

#[test]
fn colours_no_reflectance_has_are_brought_onto_the_range_counted_and_reported_never_black() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An HDR highlight, a texel below black, an ordinary colour and a saturated one outside sRGB.
    exr_row(&d.join("hdr.exr"), &[[1e7, 1e7, 1e7], [-0.2, -0.1, -0.3], [0.4, 0.2, 0.1], [1.3, 0.1, 0.05]]);
    for (method, extra) in [("tetra", None), ("maxent", None), ("grid", Some("4")), ("sigmoid", Some("8"))] {
        let out = format!("{method}.exr");
        let mut args = vec!["convert", "hdr.exr", "-o", out.as_str(), "--method", method];
        if let Some(r) = extra {
            args.extend([if method == "grid" { "--grid-resolution" } else { "--sigmoid-resolution" }, r]);
        }
        let run = run(d, &[], &args);
        assert_eq!(run.status.code(), Some(0), "{}", describe(&args, &run));
        let stderr = String::from_utf8_lossy(&run.stderr);
        let (pixels, count) = spectral_pixels(&d.join(&out));
        // Tables clamp everything outside their cube; a direct method answers the saturated red
        // exactly (a reflectance has it) and maps only what no reflectance has.
        let expected = if extra.is_some() { 3 } else { 2 };
        assert_eq!(count, expected, "{method}");
        assert!(stderr.contains(&format!("note: {expected} of 4 pixels")), "{method}: {stderr}");
        // The highlight becomes the brightest reflectance (white), the negative texel black's.
        let mean = |p: &[f32]| p.iter().sum::<f32>() / p.len() as f32;
        assert!(mean(&pixels[0]) > 0.95, "{method}: highlight {:?}", &pixels[0][..4]);
        assert!(mean(&pixels[1]) < 0.05, "{method}: below black {:?}", &pixels[1][..4]);
        assert!(pixels.iter().flatten().all(|v| (0.0..=1.0).contains(v)), "{method}");
        // The saturated red keeps its hue: more reflectance at 650 nm than at 450 nm.
        assert!(pixels[3][54] > pixels[3][14] + 0.3, "{method}: {:?}", pixels[3]);
    }
    // upsample takes the same colour and says it was mapped rather than refusing it.
    let run = run(d, &[], &["upsample", "--rgb", "1e7,1e7,1e7", "--format", "csv"]);
    assert_eq!(run.status.code(), Some(0), "{}", describe(&["upsample"], &run));
    assert!(String::from_utf8_lossy(&run.stdout).contains("mapped"));
}

#[test]
fn an_illuminant_of_one_spectral_line_is_refused_for_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("spike.csv"), "wavelength,spike\n380,0\n550,0\n555,100\n560,0\n780,0\n").unwrap();
    fs::write(
        d.join("two.csv"),
        "wavelength,two\n380,0\n445,0\n450,50\n455,0\n600,0\n605,80\n610,0\n780,0\n",
    )
    .unwrap();
    for light in ["spike.csv", "two.csv"] {
        refused(
            d,
            &[],
            &["upsample", "--hex", "#808080", "--illuminant", light],
            &[light, "too few wavelengths"],
        );
    }
}

#[test]
fn the_renderer_warns_of_colours_no_reflectance_has_naming_the_material() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    exr_row(&d.join("hdr.exr"), &[[1e7, 1e7, 1e7], [0.4, 0.2, 0.1]]);
    let scene =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.toml"))
            .unwrap();
    let extra = "[materials.glowing]\ntype = \"diffuse\"\nrgb = [3.0, 0.1, 0.1]\n\n[materials.hdr]\ntype = \"diffuse\"\ntexture = \"hdr.exr\"\n\n[materials.";
    fs::write(d.join("s.toml"), scene.replacen("[materials.", extra, 1)).unwrap();
    let args = ["render", "s.toml", "-o", "r.png", "--resolution", "8x8", "--spp", "1"];
    let out = run(d, &[], &args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(&args, &out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let warnings: Vec<&str> =
        stderr.lines().filter(|l| l.starts_with("tetraspec: warning: s.toml: ")).collect();
    assert_eq!(warnings.len(), 2, "{stderr}");
    assert!(
        warnings.iter().any(|w| w.contains("material 'materials.glowing': rgb [3.0, 0.1, 0.1]")),
        "{stderr}"
    );
    assert!(
        warnings.iter().any(|w| w.contains("material 'materials.hdr': 1 of 2 texels of texture hdr.exr")),
        "{stderr}"
    );
    // The scenes of the project ask for nothing a reflectance cannot have.
    let cornell = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell-box.toml");
    let out = run(
        d,
        &[],
        &["render", cornell.to_str().unwrap(), "-o", "c.png", "--resolution", "8x8", "--spp", "1"],
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
}

#[test]
fn no_command_writes_over_its_own_input_even_with_force() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    exr_row(&d.join("a.exr"), &[[0.4, 0.2, 0.1]]);
    fs::write(d.join("c.csv"), "R,G,B\n0.1,0.2,0.3\n").unwrap();
    fs::write(d.join("base.csv"), "wavelength,a,b,c,d\n400,0.1,0.2,0.3,0.4\n700,0.5,0.6,0.7,0.8\n").unwrap();
    let before = fs::read(d.join("a.exr")).unwrap();
    let input = ["is an input of the command", "not even with --force"];
    refused(d, &[], &["convert", "a.exr", "-o", "./a.exr", "--force"], &input);
    assert_eq!(fs::read(d.join("a.exr")).unwrap(), before);
    refused(d, &[], &["upsample", "--input", "c.csv", "-o", "c.csv", "--force"], &input);
    refused(
        d,
        &[],
        &["upsample", "--hex", "#808080", "--base", "base.csv", "-o", "base.csv", "--force"],
        &input,
    );
    refused(
        d,
        &[],
        &["bake", "--resolution", "2", "--base", "base.csv", "-o", "base.csv", "--force"],
        &input,
    );
    assert!(fs::read_to_string(d.join("c.csv")).unwrap().starts_with("R,G,B"));
}
