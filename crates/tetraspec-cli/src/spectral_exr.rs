//! Spectral OpenEXR images of reflectances, in the layout of Fichet, Pacanowski and Wilkie.
//!
//! # The layout
//!
//! A. Fichet, R. Pacanowski, A. Wilkie, "An OpenEXR Layout for Spectral Images", Journal of
//! Computer Graphics Techniques 10(3), 2021 (<https://jcgt.org/published/0010/03/01/>), and
//! its reference code, `afichet/spectral-exr` (`lib/EXRBiSpectralImage.cpp`:
//! `getReflectiveChannelName`, `channelType`, `save`), which this module follows:
//!
//! - one single-part scan-line image; each spectral band is a `FLOAT` channel whose name says
//!   what it holds and at which wavelength;
//! - a *reflective* (non-emissive, non-polarised) band is named `T.` followed by the wavelength
//!   and its unit, the wavelength written as C++'s `std::to_string(double)` writes it (six
//!   decimals) with the decimal point replaced by a comma, since a dot separates layers in
//!   OpenEXR channel names: 550 nm is `T.550,000000nm`, 400.5 nm is `T.400,500000nm`. Readers
//!   accept the grammar `^T\.(\d*,?\d*([Ee][+-]?\d+)?)(Y|Z|E|P|T|G|M|k|h|da|d|c|m|u|n|p)?(m|Hz)$`,
//!   which [`parse_reflective_channel_name`] implements;
//! - a texture's reflectance is written as reflective bands; a render's radiance as emissive
//!   bands of the unpolarised Stokes component, `S0.` then the same wavelength form
//!   (`S0.550,000000nm`), with the `emissiveUnits` attribute ([`Layout::emissive`]); the other
//!   Stokes components (`S1.` ... `S3.`) are never written;
//! - the header carries the string attribute `spectralLayoutVersion` = `"1.0"`
//!   ([`LAYOUT_VERSION_ATTRIBUTE`], [`LAYOUT_VERSION`]), as the reference `save` writes it and
//!   its reader checks it;
//! - the reference writer also stores an RGB rendition in channels `R`, `G`, `B`, which
//!   viewers that know nothing of spectra show. Here those are the *input's* linear RGB (not a
//!   re-rendering of the spectra), tagged with the standard OpenEXR `chromaticities` attribute
//!   of the working space, and `A` (straight, not premultiplied) when the input had alpha.
//!
//! Files also carry `software` = `tetraspec <version>`. Samples are `FLOAT`, or `HALF` when
//! the [`Encoding`] asks; the compression is any the `exr` crate writes ([`COMPRESSIONS`]),
//! ZIP by default: lossless, 16 scan lines per block while such a block stays under 8 MiB of
//! samples, single lines otherwise. ZIP blocks are compressed here, as OpenEXR's ZIP
//! compressor does but at a fast deflate level (`zip_chunk`); the others by the `exr` crate.
//!
//! # Bounded memory
//!
//! [`write`] never holds the whole spectral image. It goes through the `exr` crate's block API
//! (`exr::block::write`: headers first, then compressed chunks pushed one by one, the offset
//! table patched at the end; the high-level `exr::image` writers need every channel's samples
//! in memory, or a fixed tuple of channels). The image is produced in strips of whole blocks,
//! each strip at most [`STRIP_BUDGET_BYTES`] of samples (or one block, if a single block is
//! larger): the caller fills one strip, the strip's blocks are laid out and compressed in
//! parallel, written in order, and the strip buffer is reused for the next. Peak memory is
//! about twice the strip budget (the strip's samples, and its compressed blocks until they are
//! written) plus a few copies of one uncompressed block per worker thread (a ZIP block at most
//! 8 MiB unless a single scan line is larger; a block of the other compressions is 32 lines at
//! most), whatever the image's height; plus the caller's input image.
//!
//! The same writer writes a render's plain RGB OpenEXR (a [`Layout`] without bands), and a
//! part of an image (a render's tile) with the whole image as its display window and the part
//! as its data window ([`Window`]). The header's attributes are written in the order of their
//! names, so that an image is always the same bytes.
//!
//! [`read`] loads a whole image into memory: for `tetraspec merge`, tests and inspection.

use std::io::{Seek, Write};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use anyhow::{Result, anyhow, bail};
use exr::block::BlockIndex;
use exr::block::UncompressedBlock;
use exr::block::chunk::{Chunk, CompressedBlock, CompressedScanLineBlock};
use exr::block::writer::ChunksWriter;
use exr::math::Vec2;
use exr::meta::BlockDescription;
use exr::meta::attribute::{AttributeValue, ChannelDescription, Chromaticities, LineOrder, SampleType, Text};
use exr::meta::header::Header;
use exr::prelude::{Compression, FlatSamples, ReadChannels, ReadLayers, SmallVec, f16};
use rayon::prelude::*;
use tetraspec::color::RgbSpace;

use crate::output::{WriteFailure, write_file_atomically};

/// The header attribute that marks a spectral image of this layout.
pub const LAYOUT_VERSION_ATTRIBUTE: &str = "spectralLayoutVersion";
/// The layout version written (the only one published).
pub const LAYOUT_VERSION: &str = "1.0";
/// The most bytes of samples one strip holds (unless a single block is larger).
pub const STRIP_BUDGET_BYTES: usize = 32 << 20;
/// Blocks of 16 scan lines are used while one stays under this many bytes of samples.
const BLOCK_BUDGET_BYTES: usize = 8 << 20;

/// The name of the reflective channel at `wavelength_nm`: `T.550,000000nm` for 550 nm.
pub fn reflective_channel_name(wavelength_nm: f64) -> String {
    format!("T.{}nm", format!("{wavelength_nm:.6}").replace('.', ","))
}

