//! RGB image textures: decoded to linear RGB once, looked up bilinearly with wrapping.

use std::path::Path;

use glam::Vec2;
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

    /// Reads a PNG or JPEG (sRGB-encoded: decoded to linear) or OpenEXR (linear) image.
    pub fn read(path: &Path) -> Result<Self> {
        let fail = |message: String| Error::Texture { path: path.display().to_string(), message };
        let (_, img) = decode_image(path).map_err(|e| match e {
            tetraspec::Error::Input { message, .. } => fail(message),
            other => other.into(),
        })?;
        let linear = matches!(img.color(), image::ColorType::Rgb32F | image::ColorType::Rgba32F);
        let rgb = img.to_rgb32f();
        let (w, h) = (rgb.width() as usize, rgb.height() as usize);
        let texels = rgb
            .pixels()
            .map(|p| {
                let c = [p.0[0], p.0[1], p.0[2]];
                if linear { c } else { c.map(|v| srgb_decode(f64::from(v)) as f32) }
            })
            .collect::<Vec<_>>();
        if texels.iter().flatten().any(|v| !v.is_finite()) {
            return Err(fail("holds a value that is not a finite number".into()));
        }
        Texture::new(w, h, texels).map_err(|_| fail("empty image".into()))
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
