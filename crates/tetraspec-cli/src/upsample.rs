//! `tetraspec upsample`: spectra for colours given on the command line or in a CSV file.

use std::io::Write;
use std::path::PathBuf;

use crate::colours::{ColourArgs, Query};
use crate::method::MethodArgs;
use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;
use tetraspec::color::RgbSpace;
use tetraspec::methods::{Answer, Contribution, Method, emission};
use tetraspec::spectrum::{SAMPLES, Spectrum, wavelength, wavelengths};

use crate::common::{BaseArgs, ViewingArgs};
use crate::output::write_atomically;

#[derive(ClapArgs)]
pub struct Args {
    #[command(flatten)]
    colours: ColourArgs,
    /// Write the result to this file instead of stdout (whole or not at all).
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Overwrite --output if it exists.
    #[arg(long)]
    force: bool,
    /// Output format (default: table for single colours, csv for --input).
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// Take each colour as an emitter's RGB radiance and print the emitted spectrum, as the
    /// renderer makes RGB lights: s R(rgb / s) S with s = 2 max(rgb) (linear RGB of --space)
    /// and S the illuminant at luminance 1.
    #[arg(long)]
    emission: bool,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    Table,
    Csv,
    Json,
}

/// Contributions listed by the table format, heaviest first; the rest are counted.
const TABLE_CONTRIBUTIONS: usize = 8;
/// Contributions the JSON format lists: all with at least this weight.
const JSON_MIN_WEIGHT: f64 = 1e-6;

/// One answered colour: the reflectance's answer, and for an emission its radiance and scale.
struct Row {
    answer: Answer,
    emission: Option<(f64, Spectrum)>,
}

impl Row {
    /// What is printed: the radiance of an emission, else the reflectance.
    fn values(&self) -> &Spectrum {
        self.emission.as_ref().map_or(&self.answer.spectrum, |e| &e.1)
    }
}

pub fn run(args: Args) -> Result<()> {
    let space = args.colours.space()?;
    if args.colours.is_empty() {
        bail!("no colour given: use --hex, --rgb, --xyz or --input FILE");
    }
    if let Some(out) = &args.output {
        crate::output::check_writable(out, args.force)?;
    }
    // Inputs are checked before the (slower) method is built, so bad input fails at once.
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    let method = args.method.build(&colorimeter, &args.base, space)?;
    let rows = construct_all(method.as_ref(), &queries, args.emission.then_some(space))?;
    let format =
        args.format.unwrap_or(if args.colours.input.is_some() { Format::Csv } else { Format::Table });
    let render = |w: &mut dyn Write| match format {
        Format::Table => write_table(w, method.as_ref(), &queries, &rows),
        Format::Csv => write_csv(w, &rows),
        Format::Json => write_json(w, method.as_ref(), &queries, &rows),
    };
    match &args.output {
        Some(path) => write_atomically(path, args.force, render),
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            render(&mut lock)
                .inspect_err(crate::output::quit_on_broken_pipe)
                .map_err(|e| crate::output::WriteFailure(format!("writing to stdout: {e}")).into())
        }
    }
}

