//! `tetraspec plot`: figures of spectra, gamuts, tetrahedra, evaluations and metamers, written
//! as SVG or PNG by the output's extension (see [`style`] for what they share).
//!
//! - `spectrum`: the constructed spectrum and the vertex spectra it blends (the paper's Fig. 3b);
//! - `gamut`: the xy (or u'v') chromaticity diagram with the base colours (Fig. 1b, 1c);
//! - `tetra`: the octant neighbours and the chosen tetrahedron around P (Fig. 3a);
//! - `eval`: box plots of spectral and metamerism errors per method;
//! - `metamers`: swatches under D65, A and F11;
//! - `ramp`: a ramp of colours as swatch strips per method under D65, A and F11.

mod eval;
mod gamut;
mod metamers;
mod ramp;
mod spectrum;
mod style;
mod tetra;

use std::sync::Arc;

use anyhow::Result;
use clap::{Args as ClapArgs, Subcommand};
use tetraspec::cie::Colorimeter;
use tetraspec::color::RgbSpace;
use tetraspec::methods::{Method, MethodKind, Recipe};
use tetraspec::tables::SigmoidTable;
use tetraspec::tables::grid::DEFAULT_RESOLUTION;

use crate::common::BaseArgs;
use crate::method::{MaxentArgs, given, method_parser, shared_upsampler};

/// `tetraspec plot`.
#[derive(ClapArgs)]
pub struct Args {
    #[command(subcommand)]
    command: PlotCommand,
}

#[derive(Subcommand)]
enum PlotCommand {
    /// The constructed spectrum of each colour with the vertex spectra it blends, their weights
    /// and source sets (the paper's Figure 3b); --method overlays grid or sigmoid.
    Spectrum(spectrum::Args),
    /// The CIE 1931 xy (or --uv: CIE 1976 u'v') diagram: spectral locus, sRGB / Display P3 /
    /// Rec.2020 triangles, and the base colours, measured, Bouguer-generated and synthetic.
    Gamut(gamut::Args),
    /// A colour P in the construction space: base colours around it, the eight octant
    /// neighbours and the chosen tetrahedron, in three orthogonal projections.
    Tetra(tetra::Args),
    /// Box plots of spectral RMSE and metamerism (CIEDE2000 under A and F11) per method, on
    /// measured reflectances.
    Eval(eval::Args),
    /// Swatches under D65, A and F11 of measured spectra and each method's construction.
    Metamers(metamers::Args),
    /// A ramp from one colour to another as swatch strips per method under D65, A and F11:
    /// banding made visible.
    Ramp(ramp::Args),
}

/// Runs `tetraspec plot ...`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        PlotCommand::Spectrum(a) => spectrum::run(a),
        PlotCommand::Gamut(a) => gamut::run(a),
        PlotCommand::Tetra(a) => tetra::run(a),
        PlotCommand::Eval(a) => eval::run(a),
        PlotCommand::Metamers(a) => metamers::run(a),
        PlotCommand::Ramp(a) => ramp::run(a),
    }
}

/// The methods the comparing plots (eval, metamers, ramp) show unless `--method` says.
pub const COMPARED: [MethodKind; 4] =
    [MethodKind::Tetra, MethodKind::Maxent, MethodKind::Grid, MethodKind::Sigmoid];

/// The methods a plot compares, and the resolution of the tables baked for them.
#[derive(ClapArgs, Clone, Debug)]
pub struct CompareArgs {
    /// Methods to compare, comma separated or repeated: maxent, tetra, grid, sigmoid.
    #[arg(long = "method", value_parser = method_parser(), value_delimiter = ',', value_name = "METHOD,...")]
    pub methods: Vec<MethodKind>,
    /// Nodes per axis of the grid baked for the grid method.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_RESOLUTION, value_parser = crate::common::count_in(2..=tetraspec::tables::grid::MAX_RESOLUTION as u64))]
    pub grid_resolution: usize,
    /// The direct method whose constructions the grid's nodes hold (maxent or tetra)
    /// [default: the default direct method].
    #[arg(long, value_parser = method_parser(), value_name = "METHOD")]
    pub grid_construction: Option<MethodKind>,
    /// Nodes per axis of the sigmoid table baked for the sigmoid method.
    #[arg(long, value_name = "N", default_value_t = SigmoidTable::DEFAULT_RESOLUTION, value_parser = crate::common::count_in(2..=SigmoidTable::MAX_RESOLUTION as u64))]
    pub sigmoid_resolution: usize,
    #[command(flatten)]
    pub maxent: MaxentArgs,
}

impl CompareArgs {
    /// The methods given, in order and without repeats, or `default` when none is.
    pub fn kinds(&self, default: &[MethodKind]) -> Vec<MethodKind> {
        let given = if self.methods.is_empty() { default } else { &self.methods };
        let mut kinds: Vec<MethodKind> = Vec::new();
        for k in given {
            if !kinds.contains(k) {
                kinds.push(*k);
            }
        }
        kinds
    }

    /// A method per kind, in order, for colours under `colorimeter`: tables for `space` are
    /// baked in memory, from one upsampler that the direct construction shares.
    pub fn methods(
        &self,
        kinds: &[MethodKind],
        colorimeter: &Colorimeter,
        base: &BaseArgs,
        space: RgbSpace,
    ) -> Result<Vec<Arc<dyn Method>>> {
        let up = shared_upsampler(kinds, colorimeter, base)?;
        kinds
            .iter()
            .map(|&kind| {
                let d = Recipe::new(kind);
                let recipe = Recipe {
                    space,
                    grid_resolution: self.grid_resolution,
                    grid_nodes: self.grid_construction.unwrap_or(d.grid_nodes),
                    sigmoid_resolution: self.sigmoid_resolution,
                    maxent: self.maxent.options()?,
                    ..d
                };
                Ok(recipe.build(colorimeter, given(&up))?)
            })
            .collect()
    }
}
