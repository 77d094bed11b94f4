//! `tetraspec eval`: spectral and colour errors of the construction on measured reflectances.

use crate::output::outln;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::Args as ClapArgs;
use serde_json::json;
use tetraspec::color::RgbSpace;
use tetraspec::eval::{
    Coverage, CrossValidation, Ramps, Report, Smoothness, Summary, Tail, cross_validate, cube_coverage,
    evaluate, smoothness,
};
use tetraspec::methods::MethodKind;
use tetraspec::spectrum::read_spectra_csv;

use crate::common::{BaseArgs, ViewingArgs};
use crate::method::MethodArgs;

#[derive(ClapArgs)]
pub struct Args {
    /// Reflectances to reconstruct (CSV, repeatable); they are not part of the base. Without
    /// it: k-fold cross-validation over the measured base set.
    #[arg(long, value_name = "FILE")]
    reference: Vec<PathBuf>,
    /// Number of cross-validation folds.
    #[arg(long, default_value_t = 5, value_parser = crate::common::count_in(2..=100_000))]
    folds: usize,
    /// Seed of the fold assignment.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Reconstruct only the spectra whose colours lie in the unit cube of --space (the colours
    /// a table answers without clamping), so that a table and a direct method are compared on
    /// the same colours.
    #[arg(long)]
    inside_cube: bool,
    /// Also report the share of a 17^3 grid over each RGB space's unit cube inside the base hull.
    #[arg(long)]
    coverage: bool,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Segments of the smoothness ramps (0: no smoothness figures).
    #[arg(long, value_name = "N", default_value_t = 50, value_parser = crate::common::count_in(0..=10_000))]
    ramps: usize,
    /// Equal steps per ramp segment.
    #[arg(long, value_name = "N", default_value_t = 400, value_parser = crate::common::count_in(1..=100_000))]
    ramp_steps: usize,
    /// Seed of the ramps' ends.
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    ramp_seed: u64,
    /// RGB working space of a table method (grid, sigmoid).
    #[arg(long, default_value = "srgb", value_name = "SPACE")]
    space: String,
    #[command(flatten)]
    method: MethodArgs,
    #[command(flatten)]
    viewing: ViewingArgs,
    #[command(flatten)]
    base: BaseArgs,
}

pub fn run(args: Args) -> Result<()> {
    if args.folds < 2 {
        bail!("--folds must be at least 2");
    }
    let colorimeter = args.viewing.colorimeter()?;
    let space: RgbSpace = args.space.parse()?;
    let (mode, kind, errors) = if args.reference.is_empty() {
        if args.method.table.is_some() {
            bail!("cross-validation bakes a table per fold: --table FILE needs --reference");
        }
        let cv = CrossValidation {
            folds: args.folds,
            seed: args.seed,
            bouguer: args.base.bouguer()?,
            options: args.base.options()?,
            inside: args.inside_cube.then_some(space),
        };
        let mode = format!("{}-fold cross-validation over the measured base set", args.folds);
        let mut base = args.base.measured()?;
        if args.folds > base.len() {
            bail!("--folds {} is more than the {} measured spectra", args.folds, base.len());
        }
        args.base.add_surface(&mut base, colorimeter.observer())?;
        let kind = args.method.method.unwrap_or(MethodKind::Tetra);
        let recipe = args.method.recipe(kind, space)?;
        (mode, kind, cross_validate(&base, &colorimeter, &cv, &recipe)?)
    } else {
        let mut refs = Vec::new();
        for path in &args.reference {
            refs.extend(read_spectra_csv(path)?.spectra);
        }
        if args.inside_cube {
            refs.retain(|s| tetraspec::eval::in_cube(&colorimeter, space, s));
        }
        let method = args.method.build(&colorimeter, &args.base, space)?;
        let names: Vec<String> = args.reference.iter().map(|p| p.display().to_string()).collect();
        method.prepare(refs.len());
        (format!("reference {}", names.join(", ")), method.kind(), evaluate(method.as_ref(), &refs)?)
    };
    let report = errors.report();
    let ramps = Ramps {
        space,
        segments: args.ramps,
        steps: args.ramp_steps,
        seed: args.ramp_seed,
        ..Ramps::default()
    };
    if ramps.segments > 10_000 || !(1..=100_000).contains(&ramps.steps) {
        bail!("--ramps must be at most 10000 and --ramp-steps from 1 to 100000");
    }
    let smooth = if ramps.segments > 0 {
        // Along the ramps the method is built on the whole base set.
        let method = args.method.build(&colorimeter, &args.base, space)?;
        Some(smoothness(method.as_ref(), &ramps)?.summary())
    } else {
        None
    };
    let coverage: Vec<(String, Coverage)> = if args.coverage {
        let up = args.base.upsampler(&colorimeter)?;
        RgbSpace::ALL.iter().map(|&s| (s.name().to_string(), cube_coverage(&up, s, 17))).collect()
    } else {
        Vec::new()
    };
    let mut setup =
        format!("{}, {} / {}", args.base.describe(), colorimeter.illuminant().name(), colorimeter.observer());
    let recipe = args.method.recipe(kind, space)?;
    if kind == MethodKind::Maxent || (kind == MethodKind::Grid && recipe.grid_nodes == MethodKind::Maxent) {
        setup.push_str(&format!("; maxent {}", recipe.maxent));
    }
    if args.json {
        let cov: serde_json::Map<String, serde_json::Value> =
            coverage.iter().map(|(k, v)| (k.clone(), json!(v))).collect();
        outln!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "mode": mode,
                "setup": setup,
                "method": kind.name(),
                "report": report,
                "smoothness": smooth.as_ref().map(|s| json!({
                    "ramps": describe_ramps(&ramps),
                    "summary": s,
                })),
                "cube_coverage": cov,
            }))?
        );
    } else {
        print_table(&mode, &setup, &report);
        if let Some(s) = &smooth {
            print_smoothness(&ramps, s);
        }
        if !coverage.is_empty() {
            outln!();
            outln!("unit cube (17^3 grid)   in hull   realisable   max dE2000 of realisable mapped");
        }
        for (space, c) in &coverage {
            outln!(
                "  {space:<20} {:>7.1}%   {:>9.1}%   {:>8.3}",
                100.0 * c.in_hull,
                100.0 * c.realisable,
                c.shell_max_de2000
            );
        }
    }
    Ok(())
}

