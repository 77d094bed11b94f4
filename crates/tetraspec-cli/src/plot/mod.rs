//! `tetraspec plot`: figures of spectra, gamuts, tetrahedra, evaluations and metamers, written
//! as SVG or PNG by the output's extension (see [`style`] for what they share).
//!
//! - `spectrum`: the constructed spectrum and the vertex spectra it blends (the paper's Fig. 3b);
//! - `gamut`: the xy (or u'v') chromaticity diagram with the base colours (Fig. 1b, 1c);
//! - `tetra`: the octant neighbours and the chosen tetrahedron around P (Fig. 3a);
//! - `eval`: box plots of spectral and metamerism errors per method;
//! - `metamers`: swatches under D65, A and F11.

mod eval;
mod gamut;
mod metamers;
mod spectrum;
mod style;
mod tetra;

use anyhow::Result;
use clap::{Args as ClapArgs, Subcommand};
use tetraspec::color::RgbSpace;
use tetraspec::grid::DEFAULT_RESOLUTION;
use tetraspec::methods::sigmoid::SigmoidTable;

use crate::common::{BaseArgs, ViewingArgs};
use crate::method::{Engine, MethodKind, Table};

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
}

/// Runs `tetraspec plot ...`.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        PlotCommand::Spectrum(a) => spectrum::run(a),
        PlotCommand::Gamut(a) => gamut::run(a),
        PlotCommand::Tetra(a) => tetra::run(a),
        PlotCommand::Eval(a) => eval::run(a),
        PlotCommand::Metamers(a) => metamers::run(a),
    }
}

/// The methods a plot compares, and the resolution of the tables baked for them.
#[derive(ClapArgs, Clone, Debug)]
pub struct CompareArgs {
    /// Methods to compare, comma separated or repeated: tetra, grid, sigmoid.
    #[arg(long = "method", value_enum, value_delimiter = ',', value_name = "METHOD,...")]
    pub methods: Vec<MethodKind>,
    /// Nodes per axis of the grid baked for the grid method.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_RESOLUTION)]
    pub grid_resolution: usize,
    /// Nodes per axis of the sigmoid table baked for the sigmoid method.
    #[arg(long, value_name = "N", default_value_t = SigmoidTable::DEFAULT_RESOLUTION)]
    pub sigmoid_resolution: usize,
}

/// The method's name as the command line writes it.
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

    /// An engine per kind, in order: tables for `space` are baked in memory, a grid from the
    /// same upsampler as the direct construction.
    pub fn engines(
        &self,
        kinds: &[MethodKind],
        base: &BaseArgs,
        viewing: &ViewingArgs,
        space: RgbSpace,
    ) -> Result<Vec<(MethodKind, Engine)>> {
        let colorimeter = viewing.colorimeter()?;
        let needs_upsampler = kinds.iter().any(|k| matches!(k, MethodKind::Tetra | MethodKind::Grid));
        let mut up = if needs_upsampler { Some(base.upsampler(viewing)?) } else { None };
        let mut engines = Vec::new();
        for &kind in kinds {
            let engine = match kind {
                MethodKind::Grid => {
                    let up = up.as_ref().expect("built for the grid");
                    Engine::table(Table::bake_grid(up, space, self.grid_resolution)?, colorimeter.clone())
                }
                MethodKind::Sigmoid => Engine::table(
                    Table::bake_sigmoid(&colorimeter, space, self.sigmoid_resolution)?,
                    colorimeter.clone(),
                ),
                MethodKind::Tetra => continue,
            };
            engines.push((kind, engine));
        }
        if kinds.contains(&MethodKind::Tetra) {
            let tetra = Engine::Tetra(Box::new(up.take().expect("built for tetra")));
            let at = kinds.iter().position(|k| *k == MethodKind::Tetra).expect("present");
            engines.insert(at, (MethodKind::Tetra, tetra));
        }
        Ok(engines)
    }
}