/// The name of the emissive (unpolarised, Stokes S0) channel at `wavelength_nm`:
/// `S0.550,000000nm` for 550 nm.
pub fn emissive_channel_name(wavelength_nm: f64) -> String {
    format!("S0.{}", &reflective_channel_name(wavelength_nm)[2..])
}

/// The wavelength of a reflective (`T.`) or unpolarised emissive (`S0.`) band's channel name.
fn parse_band_channel_name(name: &str) -> Option<f64> {
    match name.strip_prefix("S0.") {
        Some(rest) => parse_reflective_channel_name(&format!("T.{rest}")),
        None => parse_reflective_channel_name(name),
    }
}

/// The units an emissive image states in its `emissiveUnits` attribute.
pub const EMISSIVE_UNITS: &str = "W.m^-2.sr^-1";

/// The wavelength in nm of a reflective channel name (`T.<value><prefix><m|Hz>`), `None` for
/// any other channel (RGB, alpha, emissive `S0.`, bi-spectral `T.<a>nm.<b>nm`).
pub fn parse_reflective_channel_name(name: &str) -> Option<f64> {
    const SPEED_OF_LIGHT: f64 = 299_792_458.0;
    // SI prefixes and their powers of ten ("da" before "d").
    const PREFIXES: [(&str, i32); 16] = [
        ("da", 1),
        ("Y", 24),
        ("Z", 21),
        ("E", 18),
        ("P", 15),
        ("T", 12),
        ("G", 9),
        ("M", 6),
        ("k", 3),
        ("h", 2),
        ("d", -1),
        ("c", -2),
        ("m", -3),
        ("u", -6),
        ("n", -9),
        ("p", -12),
    ];
    let rest = name.strip_prefix("T.")?;
    let (rest, hertz) = match rest.strip_suffix("Hz") {
        Some(r) => (r, true),
        None => (rest.strip_suffix('m')?, false),
    };
    // The number ends in a digit or a comma, so a trailing letter is a prefix.
    let (number, power) = match PREFIXES.iter().find(|(p, _)| rest.ends_with(p)) {
        Some((p, e)) if !rest[..rest.len() - p.len()].is_empty() => (&rest[..rest.len() - p.len()], *e),
        _ => (rest, 0),
    };
    if !is_layout_number(number) {
        return None;
    }
    let value = number.replace(',', ".").parse::<f64>().ok()?;
    // Powers of ten applied once, so that nanometres come back exactly.
    let nm = if hertz {
        SPEED_OF_LIGHT / (value * 10_f64.powi(power)) * 1e9
    } else if power + 9 >= 0 {
        value * 10_f64.powi(power + 9)
    } else {
        value / 10_f64.powi(-(power + 9))
    };
    (nm.is_finite() && nm > 0.0).then_some(nm)
}

/// `\d*,?\d*([Ee][+-]?\d+)?` with at least one digit before any exponent.
fn is_layout_number(s: &str) -> bool {
    let (mantissa, exponent) = match s.find(['E', 'e']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let mut parts = mantissa.splitn(2, ',');
    let whole = parts.next().unwrap_or("");
    let fraction = parts.next().unwrap_or("");
    let digits = |t: &str| t.bytes().all(|b| b.is_ascii_digit());
    if !digits(whole) || !digits(fraction) || whole.len() + fraction.len() == 0 {
        return false;
    }
    match exponent {
        None => true,
        Some(e) => {
            let e = e.strip_prefix(['+', '-']).unwrap_or(e);
            !e.is_empty() && digits(e)
        }
    }
}

/// What a spectral image holds.
#[derive(Clone, Debug)]
pub struct Layout {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The band wavelengths in nm, increasing.
    pub wavelengths_nm: Vec<f64>,
    /// Whether an `A` channel is written.
    pub alpha: bool,
    /// The working space of the `R`, `G`, `B` channels, written as `chromaticities`.
    pub rgb_space: Option<RgbSpace>,
    /// Whether the bands are emitted radiance (`S0.` channels, in W m^-2 sr^-1 up to scale)
    /// rather than reflectance (`T.` channels).
    pub emissive: bool,
    /// More string attributes for the header: how the image was made (`tetraspecMethod`, ...).
    pub attributes: Vec<(String, String)>,
    /// Integer attributes whose values are known only when every pixel is made (how many were
    /// mapped, say): [`write_file`] writes each counter's final value into the header.
    pub counts: Vec<(String, Arc<AtomicU32>)>,
    /// Where the image lies in a larger one (a tile of a render): its data window then starts
    /// at `origin` within a display window of `display` pixels. `None`: the image is whole.
    pub window: Option<Window>,
}

/// The place of a part of an image in the whole, as OpenEXR's data and display windows say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// The whole image's width and height: the display window, from (0, 0).
    pub display: (usize, usize),
    /// The part's first column and row: where its data window starts.
    pub origin: (usize, usize),
}

impl Layout {
    /// Values per pixel in a [`Strip`]: the bands, then R, G, B, then A if any. With no bands the
    /// image is a plain RGB one, without the spectral layout's attributes.
    pub fn values_per_pixel(&self) -> usize {
        self.wavelengths_nm.len() + 3 + usize::from(self.alpha)
    }

