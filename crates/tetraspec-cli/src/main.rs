//! The `tetraspec` command line.
//!
//! The library never prints; this binary owns the terminal: results on stdout, progress bars
//! and one-line errors on stderr. Exit codes: 0 success, 2 bad input or usage, 1 anything else
//! (an output that could not be written), 130 or 143 when interrupted by SIGINT or SIGTERM
//! (the unfinished outputs removed).

mod bake;
mod bench;
mod colours;
mod common;
mod convert;
mod eval;
mod info;
mod merge;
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
    /// Worker threads of every parallel step (0: all cores).
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u32).range(0..=1024))]
    threads: Option<u32>,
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
    /// Assemble render tiles and sample passes into the full image.
    Merge(merge::Args),
    /// Measure how close constructed spectra come to measured ones.
    Eval(eval::Args),
    /// Plots: spectra, gamut, tetrahedra, evaluation, metamers (SVG or PNG by extension).
    Plot(plot::Args),
    /// Version, base set sizes and defaults.
    Info(info::Args),
    /// Speed measurements.
    Bench(bench::Args),
}

/// Longest error line: a last guard should some message echo a long input whole.
const MAX_MESSAGE: usize = 2000;

/// Longest word (the user's text echoed) in a usage error.
const MAX_ECHO: usize = 200;

/// Clap's error as one line `tetraspec: error: ...` (its message, the user's text in it
/// abbreviated), exit code 2; help and version are printed in full, as clap does.
fn usage_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => e.exit(),
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprintln!("tetraspec: error: a subcommand is required (see tetraspec --help)");
        }
        _ => {
            // The message and its details (the missing options, the possible values), without
            // the tips and the usage that follow.
            let text = e.render().to_string();
            let parts: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
                .filter(|l| !l.is_empty() && !l.starts_with("tip:"))
                .collect();
            let message = parts.join(" ");
            let message = message.strip_prefix("error:").map_or(message.as_str(), str::trim_start);
            let message = if message.is_empty() { "invalid usage" } else { message };
            // Each long word (a value echoed) is shortened, so the option's name stays.
            let words: Vec<String> =
                message.split(' ').map(|w| tetraspec::input::abbreviate(w, MAX_ECHO)).collect();
            eprintln!("tetraspec: error: {}", words.join(" "));
        }
    }
    ExitCode::from(2)
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return usage_error(&e),
    };
    if let Err(e) = output::remove_unfinished_on_signal() {
        eprintln!("tetraspec: error: cannot watch for interruptions: {e}");
        return ExitCode::from(1);
    }
    let threads = cli.threads.unwrap_or(0) as usize;
    if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(threads).build_global() {
        eprintln!("tetraspec: error: --threads {threads}: cannot start the worker threads: {e}");
        return ExitCode::from(1);
    }
    let result = match cli.command {
        Command::Upsample(a) => upsample::run(a),
        Command::Bake(a) => bake::run(a),
        Command::Convert(a) => convert::run(a),
        Command::Render(a) => render::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Info(a) => info::run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line, whatever the messages inside hold (a quoted CSV field, say).
            let message = format!("{e:#}").replace(['\r', '\n'], " ");
            eprintln!("tetraspec: error: {}", tetraspec::input::abbreviate(&message, MAX_MESSAGE));
            ExitCode::from(if e.downcast_ref::<output::WriteFailure>().is_some() { 1 } else { 2 })
        }
    }
}
