//! `tetraspec convert` reads each input in the colour encoding its file gives: PNG cICP, iCCP,
//! sRGB, gAMA and cHRM, a JPEG's ICC profile, OpenEXR chromaticities; `--space` overrides;
//! what cannot be read is refused with the file's name. The header says how it was read.

mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use common::{assert_bad_input, ok_in as ok, tetraspec_in as run};

/// The two pixels of every test PNG: pure red and a mid grey.
const PIXELS: [u8; 6] = [255, 0, 0, 128, 128, 128];

/// A 2 x 1 RGB PNG of [`PIXELS`] whose header `chunks` sets up, with a cICP chunk if given.
fn png_with(
    dir: &Path,
    name: &str,
    chunks: impl FnOnce(&mut png::Info<'static>),
    cicp: Option<[u8; 4]>,
) -> PathBuf {
    let path = dir.join(name);
    let mut info = png::Info::with_size(2, 1);
    info.color_type = png::ColorType::Rgb;
    info.bit_depth = png::BitDepth::Eight;
    chunks(&mut info);
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut writer = png::Encoder::with_info(file, info).unwrap().write_header().unwrap();
    if let Some(c) = cicp {
        writer.write_chunk(png::chunk::ChunkType(*b"cICP"), &c).unwrap();
    }
    writer.write_image_data(&PIXELS).unwrap();
    writer.finish().unwrap();
    path
}

fn icc(profile: moxcms::ColorProfile) -> std::borrow::Cow<'static, [u8]> {
    profile.encode().unwrap().into()
}

/// An output's text attributes, its chromaticities (red x, y, ..., white x, y) and its channels
/// by name.
struct Output_ {
    text: HashMap<String, String>,
    chromaticities: Option<[f32; 8]>,
    channels: HashMap<String, Vec<f32>>,
}

fn read(path: &Path) -> Output_ {
    let meta = exr::meta::MetaData::read_from_file(path, false).unwrap();
    let header = &meta.headers[0];
    let text = header
        .own_attributes
        .other
        .iter()
        .filter_map(|(k, v)| match v {
            exr::meta::attribute::AttributeValue::Text(t) => Some((k.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    let chromaticities = header
        .shared_attributes
        .chromaticities
        .map(|c| [c.red.0, c.red.1, c.green.0, c.green.1, c.blue.0, c.blue.1, c.white.0, c.white.1]);
    let image = common::read_exr(path);
    let channels = image
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
        .collect();
    Output_ { text, chromaticities, channels }
}

impl Output_ {
    fn rgb(&self, pixel: usize) -> [f32; 3] {
        ["R", "G", "B"].map(|c| self.channels[c][pixel])
    }

    fn bands(&self) -> Vec<Vec<f32>> {
        let mut names: Vec<&String> = self.channels.keys().filter(|n| n.starts_with("T.")).collect();
        names.sort();
        names.into_iter().map(|n| self.channels[n].clone()).collect()
    }
}

fn srgb_decode(v: f64) -> f64 {
    if v <= 0.04045 { v / 12.92 } else { ((v + 0.055) / 1.055).powf(2.4) }
}

#[test]
fn a_display_p3_tagged_png_is_read_as_display_p3_and_the_same_bytes_untagged_as_srgb() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_with(d, "plain.png", |_| {}, None);
    png_with(d, "icc.png", |i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_display_p3())), None);
    png_with(d, "cicp.png", |_| {}, Some([12, 13, 0, 1]));
    for name in ["plain", "icc", "cicp"] {
        ok(d, &["convert", &format!("{name}.png"), "-o", &format!("{name}.exr")]);
    }
    let (plain, tagged, cicp) =
        (read(&d.join("plain.exr")), read(&d.join("icc.exr")), read(&d.join("cicp.exr")));
    assert_eq!(plain.text["tetraspecInputEncoding"], "srgb, sRGB curve (assumed)");
    assert_eq!(plain.text["tetraspecRgbSpace"], "srgb");
    assert_eq!(tagged.text["tetraspecInputEncoding"], "display-p3, sRGB curve (ICC profile 'Display P3')");
    assert_eq!(cicp.text["tetraspecInputEncoding"], "display-p3, sRGB curve (PNG cICP 12/13/0/1)");
    // A direct method works in the image's own space: the preview is its linear RGB, tagged so.
    assert_eq!(tagged.text["tetraspecRgbSpace"], "display-p3");
    assert_eq!(tagged.rgb(0), [1.0, 0.0, 0.0]);
    assert_eq!(plain.rgb(0), [1.0, 0.0, 0.0]);
    let p3 = [0.68, 0.32, 0.265, 0.69, 0.15, 0.06, 0.3127, 0.329];
    assert_eq!(tagged.chromaticities, Some(p3));
    assert_eq!(cicp.bands(), tagged.bands());
    // P3 red is another colour than sRGB red: other spectra. Grey is the same grey.
    let (a, b) = (plain.bands(), tagged.bands());
    assert!(a.iter().zip(&b).any(|(x, y)| (x[0] - y[0]).abs() > 1e-3), "red has the same spectrum");
    assert!(a.iter().zip(&b).all(|(x, y)| (x[1] - y[1]).abs() < 1e-4), "grey differs");
}

#[test]
fn a_table_in_srgb_gets_display_p3_red_as_a_colour_outside_its_cube() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_with(d, "p3.png", |_| {}, Some([12, 13, 0, 1]));
    let out = ok(d, &["convert", "p3.png", "-o", "p3.exr", "--method", "grid"]);
    let got = read(&d.join("p3.exr"));
    assert_eq!(got.text["tetraspecRgbSpace"], "srgb");
    let [r, g, b] = got.rgb(0);
    // P3 red in linear sRGB.
    assert!(
        (r - 1.2249).abs() < 1e-3 && (g + 0.0421).abs() < 1e-3 && (b + 0.0196).abs() < 1e-3,
        "{r} {g} {b}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1 of 2 pixels") && err.contains("clamped to the table's cube"), "{err}");
}

