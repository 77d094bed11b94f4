//! `tetraspec plot spectrum`: for each colour, the spectrum of the first direct method of
//! `--method` (the construction by default) and the base spectra it blends, heaviest first,
//! with their weights and source sets in the legend (the paper's Figure 3b), and the other
//! methods' spectra of the same colour.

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
use tetraspec::methods::MethodKind;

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

/// Blend spectra a panel draws, heaviest first (the rest are named by count in the legend).
pub const MAX_CONTRIBUTORS: usize = 8;

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    if queries.len() > MAX_COLOURS {
        bail!("{} colours are too many for one plot (at most {MAX_COLOURS})", queries.len());
    }
    // The first direct method given (the construction if none is) is drawn with the spectra
    // it blends; the other methods overlay it.
    let given = args.compare.kinds(&[]);
    let primary = given.iter().copied().find(|k| !k.is_table()).unwrap_or(MethodKind::Tetra);
    let kinds: Vec<MethodKind> =
        std::iter::once(primary).chain(given.into_iter().filter(|k| *k != primary)).collect();
    let methods = args.compare.methods(&kinds, &colorimeter, &args.base, args.colours.space()?)?;
    let (primary, others) = methods.split_first().expect("at least one method");
    let mut panels = Vec::new();
    for q in &queries {
        let a = primary.answer_xyz(q.xyz)?;
        let mut blend = a.blend.clone();
        blend.sort_by(|x, y| y.weight.total_cmp(&x.weight));
        let mut vertices: Vec<Line> = match primary.base() {
            Some(base) => blend
                .iter()
                .take(MAX_CONTRIBUTORS)
                .map(|v| {
                    let corner = v.corner.map_or(String::new(), |c| format!("{c:?} "));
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
                .collect(),
            None => Vec::new(),
        };
        if blend.len() > MAX_CONTRIBUTORS {
            let rest: f64 = blend[MAX_CONTRIBUTORS..].iter().map(|v| v.weight).sum();
            if let Some(last) = vertices.last_mut() {
                last.label += &format!(" (+{} more, w={rest:.3})", blend.len() - MAX_CONTRIBUTORS);
            }
        }
        let mut overlays = Vec::new();
        for m in others {
            let o = m.answer_xyz(q.xyz)?;
            overlays
                .push(Line { label: format!("{} ({})", m.kind(), o.status().name()), spectrum: o.spectrum });
        }
        panels.push(Panel {
            title: format!(
                "{}: {} ({} {}), round-trip dE2000 {:.1e}",
                q.label,
                a.status().name(),
                primary.kind(),
                a.provenance.step_name(),
                a.delta_e2000()
            ),
            xyz: q.xyz,
            constructed: Line {
                label: format!("constructed ({}, {})", primary.kind(), a.status().name()),
                spectrum: a.spectrum,
            },
            vertices,
            others: overlays,
        });
    }
    let xyz_to_srgb = colorimeter.xyz_to_rgb(tetraspec::color::RgbSpace::Srgb);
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
