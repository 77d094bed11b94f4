//! `tetraspec info`: version, base set sizes, defaults.

use crate::output::outln;
use anyhow::Result;
use clap::Args as ClapArgs;
use serde_json::json;
use tetraspec::base::{BaseSet, Bouguer, SurfaceSpectra};
use tetraspec::cie::{Illuminant, Observer};
use tetraspec::color::RgbSpace;
use tetraspec::construct::{ConstructionSpace, Options};
use tetraspec::maxent::Options as MaxentOptions;
use tetraspec::methods::MethodKind;
use tetraspec::tables::SigmoidTable;
use tetraspec::tables::grid::DEFAULT_RESOLUTION;

#[derive(ClapArgs)]
pub struct Args {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let munsell = BaseSet::munsell().len();
    let tm30 = BaseSet::tm30().len();
    let measured = BaseSet::measured_default();
    let bouguer = Bouguer::default();
    let full = measured.with_bouguer(&bouguer);
    let surface = SurfaceSpectra::default();
    let synthetic = surface.spectra(Observer::Cie1931).len();
    let options = Options::default();
    let spaces: Vec<&str> = RgbSpace::ALL.iter().map(|s| s.name()).collect();
    let observers: Vec<&str> = Observer::ALL.iter().map(|o| o.name()).collect();
    let lengths: Vec<String> = bouguer.lengths.iter().map(|l| l.to_string()).collect();
    if args.json {
        let v = json!({
            "version": env!("CARGO_PKG_VERSION"),
            "base": {
                "munsell": munsell, "tm30": tm30, "measured_unique": measured.len(),
                "with_bouguer": full.len(),
                "surface_synthetic": synthetic,
                "total": full.len() + synthetic,
            },
            "defaults": {
                "illuminant": "D65", "observer": "cie1931", "rgb_space": "srgb",
                "bouguer_mode": bouguer.mode.name(), "bouguer_lengths": bouguer.lengths,
                "construction_space": options.space.to_string(),
                "method": MethodKind::Tetra.name(),
                "maxent": MaxentOptions::default().to_string(),
                "grid_resolution": DEFAULT_RESOLUTION,
                "sigmoid_resolution": SigmoidTable::DEFAULT_RESOLUTION,
            },
            "illuminants": Illuminant::builtin_names(),
            "observers": observers,
            "rgb_spaces": spaces,
        });
        outln!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    outln!("tetraspec {}", env!("CARGO_PKG_VERSION"));
    outln!();
    outln!("embedded base set");
    outln!("  Munsell matt chips         {munsell:>6}");
    outln!("  IES TM-30-15 samples       {tm30:>6}");
    outln!("  unique measured spectra    {:>6}  (duplicates equal at 4 decimals removed)", measured.len());
    outln!("  with Bouguer generation    {:>6}  ({} l={})", full.len(), bouguer.mode, lengths.join(","));
    outln!(
        "  synthetic surface spectra  {synthetic:>6}  ({} directions, steepness {}, white, black)",
        surface.directions,
        surface.steepness
    );
    outln!("  total                      {:>6}", full.len() + synthetic);
    outln!();
    outln!("defaults");
    outln!("  illuminant D65, observer cie1931, RGB space srgb (linear unless --encoded)");
    outln!("  construction space {} (octants and distances), weights in XYZ", options.space);
    outln!("  Bouguer {} with l = {}", bouguer.mode, lengths.join(", "));
    outln!("  method tetra (the paper's construction); maxent: {}", MaxentOptions::default());
    outln!(
        "  grid table {DEFAULT_RESOLUTION}^3 nodes (f32), sigmoid table 3 x {}^3 nodes; both baked in memory unless --grid FILE",
        SigmoidTable::DEFAULT_RESOLUTION
    );
    outln!();
    outln!("illuminants   {}", Illuminant::builtin_names().join(" "));
    outln!("observers     {}", observers.join(" "));
    outln!("RGB spaces    {}", spaces.join(" "));
    let cs: Vec<String> = [ConstructionSpace::Xyz, ConstructionSpace::Lab]
        .iter()
        .map(|s| s.to_string())
        .chain(spaces.iter().map(|s| s.to_string()))
        .collect();
    outln!("construction spaces  {}", cs.join(" "));
    Ok(())
}