#[test]
fn space_overrides_what_the_file_says_with_a_note() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_with(d, "plain.png", |_| {}, None);
    png_with(d, "p3.png", |i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_display_p3())), None);
    ok(d, &["convert", "plain.png", "-o", "plain.exr"]);
    let out = ok(d, &["convert", "p3.png", "-o", "given.exr", "--space", "srgb"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim(),
        "tetraspec: note: read as srgb (--space), not as the file says: display-p3, sRGB curve (ICC profile 'Display P3')"
    );
    let (plain, given) = (read(&d.join("plain.exr")), read(&d.join("given.exr")));
    assert_eq!(given.text["tetraspecInputEncoding"], "srgb, sRGB curve (given)");
    assert_eq!(given.bands(), plain.bands());
    // An untagged file read as another space: no note of an override (Rec.2020 red is outside
    // the base's hull, which a note says), the values taken in that space.
    let out = ok(d, &["convert", "plain.png", "-o", "as2020.exr", "--space", "rec2020"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("--space") && err.contains("unit cube of rec2020"), "{err}");
    let as2020 = read(&d.join("as2020.exr"));
    assert_eq!(as2020.text["tetraspecRgbSpace"], "rec2020");
    assert_eq!(as2020.rgb(1), [srgb_decode(128.0 / 255.0) as f32; 3]);
}

#[test]
fn unsupported_encodings_are_refused_unless_space_says_how_to_read_them() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_with(d, "pro.png", |i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_pro_photo_rgb())), None);
    png_with(d, "pq.png", |_| {}, Some([9, 16, 0, 1]));
    let args = ["convert", "pro.png", "-o", "pro.exr"];
    assert_bad_input(
        &args,
        &run(d, &args),
        &["tetraspec: error: pro.png: unknown ICC profile 'ProPhoto RGB'", "--space"],
    );
    let args = ["convert", "pq.png", "-o", "pq.exr"];
    assert_bad_input(
        &args,
        &run(d, &args),
        &["tetraspec: error: pq.png: PNG cICP 9/16/0/1: PQ (HDR) values are not supported"],
    );
    assert!(!d.join("pro.exr").exists() && !d.join("pq.exr").exists());
    let out = ok(d, &["convert", "pro.png", "-o", "pro.exr", "--space", "adobe-rgb"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("read as adobe-rgb (--space), not as the file says: unknown ICC profile 'ProPhoto RGB'"),
        "{err}"
    );
    assert_eq!(read(&d.join("pro.exr")).text["tetraspecInputEncoding"], "adobe-rgb, sRGB curve (given)");
}

