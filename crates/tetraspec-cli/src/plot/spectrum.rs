//! `tetraspec plot spectrum`: for each colour, the constructed spectrum and the vertex spectra
//! it blends, with their weights and source sets in the legend (the paper's Figure 3b), and,
//! with `--method`, the grid or sigmoid spectrum of the same colour.

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::cie::Observer;
use tetraspec::color::Xyz;
use tetraspec::spectrum::{Spectrum, wavelengths};

use super::CompareArgs;
use super::style::{self, Figure, OutputArgs, drawing, palette};
use crate::colours::ColourArgs;
use crate::common::{BaseArgs, ViewingArgs};
use crate::method::MethodKind;

/// Most colours one figure holds (one panel each).
pub const MAX_COLOURS: usize = 12;

#[derive(ClapArgs)]
pub struct Args {
    #[command(flatten)]
    colours: ColourArgs,
    #[command(flatten)]
    out: OutputArgs,
    #[command(flatten)]
    compare: CompareArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

/// One line of a panel.
pub struct Line {
    /// The legend entry.
    pub label: String,
    /// The spectrum.
    pub spectrum: Spectrum,
}

/// One colour's panel.
struct Panel {
    title: String,
    xyz: Xyz,
    constructed: Line,
    vertices: Vec<Line>,
    others: Vec<Line>,
}

struct SpectrumFigure {
    panels: Vec<Panel>,
    observer: Observer,
    /// XYZ under the plot's illuminant to linear sRGB, for the swatches.
    xyz_to_srgb: glam::DMat3,
}

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    if queries.len() > MAX_COLOURS {
        bail!("{} colours are too many for one plot (at most {MAX_COLOURS})", queries.len());
    }
    let mut kinds = vec![MethodKind::Tetra];
    kinds.extend(args.compare.kinds(&[]).into_iter().filter(|k| *k != MethodKind::Tetra));
    let engines = args.compare.engines(&kinds, &args.base, &args.viewing, args.colours.space()?)?;
    let up = engines[0].1.upsampler().expect("tetra comes first");
    let mut panels = Vec::new();
    for q in &queries {
        let c = up.upsample_xyz(q.xyz)?;
        let vertices = c
            .vertices()
            .iter()
            .map(|v| {
                let corner = v.corner.map_or(String::new(), |c| format!("{c:?} "));
                let base = up.base();
                Line {
                    label: format!(
                        "{corner}w={:.3} {} [{}]",
                        v.weight,
                        base.name(v.index),
                        base.source(v.index).name
                    ),
                    spectrum: base.spectrum(v.index).clone(),
                }
            })
            .collect();
        let mut others = Vec::new();
        for (kind, engine) in engines.iter().filter(|(k, _)| *k != MethodKind::Tetra) {
            let a = engine.answer(q.xyz)?;
            others.push(Line { label: format!("{} ({})", kind.name(), a.status), spectrum: a.spectrum });
        }
        panels.push(Panel {
            title: format!(
                "{}: {} ({}), round-trip dE2000 {:.1e}",
                q.label,
                c.status.name(),
                c.step.name(),
                c.delta_e2000()
            ),
            xyz: q.xyz,
            constructed: Line {
                label: format!("constructed (tetra, {})", c.status.name()),
                spectrum: c.spectrum,
            },
            vertices,
            others,
        });
    }
    let xyz_to_srgb = colorimeter.rgb_to_xyz(tetraspec::color::RgbSpace::Srgb).inverse();
    style::save(&SpectrumFigure { panels, observer: colorimeter.observer(), xyz_to_srgb }, &args.out)
}

/// Draws one spectrum chart: `lines` as (label, spectrum, colour, width), a wavelength strip
/// below zero, and a legend.
pub fn draw_spectra<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    observer: Observer,
    lines: &[(&Line, RGBColor, u32)],
    swatch: Option<RGBColor>,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let top = lines.iter().map(|(l, _, _)| l.spectrum.range().1).fold(1.0f64, f64::max) * 1.02;
    let strip = 0.04 * top;
    let mut chart = ChartBuilder::on(area)
        .caption(title, style::title_font())
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(380f64..780f64, -strip..top)
        .map_err(drawing)?;
    chart
        .configure_mesh()
        .x_desc("wavelength (nm)")
        .y_desc("reflectance")
        .label_style(style::label_font())
        .light_line_style(TRANSPARENT)
        .draw()
        .map_err(drawing)?;
    style::draw_wavelength_strip(&mut chart, observer, strip)?;
    for (line, colour, width) in lines {
        let points = wavelengths().into_iter().zip(line.spectrum.values().iter().copied());
        let colour = *colour;
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(*width)))
            .map_err(drawing)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(3)));
    }
    if let Some(c) = swatch {
        let element = Rectangle::new([(745.0, 0.86 * top), (775.0, 0.98 * top)], c.filled());
        chart.draw_series(std::iter::once(element)).map_err(drawing)?;
    }
    style::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    Ok(())
}

impl Figure for SpectrumFigure {
    fn default_size(&self) -> (u32, u32) {
        (1000, 520 * self.panels.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let areas = root.split_evenly((self.panels.len(), 1));
        for (panel, area) in self.panels.iter().zip(&areas) {
            let mut lines = vec![(&panel.constructed, BLACK, 3)];
            lines.extend(panel.vertices.iter().enumerate().map(|(i, l)| (l, palette(i), 1)));
            let offset = panel.vertices.len();
            lines.extend(panel.others.iter().enumerate().map(|(i, l)| (l, palette(offset + i), 2)));
            draw_spectra(
                area,
                &panel.title,
                self.observer,
                &lines,
                Some(style::display_color(panel.xyz, self.xyz_to_srgb)),
            )?;
        }
        Ok(())
    }
}