fn print_table(mode: &str, setup: &str, r: &Report) {
    outln!("evaluation: {mode}");
    outln!("setup:      {setup}");
    outln!("spectra:    {}", r.count);
    outln!();
    outln!("{:<24} {:>10} {:>10} {:>10}", "", "median", "p95", "max");
    let row =
        |name: &str, s: &Summary| outln!("{name:<24} {:>10.4} {:>10.4} {:>10.4}", s.median, s.p95, s.max);
    row("spectral RMSE 400-700", &r.rmse);
    row("round trip dE2000", &r.round_trip_de2000);
    row("metamerism A dE2000", &r.metamerism_a_de2000);
    row("metamerism F11 dE2000", &r.metamerism_f11_de2000);
    outln!();
    outln!("inside the base hull: {:.1}%", 100.0 * r.in_hull);
    outln!("answered by step:                   median RMSE");
    for (step, n) in &r.steps {
        outln!(
            "  {step:<20} {n:>7}  {:>5.1}%  {:>10.4}",
            100.0 * *n as f64 / r.count.max(1) as f64,
            r.step_rmse_median[step]
        );
    }
}

/// The ramps in words.
pub fn describe_ramps(r: &Ramps) -> String {
    format!(
        "{} segments of {} steps between random points of [{}, {}]^3 of linear {}, seed {}",
        r.segments, r.steps, r.range[0], r.range[1], r.space, r.seed
    )
}

fn print_smoothness(ramps: &Ramps, s: &Smoothness) {
    outln!();
    outln!("smoothness: {} ({} steps)", describe_ramps(ramps), s.steps);
    outln!("{:<24} {:>10} {:>10} {:>10}", "", "median", "p99", "max");
    let row = |name: &str, t: &Tail| outln!("{name:<24} {:>10.4} {:>10.4} {:>10.4}", t.median, t.p99, t.max);
    row("step dE2000 (own)", &s.own_de2000);
    row("step dE2000 under A", &s.a_de2000);
    row("step dE2000 under F11", &s.f11_de2000);
    row("largest spectral jump", &s.spectral_jump);
    outln!("steps between two steps of the method: {}", s.switches);
    let answered: Vec<String> = s.answered.iter().map(|(k, v)| format!("{k} {v}")).collect();
    outln!("ramp colours answered by: {}", answered.join(", "));
}