    fn check(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            bail!("the image is empty ({} x {})", self.width, self.height);
        }
        if i32::try_from(self.width).is_err() || i32::try_from(self.height).is_err() {
            bail!("the image is too large for OpenEXR ({} x {})", self.width, self.height);
        }
        if let Some(w) = self.window {
            let fits = |origin: usize, size: usize, display: usize| {
                origin.checked_add(size).is_some_and(|end| end <= display) && i32::try_from(display).is_ok()
            };
            if !(fits(w.origin.0, self.width, w.display.0) && fits(w.origin.1, self.height, w.display.1)) {
                bail!(
                    "a {} x {} image at ({}, {}) is not within {} x {}",
                    self.width,
                    self.height,
                    w.origin.0,
                    w.origin.1,
                    w.display.0,
                    w.display.1
                );
            }
        }
        let names: Vec<String> = self.wavelengths_nm.iter().map(|&w| reflective_channel_name(w)).collect();
        if self.wavelengths_nm.iter().any(|w| !w.is_finite() || *w <= 0.0)
            || self.wavelengths_nm.windows(2).any(|p| p[1] <= p[0])
            || names.windows(2).any(|p| p[0] == p[1])
        {
            bail!("the wavelengths must be positive, increasing and distinct to six decimals");
        }
        Ok(())
    }
}

/// One strip of whole scan lines to fill, pixel-major: pixel `(x, first_line + j)` is at
/// `values[(j * width + x) * layout.values_per_pixel()..]`.
pub struct Strip<'a> {
    /// The first scan line of the strip.
    pub first_line: usize,
    /// How many scan lines it has.
    pub lines: usize,
    /// The image width.
    pub width: usize,
    /// The values, `lines * width * values_per_pixel` of them.
    pub values: &'a mut [f32],
}

/// How the samples of a spectral image are stored: their type and the file's compression.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoding {
    /// 16-bit floats (`HALF`) instead of 32-bit (`FLOAT`) for every channel.
    pub half: bool,
    /// The OpenEXR compression of the blocks.
    pub compression: Compression,
}

impl Encoding {
    /// Bytes of one stored sample.
    pub fn sample_bytes(self) -> usize {
        if self.half { 2 } else { 4 }
    }
}

impl Default for Encoding {
    fn default() -> Self {
        Encoding { half: false, compression: DEFAULT_COMPRESSION }
    }
}

/// The compression written unless another is asked for: lossless, and the fastest to write
/// and read of those that make spectral textures smaller.
pub const DEFAULT_COMPRESSION: Compression = Compression::ZIP16;

/// The compressions that can be written, by the names `--compression` takes (OpenEXR's own
/// names as aliases), with what each keeps.
pub const COMPRESSIONS: [(&str, &str, Compression, &str); 8] = [
    ("none", "none", Compression::Uncompressed, "uncompressed, 1 line a block"),
    ("rle", "rle", Compression::RLE, "run-length, lossless, 1 line a block"),
    ("zip1", "zips", Compression::ZIP1, "deflate, lossless, 1 line a block"),
    ("zip16", "zip", Compression::ZIP16, "deflate, lossless, 16 lines a block"),
    ("piz", "piz", Compression::PIZ, "wavelet and Huffman, lossless, 32 lines a block"),
    ("pxr24", "pxr24", Compression::PXR24, "lossless for half; float rounded to 24 bits; 16 lines a block"),
    (
        "b44",
        "b44",
        Compression::B44,
        "lossy for half (4x4 blocks); float left uncompressed; 32 lines a block",
    ),
    ("b44a", "b44a", Compression::B44A, "b44, flat 4x4 blocks smaller; 32 lines a block"),
];

/// The `--compression` name of `compression`.
pub fn compression_name(compression: Compression) -> &'static str {
    COMPRESSIONS.iter().find(|c| c.2 == compression).map_or("other", |c| c.0)
}

/// The compression named `name` (a `--compression` name or its OpenEXR alias).
pub fn parse_compression(name: &str) -> Result<Compression> {
    let lower = name.to_ascii_lowercase();
    COMPRESSIONS.iter().find(|c| c.0 == lower || c.1 == lower).map(|c| c.2).ok_or_else(|| {
        let names: Vec<&str> = COMPRESSIONS.iter().map(|c| c.0).collect();
        anyhow!("--compression '{name}': unknown compression (expected one of {})", names.join(", "))
    })
}

/// Where each channel of the (name-sorted) channel list takes its value within a pixel.
fn channel_plan(layout: &Layout) -> Vec<(String, usize)> {
    let n = layout.wavelengths_nm.len();
    let name = if layout.emissive { emissive_channel_name } else { reflective_channel_name };
    let mut plan: Vec<(String, usize)> =
        layout.wavelengths_nm.iter().enumerate().map(|(i, &w)| (name(w), i)).collect();
    plan.extend([("R".to_string(), n), ("G".to_string(), n + 1), ("B".to_string(), n + 2)]);
    if layout.alpha {
        plan.push(("A".to_string(), n + 3));
    }
    plan.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    plan
}

