//! `tetraspec plot eval`: the distributions behind `tetraspec eval --reference`: for each
//! method, box plots of the spectral RMSE (400-700 nm) and of the metamerism CIEDE2000 under
//! illuminants A and F11 over the measured reflectances, from the same per-spectrum errors
//! ([`tetraspec::eval::Errors`]) that `tetraspec eval` summarises, and of the steps along the
//! smoothness ramps under A ([`tetraspec::eval::smoothness`]).

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use tetraspec::eval::{Errors, Ramps, smoothness};
use tetraspec::spectrum::read_spectra_csv;

use super::CompareArgs;
use super::style::{self, Figure, OutputArgs, drawing, palette};
use crate::common::{BaseArgs, ViewingArgs};

#[derive(ClapArgs)]
pub struct Args {
    /// Measured reflectances to reconstruct (CSV, repeatable); they are not part of the base.
    #[arg(long, value_name = "FILE", required = true)]
    reference: Vec<PathBuf>,
    /// RGB working space of the grid and sigmoid tables, and of the smoothness ramps.
    #[arg(long, default_value = "srgb", value_name = "SPACE")]
    space: String,
    /// Segments of the smoothness ramps, shown in a fourth panel (0: none).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = crate::common::count_in(0..=10_000))]
    ramps: usize,
    #[command(flatten)]
    out: OutputArgs,
    #[command(flatten)]
    compare: CompareArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

/// One error measure of an evaluation: its per-spectrum values.
type Measure = fn(&Errors) -> &[f64];

/// The three error measures, as (panel title, values of a method's errors).
const MEASURES: [(&str, Measure); 3] = [
    ("spectral RMSE 400-700 nm", |e| &e.rmse),
    ("metamerism under A (dE2000)", |e| &e.metamerism_a),
    ("metamerism under F11 (dE2000)", |e| &e.metamerism_f11),
];

/// Tukey's box plot of a sample: quartiles, and whiskers to the farthest values within 1.5
/// inter-quartile ranges of the box; values beyond are outliers.
pub struct BoxStats {
    /// First quartile, median, third quartile (linear interpolation between ranks).
    pub quartiles: [f64; 3],
    /// The whisker ends.
    pub whiskers: [f64; 2],
    /// Values beyond the whiskers.
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// The statistics of `values` (non-finite ones ignored); `None` when none is left.
    pub fn of(values: &[f64]) -> Option<BoxStats> {
        let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let at = |q: f64| {
            let pos = q * (v.len() - 1) as f64;
            let (i, f) = (pos.floor() as usize, pos.fract());
            v[i] + f * (v[(i + 1).min(v.len() - 1)] - v[i])
        };
        let quartiles = [at(0.25), at(0.5), at(0.75)];
        let reach = 1.5 * (quartiles[2] - quartiles[0]);
        let (lo, hi) = (quartiles[0] - reach, quartiles[2] + reach);
        let inside = v.iter().copied().filter(|x| (lo..=hi).contains(x));
        let whiskers =
            [inside.clone().fold(f64::INFINITY, f64::min), inside.fold(f64::NEG_INFINITY, f64::max)];
        let outliers = v.iter().copied().filter(|x| !(lo..=hi).contains(x)).collect();
        Some(BoxStats { quartiles, whiskers, outliers })
    }
}

/// Draws box `b` centred at `x`, with its median written beside it.
fn draw_box<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    x: f64,
    b: &BoxStats,
    colour: RGBColor,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let [q1, median, q3] = b.quartiles;
    let [lo, hi] = b.whiskers;
    let (w, cap) = (0.18, 0.08);
    let line = colour.stroke_width(2);
    let parts = [
        PathElement::new([(x - w, q1), (x + w, q1), (x + w, q3), (x - w, q3), (x - w, q1)], line),
        PathElement::new([(x - w, median), (x + w, median)], colour.stroke_width(3)),
        PathElement::new([(x, q3), (x, hi)], line),
        PathElement::new([(x, q1), (x, lo)], line),
        PathElement::new([(x - cap, hi), (x + cap, hi)], line),
        PathElement::new([(x - cap, lo), (x + cap, lo)], line),
    ];
    chart.draw_series(parts).map_err(drawing)?;
    chart
        .draw_series(b.outliers.iter().map(|&v| Circle::new((x, v), 2, colour.mix(0.7))))
        .map_err(drawing)?;
    let label =
        EmptyElement::at((x + w, median)) + Text::new(format!("{median:.3}"), (4, -8), style::label_font());
    chart.draw_series(std::iter::once(label)).map_err(drawing)?;
    Ok(())
}

