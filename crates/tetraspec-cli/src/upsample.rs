//! `tetraspec upsample`: spectra for colours given on the command line or in a CSV file.

use std::io::Write;
use std::path::PathBuf;

use crate::colours::{ColourArgs, Query};
use crate::method::{Answer, Engine, MethodArgs};
use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde_json::json;
use tetraspec::spectrum::{SAMPLES, wavelength, wavelengths};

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

pub fn run(args: Args) -> Result<()> {
    let space = args.colours.space()?;
    if args.colours.is_empty() {
        bail!("no colour given: use --hex, --rgb, --xyz or --input FILE");
    }
    if let Some(out) = &args.output {
        crate::output::check_writable(out, args.force)?;
    }
    // Inputs are checked before the (slower) upsampler is built, so bad input fails at once.
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    let engine = args.method.engine(&args.base, &args.viewing, space)?;
    let results = construct_all(&engine, &queries)?;
    let format =
        args.format.unwrap_or(if args.colours.input.is_some() { Format::Csv } else { Format::Table });
    let render = |w: &mut dyn Write| match format {
        Format::Table => write_table(w, &engine, &queries, &results),
        Format::Csv => write_csv(w, &results),
        Format::Json => write_json(w, &engine, &queries, &results),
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

fn construct_all(engine: &Engine, queries: &[Query]) -> Result<Vec<Answer>> {
    let bar =
        if queries.len() >= 2000 { ProgressBar::new(queries.len() as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{spinner} constructing {pos}/{len} colours [{bar:40}] {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let results = queries
        .par_iter()
        .map(|q| {
            let r = engine.answer(q.xyz).with_context(|| q.label.clone());
            bar.inc(1);
            r
        })
        .collect::<Result<Vec<_>>>();
    bar.finish_and_clear();
    results
}

fn write_csv(w: &mut dyn Write, results: &[Answer]) -> std::io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    let mut header = vec!["status".to_string(), "delta_e2000".to_string()];
    header.extend((0..SAMPLES).map(|i| format!("{}", wavelength(i))));
    out.write_record(&header)?;
    for r in results {
        let mut rec = vec![r.status.to_string(), format!("{}", r.delta_e2000)];
        rec.extend(r.spectrum.values().iter().map(|v| format!("{v}")));
        out.write_record(&rec)?;
    }
    out.flush()
}

/// A vertex's name and source set, when the direct construction made the answer.
fn vertex_names(engine: &Engine, index: usize) -> (String, String) {
    engine
        .upsampler()
        .map(|up| (up.base().name(index).to_string(), up.base().source(index).name.clone()))
        .unwrap_or_default()
}

fn json_of(engine: &Engine, q: &Query, r: &Answer) -> serde_json::Value {
    let colorimeter = engine.colorimeter();
    json!({
        "input": q.label,
        "illuminant": colorimeter.illuminant().name(),
        "observer": colorimeter.observer().name(),
        "input_xyz": r.input_xyz.to_array(),
        "output_xyz": r.output_xyz.to_array(),
        "status": r.status,
        "step": r.step,
        "delta_e2000": r.delta_e2000,
        "wavelengths_nm": wavelengths().to_vec(),
        "reflectance": r.spectrum.values().to_vec(),
        "vertices": r.vertices.iter().map(|v| {
            let (name, source) = vertex_names(engine, v.index);
            json!({
                "index": v.index,
                "weight": v.weight,
                "corner": v.corner.map(|c| format!("{c:?}")),
                "name": name,
                "source": source,
            })
        }).collect::<Vec<_>>(),
    })
}

fn write_json(
    w: &mut dyn Write,
    engine: &Engine,
    queries: &[Query],
    results: &[Answer],
) -> std::io::Result<()> {
    let value = if results.len() == 1 {
        json_of(engine, &queries[0], &results[0])
    } else {
        serde_json::Value::Array(queries.iter().zip(results).map(|(q, r)| json_of(engine, q, r)).collect())
    };
    serde_json::to_writer_pretty(&mut *w, &value)?;
    writeln!(w)
}

fn write_table(
    w: &mut dyn Write,
    engine: &Engine,
    queries: &[Query],
    results: &[Answer],
) -> std::io::Result<()> {
    let colorimeter = engine.colorimeter();
    for (n, (q, r)) in queries.iter().zip(results).enumerate() {
        if n > 0 {
            writeln!(w)?;
        }
        let [x, y, z] = r.input_xyz.to_array();
        let [ox, oy, oz] = r.output_xyz.to_array();
        writeln!(w, "colour      {}", q.label)?;
        writeln!(
            w,
            "input XYZ   {x:.6} {y:.6} {z:.6}  ({} / {})",
            colorimeter.illuminant().name(),
            colorimeter.observer()
        )?;
        writeln!(w, "output XYZ  {ox:.6} {oy:.6} {oz:.6}")?;
        writeln!(w, "status      {} ({}), round-trip dE2000 {:.2e}", r.status, r.step, r.delta_e2000)?;
        if !r.vertices.is_empty() {
            writeln!(w, "blend of    {} base spectra:", r.vertices.len())?;
        }
        for v in &r.vertices {
            let corner = v.corner.map_or(String::new(), |c| format!("{c:?} "));
            let (name, source) = vertex_names(engine, v.index);
            writeln!(w, "  {corner}{:>6.4}  #{:<6} {:<14} {source}", v.weight, v.index, name)?;
        }
        writeln!(w, "wavelength_nm reflectance")?;
        for (l, v) in wavelengths().iter().zip(r.spectrum.values()) {
            writeln!(w, "{l:>13} {v:.6}")?;
        }
    }
    Ok(())
}