fn header(layout: &Layout, plan: &[(String, usize)], encoding: Encoding) -> (Header, usize) {
    let sample_type = if encoding.half { SampleType::F16 } else { SampleType::F32 };
    let channels: SmallVec<[ChannelDescription; 5]> = plan
        .iter()
        .map(|(name, _)| ChannelDescription::new(Text::from(name.as_str()), sample_type, true))
        .collect();
    let line_bytes = layout.width * plan.len() * encoding.sample_bytes();
    // Very wide images get single-line blocks, so that a block stays small in memory.
    let compression = match encoding.compression {
        Compression::ZIP16 if 16 * line_bytes > BLOCK_BUDGET_BYTES => Compression::ZIP1,
        c => c,
    };
    let block_lines = compression.scan_lines_per_block();
    let mut header = Header::new(Text::from(""), (layout.width, layout.height), channels).with_encoding(
        compression,
        BlockDescription::ScanLines,
        LineOrder::Increasing,
    );
    header.own_attributes.layer_name = None;
    header.own_attributes.software_name = Some(Text::from(concat!("tetraspec ", env!("CARGO_PKG_VERSION"))));
    if let Some(w) = layout.window {
        let i = |v: usize| i32::try_from(v).expect("checked by Layout::check");
        header.own_attributes.layer_position = Vec2(i(w.origin.0), i(w.origin.1));
        header.shared_attributes.display_window =
            exr::meta::attribute::IntegerBounds::new(Vec2(0, 0), Vec2(w.display.0, w.display.1));
    }
    let spectral = !layout.wavelengths_nm.is_empty();
    if spectral {
        header
            .own_attributes
            .other
            .insert(Text::from(LAYOUT_VERSION_ATTRIBUTE), AttributeValue::Text(Text::from(LAYOUT_VERSION)));
    }
    if spectral && layout.emissive {
        header
            .own_attributes
            .other
            .insert(Text::from("emissiveUnits"), AttributeValue::Text(Text::from(EMISSIVE_UNITS)));
    }
    for (name, value) in &layout.attributes {
        header
            .own_attributes
            .other
            .insert(Text::from(name.as_str()), AttributeValue::Text(Text::from(value.as_str())));
    }
    for (name, _) in &layout.counts {
        header.own_attributes.other.insert(Text::from(name.as_str()), AttributeValue::I32(0));
    }
    if let Some(space) = layout.rgb_space {
        let v = |c: tetraspec::color::Chromaticity| Vec2(c.x as f32, c.y as f32);
        let [r, g, b] = space.primaries();
        header.shared_attributes.chromaticities =
            Some(Chromaticities { red: v(r), green: v(g), blue: v(b), white: v(space.white()) });
    }
    (header, block_lines)
}

