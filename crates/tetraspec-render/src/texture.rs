//! Image input and RGB image textures.
//!
//! [`read_rgba`] is the one reader of images for their colours, used by textures and by
//! `tetraspec convert`: PNG or JPEG (8 or 16 bits, grey or RGB, with or without alpha) and
//! OpenEXR (the `R`, `G`, `B`, and `A` if present, channels of the first layer that has them).
//! The file's colour encoding ([`ColorEncoding`]: PNG `cICP`, `iCCP`, `sRGB`, `gAMA` and
//! `cHRM`; a JPEG's ICC profile; OpenEXR `chromaticities`, see [`encoding`]) says how the
//! values become linear RGB of a space, and the image is returned as that linear RGB with the
//! encoding. A file that says nothing is sRGB: sRGB-encoded for PNG and JPEG, linear for
//! OpenEXR. [`read_rgba_as`] reads the values as the caller says instead. The file's size and
//! the header's pixel count are checked against [`Limits`] before any pixel is allocated. A
//! [`Texture`] is such an image's RGB in a given space, looked up bilinearly with wrapping.

use std::io::Read;
use std::path::Path;

use exr::prelude::{ReadChannels, ReadLayers, ReadSpecificChannel};
use glam::Vec2;
use rayon::prelude::*;
use tetraspec::color::RgbSpace;
use tetraspec::input::Limits;

use crate::error::{Error, Result};

pub mod encoding;

pub use encoding::{ColorEncoding, Transfer};

/// A linear-RGB image.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    width: usize,
    height: usize,
    texels: Vec<[f32; 3]>,
}

/// Decodes the image file at `path` (any format the `image` crate reads here: PNG, JPEG,
/// OpenEXR) after checking, from its header, that it is a regular file within
/// [`Limits::file_bytes`] and has at most [`Limits::pixels`] pixels, so that a crafted header
/// cannot make the decoder allocate gigabytes. Returns the format found and the image.
pub fn decode_image(path: &Path) -> tetraspec::Result<(image::ImageFormat, image::DynamicImage)> {
    decode_image_with(path, &Limits::from_env()?)
}

/// [`decode_image`] within `limits` rather than the environment's.
pub fn decode_image_with(
    path: &Path,
    limits: &Limits,
) -> tetraspec::Result<(image::ImageFormat, image::DynamicImage)> {
    decode_with_profile(path, limits).map(|(format, img, _)| (format, img))
}

/// [`decode_image_with`], with the file's embedded ICC profile if it has one.
fn decode_with_profile(
    path: &Path,
    limits: &Limits,
) -> tetraspec::Result<(image::ImageFormat, image::DynamicImage, Option<Vec<u8>>)> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    let open = || -> tetraspec::Result<image::ImageReader<std::io::BufReader<std::fs::File>>> {
        let (file, _) = tetraspec::input::open(path, limits)?;
        let mut reader = image::ImageReader::new(std::io::BufReader::new(file))
            .with_guessed_format()
            .map_err(|e| fail(e.to_string()))?;
        // Content of no known format is taken for what its name says, to be named so.
        if reader.format().is_none()
            && let Ok(format) = image::ImageFormat::from_path(path)
        {
            reader.set_format(format);
        }
        Ok(reader)
    };
    let reader = open()?;
    let format = reader
        .format()
        .ok_or_else(|| fail("unsupported image format (expected PNG, JPEG or OpenEXR)".into()))?;
    let name = match format {
        image::ImageFormat::Png => "PNG",
        image::ImageFormat::Jpeg => "JPEG",
        image::ImageFormat::OpenExr => "OpenEXR",
        _ => format.extensions_str().first().copied().unwrap_or("its format"),
    };
    let decoding = |e: image::ImageError| fail(format!("cannot decode as {name}: {e}"));
    let (width, height) = reader.into_dimensions().map_err(decoding)?;
    limits.check_image(path, width.into(), height.into())?;
    let mut reader = open()?;
    // The decoder's own limit, as a second guard: four 32-bit channels a pixel, and as much again
    // for its working copies.
    let mut decoder_limits = image::Limits::default();
    decoder_limits.max_alloc = Some(limits.pixels.saturating_mul(32).max(1 << 26));
    reader.limits(decoder_limits);
    let mut decoder = reader.into_decoder().map_err(decoding)?;
    let icc = image::ImageDecoder::icc_profile(&mut decoder).map_err(decoding)?;
    let img = image::DynamicImage::from_decoder(decoder).map_err(decoding)?;
    Ok((format, img, icc))
}

