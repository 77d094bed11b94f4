//! What every plot shares: the output file (SVG or PNG by extension, written atomically), the
//! embedded font, the palette and the wavelength colours.

use std::path::PathBuf;
use std::sync::Once;

use anyhow::{Result, anyhow, bail};
use clap::Args;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::cie::Observer;
use tetraspec::color::{RgbSpace, Xyz, srgb_encode};
use tetraspec::spectrum::SAMPLES;

use crate::output::{check_writable, write_file_atomically};

/// The output image.
#[derive(Args, Clone, Debug)]
pub struct OutputArgs {
    /// The image to write: .svg or .png (written whole or not at all).
    #[arg(long, short, value_name = "FILE")]
    pub output: PathBuf,
    /// Overwrite --output if it exists.
    #[arg(long)]
    pub force: bool,
    /// Image size in pixels, WIDTHxHEIGHT (default: the plot's own).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
}

/// The two file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics, text as text.
    Svg,
    /// An 8-bit RGB PNG.
    Png,
}

impl OutputArgs {
    /// The format the extension names; fails for any other.
    pub fn format(&self) -> Result<Format> {
        let ext = self.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => bail!("{}: the output must end in .svg or .png", self.output.display()),
        }
    }

    /// Checks the format, the size and that the output may be written: before any slow work.
    pub fn check(&self) -> Result<()> {
        self.format()?;
        self.size((1, 1))?;
        check_writable(&self.output, self.force)
    }

    /// `--size`, or `default`.
    pub fn size(&self, default: (u32, u32)) -> Result<(u32, u32)> {
        let Some(s) = &self.size else { return Ok(default) };
        let parse = |v: &str| v.trim().parse::<u32>().ok().filter(|n| (64..=8192).contains(n));
        match s.split_once(['x', 'X']) {
            Some((w, h)) => match (parse(w), parse(h)) {
                (Some(w), Some(h)) => Ok((w, h)),
                _ => bail!("--size '{s}': width and height must be whole numbers from 64 to 8192"),
            },
            None => bail!("--size '{s}': expected WIDTHxHEIGHT, e.g. 1200x800"),
        }
    }
}

/// A plot that can draw itself on any plotters backend.
pub trait Figure {
    /// Its size in pixels unless `--size` says otherwise.
    fn default_size(&self) -> (u32, u32);

    /// Draws the whole figure on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draws `figure` into `out.output`, SVG or PNG by its extension.
pub fn save(figure: &impl Figure, out: &OutputArgs) -> Result<()> {
    register_font();
    let (w, h) = out.size(figure.default_size())?;
    let format = out.format()?;
    let drawn = |e: &dyn std::fmt::Display| anyhow!("drawing the plot: {e}");
    match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| drawn(&e))?;
                figure.draw(&root)?;
                root.present().map_err(|e| drawn(&e))?;
            }
            write_file_atomically(&out.output, out.force, |f| {
                use std::io::Write;
                f.write_all(svg.as_bytes()).map_err(|e| write_failure(out, &e))
            })
        }
        Format::Png => {
            let mut pixels = vec![0u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
                root.fill(&WHITE).map_err(|e| drawn(&e))?;
                figure.draw(&root)?;
                root.present().map_err(|e| drawn(&e))?;
            }
            write_file_atomically(&out.output, out.force, |f| {
                use image::ImageEncoder;
                use image::codecs::png::{CompressionType, FilterType, PngEncoder};
                PngEncoder::new_with_quality(f, CompressionType::Best, FilterType::Adaptive)
                    .write_image(&pixels, w, h, image::ExtendedColorType::Rgb8)
                    .map_err(|e| write_failure(out, &e))
            })
        }
    }
}

fn write_failure(out: &OutputArgs, e: &dyn std::fmt::Display) -> anyhow::Error {
    crate::output::WriteFailure(format!("{}: write failed: {e}", out.output.display())).into()
}

/// Registers the embedded DejaVu Sans (see data/README.md) as the sans-serif font: PNG text
/// needs no system fonts.
fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let font: &'static [u8] = include_bytes!("../../../../data/fonts/DejaVuSans.ttf");
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The embedded font is valid; were it not, text would be missing, not the plot.
            let _ = plotters::style::register_font("sans-serif", style, font);
        }
    });
}

/// A plotters error as an anyhow error.
pub fn drawing<E: std::error::Error + Send + Sync + 'static>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("drawing the plot: {e}")
}

/// The text style of titles.
pub fn title_font() -> TextStyle<'static> {
    ("sans-serif", 20).into_font().into()
}

/// The text style of axis labels and legends.
pub fn label_font() -> TextStyle<'static> {
    ("sans-serif", 14).into_font().into()
}

