//! `tetraspec plot gamut`: the chromaticity diagram (CIE 1931 xy, or CIE 1976 u'v' with
//! `--uv`) with the spectral locus of the observer, the sRGB, Display P3 and Rec.2020
//! triangles, the illuminant's white, and the base colours: measured, Bouguer-generated and
//! synthetic in distinct marks (the paper's Figures 1b and 1c).

use anyhow::Result;
use clap::Args as ClapArgs;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::base::SourceKind;
use tetraspec::cie::Observer;
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::spectrum::{SAMPLES, wavelength};

use super::style::{self, Figure, OutputArgs, drawing, palette};
use crate::common::{BaseArgs, ViewingArgs};

#[derive(ClapArgs)]
pub struct Args {
    /// Draw the CIE 1976 u'v' diagram instead of CIE 1931 xy.
    #[arg(long)]
    uv: bool,
    /// Most points drawn per kind of base colour (evenly thinned beyond it; 0: all).
    #[arg(long, value_name = "N", default_value_t = 3000, value_parser = crate::common::count_in(1..=1_000_000))]
    max_points: usize,
    #[command(flatten)]
    out: OutputArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

/// The three kinds of base colour, in drawing order (synthetic first, measured on top).
const KINDS: [&str; 3] = ["synthetic", "Bouguer-generated", "measured"];

struct GamutFigure {
    uv: bool,
    observer: Observer,
    white: Xyz,
    /// Per kind: its legend label and its colours.
    points: [(String, Vec<Xyz>); 3],
    /// The working spaces' primaries as this colorimeter makes them (adapted to its white
    /// where the space's white differs, as `--rgb` inputs are).
    triangles: Vec<(RgbSpace, [Xyz; 3])>,
    title: String,
}

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    let colorimeter = args.viewing.colorimeter()?;
    let mut base = args.base.measured()?.with_bouguer(&args.base.bouguer()?);
    args.base.add_surface(&mut base, colorimeter.observer())?;
    let mut points: [Vec<Xyz>; 3] = Default::default();
    for i in 0..base.len() {
        let k = match base.source(i).kind {
            SourceKind::Synthetic => 0,
            SourceKind::Bouguer { .. } => 1,
            SourceKind::Measured => 2,
        };
        points[k].push(colorimeter.xyz(base.spectrum(i)));
    }
    let points = std::array::from_fn(|k| {
        let all = std::mem::take(&mut points[k]);
        let label = format!("{} ({})", KINDS[k], all.len());
        (label, style::thin(all, args.max_points))
    });
    let title = format!(
        "{}: {} base colours under {} / {}",
        if args.uv { "CIE 1976 u'v'" } else { "CIE 1931 xy" },
        base.len(),
        colorimeter.illuminant().name(),
        colorimeter.observer()
    );
    let figure = GamutFigure {
        uv: args.uv,
        observer: colorimeter.observer(),
        white: colorimeter.white(),
        triangles: [RgbSpace::Srgb, RgbSpace::DisplayP3, RgbSpace::Rec2020]
            .into_iter()
            .map(|space| {
                let m = colorimeter.rgb_to_xyz(space);
                (space, [0, 1, 2].map(|k| Xyz::from(m.col(k))))
            })
            .collect(),
        points,
        title,
    };
    style::save(&figure, &args.out)
}

impl GamutFigure {
    /// The diagram coordinates of a colour; `None` for black.
    fn coords(&self, c: Xyz) -> Option<(f64, f64)> {
        let Xyz { x, y, z } = c;
        if self.uv {
            let d = x + 15.0 * y + 3.0 * z;
            (d > 0.0).then(|| (4.0 * x / d, 9.0 * y / d))
        } else {
            let d = x + y + z;
            (d > 0.0).then(|| (x / d, y / d))
        }
    }
}

impl Figure for GamutFigure {
    fn default_size(&self) -> (u32, u32) {
        (900, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let (xr, yr, names) =
            if self.uv { (0.0..0.65, 0.0..0.62, ("u'", "v'")) } else { (0.0..0.8, 0.0..0.9, ("x", "y")) };
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, style::title_font())
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(xr, yr)
            .map_err(drawing)?;
        chart
            .configure_mesh()
            .x_desc(names.0)
            .y_desc(names.1)
            .label_style(style::label_font())
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(drawing)?;

        // The base colours, one mark per kind.
        let marks = [RGBColor(0, 158, 115), RGBColor(213, 94, 0), RGBColor(0, 114, 178)];
        for (k, (label, points)) in self.points.iter().enumerate() {
            let colour = marks[k];
            let xy: Vec<(f64, f64)> = points.iter().filter_map(|p| self.coords(*p)).collect();
            match k {
                0 => chart
                    .draw_series(xy.iter().map(|&p| TriangleMarker::new(p, 3, colour.mix(0.6).filled())))
                    .map_err(drawing)?
                    .label(label.as_str())
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 4, colour.filled())),
                1 => chart
                    .draw_series(xy.iter().map(|&p| Cross::new(p, 2, colour.mix(0.6))))
                    .map_err(drawing)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Cross::new((x + 10, y), 4, colour.stroke_width(2))),
                _ => chart
                    .draw_series(xy.iter().map(|&p| Circle::new(p, 2, colour.mix(0.8).filled())))
                    .map_err(drawing)?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled())),
            };
        }

        // The spectral locus, closed by the line of purples.
        let locus: Vec<(f64, f64)> = (0..SAMPLES)
            .filter_map(|i| {
                let [x, y, z] = self.observer.cmfs().each_ref().map(|c| c.values()[i]);
                self.coords(Xyz::new(x, y, z))
            })
            .collect();
        let mut closed = locus.clone();
        closed.extend(locus.first().copied());
        chart
            .draw_series(LineSeries::new(closed, BLACK.stroke_width(2)))
            .map_err(drawing)?
            .label(format!("spectral locus ({})", self.observer))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        let ticks = (460..=620).step_by(20).filter_map(|nm| {
            let i = ((nm as f64 - wavelength(0)) / tetraspec::spectrum::LAMBDA_STEP) as usize;
            let p = locus.get(i)?;
            Some(Text::new(format!("{nm}"), (p.0 + 0.008, p.1), style::label_font()))
        });
        chart.draw_series(ticks).map_err(drawing)?;

        // The working-space triangles.
        for (n, &(space, primaries)) in self.triangles.iter().enumerate() {
            let mut corners: Vec<(f64, f64)> =
                primaries.into_iter().map(|c| self.coords(c).unwrap_or((0.0, 0.0))).collect();
            corners.push(corners[0]);
            let colour = palette(n + 3);
            chart
                .draw_series(LineSeries::new(corners, colour.stroke_width(2)))
                .map_err(drawing)?
                .label(match space {
                    RgbSpace::Srgb => "sRGB",
                    RgbSpace::DisplayP3 => "Display P3",
                    _ => "Rec.2020",
                })
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
        if let Some(w) = self.coords(self.white) {
            chart
                .draw_series(std::iter::once(Cross::new(w, 6, BLACK.stroke_width(2))))
                .map_err(drawing)?
                .label("illuminant white")
                .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
        }
        style::draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}