/// An image read for its colours: linear RGB of `encoding.space` and straight alpha (1 where
/// the file has none), row-major from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RgbaImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Whether the file had an alpha channel.
    pub alpha: bool,
    /// Linear R, G, B and A per pixel.
    pub pixels: Vec<[f32; 4]>,
    /// How the file's values were read: the space of `pixels`, the transfer function they
    /// were decoded with and what said so.
    pub encoding: ColorEncoding,
    /// The encoding the file itself gives, where the caller's one replaced it and it differs
    /// ([`read_rgba_as`]): its description, or why it could not be read.
    pub overridden: Option<String>,
}

impl RgbaImage {
    /// Converts the pixels to linear RGB of `space` (a 3x3 matrix through XYZ, see
    /// [`RgbSpace::conversion_to`]); colours outside that space's gamut get components
    /// outside `[0, 1]`.
    pub fn convert_to(&mut self, space: RgbSpace) {
        if space == self.encoding.space {
            return;
        }
        let m = self.encoding.space.conversion_to(space);
        self.pixels.par_iter_mut().for_each(|p| {
            let rgb = m * glam::DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            p[..3].copy_from_slice(&rgb.as_vec3().to_array());
        });
        self.encoding.space = space;
    }
}

/// Reads a PNG, JPEG or OpenEXR image's linear RGB and alpha in the space its encoding says
/// (see the module docs), within `limits`. Refuses an encoding that is no supported one
/// (`unknown ICC profile '<name>'`, PQ, ...), empty images and, naming the pixel, non-finite
/// values (possible in OpenEXR: they have no colour).
///
/// ```
/// use tetraspec::input::Limits;
/// use tetraspec_render::texture::read_rgba;
///
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("two.png");
/// image::RgbImage::from_raw(2, 1, vec![255, 0, 0, 0, 0, 0]).unwrap().save(&path).unwrap();
/// let img = read_rgba(&path, &Limits::default()).unwrap();
/// assert_eq!((img.width, img.height, img.alpha), (2, 1, false));
/// assert_eq!(img.pixels[0], [1.0, 0.0, 0.0, 1.0]);
/// assert_eq!(img.encoding.source, "assumed");
/// ```
pub fn read_rgba(path: &Path, limits: &Limits) -> tetraspec::Result<RgbaImage> {
    read_rgba_as(path, limits, None)
}

/// [`read_rgba`], with the values read as linear RGB of `space` where it is given, whatever the
/// file says: decoded with the sRGB curve for PNG and JPEG, as they are for OpenEXR (as a file
/// that says nothing is read, in that space). The file's own encoding, where it differs or
/// cannot be read, is in [`RgbaImage::overridden`] (not where the file says nothing).
pub fn read_rgba_as(path: &Path, limits: &Limits, space: Option<RgbSpace>) -> tetraspec::Result<RgbaImage> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    let mut magic = [0_u8; 4];
    let (mut file, _) = tetraspec::input::open(path, limits)?;
    let is_exr = file.read_exact(&mut magic).is_ok() && magic == [0x76, 0x2f, 0x31, 0x01];
    drop(file);
    let mut raw = if is_exr { read_exr(path, limits)? } else { read_png_or_jpeg(path, limits)? };
    let mut overridden = None;
    if let Some(space) = space {
        let transfer = if is_exr { Transfer::Linear } else { Transfer::Srgb };
        let given = ColorEncoding { space, transfer, source: "given".into() };
        overridden = match &raw.encoding {
            Ok(t) if t.is_assumed() || (t.space, t.transfer) == (given.space, given.transfer) => None,
            Ok(t) => Some(t.to_string()),
            Err(e) => Some(e.clone()),
        };
        raw.encoding = Ok(given);
    }
    let encoding = std::mem::replace(&mut raw.encoding, Err(String::new())).map_err(&fail)?;
    let mut image = raw.decode(encoding);
    image.overridden = overridden;
    if image.width == 0 || image.height == 0 {
        return Err(fail("the image is empty".into()));
    }
    if let Some(k) = image.pixels.iter().position(|p| p.iter().any(|v| !v.is_finite())) {
        return Err(fail(format!(
            "pixel ({}, {}) has a non-finite value {:?}",
            k % image.width,
            k / image.width,
            image.pixels[k]
        )));
    }
    Ok(image)
}