/// Distinct line colours (Okabe-Ito, readable by colour-blind viewers).
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
];

/// The `i`-th palette colour, cycling.
pub fn palette(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Display colour of an XYZ under D65 (white Y = 1): sRGB-encoded, out-of-gamut colours
/// clipped, too-bright ones scaled down.
///
/// `xyz_to_srgb` is the matrix of the viewing conditions the colour was computed under
/// (`Colorimeter::xyz_to_rgb(RgbSpace::Srgb)`): an sRGB input then shows as itself
/// under any illuminant.
pub fn display_color(xyz: Xyz, xyz_to_srgb: glam::DMat3) -> RGBColor {
    let linear = xyz_to_srgb * xyz.to_vec3();
    let mut rgb = linear.to_array().map(|v| v.max(0.0));
    let max = rgb.iter().cloned().fold(0.0, f64::max);
    if max > 1.0 {
        rgb = rgb.map(|v| v / max);
    }
    let [r, g, b] = rgb.map(|v| (srgb_encode(v).clamp(0.0, 1.0) * 255.0).round() as u8);
    RGBColor(r, g, b)
}

/// The lights under which metamers and ramps are shown: where spectra that match under the
/// viewing illuminant can differ.
pub const LIGHTS: [&str; 3] = ["D65", "A", "F11"];

/// A light a spectrum is shown under: its colorimeter (the viewing observer) and the Bradford
/// adaptation of its colours to D65, as an eye adapted to the light sees them.
pub struct Light {
    /// The light's colorimeter.
    pub colorimeter: tetraspec::cie::Colorimeter,
    adapt: glam::DMat3,
}

impl Light {
    /// [`LIGHTS`] for `observer`.
    pub fn all(observer: Observer) -> Result<Vec<Light>> {
        let d65 = RgbSpace::Srgb.nominal_white();
        LIGHTS
            .iter()
            .map(|name| {
                let illuminant = tetraspec::cie::Illuminant::named(name)?;
                let c = tetraspec::cie::Colorimeter::new(illuminant, observer)?;
                Ok(Light { adapt: tetraspec::color::bradford(c.white(), d65), colorimeter: c })
            })
            .collect()
    }

    /// The display colour of `spectrum` under this light, adapted to D65.
    pub fn swatch(&self, spectrum: &tetraspec::spectrum::Spectrum) -> RGBColor {
        let xyz = self.colorimeter.xyz(spectrum);
        display_color(Xyz::from(self.adapt * xyz.to_vec3()), RgbSpace::Srgb.nominal_xyz_to_rgb())
    }
}

/// The colour of monochromatic light at sample `i` of the canonical grid, normalised to the
/// brightest displayable, for wavelength strips.
pub fn wavelength_color(observer: Observer, i: usize) -> RGBColor {
    let [x, y, z] = observer.cmfs().each_ref().map(|c| c.values()[i.min(SAMPLES - 1)]);
    let linear = RgbSpace::Srgb.nominal_xyz_to_rgb() * Xyz::new(x, y, z).to_vec3();
    let rgb = linear.to_array().map(|v| v.max(0.0));
    let max = rgb.iter().cloned().fold(0.0, f64::max);
    if max <= 0.0 {
        return RGBColor(0, 0, 0);
    }
    // Fade toward black at the ends, where the eye is insensitive.
    let fade = (y / 0.1).clamp(0.25, 1.0);
    let [r, g, b] = rgb.map(|v| (srgb_encode(fade * v / max).clamp(0.0, 1.0) * 255.0).round() as u8);
    RGBColor(r, g, b)
}

/// Draws the wavelength strip (the spectrum's colours) along the bottom of a spectrum chart
/// whose y axis starts at 0: a band `height` high in data units.
pub fn draw_wavelength_strip<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    observer: Observer,
    height: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let bars = (0..SAMPLES).map(|i| {
        let l = tetraspec::spectrum::wavelength(i);
        let step = tetraspec::spectrum::LAMBDA_STEP / 2.0;
        Rectangle::new([(l - step, -height), (l + step, 0.0)], wavelength_color(observer, i).filled())
    });
    chart.draw_series(bars).map_err(drawing)?;
    Ok(())
}

/// Draws the chart's legend at `position`, on a light box.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(label_font())
        .background_style(WHITE.mix(0.88))
        .border_style(BLACK.mix(0.3))
        .draw()
        .map_err(drawing)
}

/// At most `max` of `v`, evenly spaced (all when `max` is 0): a point cloud thinned for drawing.
pub fn thin<T: Copy>(v: Vec<T>, max: usize) -> Vec<T> {
    if max == 0 || v.len() <= max {
        return v;
    }
    let step = v.len() as f64 / max as f64;
    (0..max).map(|i| v[(i as f64 * step) as usize]).collect()
}
