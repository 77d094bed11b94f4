//! Image input and RGB image textures.
//!
//! [`read_rgba`] is the one reader of images for their colours, used by textures and by
//! `tetraspec convert`: PNG or JPEG (8 or 16 bits, grey or RGB, with or without alpha) taken as
//! sRGB-encoded and decoded with the sRGB transfer function (embedded gamma or ICC profiles are
//! not read); OpenEXR, the `R`, `G`, `B` (and `A` if present) channels of the first layer that
//! has them, taken as linear. The file's size and the header's pixel count are checked against
//! [`Limits`] before any pixel is allocated. A [`Texture`] is such an image's RGB, looked up
//! bilinearly with wrapping.

use std::io::Read;
use std::path::Path;

use exr::prelude::{ReadChannels, ReadLayers, ReadSpecificChannel};
use glam::Vec2;
use rayon::prelude::*;
use tetraspec::color::srgb_decode;
use tetraspec::input::Limits;

use crate::error::{Error, Result};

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
    let img = reader.decode().map_err(decoding)?;
    Ok((format, img))
}

/// An image read for its colours: linear RGB and straight alpha (1 where the file has none),
/// row-major from the top.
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
}

/// Reads a PNG, JPEG or OpenEXR image's linear RGB and alpha (see the module docs for what
/// each format is taken to hold), within `limits`. Refuses empty images and, naming the pixel,
/// non-finite values (possible in OpenEXR: they have no colour).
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
/// ```
pub fn read_rgba(path: &Path, limits: &Limits) -> tetraspec::Result<RgbaImage> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    let mut magic = [0_u8; 4];
    let (mut file, _) = tetraspec::input::open(path, limits)?;
    let is_exr = file.read_exact(&mut magic).is_ok() && magic == [0x76, 0x2f, 0x31, 0x01];
    drop(file);
    let image = if is_exr { read_exr(path, limits)? } else { read_png_or_jpeg(path, limits)? };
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

fn read_png_or_jpeg(path: &Path, limits: &Limits) -> tetraspec::Result<RgbaImage> {
    let (format, img) = decode_image_with(path, limits)?;
    if !matches!(format, image::ImageFormat::Png | image::ImageFormat::Jpeg) {
        return Err(tetraspec::Error::Input {
            path: path.to_path_buf(),
            message: format!("unsupported image format {format:?} (expected PNG, JPEG or OpenEXR)"),
        });
    }
    let (width, height) = (img.width() as usize, img.height() as usize);
    let alpha = img.color().has_alpha();
    let sixteen_bit = img.color().bytes_per_pixel() > img.color().channel_count();
    let linear = |v: f64| srgb_decode(v) as f32;
    let pixels: Vec<[f32; 4]> = if sixteen_bit {
        let buf = img.into_rgba16();
        buf.as_raw()
            .par_chunks_exact(4)
            .map(|p| {
                let c = |v: u16| f64::from(v) / 65535.0;
                [linear(c(p[0])), linear(c(p[1])), linear(c(p[2])), c(p[3]) as f32]
            })
            .collect()
    } else {
        let buf = img.into_rgba8();
        let table: Vec<f32> = (0..=255_u8).map(|v| linear(f64::from(v) / 255.0)).collect();
        buf.as_raw()
            .par_chunks_exact(4)
            .map(|p| {
                [table[p[0] as usize], table[p[1] as usize], table[p[2] as usize], f32::from(p[3]) / 255.0]
            })
            .collect()
    };
    Ok(RgbaImage { width, height, alpha, pixels })
}

fn read_exr(path: &Path, limits: &Limits) -> tetraspec::Result<RgbaImage> {
    let fail = |message: String| tetraspec::Error::Input { path: path.to_path_buf(), message };
    // The header's sizes, checked before the pixels are allocated.
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| fail(format!("cannot read the OpenEXR header: {e}")))?;
    for header in &meta.headers {
        let size = header.layer_size;
        limits.check_image(path, size.width() as u64, size.height() as u64)?;
    }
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
    Ok(RgbaImage { width, height, alpha: c.alpha, pixels: c.pixels })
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
    /// if any, is dropped).
    pub fn read(path: &Path) -> Result<Self> {
        let fail = |message: String| Error::Texture { path: path.display().to_string(), message };
        let img = Limits::from_env().and_then(|limits| read_rgba(path, &limits)).map_err(|e| match e {
            tetraspec::Error::Input { message, .. } => fail(message),
            other => other.into(),
        })?;
        let texels = img.pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
        Texture::new(img.width, img.height, texels).map_err(|_| fail("empty image".into()))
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