/// An image's values as stored, before its transfer function, and its encoding as far as the
/// file says it (or why it cannot be used).
struct Raw {
    width: usize,
    height: usize,
    alpha: bool,
    values: RawValues,
    encoding: std::result::Result<ColorEncoding, String>,
}

/// RGBA values as stored: integers of 8 or 16 bits (full scale 1), or floats.
enum RawValues {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<[f32; 4]>),
}

impl Raw {
    /// The linear RGB and alpha of the values, decoded by `encoding`'s transfer function (the
    /// one place values become linear).
    fn decode(self, encoding: ColorEncoding) -> RgbaImage {
        let t = encoding.transfer;
        let linear = |v: f64| t.decode(v) as f32;
        let pixels: Vec<[f32; 4]> = match self.values {
            RawValues::U8(v) => {
                let table: Vec<f32> = (0..=255_u8).map(|v| linear(f64::from(v) / 255.0)).collect();
                v.par_chunks_exact(4)
                    .map(|p| {
                        let [r, g, b] = [p[0], p[1], p[2]].map(|c| table[c as usize]);
                        [r, g, b, f32::from(p[3]) / 255.0]
                    })
                    .collect()
            }
            RawValues::U16(v) => v
                .par_chunks_exact(4)
                .map(|p| {
                    let c = |v: u16| f64::from(v) / 65535.0;
                    [linear(c(p[0])), linear(c(p[1])), linear(c(p[2])), c(p[3]) as f32]
                })
                .collect(),
            RawValues::F32(v) if t == Transfer::Linear => v,
            RawValues::F32(v) => v
                .into_par_iter()
                .map(|p| [linear(p[0].into()), linear(p[1].into()), linear(p[2].into()), p[3]])
                .collect(),
        };
        RgbaImage {
            width: self.width,
            height: self.height,
            alpha: self.alpha,
            pixels,
            encoding,
            overridden: None,
        }
    }
}

/// The encoding a PNG file's header chunks give (read without its pixels).
fn png_header_encoding(
    path: &Path,
    limits: &Limits,
) -> tetraspec::Result<std::result::Result<ColorEncoding, String>> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    let (file, _) = tetraspec::input::open(path, limits)?;
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let reader = decoder.read_info().map_err(|e| fail(format!("cannot decode as PNG: {e}")))?;
    Ok(encoding::png_encoding(reader.info()))
}

fn read_png_or_jpeg(path: &Path, limits: &Limits) -> tetraspec::Result<Raw> {
    let (format, img, icc) = decode_with_profile(path, limits)?;
    let encoding = match format {
        image::ImageFormat::Png => png_header_encoding(path, limits)?,
        image::ImageFormat::Jpeg => match icc {
            Some(icc) => encoding::icc_encoding(&icc),
            None => Ok(ColorEncoding::assumed_srgb()),
        },
        _ => {
            return Err(tetraspec::Error::Input {
                path: path.to_path_buf(),
                message: format!("unsupported image format {format:?} (expected PNG, JPEG or OpenEXR)"),
            });
        }
    };
    let (width, height) = (img.width() as usize, img.height() as usize);
    let alpha = img.color().has_alpha();
    let sixteen_bit = img.color().bytes_per_pixel() > img.color().channel_count();
    let values = if sixteen_bit {
        RawValues::U16(img.into_rgba16().into_raw())
    } else {
        RawValues::U8(img.into_rgba8().into_raw())
    };
    Ok(Raw { width, height, alpha, values, encoding })
}

