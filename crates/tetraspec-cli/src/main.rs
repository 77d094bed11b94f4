//! The `tetraspec` command line.
//!
//! The library never prints; this binary owns the terminal: results on stdout, progress bars
//! and one-line errors on stderr. Exit codes: 0 success, 2 bad input or usage, 1 anything else
//! (an output that could not be written).

mod bake;
mod bench;
mod colours;
mod common;
mod convert;
mod eval;
mod info;
mod method;
mod output;
mod plot;
mod render;
mod spectral_exr;
mod upsample;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Realistic reflectance spectra from colours, built from measured spectra.
#[derive(Parser)]
#[command(name = "tetraspec", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Construct reflectance spectra for colours (one colour, or a CSV of colours).
    Upsample(upsample::Args),
    /// Precompute a table file (a grid of constructions, or the sigmoid table) for constant-time lookups.
    Bake(bake::Args),
    /// Convert an RGB image (PNG, JPEG, OpenEXR) to a spectral OpenEXR image.
    Convert(convert::Args),
    /// Render a scene spectrally (path tracing; the paper's figures are in scenes/).
    Render(render::Args),
    /// Measure how close constructed spectra come to measured ones.
    Eval(eval::Args),
    /// Plots: spectra, gamut, tetrahedra, evaluation, metamers (SVG or PNG by extension).
    Plot(plot::Args),
    /// Version, base set sizes and defaults.
    Info(info::Args),
    /// Speed measurements.
    Bench(bench::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Upsample(a) => upsample::run(a),
        Command::Bake(a) => bake::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Render(a) => render::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Info(a) => info::run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, whatever the messages inside hold (a quoted CSV field, say).
            eprintln!("tetraspec: error: {}", format!("{e:#}").replace(['\r', '\n'], " "));
            ExitCode::from(if e.downcast_ref::<output::WriteFailure>().is_some() { 1 } else { 2 })
        }
    }
}