/// One panel: its title and a sample per method.
struct Panel {
    title: String,
    samples: Vec<Vec<f64>>,
}

struct EvalFigure {
    title: String,
    names: Vec<&'static str>,
    panels: Vec<Panel>,
}

/// The most outliers drawn per box (evenly thinned, the largest always kept): a smoothness
/// sample has tens of thousands of steps.
const MAX_OUTLIERS: usize = 300;

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    let space = args.space.parse()?;
    let colorimeter = args.viewing.colorimeter()?;
    let mut refs = Vec::new();
    for path in &args.reference {
        refs.extend(read_spectra_csv(path)?.spectra);
    }
    if refs.is_empty() {
        bail!("--reference: no spectra in the files given");
    }
    let kinds = args.compare.kinds(&super::COMPARED);
    let ramps = Ramps { space, segments: args.ramps, ..Ramps::default() };
    let mut errors = Vec::new();
    let mut steps = Vec::new();
    let mut names = Vec::new();
    for method in args.compare.methods(&kinds, &colorimeter, &args.base, space)? {
        names.push(method.kind().name());
        errors.push(tetraspec::eval::evaluate(method.as_ref(), &refs)?);
        if ramps.segments > 0 {
            steps.push(smoothness(method.as_ref(), &ramps)?.a);
        }
    }
    let mut panels: Vec<Panel> = MEASURES
        .iter()
        .map(|(title, values)| Panel {
            title: title.to_string(),
            samples: errors.iter().map(|e| values(e).to_vec()).collect(),
        })
        .collect();
    if ramps.segments > 0 {
        panels.push(Panel {
            title: format!("ramp steps under A (dE2000, {} steps)", steps[0].len()),
            samples: steps,
        });
    }
    let files: Vec<String> = args
        .reference
        .iter()
        .map(|p| p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned()))
        .collect();
    let title = format!(
        "{} reference spectra ({}), {} / {}; box: quartiles, whiskers: 1.5 IQR",
        refs.len(),
        files.join(", "),
        colorimeter.illuminant().name(),
        colorimeter.observer()
    );
    style::save(&EvalFigure { title, names, panels }, &args.out)
}

impl Figure for EvalFigure {
    fn default_size(&self) -> (u32, u32) {
        (375 * self.panels.len() as u32, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let root = root.titled(&self.title, style::title_font()).map_err(drawing)?;
        let areas = root.split_evenly((1, self.panels.len()));
        let names = &self.names;
        for (panel, area) in self.panels.iter().zip(&areas) {
            let title = panel.title.as_str();
            let samples: Vec<Vec<f64>> =
                panel.samples.iter().map(|v| v.iter().copied().filter(|v| v.is_finite()).collect()).collect();
            let top = samples.iter().flatten().copied().fold(0.0f64, f64::max).max(1e-9) * 1.08;
            let n = names.len();
            let mut chart = ChartBuilder::on(area)
                .caption(title, style::label_font())
                .margin(12)
                // Room for the last box's median label.
                .margin_right(40)
                .x_label_area_size(35)
                .y_label_area_size(55)
                .build_cartesian_2d(-0.5..n as f64 - 0.5, 0f64..top)
                .map_err(drawing)?;
            let label = |x: &f64| {
                let i = x.round();
                let k = i as usize;
                if (x - i).abs() < 1e-6 && i >= 0.0 && k < n { names[k].to_string() } else { String::new() }
            };
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(n)
                .x_label_formatter(&label)
                .label_style(style::label_font())
                .light_line_style(TRANSPARENT)
                .draw()
                .map_err(drawing)?;
            for (k, sample) in samples.iter().enumerate() {
                if let Some(mut b) = BoxStats::of(sample) {
                    if b.outliers.len() > MAX_OUTLIERS {
                        let top = b.outliers.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                        b.outliers = style::thin(std::mem::take(&mut b.outliers), MAX_OUTLIERS);
                        b.outliers.push(top);
                    }
                    draw_box(&mut chart, k as f64, &b, palette(k))?;
                }
            }
        }
        Ok(())
    }
}