/// Writes a spectral EXR to `out`, asking `fill` for one strip of scan lines after another (top
/// to bottom) and telling `progress` how many lines each finished strip held.
///
/// An error from `fill` stops the writing and is returned as it is; `out` is then incomplete.
pub fn write<W: Write + Seek>(
    out: W,
    layout: &Layout,
    encoding: Encoding,
    mut fill: impl FnMut(Strip<'_>) -> Result<()>,
    mut progress: impl FnMut(usize),
) -> Result<()> {
    layout.check()?;
    let plan = channel_plan(layout);
    let (header, block_lines) = header(layout, &plan, encoding);
    let stride = layout.values_per_pixel();
    let width = layout.width;
    let block_bytes = block_lines * width * stride * 4;
    let blocks_per_strip = (STRIP_BUDGET_BYTES / block_bytes).max(1);
    let mut failure: Option<anyhow::Error> = None;

    let result = exr::block::write(out, single_part(header), true, |meta, writer| {
        let blocks: Vec<(usize, BlockIndex)> =
            exr::block::enumerate_ordered_header_block_indices(&meta.headers).collect();
        let blocks_per_strip = blocks_per_strip.min(blocks.len());
        let strip_lines = (blocks_per_strip * block_lines).min(layout.height);
        let mut buffer = vec![0.0_f32; strip_lines * width * stride];
        for strip_blocks in blocks.chunks(blocks_per_strip) {
            let first_line = strip_blocks[0].1.pixel_position.y();
            let last = strip_blocks[strip_blocks.len() - 1].1;
            let lines = last.pixel_position.y() + last.pixel_size.y() - first_line;
            let values = &mut buffer[..lines * width * stride];
            if let Err(e) = fill(Strip { first_line, lines, width, values }) {
                failure = Some(e);
                return Err(exr::error::Error::Aborted);
            }
            let values = &buffer[..lines * width * stride];
            let chunks: Vec<exr::error::Result<_>> = strip_blocks
                .par_iter()
                .map(|&(_, index)| {
                    let start = (index.pixel_position.y() - first_line) * width;
                    let values = &values[start * stride..];
                    match meta.headers[0].compression {
                        Compression::ZIP1 | Compression::ZIP16 => {
                            let top = meta.headers[0].own_attributes.layer_position.y();
                            Ok(zip_chunk(values, index, top, &plan, stride, encoding.half))
                        }
                        _ => {
                            let data = block_bytes_of(values, index, &plan, stride, encoding.half, false);
                            UncompressedBlock { index, data }.compress_to_chunk(&meta.headers)
                        }
                    }
                })
                .collect();
            for (&(index_in_header, _), chunk) in strip_blocks.iter().zip(chunks) {
                writer.write_chunk(index_in_header, chunk?)?;
            }
            progress(lines);
        }
        Ok(())
    });
    match (result, failure) {
        (_, Some(e)) => Err(e),
        (Err(e), None) => Err(anyhow!("writing OpenEXR: {e}")),
        (Ok(()), None) => Ok(()),
    }
}

fn single_part(header: Header) -> exr::meta::Headers {
    let mut headers = exr::meta::Headers::new();
    headers.push(header);
    headers
}

/// The uncompressed bytes of a block: for each scan line, for each channel in list order, the
/// line's samples, as 16-bit floats if `half`, little-endian if `little_endian` and otherwise
/// native-endian (what `exr::block::UncompressedBlock` expects).
fn block_bytes_of(
    pixels: &[f32],
    index: BlockIndex,
    plan: &[(String, usize)],
    stride: usize,
    half: bool,
    little_endian: bool,
) -> Vec<u8> {
    let (w, h) = (index.pixel_size.x(), index.pixel_size.y());
    let size = if half { 2 } else { 4 };
    // Allocated whole and filled in place: one pass over the samples, no growing.
    let mut data = vec![0_u8; w * h * plan.len() * size];
    let mut lines = data.chunks_exact_mut(w * size);
    for line in 0..h {
        let row = &pixels[line * w * stride..(line + 1) * w * stride];
        for &(_, offset) in plan {
            let out = lines.next().expect("one line of samples per channel and scan line");
            let samples = row.chunks_exact(stride).map(|pixel| pixel[offset]);
            match (half, little_endian) {
                (true, true) => put(out, samples.map(|v| f16::from_f32(v).to_le_bytes())),
                (true, false) => put(out, samples.map(|v| f16::from_f32(v).to_ne_bytes())),
                (false, true) => put(out, samples.map(f32::to_le_bytes)),
                (false, false) => put(out, samples.map(f32::to_ne_bytes)),
            }
        }
    }
    data
}

/// Writes the byte arrays of `samples` one after the other into `out`.
fn put<const N: usize>(out: &mut [u8], samples: impl Iterator<Item = [u8; N]>) {
    for (o, bytes) in out.chunks_exact_mut(N).zip(samples) {
        o.copy_from_slice(&bytes);
    }
}

/// The deflate level of ZIP blocks: the fast end, since spectral samples (floats whose low
/// mantissa bytes are noise) gain little from harder searching while it costs several times the
/// time.
const ZIP_LEVEL: u8 = 1;

/// A ZIP (or ZIPS) block compressed as OpenEXR's ZIP compressor does (the bytes split into even
/// and odd halves, each byte replaced by its difference to the previous one plus 128, zlib),
/// but at [`ZIP_LEVEL`]: the `exr` crate's fixed, slower level made compression nine tenths of
/// a conversion's time. Stored raw when deflating does not make it smaller, as the format
/// allows.
fn zip_chunk(
    pixels: &[f32],
    index: BlockIndex,
    top: i32,
    plan: &[(String, usize)],
    stride: usize,
    half: bool,
) -> Chunk {
    let raw = block_bytes_of(pixels, index, plan, stride, half, true);
    // Written as independent element-wise passes (no index arithmetic, no carried value), which
    // the compiler vectorises.
    // Samples are 2 or 4 bytes, so the block has an even length and splits into equal halves.
    debug_assert!(raw.len() % 2 == 0);
    let mut split = vec![0_u8; raw.len()];
    let (evens, odds) = split.split_at_mut(raw.len() / 2);
    for ((e, o), pair) in evens.iter_mut().zip(odds.iter_mut()).zip(raw.chunks_exact(2)) {
        *e = pair[0];
        *o = pair[1];
    }
    let mut packed = Vec::with_capacity(split.len());
    packed.extend(split.first());
    packed.extend(split.windows(2).map(|w| w[1].wrapping_sub(w[0]).wrapping_add(128)));
    let compressed = miniz_oxide::deflate::compress_to_vec_zlib(&packed, ZIP_LEVEL);
    let compressed_pixels_le = if compressed.len() < raw.len() { compressed } else { raw };
    // The block's line in the file's coordinates: the data window's top plus its line in it.
    let y_coordinate = top + i32::try_from(index.pixel_position.y()).expect("the layout checked the height");
    Chunk {
        layer_index: index.layer,
        compressed_block: CompressedBlock::ScanLine(CompressedScanLineBlock {
            y_coordinate,
            compressed_pixels_le,
        }),
    }
}

/// Writes a spectral EXR at `path` as [`write`] does, whole or not at all: into a temporary
/// file in the same folder, renamed into place when complete. Refuses to replace an existing
/// file unless `force`. Failures to write are [`WriteFailure`]s (exit code 1); an error from
/// `fill` is returned as it is; either way no file is left behind. Samples are `FLOAT`, with
/// the [`DEFAULT_COMPRESSION`].
pub fn write_file(
    path: &Path,
    force: bool,
    layout: &Layout,
    fill: impl FnMut(Strip<'_>) -> Result<()>,
    progress: impl FnMut(usize),
) -> Result<()> {
    write_file_encoded(path, force, layout, Encoding::default(), fill, progress)
}

/// [`write_file`] with the samples stored as `encoding` says.
pub fn write_file_encoded(
    path: &Path,
    force: bool,
    layout: &Layout,
    encoding: Encoding,
    fill: impl FnMut(Strip<'_>) -> Result<()>,
    progress: impl FnMut(usize),
) -> Result<()> {
    layout.check()?;
    let mut fill_failed = false;
    let mut fill = fill;
    write_file_atomically(path, force, |out| {
        let noting_fill = |strip: Strip<'_>| fill(strip).inspect_err(|_| fill_failed = true);
        write(&mut *out, layout, encoding, noting_fill, progress)
            .and_then(|()| finish_header(out, &layout.counts))
            .map_err(|e| {
                // A failure to produce the pixels is the caller's; anything else is the output's.
                if fill_failed {
                    e
                } else {
                    WriteFailure(format!("{}: write failed: {e:#}", path.display())).into()
                }
            })
    })
}

/// Finishes the header at the start of the written file: each integer attribute of `counts`
/// gets its counter's value in place of the 0 it was written with, and the attributes are put
/// in the order of their names, as OpenEXR's own library writes them (the `exr` crate writes
/// its other attributes in an order that changes from one process to the next; sorted, the
/// same image is the same bytes). Neither changes the header's size, so the chunk offsets
/// after it stay right.
fn finish_header(out: &mut crate::output::OutFile<'_>, counts: &[(String, Arc<AtomicU32>)]) -> Result<()> {
    use std::io::{Read, SeekFrom};
    out.flush()?;
    let file = out.get_mut();
    let end = file.stream_position()?;
    file.seek(SeekFrom::Start(0))?;
    // The header lies within its first bytes: attributes and channel names, well under 64 KB
    // even with hundreds of bands.
    let mut head = Vec::new();
    (&mut **file).take(1 << 16).read_to_end(&mut head)?;
    // After the magic number and version: attributes, each its name, NUL, its type name, NUL,
    // the value's size (little-endian i32) and the value; an empty name ends the list.
    let mut attributes: Vec<Vec<u8>> = Vec::new();
    let mut at = 8;
    let nul = |from: usize| head[from..].iter().position(|&b| b == 0).map(|i| from + i);
    let bad = || anyhow!("the header written is not one this module reads back");
    while *head.get(at).ok_or_else(bad)? != 0 {
        let name_end = nul(at).ok_or_else(bad)?;
        let type_end = nul(name_end + 1).ok_or_else(bad)?;
        let size_bytes = head.get(type_end + 1..type_end + 5).ok_or_else(bad)?;
        let size = usize::try_from(i32::from_le_bytes(size_bytes.try_into()?)).map_err(|_| bad())?;
        let value_end = type_end + 5 + size;
        let mut attribute = head.get(at..value_end).ok_or_else(bad)?.to_vec();
        let name = &head[at..name_end];
        if let Some((_, counter)) = counts.iter().find(|(n, _)| n.as_bytes() == name) {
            if &head[name_end..type_end] != b"\0int" || size != 4 {
                bail!("the attribute {} is not an integer", String::from_utf8_lossy(name));
            }
            let value = i32::try_from(counter.load(Ordering::Relaxed)).unwrap_or(i32::MAX);
            let n = attribute.len();
            attribute[n - 4..].copy_from_slice(&value.to_le_bytes());
        }
        attributes.push(attribute);
        at = value_end;
    }
    for (name, _) in counts {
        let prefix = [name.as_bytes(), b"\0"].concat();
        if !attributes.iter().any(|a| a.starts_with(&prefix)) {
            bail!("the header holds no attribute {name}");
        }
    }
    // Names are NUL-terminated and unique, so the bytes sort by name.
    attributes.sort();
    file.seek(SeekFrom::Start(8))?;
    file.write_all(&attributes.concat())?;
    file.seek(SeekFrom::Start(end))?;
    Ok(())
}

/// A spectral image read whole into memory.
#[derive(Clone, Debug)]
#[cfg_attr(
    not(test),
    allow(dead_code, reason = "merge reads some fields, tests and users of the module the rest")
)]
pub struct SpectralImage {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The bands' wavelengths in nm, increasing (none in a plain RGB image).
    pub wavelengths_nm: Vec<f64>,
    /// The band channels' names, in the order of `wavelengths_nm`.
    pub band_names: Vec<String>,
    /// Pixel-major band values (reflectances, or radiances in an emissive image):
    /// `wavelengths_nm.len()` values per pixel, rows top to bottom.
    pub reflectance: Vec<f32>,
    /// The `R`, `G`, `B` channels, per pixel, when present.
    pub rgb: Option<Vec<[f32; 3]>>,
    /// The `A` channel, when present.
    pub alpha: Option<Vec<f32>>,
    /// The value of the `spectralLayoutVersion` attribute, when present.
    pub layout_version: Option<String>,
    /// Every channel name in the file, in file order.
    pub channel_names: Vec<String>,
    /// The string attributes of the header (the layout version among them), by name.
    pub attributes: std::collections::BTreeMap<String, String>,
}

#[cfg_attr(not(test), allow(dead_code, reason = "for tests and users of the module"))]
impl SpectralImage {
    /// The reflectances of pixel `(x, y)`.
    pub fn pixel(&self, x: usize, y: usize) -> &[f32] {
        let n = self.wavelengths_nm.len();
        let i = (y * self.width + x) * n;
        &self.reflectance[i..i + n]
    }
}

/// Reads the first layer of the OpenEXR file at `path`: its reflective (`T.`) or emissive
/// (`S0.`) bands, if any, and its `R`, `G`, `B` and `A` channels.
pub fn read(path: &Path) -> Result<SpectralImage> {
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| anyhow!("{}: cannot read OpenEXR: {e}", path.display()))?;
    let layer = &image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let pixels = width * height;
    let channels = &layer.channel_data.list;
    let values = |samples: &FlatSamples| -> Vec<f32> { samples.values_as_f32().collect() };

    let mut bands: Vec<(f64, usize)> = channels
        .iter()
        .enumerate()
        .filter_map(|(i, c)| parse_band_channel_name(&c.name.to_string()).map(|w| (w, i)))
        .collect();
    bands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let n = bands.len();
    let mut reflectance = vec![0.0_f32; pixels * n];
    for (k, &(_, i)) in bands.iter().enumerate() {
        for (p, v) in values(&channels[i].sample_data).into_iter().enumerate() {
            reflectance[p * n + k] = v;
        }
    }
    let find =
        |name: &str| channels.iter().find(|c| c.name.to_string() == name).map(|c| values(&c.sample_data));
    let rgb = match (find("R"), find("G"), find("B")) {
        (Some(r), Some(g), Some(b)) => Some((0..pixels).map(|p| [r[p], g[p], b[p]]).collect()),
        _ => None,
    };
    let attributes = [&image.attributes.other, &layer.attributes.other]
        .into_iter()
        .flatten()
        .filter_map(|(k, v)| match v {
            AttributeValue::Text(t) => Some((k.to_string(), t.to_string())),
            _ => None,
        })
        .collect();
    let attribute = [&layer.attributes.other, &image.attributes.other]
        .into_iter()
        .find_map(|attrs| attrs.get(&Text::from(LAYOUT_VERSION_ATTRIBUTE)).cloned());
    let layout_version = match attribute {
        Some(AttributeValue::Text(t)) => Some(t.to_string()),
        Some(other) => Some(format!("{other:?}")),
        None => None,
    };
    Ok(SpectralImage {
        width,
        height,
        wavelengths_nm: bands.iter().map(|b| b.0).collect(),
        band_names: bands.iter().map(|&(_, i)| channels[i].name.to_string()).collect(),
        reflectance,
        rgb,
        alpha: find("A"),
        layout_version,
        channel_names: channels.iter().map(|c| c.name.to_string()).collect(),
        attributes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_names_follow_the_reference_code() {
        assert_eq!(reflective_channel_name(550.0), "T.550,000000nm");
        assert_eq!(reflective_channel_name(400.5), "T.400,500000nm");
        assert_eq!(reflective_channel_name(380.0), "T.380,000000nm");
    }

    #[test]
    fn channel_names_parse_with_the_layout_grammar() {
        assert_eq!(parse_reflective_channel_name("T.550,000000nm"), Some(550.0));
        assert_eq!(parse_reflective_channel_name("T.400,5nm"), Some(400.5));
        assert_eq!(parse_reflective_channel_name("T.550nm"), Some(550.0));
        let m = parse_reflective_channel_name("T.5,5E-7m").unwrap();
        assert!((m - 550.0).abs() < 1e-9);
        let um = parse_reflective_channel_name("T.0,55um").unwrap();
        assert!((um - 550.0).abs() < 1e-9);
        let hz = parse_reflective_channel_name("T.545,077196THz").unwrap();
        assert!((hz - 550.0).abs() < 1e-3, "{hz}");
        for other in [
            "R",
            "A",
            "S0.550,000000nm",
            "T.550,000000nm.600,000000nm",
            "T.nm",
            "T.abcnm",
            "T.5,5,5nm",
            "T.550",
        ] {
            assert_eq!(parse_reflective_channel_name(other), None, "{other}");
        }
    }

    fn layout(width: usize, height: usize, alpha: bool) -> Layout {
        Layout {
            width,
            height,
            wavelengths_nm: vec![400.0, 500.5, 600.0],
            alpha,
            rgb_space: Some(RgbSpace::Srgb),
            emissive: false,
            attributes: vec![("tetraspecMethod".into(), "test".into())],
            counts: Vec::new(),
            window: None,
        }
    }

    /// A test pattern: value k of pixel (x, y).
    fn pattern(x: usize, y: usize, k: usize) -> f32 {
        (x as f32) * 0.001 + (y as f32) * 0.01 + k as f32
    }

    fn fill_pattern(layout: &Layout) -> impl FnMut(Strip<'_>) -> Result<()> + '_ {
        let stride = layout.values_per_pixel();
        move |s: Strip<'_>| {
            for (i, px) in s.values.chunks_exact_mut(stride).enumerate() {
                let (x, y) = (i % s.width, s.first_line + i / s.width);
                for (k, v) in px.iter_mut().enumerate() {
                    *v = pattern(x, y, k);
                }
            }
            Ok(())
        }
    }

    fn round_trip(layout: &Layout) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.exr");
        let mut lines = 0;
        write_file(&path, false, layout, fill_pattern(layout), |n| lines += n).unwrap();
        assert_eq!(lines, layout.height);
        #[cfg(unix)]
        {
            // Same permissions as any new file (not a temporary file's 0o600).
            use std::os::unix::fs::PermissionsExt;
            let plain = dir.path().join("plain");
            std::fs::File::create(&plain).unwrap();
            let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode(&path), mode(&plain));
            std::fs::remove_file(&plain).unwrap();
        }
        let img = read(&path).unwrap();
        assert_eq!((img.width, img.height), (layout.width, layout.height));
        assert_eq!(img.wavelengths_nm, layout.wavelengths_nm);
        assert_eq!(img.band_names, ["T.400,000000nm", "T.500,500000nm", "T.600,000000nm"]);
        assert_eq!(img.layout_version.as_deref(), Some("1.0"));
        assert_eq!(img.attributes.get("tetraspecMethod").map(String::as_str), Some("test"));
        let n = layout.wavelengths_nm.len();
        for y in 0..layout.height {
            for x in 0..layout.width {
                let p = y * layout.width + x;
                for k in 0..n {
                    assert_eq!(img.pixel(x, y)[k], pattern(x, y, k));
                }
                let rgb = img.rgb.as_ref().unwrap()[p];
                assert_eq!(rgb, [pattern(x, y, n), pattern(x, y, n + 1), pattern(x, y, n + 2)]);
                match &img.alpha {
                    Some(a) => assert_eq!(a[p], pattern(x, y, n + 3)),
                    None => assert!(!layout.alpha),
                }
            }
        }
        assert_eq!(img.alpha.is_some(), layout.alpha);
    }

    #[test]
    fn round_trips_small_images_with_and_without_alpha() {
        round_trip(&layout(5, 3, false));
        round_trip(&layout(7, 37, true));
    }

    #[test]
    fn round_trips_wide_images_in_single_line_blocks_over_several_strips() {
        // 6 values a pixel, 24 bytes: 16 lines of 21846 pixels exceed the 8 MiB block budget,
        // so blocks are single lines, and 100 lines of 21846 px exceed the 32 MiB strip budget.
        let l = layout(21846, 100, false);
        let plan = channel_plan(&l);
        let (h, block_lines) = header(&l, &plan, Encoding::default());
        assert_eq!(block_lines, 1);
        assert_eq!(h.compression, Compression::ZIP1);
        let (narrower, _) = header(&layout(21845, 100, false), &plan, Encoding::default());
        assert_eq!(narrower.compression, Compression::ZIP16);
        let mut strips = 0;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("wide.exr");
        write_file(&path, false, &l, fill_pattern(&l), |_| strips += 1).unwrap();
        assert!(strips >= 2, "{strips} strips");
        let img = read(&path).unwrap();
        assert_eq!(img.pixel(21845, 99)[2], pattern(21845, 99, 2));
        assert_eq!(img.pixel(17, 50)[0], pattern(17, 50, 0));
    }

    /// Writes `layout` filled by `value` with `encoding`, reads it back and returns the largest
    /// error relative to max(|value|, 1) over every channel, and the file's channel sample types.
    fn encoded_round_trip(
        layout: &Layout,
        encoding: Encoding,
        value: &dyn Fn(usize, usize, usize) -> f32,
    ) -> (f32, Vec<SampleType>) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.exr");
        let stride = layout.values_per_pixel();
        let fill = |s: Strip<'_>| {
            for (i, px) in s.values.chunks_exact_mut(stride).enumerate() {
                let (x, y) = (i % s.width, s.first_line + i / s.width);
                for (k, v) in px.iter_mut().enumerate() {
                    *v = value(x, y, k);
                }
            }
            Ok(())
        };
        write_file_encoded(&path, false, layout, encoding, fill, |_| {}).unwrap();
        let meta = exr::meta::MetaData::read_from_file(&path, false).unwrap();
        let header = &meta.headers[0];
        let expected = match encoding.compression {
            Compression::ZIP16
                if 16 * layout.width * stride * encoding.sample_bytes() > BLOCK_BUDGET_BYTES =>
            {
                Compression::ZIP1
            }
            c => c,
        };
        assert_eq!(header.compression, expected);
        let types = header.channels.list.iter().map(|c| c.sample_type).collect();
        let img = read(&path).unwrap();
        let mut worst = 0.0_f32;
        for y in 0..layout.height {
            for x in 0..layout.width {
                let p = y * layout.width + x;
                let rgb = img.rgb.as_ref().unwrap()[p];
                let mut got: Vec<f32> = img.pixel(x, y).to_vec();
                got.extend(rgb);
                got.extend(img.alpha.as_ref().map(|a| a[p]));
                assert_eq!(got.len(), stride);
                for (k, g) in got.iter().enumerate() {
                    let want = value(x, y, k);
                    worst = worst.max((g - want).abs() / want.abs().max(1.0));
                }
            }
        }
        (worst, types)
    }

    #[test]
    fn every_compression_round_trips_float_and_half_samples() {
        let l = layout(37, 45, true);
        // Smooth values (what compresses) and noise (what does not: stored raw).
        let smooth = |x: usize, y: usize, k: usize| pattern(x, y, k) / 4.0;
        let noise = |x: usize, y: usize, k: usize| {
            let h = (x as u64 * 7919 + y as u64 * 104_729 + k as u64 * 1_299_709)
                .wrapping_mul(0x9E37_79B9_7F4A_7C15);
            (h >> 40) as f32 / (1_u64 << 24) as f32
        };
        for (name, _, compression, _) in COMPRESSIONS {
            for half in [false, true] {
                for (what, value) in
                    [("smooth", &smooth as &dyn Fn(usize, usize, usize) -> f32), ("noise", &noise)]
                {
                    let encoding = Encoding { half, compression };
                    let (worst, types) = encoded_round_trip(&l, encoding, value);
                    let want_type = if half { SampleType::F16 } else { SampleType::F32 };
                    assert!(types.iter().all(|&t| t == want_type), "{name} half {half}: {types:?}");
                    // Exact unless the samples are half or the compression is lossy for them.
                    let bound = match (name, half) {
                        ("b44" | "b44a", true) => 0.05,
                        ("pxr24", false) => 2.0_f32.powi(-15),
                        (_, true) => 2.0_f32.powi(-11),
                        (_, false) => 0.0,
                    };
                    assert!(worst <= bound, "{name} half {half} {what}: relative error {worst} > {bound}");
                }
            }
        }
    }

    #[test]
    fn compressions_parse_by_name_and_alias_and_unknown_ones_say_so() {
        assert_eq!(parse_compression("zip16").unwrap(), Compression::ZIP16);
        assert_eq!(parse_compression("zip").unwrap(), Compression::ZIP16);
        assert_eq!(parse_compression("ZIPS").unwrap(), Compression::ZIP1);
        assert_eq!(parse_compression("none").unwrap(), Compression::Uncompressed);
        for (name, _, c, _) in COMPRESSIONS {
            assert_eq!(compression_name(c), name);
        }
        let e = format!("{:#}", parse_compression("dwaa").unwrap_err());
        assert!(e.contains("dwaa") && e.contains("piz"), "{e}");
        assert_eq!(compression_name(DEFAULT_COMPRESSION), "zip16");
    }

    #[test]
    fn a_failing_fill_leaves_no_file() {
        let l = layout(4, 40, false);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.exr");
        let err = write_file(&path, false, &l, |_| bail!("no more"), |_| {}).unwrap_err();
        assert_eq!(format!("{err:#}"), "no more");
        assert!(err.downcast_ref::<WriteFailure>().is_none());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn bad_layouts_are_refused() {
        let mut l = layout(2, 2, false);
        l.wavelengths_nm = vec![500.0, 500.0000001];
        assert!(l.check().is_err());
        l.wavelengths_nm = vec![];
        assert!(l.check().is_ok(), "no bands: a plain RGB image");
        l.window = Some(Window { display: (3, 3), origin: (1, 1) });
        assert!(l.check().is_ok());
        l.window = Some(Window { display: (3, 3), origin: (2, 0) });
        assert!(l.check().is_err(), "two columns from column 2 are not within three");
        assert!(layout(0, 2, false).check().is_err());
    }
}
