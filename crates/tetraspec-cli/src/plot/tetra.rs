//! `tetraspec plot tetra`: a colour P in the construction space (the paper's Figure 3a): the
//! base colours around it, the nearest base colour in each of the eight octants (corners A..H)
//! and the tetrahedron whose vertices were blended, with P inside it, in three orthogonal
//! projections. One row per colour.

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::construct::tetra::Corner;
use tetraspec::construct::{ConstructionSpace, Search};

use super::style::{self, Figure, OutputArgs, drawing};
use crate::colours::ColourArgs;
use crate::common::{BaseArgs, ViewingArgs};

/// Most colours one figure holds (one row each).
const MAX_COLOURS: usize = 4;
/// Most context base colours drawn per panel.
const MAX_CONTEXT: usize = 4000;

#[derive(ClapArgs)]
pub struct Args {
    #[command(flatten)]
    colours: ColourArgs,
    #[command(flatten)]
    out: OutputArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

/// One colour's construction, in construction-space coordinates.
struct Row {
    label: String,
    p: DVec3,
    /// Octant neighbours: corner and point.
    neighbours: Vec<(Corner, DVec3)>,
    /// The blended vertices (points), and the tetrahedron's name.
    vertices: Vec<DVec3>,
    /// Where a mapped colour was answered (P mapped toward the neutral axis), if it was.
    answered: Option<DVec3>,
    tetra: String,
    /// Base colours around P.
    context: Vec<DVec3>,
    /// The plotted box: low and high corner.
    lo: DVec3,
    hi: DVec3,
}

struct TetraFigure {
    rows: Vec<Row>,
    axes: [&'static str; 3],
    space: String,
}

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    if queries.len() > MAX_COLOURS {
        bail!("{} colours are too many for one tetra plot (at most {MAX_COLOURS})", queries.len());
    }
    let up = args.base.upsampler(&colorimeter)?;
    let mut rows = Vec::new();
    for q in &queries {
        let c = up.upsample_xyz(q.xyz)?;
        let p = up.to_construction_space(q.xyz);
        let neighbours: Vec<(Corner, DVec3)> = Corner::ALL
            .into_iter()
            .zip(up.octant_neighbours(q.xyz, Search::Index))
            .filter_map(|(corner, i)| Some((corner, up.base_point(i?))))
            .collect();
        let vertices: Vec<DVec3> = c.blend().iter().map(|v| up.base_point(v.index)).collect();
        let tetra: String = c.blend().iter().filter_map(|v| v.corner).map(|c| format!("{c:?}")).collect();
        let answered =
            (c.status == tetraspec::methods::Status::Mapped).then(|| up.to_construction_space(c.output_xyz));
        let shown = neighbours.iter().map(|n| n.1).chain(vertices.iter().copied()).chain([p]).chain(answered);
        let (mut lo, mut hi) = (p, p);
        for x in shown {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        let pad = ((hi - lo) * 0.12).max(DVec3::splat(1e-3));
        (lo, hi) = (lo - pad, hi + pad);
        let inside = |x: &DVec3| x.cmpge(lo).all() && x.cmple(hi).all();
        let context =
            style::thin((0..up.base().len()).map(|i| up.base_point(i)).filter(inside).collect(), MAX_CONTEXT);
        let tetra = format!(
            "{} ({}, {})",
            if tetra.is_empty() { format!("{} vertices", vertices.len()) } else { tetra },
            c.status.name(),
            c.step.name()
        );
        rows.push(Row { label: q.label.clone(), p, neighbours, vertices, answered, tetra, context, lo, hi });
    }
    let space = up.options().space;
    let axes = match space {
        ConstructionSpace::Xyz => ["X", "Y", "Z"],
        ConstructionSpace::Lab => ["L*", "a*", "b*"],
        ConstructionSpace::LinearRgb(_) => ["R", "G", "B"],
    };
    let space = match space {
        ConstructionSpace::LinearRgb(s) => format!("linear {s}"),
        other => other.to_string(),
    };
    style::save(&TetraFigure { rows, axes, space }, &args.out)
}

/// Width of the legend column, pixels.
const LEGEND_W: i32 = 250;
/// The smallest projection panel drawn, pixels (plotters spins on panels too small for axes).
const MIN_PANEL: u32 = 120;

/// The legend beside a row's projections.
fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, row: &Row) -> Result<()>
where
    DB::ErrorType: 'static,
{
    enum Mark {
        P,
        Answered,
        Edge,
        Dot(RGBColor, u32),
    }
    let blended = if row.vertices.len() == 4 { "chosen tetrahedron" } else { "blended vertices" };
    let mut entries = vec![(Mark::P, "P".to_string()), (Mark::Edge, blended.to_string())];
    if row.answered.is_some() {
        entries.push((Mark::Answered, "P mapped (answered colour)".to_string()));
    }
    for &(c, _) in &row.neighbours {
        entries.push((Mark::Dot(corner_colour(c), 5), format!("octant neighbour {c:?}")));
    }
    entries.push((Mark::Dot(RGBColor(170, 170, 170), 3), "base colours".to_string()));
    for (k, (mark, text)) in entries.iter().enumerate() {
        let y = 60 + 26 * k as i32;
        match mark {
            Mark::P => area.draw(&Cross::new((20, y), 6, BLACK.stroke_width(3))),
            Mark::Answered => area.draw(&Cross::new((20, y), 6, RED_EDGE.stroke_width(3))),
            Mark::Edge => area.draw(&PathElement::new([(8, y), (32, y)], RED_EDGE.stroke_width(2))),
            Mark::Dot(c, r) => area.draw(&Circle::new((20, y), *r, c.filled())),
        }
        .map_err(drawing)?;
        area.draw(&Text::new(text.as_str(), (40, y - 8), style::label_font())).map_err(drawing)?;
    }
    Ok(())
}

/// The colour of the tetrahedron's edges.
const RED_EDGE: RGBColor = RGBColor(200, 30, 30);

/// The corner colours: one per octant.
fn corner_colour(c: Corner) -> RGBColor {
    match c {
        Corner::H => RGBColor(140, 86, 75),
        c => style::palette(c as usize),
    }
}

impl Figure for TetraFigure {
    fn default_size(&self) -> (u32, u32) {
        (1500, 500 * self.rows.len() as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let rows = root.split_evenly((self.rows.len(), 1));
        for (row, area) in self.rows.iter().zip(&rows) {
            let title = format!("{} in {}: tetrahedron {}", row.label, self.space, row.tetra);
            let area = area.titled(&title, style::title_font()).map_err(drawing)?;
            let (w, h) = area.dim_in_pixel();
            if w < 3 * MIN_PANEL + LEGEND_W as u32 || h < MIN_PANEL {
                anyhow::bail!(
                    "a tetra plot needs at least {} x {} pixels per colour (use --size)",
                    3 * MIN_PANEL + LEGEND_W as u32,
                    MIN_PANEL + 40
                );
            }
            let (plots, legend) = area.split_horizontally(w as i32 - LEGEND_W);
            let panels = plots.split_evenly((1, 3));
            for (n, (a, b)) in [(0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
                self.draw_projection(&panels[n], row, a, b)?;
            }
            draw_legend(&legend, row)?;
        }
        Ok(())
    }
}

impl TetraFigure {
    fn draw_projection<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        row: &Row,
        a: usize,
        b: usize,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let xy = |v: DVec3| (v[a], v[b]);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(row.lo[a]..row.hi[a], row.lo[b]..row.hi[b])
            .map_err(drawing)?;
        chart
            .configure_mesh()
            .x_desc(self.axes[a])
            .y_desc(self.axes[b])
            .label_style(style::label_font())
            .light_line_style(TRANSPARENT)
            .draw()
            .map_err(drawing)?;
        // The octant planes through P.
        let grey = BLACK.mix(0.35);
        let (px, py) = xy(row.p);
        chart
            .draw_series([
                PathElement::new([(px, row.lo[b]), (px, row.hi[b])], grey),
                PathElement::new([(row.lo[a], py), (row.hi[a], py)], grey),
            ])
            .map_err(drawing)?;
        chart
            .draw_series(row.context.iter().map(|&v| Circle::new(xy(v), 2, BLACK.mix(0.18).filled())))
            .map_err(drawing)?;
        // The tetrahedron: every edge between its vertices.
        let red = RED_EDGE;
        let mut edges = Vec::new();
        for i in 0..row.vertices.len() {
            for j in i + 1..row.vertices.len() {
                edges.push(PathElement::new([xy(row.vertices[i]), xy(row.vertices[j])], red.stroke_width(2)));
            }
        }
        chart.draw_series(edges).map_err(drawing)?;
        // The octant neighbours, each with its corner letter.
        chart
            .draw_series(row.neighbours.iter().map(|&(c, v)| {
                EmptyElement::at(xy(v))
                    + Circle::new((0, 0), 5, corner_colour(c).filled())
                    + Text::new(format!("{c:?}"), (6, -14), style::label_font())
            }))
            .map_err(drawing)?;
        chart
            .draw_series(std::iter::once(
                EmptyElement::at((px, py))
                    + Cross::new((0, 0), 7, BLACK.stroke_width(3))
                    + Text::new("P", (9, 3), style::label_font()),
            ))
            .map_err(drawing)?;
        if let Some(a) = row.answered {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(xy(a))
                        + Cross::new((0, 0), 7, RED_EDGE.stroke_width(3))
                        + Text::new("P mapped", (9, 3), style::label_font()),
                ))
                .map_err(drawing)?;
        }
        Ok(())
    }
}