fn read_exr(path: &Path, limits: &Limits) -> tetraspec::Result<Raw> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    // The header's sizes, checked before the pixels are allocated.
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| fail(format!("cannot read the OpenEXR header: {e}")))?;
    for header in &meta.headers {
        let size = header.layer_size;
        limits.check_image(path, size.width() as u64, size.height() as u64)?;
    }
    // Chromaticities are an attribute of the whole file, shared by its layers.
    let encoding = encoding::exr_encoding(
        meta.headers.first().and_then(|h| h.shared_attributes.chromaticities.as_ref()),
    );
    struct Collected {
        width: usize,
        alpha: bool,
        pixels: Vec<[f32; 4]>,
    }
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .specific_channels()
        .required("R")
        .required("G")
        .required("B")
        .optional("A", 1.0_f32)
        .collect_pixels(
            |size, (_, _, _, a)| Collected {
                width: size.width(),
                alpha: a.is_some(),
                pixels: vec![[0.0; 4]; size.area()],
            },
            |c: &mut Collected, pos, (r, g, b, a): (f32, f32, f32, f32)| {
                c.pixels[pos.y() * c.width + pos.x()] = [r, g, b, a]
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| fail(format!("cannot read R, G, B channels from OpenEXR: {e}")))?;
    let layer = image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let c = layer.channel_data.pixels;
    Ok(Raw { width, height, alpha: c.alpha, values: RawValues::F32(c.pixels), encoding })
}

impl Texture {
    /// From linear RGB texels in rows from the top.
    pub fn new(width: usize, height: usize, texels: Vec<[f32; 3]>) -> Result<Self> {
        if width == 0 || height == 0 || texels.len() != width * height {
            return Err(Error::Texture {
                path: "<memory>".into(),
                message: "size does not match its texels".into(),
            });
        }
        Ok(Texture { width, height, texels })
    }

    /// Reads a texture through [`read_rgba`] within the environment's [`Limits`] (its alpha,
    /// if any, is dropped), as linear sRGB.
    pub fn read(path: &Path) -> Result<Self> {
        Texture::read_in(path, RgbSpace::Srgb, None).map(|(t, ..)| t)
    }

    /// Reads a texture through [`read_rgba_as`] (with `assume`, the space to read the file's
    /// values in whatever it says, if any) within the environment's [`Limits`], and converts
    /// its colours to linear RGB of `space`; returns it with how the file was read and the
    /// file's own encoding where `assume` replaced it ([`RgbaImage::overridden`]). Its alpha,
    /// if any, is dropped.
    pub fn read_in(
        path: &Path,
        space: RgbSpace,
        assume: Option<RgbSpace>,
    ) -> Result<(Self, ColorEncoding, Option<String>)> {
        let fail = |message: String| Error::Texture { path: path.display().to_string(), message };
        let mut img = Limits::from_env().and_then(|limits| read_rgba_as(path, &limits, assume)).map_err(
            |e| match e {
                tetraspec::Error::Input { message, .. } => fail(message),
                other => other.into(),
            },
        )?;
        let encoding = img.encoding.clone();
        img.convert_to(space);
        let texels = img.pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
        let texture = Texture::new(img.width, img.height, texels).map_err(|_| fail("empty image".into()))?;
        Ok((texture, encoding, img.overridden))
    }

    /// The linear RGB texels, row by row.
    pub fn texels(&self) -> &[[f32; 3]] {
        &self.texels
    }

