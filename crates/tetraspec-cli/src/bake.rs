//! `tetraspec bake`: a precomputed table file for constant-time lookups.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use indicatif::{ProgressBar, ProgressStyle};
use tetraspec::color::RgbSpace;
use tetraspec::methods::{MethodKind, Recipe};
use tetraspec::tables::{SigmoidTable, Table, grid};

use crate::common::{BaseArgs, ViewingArgs};
use crate::method::{MaxentArgs, given, method_parser, shared_upsampler};
use crate::output::{check_writable, outln, write_atomically};

#[derive(ClapArgs)]
pub struct Args {
    /// RGB working space whose unit cube the table covers.
    #[arg(long, default_value = "srgb", value_name = "SPACE")]
    space: String,
    /// Nodes per axis [default: 16 for a grid, 64 for sigmoid].
    #[arg(long, value_name = "N", value_parser = crate::common::count_in(2..=SigmoidTable::MAX_RESOLUTION as u64))]
    resolution: Option<usize>,
    /// What the table holds: a grid of a direct method's constructions (maxent or tetra; grid
    /// is a grid of the default one), or the Jakob-Hanika 2019 sigmoid table (sigmoid).
    #[arg(long, value_parser = method_parser(), default_value = "tetra", value_name = "METHOD")]
    method: MethodKind,
    /// The table file to write.
    #[arg(long, short, value_name = "FILE")]
    output: PathBuf,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
    #[command(flatten)]
    maxent: MaxentArgs,
}

pub fn run(args: Args) -> Result<()> {
    let space: RgbSpace = args.space.parse()?;
    check_writable(&args.output, args.force)?;
    crate::output::refuse_inputs(&args.output, &[args.base.files(), args.viewing.files()].concat())?;
    let colorimeter = args.viewing.colorimeter()?;
    let recipe = match args.method {
        MethodKind::Sigmoid => Recipe {
            space,
            sigmoid_resolution: args.resolution.unwrap_or(SigmoidTable::DEFAULT_RESOLUTION),
            ..Recipe::new(MethodKind::Sigmoid)
        },
        MethodKind::Grid => Recipe { space, ..grid_recipe(args.resolution) },
        nodes if !nodes.is_table() => Recipe { space, grid_nodes: nodes, ..grid_recipe(args.resolution) },
        other => bail!("--method {other}: no table of it can be baked"),
    };
    let recipe = Recipe { maxent: args.maxent.options()?, ..recipe };
    let start = Instant::now();
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{spinner} baking {pos}/{len} [{bar:40}] {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let up = shared_upsampler(&[recipe.kind], &colorimeter, &args.base)?;
    let table = recipe.table(&colorimeter, given(&up), &progress)?;
    bar.finish_and_clear();
    let summary = match &table {
        Table::Grid(g) => format!(
            "grid {}^3 of {} constructions over {space}, {} mapped nodes",
            g.resolution(),
            g.nodes(),
            g.mapped_nodes().len()
        ),
        Table::Sigmoid(t) => format!("sigmoid table 3 x {}^3 over {space}", t.resolution()),
    };
    let mut bytes = Vec::new();
    table.write(&mut bytes)?;
    write_atomically(&args.output, args.force, |w| w.write_all(&bytes))?;
    outln!(
        "{}: {summary}, {} bytes, baked in {:.2} s",
        args.output.display(),
        bytes.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A grid of `resolution` (default 16) nodes per axis of the default construction.
fn grid_recipe(resolution: Option<usize>) -> Recipe {
    Recipe {
        grid_resolution: resolution.unwrap_or(grid::DEFAULT_RESOLUTION),
        ..Recipe::new(MethodKind::Grid)
    }
}
