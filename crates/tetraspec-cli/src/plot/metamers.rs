//! `tetraspec plot metamers`: swatches of each colour under D65, A and F11, side by side for
//! the measured spectrum (with `--reference`) and each method's spectrum for its colour.
//!
//! The spectra match under the viewing illuminant (D65 by default); under another light they
//! can differ, and the swatches show by how much. Each swatch is the spectrum's colour under
//! that light, adapted to D65 by Bradford (as an eye adapted to the light sees it) and shown in
//! sRGB; with a measured spectrum, the CIEDE2000 of each method's swatch to it is printed below.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use plotters::coord::Shift;
use plotters::prelude::*;
use tetraspec::color::delta_e2000;
use tetraspec::spectrum::{Spectrum, read_spectra_csv};

use super::CompareArgs;
use super::style::{self, Figure, LIGHTS, Light, OutputArgs, drawing};
use crate::colours::{ColourArgs, Query};
use crate::common::{BaseArgs, ViewingArgs};

/// Most rows one figure holds.
const MAX_ROWS: usize = 24;

#[derive(ClapArgs)]
pub struct Args {
    /// Measured reflectances (CSV): one row per spectrum, the measured swatch beside the
    /// constructions for its colour.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["hex", "rgb", "xyz", "input"])]
    reference: Option<PathBuf>,
    /// With --reference: how many of its spectra, from the first (default 12).
    #[arg(long, value_name = "N", requires = "reference", value_parser = crate::common::count_in(1..=10_000))]
    limit: Option<usize>,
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

/// One row: its label and, per light, the swatch colours (measured first when given) and the
/// CIEDE2000 of each to the measured one.
struct Row {
    label: String,
    swatches: Vec<[(RGBColor, Option<f64>); 3]>,
}

struct MetamerFigure {
    title: String,
    columns: Vec<String>,
    rows: Vec<Row>,
}

pub fn run(args: Args) -> Result<()> {
    args.out.check()?;
    if args.reference.is_none() && args.limit.is_some() {
        bail!("--limit goes with --reference (it counts the reference's spectra)");
    }
    let colorimeter = args.viewing.colorimeter()?;
    let (queries, measured): (Vec<Query>, Vec<Option<Spectrum>>) = match &args.reference {
        Some(path) => {
            let table = read_spectra_csv(path)?;
            let limit = args.limit.unwrap_or(12);
            if limit == 0 {
                bail!("--limit must be at least 1");
            }
            let n = table.len().min(limit);
            let queries = (0..n)
                .map(|i| Query {
                    label: table.names[i].clone(),
                    xyz: colorimeter.xyz(&table.spectra[i]),
                    line: None,
                })
                .collect();
            (queries, table.spectra.into_iter().take(n).map(Some).collect())
        }
        None => {
            let q = args.colours.queries(&colorimeter)?;
            let n = q.len();
            (q, vec![None; n])
        }
    };
    if queries.len() > MAX_ROWS {
        bail!("{} colours are too many for one plot (at most {MAX_ROWS})", queries.len());
    }
    let space = args.colours.space()?;
    let kinds = args.compare.kinds(&super::COMPARED);
    let methods = args.compare.methods(&kinds, &colorimeter, &args.base, space)?;
    let lights = Light::all(colorimeter.observer())?;
    let mut rows = Vec::new();
    for (q, m) in queries.iter().zip(&measured) {
        let mut spectra: Vec<Spectrum> = m.iter().cloned().collect();
        for method in &methods {
            spectra.push(method.answer_xyz(q.xyz)?.spectrum);
        }
        let swatches = spectra
            .iter()
            .map(|s| {
                std::array::from_fn(|l| {
                    let light = &lights[l];
                    let c = &light.colorimeter;
                    let de = m.as_ref().map(|m| delta_e2000(c.lab(c.xyz(m)), c.lab(c.xyz(s))));
                    (light.swatch(s), de)
                })
            })
            .collect();
        rows.push(Row { label: q.label.clone(), swatches });
    }
    let mut columns: Vec<String> = if args.reference.is_some() { vec!["measured".into()] } else { vec![] };
    columns.extend(kinds.iter().map(|k| k.name().to_string()));
    let title = format!(
        "spectra matched under {} / {}, shown under D65, A and F11 (adapted to D65){}",
        colorimeter.illuminant().name(),
        colorimeter.observer(),
        if args.reference.is_some() { "; dE2000 to measured below" } else { "" }
    );
    style::save(&MetamerFigure { title, columns, rows }, &args.out)
}

/// Swatch geometry in pixels.
const LABEL_W: i32 = 190;
const SWATCH_W: i32 = 74;
const SWATCH_H: i32 = 48;
const ROW_H: i32 = 72;
const GROUP_GAP: i32 = 28;
const HEADER_H: i32 = 86;

impl MetamerFigure {
    fn group_w(&self) -> i32 {
        self.columns.len() as i32 * SWATCH_W
    }
}

impl Figure for MetamerFigure {
    fn default_size(&self) -> (u32, u32) {
        let w = LABEL_W + 3 * (self.group_w() + GROUP_GAP) + 10;
        let h = HEADER_H + ROW_H * self.rows.len() as i32 + 10;
        (w.max(900) as u32, h as u32)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let font = style::label_font();
        let small: TextStyle = ("sans-serif", 12).into_font().into();
        root.draw(&Text::new(self.title.as_str(), (10, 10), style::label_font())).map_err(drawing)?;
        for (l, light) in LIGHTS.iter().enumerate() {
            let x0 = LABEL_W + l as i32 * (self.group_w() + GROUP_GAP);
            root.draw(&Text::new(format!("under {light}"), (x0, 38), style::title_font()))
                .map_err(drawing)?;
            for (c, name) in self.columns.iter().enumerate() {
                root.draw(&Text::new(name.as_str(), (x0 + c as i32 * SWATCH_W + 4, 64), font.clone()))
                    .map_err(drawing)?;
            }
        }
        for (r, row) in self.rows.iter().enumerate() {
            let y0 = HEADER_H + r as i32 * ROW_H;
            root.draw(&Text::new(row.label.as_str(), (10, y0 + SWATCH_H / 2 - 8), font.clone()))
                .map_err(drawing)?;
            for (c, swatch) in row.swatches.iter().enumerate() {
                for (l, (colour, de)) in swatch.iter().enumerate() {
                    let x = LABEL_W + l as i32 * (self.group_w() + GROUP_GAP) + c as i32 * SWATCH_W;
                    root.draw(&Rectangle::new([(x, y0), (x + SWATCH_W - 4, y0 + SWATCH_H)], colour.filled()))
                        .map_err(drawing)?;
                    if let Some(de) = de.filter(|_| c > 0) {
                        root.draw(&Text::new(format!("{de:.2}"), (x + 4, y0 + SWATCH_H + 3), small.clone()))
                            .map_err(drawing)?;
                    }
                }
            }
        }
        Ok(())
    }
}