    /// Width in texels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Bilinear lookup at `uv` (u right, v up, repeating; texel centres at half-integers).
    #[inline]
    pub fn lookup(&self, uv: Vec2) -> [f32; 3] {
        let x = uv.x.rem_euclid(1.0) * self.width as f32 - 0.5;
        let y = (1.0 - uv.y.rem_euclid(1.0)) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let wrap = |i: f32, n: usize| (i as isize).rem_euclid(n as isize) as usize;
        let (xa, xb) = (wrap(x0, self.width), wrap(x0 + 1.0, self.width));
        let (ya, yb) = (wrap(y0, self.height), wrap(y0 + 1.0, self.height));
        let t = |x: usize, y: usize| self.texels[y * self.width + x];
        let (a, b, c, d) = (t(xa, ya), t(xb, ya), t(xa, yb), t(xb, yb));
        std::array::from_fn(|k| {
            let top = a[k] + fx * (b[k] - a[k]);
            let bottom = c[k] + fx * (d[k] - c[k]);
            top + fy * (bottom - top)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two pixels of every test PNG: pure red and a mid grey, 8 bits.
    const PIXELS: [u8; 6] = [255, 0, 0, 128, 128, 128];

    /// A 2 x 1 RGB PNG of [`PIXELS`] whose header `chunks` sets up; `cicp` adds a cICP chunk
    /// (which the encoder has no setting for).
    fn png_with(
        dir: &Path,
        name: &str,
        chunks: impl FnOnce(&mut png::Info<'static>),
        cicp: Option<[u8; 4]>,
    ) -> std::path::PathBuf {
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

    /// What sets up a test PNG's header chunks.
    type Chunks = Box<dyn FnOnce(&mut png::Info<'static>)>;

    fn read(path: &Path) -> tetraspec::Result<RgbaImage> {
        read_rgba(path, &Limits::default())
    }

    fn chromaticities(space: RgbSpace) -> png::SourceChromaticities {
        let [r, g, b] = space.primaries();
        let w = space.white();
        let f = |c: tetraspec::color::Chromaticity| {
            (
                png::ScaledFloat::from_scaled((c.x * 1e5).round() as u32),
                png::ScaledFloat::from_scaled((c.y * 1e5).round() as u32),
            )
        };
        png::SourceChromaticities { white: f(w), red: f(r), green: f(g), blue: f(b) }
    }

    fn icc(profile: moxcms::ColorProfile) -> Vec<u8> {
        profile.encode().unwrap()
    }

    fn assert_close(got: [f32; 4], want: [f64; 3]) {
        for k in 0..3 {
            assert!((f64::from(got[k]) - want[k]).abs() < 1e-6, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn an_untagged_png_is_srgb() {
        let dir = tempfile::tempdir().unwrap();
        let img = read(&png_with(dir.path(), "a.png", |_| {}, None)).unwrap();
        assert_eq!(img.encoding, ColorEncoding::assumed_srgb());
        assert_close(img.pixels[1], [tetraspec::color::srgb_decode(128.0 / 255.0); 3]);
    }

    #[test]
    fn png_chunks_decide_the_encoding() {
        let dir = tempfile::tempdir().unwrap();
        let grey = 128.0 / 255.0_f64;
        fn gamma(g: u32) -> Option<png::ScaledFloat> {
            Some(png::ScaledFloat::from_scaled(g))
        }
        // A file name, its chunks, its cICP and what it decodes as: space, transfer, source.
        type Case = (&'static str, Chunks, Option<[u8; 4]>, RgbSpace, Transfer, &'static str);
        let cases: Vec<Case> = vec![
            (
                "srgb.png",
                Box::new(|i| i.srgb = Some(png::SrgbRenderingIntent::Perceptual)),
                None,
                RgbSpace::Srgb,
                Transfer::Srgb,
                "PNG sRGB chunk",
            ),
            (
                "linear2020.png",
                Box::new(|i| {
                    i.source_gamma = gamma(100_000);
                    i.source_chromaticities = Some(chromaticities(RgbSpace::Rec2020));
                }),
                None,
                RgbSpace::Rec2020,
                Transfer::Linear,
                "PNG gAMA 1.00000 and cHRM",
            ),
            (
                "gama22.png",
                Box::new(|i| i.source_gamma = gamma(45_455)),
                None,
                RgbSpace::Srgb,
                Transfer::Srgb,
                "PNG gAMA 0.45455",
            ),
            (
                "gama2.png",
                Box::new(|i| i.source_gamma = gamma(50_000)),
                None,
                RgbSpace::Srgb,
                Transfer::Gamma(2.0),
                "PNG gAMA 0.50000",
            ),
            (
                "adobe.png",
                Box::new(|i| {
                    i.source_gamma = gamma(45_471);
                    i.source_chromaticities = Some(chromaticities(RgbSpace::AdobeRgb));
                }),
                None,
                RgbSpace::AdobeRgb,
                Transfer::Gamma(1e5 / 45_471.0),
                "PNG gAMA 0.45471 and cHRM",
            ),
            (
                "cicp.png",
                Box::new(|_| {}),
                Some([12, 13, 0, 1]),
                RgbSpace::DisplayP3,
                Transfer::Srgb,
                "PNG cICP 12/13/0/1",
            ),
            (
                "iccp.png",
                Box::new(|i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_display_p3()).into())),
                None,
                RgbSpace::DisplayP3,
                Transfer::Srgb,
                "ICC profile 'Display P3'",
            ),
            // cICP goes before an ICC profile, which goes before gAMA and cHRM.
            (
                "cicp-and-iccp.png",
                Box::new(|i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_display_p3()).into())),
                Some([9, 8, 0, 1]),
                RgbSpace::Rec2020,
                Transfer::Linear,
                "PNG cICP 9/8/0/1",
            ),
            (
                "iccp-and-gama.png",
                Box::new(|i| {
                    i.icc_profile = Some(icc(moxcms::ColorProfile::new_bt2020()).into());
                    i.source_gamma = gamma(100_000);
                    i.source_chromaticities = Some(chromaticities(RgbSpace::Srgb));
                }),
                None,
                RgbSpace::Rec2020,
                Transfer::Rec709,
                "ICC profile 'Rec.2020'",
            ),
        ];
        for (name, chunks, cicp, space, transfer, source) in cases {
            let img = read(&png_with(dir.path(), name, chunks, cicp)).unwrap();
            assert_eq!(
                (img.encoding.space, img.encoding.transfer, img.encoding.source.as_str()),
                (space, transfer, source),
                "{name}"
            );
            assert_close(img.pixels[0], [1.0, 0.0, 0.0]);
            assert_close(img.pixels[1], [transfer.decode(grey); 3]);
        }
    }

    #[test]
    fn unsupported_png_encodings_are_refused_with_the_file_and_why() {
        let dir = tempfile::tempdir().unwrap();
        let cases: Vec<(&str, Chunks, Option<[u8; 4]>, &str)> = vec![
            ("pq.png", Box::new(|_| {}), Some([9, 16, 0, 1]), "PNG cICP 9/16/0/1: PQ"),
            (
                "prophoto.png",
                Box::new(|i| i.icc_profile = Some(icc(moxcms::ColorProfile::new_pro_photo_rgb()).into())),
                None,
                "unknown ICC profile 'ProPhoto RGB'",
            ),
            (
                "dci.png",
                Box::new(|i| {
                    let mut c = chromaticities(RgbSpace::DisplayP3);
                    c.white = (png::ScaledFloat::from_scaled(31_400), png::ScaledFloat::from_scaled(35_100));
                    i.source_chromaticities = Some(c);
                }),
                None,
                "PNG cHRM chromaticities red (0.6800, 0.3200), green (0.2650, 0.6900), blue (0.1500, 0.0600), white (0.3140, 0.3510) are none",
            ),
        ];
        for (name, chunks, cicp, why) in cases {
            let path = png_with(dir.path(), name, chunks, cicp);
            let e = read(&path).unwrap_err();
            let tetraspec::Error::Input { path: p, message } = &e else { panic!("{e}") };
            assert_eq!(p, &path);
            assert!(
                message.starts_with(why) && message.contains("--space") && !message.contains('\n'),
                "{message}"
            );
            // Given a space, the file is read in it, and what it said is kept for a warning.
            let img = read_rgba_as(&path, &Limits::default(), Some(RgbSpace::Rec2020)).unwrap();
            assert_eq!(
                (img.encoding.space, img.encoding.transfer, img.encoding.source.as_str()),
                (RgbSpace::Rec2020, Transfer::Srgb, "given")
            );
            assert_eq!(img.overridden.as_deref(), Some(message.as_str()));
        }
    }

    #[test]
    fn a_given_space_overrides_what_the_file_says() {
        let dir = tempfile::tempdir().unwrap();
        let path = png_with(dir.path(), "p3.png", |_| {}, Some([12, 13, 0, 1]));
        let img = read_rgba_as(&path, &Limits::default(), Some(RgbSpace::Srgb)).unwrap();
        assert_eq!(img.encoding.space, RgbSpace::Srgb);
        assert_eq!(img.overridden.as_deref(), Some("display-p3, sRGB curve (PNG cICP 12/13/0/1)"));
        // The same space as the file's: nothing overridden. An untagged file: nothing either.
        let img = read_rgba_as(&path, &Limits::default(), Some(RgbSpace::DisplayP3)).unwrap();
        assert_eq!(img.overridden, None);
        let untagged = png_with(dir.path(), "plain.png", |_| {}, None);
        assert_eq!(
            read_rgba_as(&untagged, &Limits::default(), Some(RgbSpace::Rec2020)).unwrap().overridden,
            None
        );
    }

    #[test]
    fn display_p3_red_converts_to_a_colour_outside_srgb() {
        let dir = tempfile::tempdir().unwrap();
        let mut img = read(&png_with(dir.path(), "p3.png", |_| {}, Some([12, 13, 0, 1]))).unwrap();
        img.convert_to(RgbSpace::Srgb);
        assert_eq!(img.encoding.space, RgbSpace::Srgb);
        let [r, g, b, a] = img.pixels[0];
        // P3 red is (1.2249, -0.0421, -0.0196) in linear sRGB.
        assert!(
            (r - 1.2249).abs() < 1e-3 && (g + 0.0421).abs() < 1e-3 && (b + 0.0196).abs() < 1e-3,
            "{:?}",
            img.pixels[0]
        );
        assert_eq!(a, 1.0);
        // Grey stays grey.
        let grey = img.pixels[1];
        assert!((grey[0] - grey[1]).abs() < 1e-6 && (grey[1] - grey[2]).abs() < 1e-6, "{grey:?}");
    }

    #[test]
    fn a_jpeg_icc_profile_decides_its_encoding() {
        use image::ImageEncoder;
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, profile: Option<moxcms::ColorProfile>| {
            let path = dir.path().join(name);
            let mut bytes = Vec::new();
            let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 100);
            if let Some(p) = profile {
                encoder.set_icc_profile(icc(p)).unwrap();
            }
            let rgb: Vec<u8> = [255, 0, 0].repeat(64);
            encoder.write_image(&rgb, 8, 8, image::ExtendedColorType::Rgb8).unwrap();
            std::fs::write(&path, bytes).unwrap();
            path
        };
        let img = read(&write("adobe.jpg", Some(moxcms::ColorProfile::new_adobe_rgb()))).unwrap();
        assert_eq!(
            (img.encoding.space, img.encoding.transfer),
            (RgbSpace::AdobeRgb, Transfer::Gamma(2.19921875))
        );
        assert_eq!(img.encoding.source, "ICC profile 'Adobe RGB 1998'");
        assert_eq!(read(&write("plain.jpg", None)).unwrap().encoding, ColorEncoding::assumed_srgb());
        let e = read(&write("pro.jpg", Some(moxcms::ColorProfile::new_pro_photo_rgb()))).unwrap_err();
        assert!(e.to_string().contains("pro.jpg: unknown ICC profile 'ProPhoto RGB'"), "{e}");
    }

    #[test]
    fn exr_chromaticities_decide_the_space() {
        use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, xy: Option<[[f32; 2]; 4]>| {
            let path = dir.path().join(name);
            let channels = SpecificChannels::rgb(|_: Vec2<usize>| (0.5_f32, 0.25_f32, 0.125_f32));
            let mut image = Image::from_channels((2, 2), channels);
            image.attributes.chromaticities = xy.map(|c| exr::meta::attribute::Chromaticities {
                red: Vec2(c[0][0], c[0][1]),
                green: Vec2(c[1][0], c[1][1]),
                blue: Vec2(c[2][0], c[2][1]),
                white: Vec2(c[3][0], c[3][1]),
            });
            image.write().to_file(&path).unwrap();
            path
        };
        let ap1 = [[0.713, 0.293], [0.165, 0.830], [0.128, 0.044], [0.32168, 0.33767]];
        let img = read(&write("ap1.exr", Some(ap1))).unwrap();
        assert_eq!((img.encoding.space, img.encoding.transfer), (RgbSpace::AcesCg, Transfer::Linear));
        assert_eq!(img.encoding.source, "EXR chromaticities");
        assert_eq!(img.pixels[0], [0.5, 0.25, 0.125, 1.0]);
        let img = read(&write("none.exr", None)).unwrap();
        assert_eq!((img.encoding.space, img.encoding.transfer), (RgbSpace::Srgb, Transfer::Linear));
        assert!(img.encoding.is_assumed());
        let ap0 = [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.077], [0.32168, 0.33767]];
        let e = read(&write("ap0.exr", Some(ap0))).unwrap_err().to_string();
        assert!(e.contains("ap0.exr: EXR chromaticities") && e.contains("ACES2065-1"), "{e}");
        let img =
            read_rgba_as(&write("ap0-given.exr", Some(ap0)), &Limits::default(), Some(RgbSpace::AcesCg))
                .unwrap();
        assert_eq!((img.encoding.space, img.encoding.transfer), (RgbSpace::AcesCg, Transfer::Linear));
    }

    #[test]
    fn a_texture_is_read_into_the_space_asked_for() {
        let dir = tempfile::tempdir().unwrap();
        let path = png_with(dir.path(), "p3.png", |_| {}, Some([12, 13, 0, 1]));
        let (t, encoding, overridden) = Texture::read_in(&path, RgbSpace::DisplayP3, None).unwrap();
        assert_eq!((encoding.space, overridden), (RgbSpace::DisplayP3, None));
        assert_eq!(t.texels()[0], [1.0, 0.0, 0.0]);
        let (t, ..) = Texture::read_in(&path, RgbSpace::Srgb, None).unwrap();
        assert!(t.texels()[0][0] > 1.2 && t.texels()[0][1] < 0.0, "{:?}", t.texels()[0]);
        let (t, encoding, overridden) =
            Texture::read_in(&path, RgbSpace::Srgb, Some(RgbSpace::Srgb)).unwrap();
        assert_eq!(t.texels()[0], [1.0, 0.0, 0.0]);
        assert_eq!(encoding.source, "given");
        assert!(overridden.unwrap().contains("cICP"));
    }

    #[test]
    fn bilinear_lookup_hits_texel_centres_and_blends_between() {
        let t = Texture::new(2, 1, vec![[0.0, 0.0, 0.0], [1.0, 0.5, 0.25]]).unwrap();
        assert_eq!(t.lookup(Vec2::new(0.25, 0.5)), [0.0, 0.0, 0.0]);
        assert_eq!(t.lookup(Vec2::new(0.75, 0.5)), [1.0, 0.5, 0.25]);
        let mid = t.lookup(Vec2::new(0.5, 0.5));
        assert!((mid[0] - 0.5).abs() < 1e-6);
        // Wraps around.
        assert_eq!(t.lookup(Vec2::new(1.25, 0.5)), t.lookup(Vec2::new(0.25, 0.5)));
        assert!(Texture::new(2, 2, vec![[0.0; 3]]).is_err());
    }
}