/// Answers every query, in parallel; as emissions of linear RGB of the space, if one is given.
fn construct_all(
    method: &dyn Method,
    queries: &[Query],
    emission_space: Option<RgbSpace>,
) -> Result<Vec<Row>> {
    let bar =
        if queries.len() >= 2000 { ProgressBar::new(queries.len() as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{spinner} constructing {pos}/{len} colours [{bar:40}] {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    method.prepare(queries.len());
    let results = queries
        .par_iter()
        .map(|q| {
            let row = match emission_space {
                Some(space) => emission(method, space, q.xyz).map(|(answer, radiance)| {
                    let scale = tetraspec::methods::emission_scale(
                        method.colorimeter().xyz_to_rgb_color(space, q.xyz),
                    );
                    Row { answer, emission: Some((scale, radiance)) }
                }),
                None => method.answer_xyz(q.xyz).map(|answer| Row { answer, emission: None }),
            };
            bar.inc(1);
            row.with_context(|| q.label.clone())
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
    results
}

fn write_csv(w: &mut dyn Write, rows: &[Row]) -> std::io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    let mut header = vec!["status".to_string(), "delta_e2000".to_string()];
    header.extend((0..SAMPLES).map(|i| format!("{}", wavelength(i))));
    out.write_record(&header)?;
    for r in rows {
        let mut rec = vec![r.answer.status().name().to_string(), format!("{}", r.answer.delta_e2000())];
        rec.extend(r.values().values().iter().map(|v| format!("{v}")));
        out.write_record(&rec)?;
    }
    out.flush()
}

/// A contribution's name and source set in the method's base set.
fn contribution_names(method: &dyn Method, c: &Contribution) -> (String, String) {
    method
        .base()
        .map(|base| (base.name(c.index).to_string(), base.source(c.index).name.clone()))
        .unwrap_or_default()
}

/// The blend, heaviest first.
fn by_weight(answer: &Answer) -> Vec<Contribution> {
    let mut blend = answer.blend.clone();
    blend.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    blend
}

fn json_of(method: &dyn Method, q: &Query, r: &Row) -> serde_json::Value {
    let colorimeter = method.colorimeter();
    let a = &r.answer;
    let mut v = json!({
        "input": q.label,
        "method": method.kind().name(),
        "illuminant": colorimeter.illuminant().name(),
        "observer": colorimeter.observer().name(),
        "input_xyz": a.input_xyz.to_array(),
        "output_xyz": a.output_xyz.to_array(),
        "status": a.status().name(),
        "step": a.provenance.step_name(),
        "delta_e2000": a.delta_e2000(),
        "wavelengths_nm": wavelengths().to_vec(),
        "reflectance": a.spectrum.values().to_vec(),
        "blend_size": a.blend.len(),
        "blend": by_weight(a).iter().filter(|c| c.weight >= JSON_MIN_WEIGHT).map(|c| {
            let (name, source) = contribution_names(method, c);
            json!({
                "index": c.index,
                "weight": c.weight,
                "corner": c.corner.map(|k| format!("{k:?}")),
                "name": name,
                "source": source,
            })
        }).collect::<Vec<_>>(),
    });
    if let Some((scale, radiance)) = &r.emission {
        v["emission_scale"] = json!(scale);
        v["radiance"] = json!(radiance.values().to_vec());
    }
    v
}

fn write_json(
    w: &mut dyn Write,
    method: &dyn Method,
    queries: &[Query],
    rows: &[Row],
) -> std::io::Result<()> {
    let value = if rows.len() == 1 {
        json_of(method, &queries[0], &rows[0])
    } else {
        serde_json::Value::Array(queries.iter().zip(rows).map(|(q, r)| json_of(method, q, r)).collect())
    };
    serde_json::to_writer_pretty(&mut *w, &value)?;
    writeln!(w)
}

fn write_table(
    w: &mut dyn Write,
    method: &dyn Method,
    queries: &[Query],
    rows: &[Row],
) -> std::io::Result<()> {
    let colorimeter = method.colorimeter();
    for (n, (q, r)) in queries.iter().zip(rows).enumerate() {
        if n > 0 {
            writeln!(w)?;
        }
        let a = &r.answer;
        let [x, y, z] = a.input_xyz.to_array();
        let [ox, oy, oz] = a.output_xyz.to_array();
        writeln!(w, "colour      {}", q.label)?;
        writeln!(
            w,
            "input XYZ   {x:.6} {y:.6} {z:.6}  ({} / {})",
            colorimeter.illuminant().name(),
            colorimeter.observer()
        )?;
        if let Some((scale, _)) = &r.emission {
            writeln!(w, "emission    radiance = {scale:.6} x reflectance of XYZ / {scale:.6} x illuminant")?;
        }
        writeln!(w, "output XYZ  {ox:.6} {oy:.6} {oz:.6}")?;
        writeln!(
            w,
            "status      {} ({} {}), round-trip dE2000 {:.2e}",
            a.status().name(),
            method.kind(),
            a.provenance.step_name(),
            a.delta_e2000()
        )?;
        if !a.blend.is_empty() {
            writeln!(w, "blend of    {} base spectra:", a.blend.len())?;
        }
        let blend = by_weight(a);
        for c in blend.iter().take(TABLE_CONTRIBUTIONS) {
            let corner = c.corner.map_or(String::new(), |k| format!("{k:?} "));
            let (name, source) = contribution_names(method, c);
            writeln!(w, "  {corner}{:>6.4}  #{:<6} {:<14} {source}", c.weight, c.index, name)?;
        }
        if blend.len() > TABLE_CONTRIBUTIONS {
            let rest: f64 = blend[TABLE_CONTRIBUTIONS..].iter().map(|c| c.weight).sum();
            writeln!(w, "  ... {} more with weight {rest:.4} in all", blend.len() - TABLE_CONTRIBUTIONS)?;
        }
        let what = if r.emission.is_some() { "radiance" } else { "reflectance" };
        writeln!(w, "wavelength_nm {what}")?;
        for (l, v) in wavelengths().iter().zip(r.values().values()) {
            writeln!(w, "{l:>13} {v:.6}")?;
        }
    }
    Ok(())
}
