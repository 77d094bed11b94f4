//! `tetraspec upsample`: spectra for colours given on the command line or in a CSV file.

use std::io::Write;
use std::path::PathBuf;

use crate::colours::{ColourArgs, Query};
use crate::method::MethodArgs;
use anyhow::{Context, Result, bail};
use clap::{Args as ClapArgs, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use tetraspec::color::RgbSpace;
use tetraspec::methods::{Answer, Contribution, Method, emission};
use tetraspec::spectrum::{SAMPLES, Spectrum, wavelength, wavelengths};

use crate::common::{BaseArgs, ViewingArgs};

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

/// Colours answered at once: the bound on what the output holds in memory.
const BLOCK: usize = 4096;
/// Colours one worker answers and formats in a go.
const CHUNK: usize = 128;

pub fn run(args: Args) -> Result<()> {
    let space = args.colours.space()?;
    if args.colours.is_empty() {
        bail!("no colour given: use --hex, --rgb, --xyz or --input FILE");
    }
    if let Some(out) = &args.output {
        crate::output::check_writable(out, args.force)?;
        let mut inputs = [args.base.files(), args.viewing.files()].concat();
        inputs.extend(args.colours.input.as_deref());
        inputs.extend(args.method.table.as_deref());
        crate::output::refuse_inputs(out, &inputs)?;
    }
    // Inputs are checked before the (slower) method is built, so bad input fails at once.
    let colorimeter = args.viewing.colorimeter()?;
    let queries = args.colours.queries(&colorimeter)?;
    let method = args.method.build(&colorimeter, &args.base, space)?;
    let format =
        args.format.unwrap_or(if args.colours.input.is_some() { Format::Csv } else { Format::Table });
    let batch = Batch {
        method: method.as_ref(),
        queries: &queries,
        emission_space: args.emission.then_some(space),
        format,
        file: args.colours.input.as_deref(),
    };
    match &args.output {
        Some(path) => crate::output::write_file_atomically(path, args.force, |w| {
            batch.write(w, &|e| crate::output::WriteFailure(format!("{}: write failed: {e}", path.display())))
        }),
        None => {
            let stdout = std::io::stdout();
            let mut lock = stdout.lock();
            batch.write(&mut lock, &|e| {
                crate::output::quit_on_broken_pipe(&e);
                crate::output::WriteFailure(format!("writing to stdout: {e}"))
            })
        }
    }
}

/// The colours to answer and how the answers are written.
struct Batch<'a> {
    method: &'a dyn Method,
    queries: &'a [Query],
    /// Answer emissions of linear RGB of this space, if given.
    emission_space: Option<RgbSpace>,
    format: Format,
    /// The CSV file the colours come from, named in errors.
    file: Option<&'a std::path::Path>,
}

impl Batch<'_> {
    /// Answers the colours in blocks, each in parallel, and writes each block's text in order
    /// as soon as it is done: memory holds one block, whatever the number of colours. An error
    /// of `w` becomes `write_error`; a colour that cannot be answered stops the output there.
    fn write(
        &self,
        w: &mut dyn Write,
        write_error: &dyn Fn(std::io::Error) -> crate::output::WriteFailure,
    ) -> Result<()> {
        let n = self.queries.len();
        let bar = if n >= 2000 { ProgressBar::new(n as u64) } else { ProgressBar::hidden() };
        bar.set_style(
            ProgressStyle::with_template("{spinner} constructing {pos}/{len} colours [{bar:40}] {eta}")
                .expect("valid template")
                .progress_chars("=> "),
        );
        self.method.prepare(n);
        let io = |r: std::io::Result<()>| r.map_err(|e| anyhow::Error::new(write_error(e)));
        io(self.head(w))?;
        for (b, block) in self.queries.chunks(BLOCK).enumerate() {
            let texts = block
                .par_chunks(CHUNK)
                .enumerate()
                .map(|(c, chunk)| {
                    let mut text = Vec::new();
                    for (k, q) in chunk.iter().enumerate() {
                        let row = self.answer(q).with_context(|| q.place(self.file))?;
                        self.format_row(&mut text, b * BLOCK + c * CHUNK + k, q, &row)?;
                    }
                    bar.inc(chunk.len() as u64);
                    Ok(text)
                })
                .collect::<Result<Vec<_>>>();
            let texts = match texts {
                Ok(t) => t,
                Err(e) => {
                    bar.finish_and_clear();
                    return Err(e);
                }
            };
            for text in texts {
                io(w.write_all(&text))?;
            }
        }
        bar.finish_and_clear();
        io(self.tail(w).and_then(|()| w.flush()))
    }

    /// Answers one colour: as an emission if asked.
    fn answer(&self, q: &Query) -> tetraspec::Result<Row> {
        match self.emission_space {
            Some(space) => emission(self.method, space, q.xyz).map(|(answer, radiance)| {
                let scale = tetraspec::methods::emission_scale(
                    self.method.colorimeter().xyz_to_rgb_color(space, q.xyz),
                );
                Row { answer, emission: Some((scale, radiance)) }
            }),
            None => self.method.answer_xyz(q.xyz).map(|answer| Row { answer, emission: None }),
        }
    }

    /// What comes before the first row.
    fn head(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self.format {
            Format::Csv => {
                let mut out = csv::Writer::from_writer(w);
                let mut header = vec!["status".to_string(), "delta_e2000".to_string()];
                header.extend((0..SAMPLES).map(|i| format!("{}", wavelength(i))));
                out.write_record(&header)?;
                out.flush()
            }
            Format::Json if self.queries.len() > 1 => w.write_all(b"[\n"),
            Format::Json | Format::Table => Ok(()),
        }
    }

    /// What comes after the last row.
    fn tail(&self, w: &mut dyn Write) -> std::io::Result<()> {
        match self.format {
            Format::Json if self.queries.len() > 1 => w.write_all(b"\n]\n"),
            Format::Json => w.write_all(b"\n"),
            Format::Csv | Format::Table => Ok(()),
        }
    }

    /// Appends the text of row `index` to `out`.
    fn format_row(&self, out: &mut Vec<u8>, index: usize, q: &Query, r: &Row) -> std::io::Result<()> {
        match self.format {
            Format::Csv => write_csv_row(out, r),
            Format::Table => {
                if index > 0 {
                    writeln!(out)?;
                }
                write_table_row(out, self.method, q, r)
            }
            // The layout of `serde_json::to_writer_pretty` of the array: elements indented by
            // one level, separated by ",\n".
            Format::Json if self.queries.len() > 1 => {
                out.extend_from_slice(if index > 0 { b",\n  " } else { b"  " });
                let mut formatter = serde_json::ser::PrettyFormatter::new();
                serde_json::ser::Formatter::begin_array(&mut formatter, &mut std::io::sink())?;
                let mut ser = serde_json::Serializer::with_formatter(out, formatter);
                serde::Serialize::serialize(&json_of(self.method, q, r), &mut ser)?;
                Ok(())
            }
            Format::Json => Ok(serde_json::to_writer_pretty(out, &json_of(self.method, q, r))?),
        }
    }
}