#[test]
fn png_gamma_and_chromaticities_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let c = |x: f64, y: f64| {
        (png::ScaledFloat::from_scaled((x * 1e5) as u32), png::ScaledFloat::from_scaled((y * 1e5) as u32))
    };
    png_with(
        d,
        "linear2020.png",
        |i| {
            i.source_gamma = Some(png::ScaledFloat::from_scaled(100_000));
            i.source_chromaticities = Some(png::SourceChromaticities {
                white: c(0.3127, 0.329),
                red: c(0.708, 0.292),
                green: c(0.17, 0.797),
                blue: c(0.131, 0.046),
            });
        },
        None,
    );
    png_with(d, "srgb.png", |i| i.srgb = Some(png::SrgbRenderingIntent::Perceptual), None);
    ok(d, &["convert", "linear2020.png", "-o", "linear2020.exr"]);
    ok(d, &["convert", "srgb.png", "-o", "srgb.exr"]);
    let got = read(&d.join("linear2020.exr"));
    assert_eq!(got.text["tetraspecInputEncoding"], "rec2020, linear (PNG gAMA 1.00000 and cHRM)");
    assert_eq!(got.rgb(1), [(128.0 / 255.0_f64) as f32; 3]);
    let got = read(&d.join("srgb.exr"));
    assert_eq!(got.text["tetraspecInputEncoding"], "srgb, sRGB curve (PNG sRGB chunk)");
}

#[test]
fn a_jpeg_icc_profile_and_exr_chromaticities_are_read() {
    use image::ImageEncoder;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut bytes = Vec::new();
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 100);
    encoder.set_icc_profile(moxcms::ColorProfile::new_adobe_rgb().encode().unwrap()).unwrap();
    encoder.write_image(&[120, 60, 30].repeat(64), 8, 8, image::ExtendedColorType::Rgb8).unwrap();
    std::fs::write(d.join("adobe.jpg"), bytes).unwrap();
    ok(d, &["convert", "adobe.jpg", "-o", "adobe.exr"]);
    let got = read(&d.join("adobe.exr"));
    assert_eq!(got.text["tetraspecInputEncoding"], "adobe-rgb, gamma 2.1992 (ICC profile 'Adobe RGB 1998')");
    assert_eq!(got.text["tetraspecRgbSpace"], "adobe-rgb");

    use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
    let channels = SpecificChannels::rgb(|_: Vec2<usize>| (0.5_f32, 0.25_f32, 0.125_f32));
    let mut image = Image::from_channels((2, 2), channels);
    image.attributes.chromaticities = Some(exr::meta::attribute::Chromaticities {
        red: Vec2(0.708, 0.292),
        green: Vec2(0.170, 0.797),
        blue: Vec2(0.131, 0.046),
        white: Vec2(0.3127, 0.3290),
    });
    image.write().to_file(d.join("2020.exr")).unwrap();
    ok(d, &["convert", "2020.exr", "-o", "out.exr"]);
    let got = read(&d.join("out.exr"));
    assert_eq!(got.text["tetraspecInputEncoding"], "rec2020, linear (EXR chromaticities)");
    assert_eq!(got.text["tetraspecRgbSpace"], "rec2020");
    assert_eq!(got.rgb(3), [0.5, 0.25, 0.125]);
}

#[test]
fn each_input_of_a_batch_is_read_in_its_own_encoding() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    png_with(d, "a.png", |_| {}, None);
    png_with(d, "b.png", |_| {}, Some([9, 13, 0, 1]));
    std::fs::create_dir(d.join("out")).unwrap();
    ok(d, &["convert", "a.png", "b.png", "--output-dir", "out"]);
    let (a, b) = (read(&d.join("out/a.exr")), read(&d.join("out/b.exr")));
    assert_eq!(a.text["tetraspecInputEncoding"], "srgb, sRGB curve (assumed)");
    assert_eq!(a.text["tetraspecRgbSpace"], "srgb");
    assert_eq!(b.text["tetraspecInputEncoding"], "rec2020, sRGB curve (PNG cICP 9/13/0/1)");
    assert_eq!(b.text["tetraspecRgbSpace"], "rec2020");
}

#[test]
fn help_says_how_space_and_the_file_decide() {
    let out = ok(Path::new("."), &["convert", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("whatever colour encoding the file gives") && help.contains("cICP"), "{help}");
}