/// One CSV row, written directly: its fields (a status name and numbers) never need quoting.
/// Numbers are printed by `zmij` in the shortest form that reads back exactly, as `serde_json`
/// prints them in the JSON output (`1.0`, `0.25`, `1.2e-10`), several times faster than `Display`.
fn write_csv_row(w: &mut Vec<u8>, r: &Row) -> std::io::Result<()> {
    let mut number = zmij::Buffer::new();
    w.extend_from_slice(r.answer.status().name().as_bytes());
    for v in std::iter::once(r.answer.delta_e2000()).chain(r.values().values().iter().copied()) {
        w.push(b',');
        w.extend_from_slice(number.format(v).as_bytes());
    }
    w.push(b'\n');
    Ok(())
}

/// A contribution's name and source set in the method's base set (empty for a table).
fn contribution_names<'a>(method: &'a dyn Method, c: &Contribution) -> (&'a str, &'a str) {
    method.base().map_or(("", ""), |base| (base.name(c.index), base.source(c.index).name.as_str()))
}

/// The blend, heaviest first.
fn by_weight(answer: &Answer) -> Vec<Contribution> {
    let mut blend = answer.blend.clone();
    blend.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    blend
}

/// The canonical grid, which every JSON row lists.
static WAVELENGTHS: std::sync::LazyLock<[f64; SAMPLES]> = std::sync::LazyLock::new(wavelengths);

/// One colour's JSON object, serialised straight from borrowed data (no `serde_json::Value`
/// per row), its keys in alphabetical order as a JSON map of them would have them.
#[derive(serde::Serialize)]
struct JsonRow<'a> {
    blend: Vec<JsonContribution<'a>>,
    blend_size: usize,
    delta_e2000: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    emission_scale: Option<f64>,
    illuminant: &'a str,
    input: &'a str,
    input_xyz: [f64; 3],
    method: &'static str,
    observer: &'static str,
    output_xyz: [f64; 3],
    #[serde(skip_serializing_if = "Option::is_none")]
    radiance: Option<&'a [f64]>,
    reflectance: &'a [f64],
    status: &'static str,
    step: &'static str,
    wavelengths_nm: &'static [f64],
}

/// One spectrum of a blend in the JSON output.
#[derive(serde::Serialize)]
struct JsonContribution<'a> {
    corner: Option<String>,
    index: usize,
    name: &'a str,
    source: &'a str,
    weight: f64,
}

fn json_of<'a>(method: &'a dyn Method, q: &'a Query, r: &'a Row) -> JsonRow<'a> {
    let colorimeter = method.colorimeter();
    let a = &r.answer;
    JsonRow {
        blend: by_weight(a)
            .iter()
            .filter(|c| c.weight >= JSON_MIN_WEIGHT)
            .map(|c| {
                let (name, source) = contribution_names(method, c);
                JsonContribution {
                    corner: c.corner.map(|k| format!("{k:?}")),
                    index: c.index,
                    name,
                    source,
                    weight: c.weight,
                }
            })
            .collect(),
        blend_size: a.blend.len(),
        delta_e2000: a.delta_e2000(),
        emission_scale: r.emission.as_ref().map(|e| e.0),
        illuminant: colorimeter.illuminant().name(),
        input: &q.label,
        input_xyz: a.input_xyz.to_array(),
        method: method.kind().name(),
        observer: colorimeter.observer().name(),
        output_xyz: a.output_xyz.to_array(),
        radiance: r.emission.as_ref().map(|e| e.1.values().as_slice()),
        reflectance: a.spectrum.values(),
        status: a.status().name(),
        step: a.provenance.step_name(),
        wavelengths_nm: WAVELENGTHS.as_slice(),
    }
}

fn write_table_row(w: &mut dyn Write, method: &dyn Method, q: &Query, r: &Row) -> std::io::Result<()> {
    let colorimeter = method.colorimeter();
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
    Ok(())
}
