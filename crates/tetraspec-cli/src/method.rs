//! `--method`: the direct construction, a grid of constructions, or the sigmoid table, behind
//! one interface for `upsample`, `eval` and `convert`.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use glam::{DMat3, DVec3};
use tetraspec::cie::Colorimeter;
use tetraspec::color::{Lab, RgbSpace, Xyz, delta_e2000};
use tetraspec::construct::{Upsampler, Vertex};
use tetraspec::eval::{Errors, RgbTable, evaluate};
use tetraspec::grid::{DEFAULT_RESOLUTION, Grid};
use tetraspec::methods::RgbToSpectrum;
use tetraspec::methods::sigmoid::SigmoidTable;
use tetraspec::spectrum::{SAMPLES, Spectrum};

use crate::common::{BaseArgs, ViewingArgs};

/// How spectra are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodKind {
    /// The direct tetrahedral construction (exact colour, a few microseconds per colour).
    Tetra,
    /// A grid of constructions over the RGB cube, blended trilinearly (constant time).
    Grid,
    /// The Jakob-Hanika 2019 sigmoid-polynomial table, the reference method.
    Sigmoid,
}

impl MethodKind {
    /// The name `--method` takes and reports print.
    pub fn name(self) -> &'static str {
        match self {
            MethodKind::Tetra => "tetra",
            MethodKind::Grid => "grid",
            MethodKind::Sigmoid => "sigmoid",
        }
    }
}

/// Choice of method and table.
#[derive(Args, Clone, Debug)]
pub struct MethodArgs {
    /// How spectra are made: tetra (direct construction), grid (table of constructions) or
    /// sigmoid (Jakob-Hanika 2019).
    #[arg(long, value_enum, default_value_t = MethodKind::Tetra)]
    pub method: MethodKind,
    /// A table file from `tetraspec bake` for the grid or sigmoid method; without it the table
    /// is baked in memory.
    #[arg(long, value_name = "FILE")]
    pub grid: Option<PathBuf>,
    /// Nodes per axis of a grid baked in memory.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_RESOLUTION)]
    pub grid_resolution: usize,
    /// Nodes per axis of a sigmoid table baked in memory.
    #[arg(long, value_name = "N", default_value_t = SigmoidTable::DEFAULT_RESOLUTION)]
    pub sigmoid_resolution: usize,
}

/// A loaded or baked table.
pub enum Table {
    /// A grid of constructions.
    Grid(Box<Grid>),
    /// A sigmoid table.
    Sigmoid(SigmoidTable),
}

impl Table {
    /// A grid of `up`'s constructions over `space`, baked in memory.
    pub fn bake_grid(up: &Upsampler, space: RgbSpace, resolution: usize) -> Result<Table> {
        Ok(Table::Grid(Box::new(Grid::bake(up, space, resolution, &|_, _| {})?)))
    }

    /// The sigmoid table for `space`, baked in memory.
    pub fn bake_sigmoid(colorimeter: &Colorimeter, space: RgbSpace, resolution: usize) -> Result<Table> {
        Ok(Table::Sigmoid(SigmoidTable::bake(colorimeter, space, resolution, &|_, _| {})?))
    }

    pub fn lookup(&self) -> &dyn RgbToSpectrum {
        match self {
            Table::Grid(g) => g.as_ref(),
            Table::Sigmoid(t) => t,
        }
    }

    /// The status of the lookup of `rgb`: `exact` for a grid cell of exact nodes, `fitted` for
    /// the sigmoid table (close, never exact), `mapped` outside the cube or a mapped cell.
    pub fn status(&self, rgb: [f32; 3]) -> &'static str {
        let tolerance = tetraspec::grid::CUBE_TOLERANCE;
        let inside = rgb.iter().all(|v| (-tolerance..=1.0 + tolerance).contains(v));
        match self {
            Table::Grid(g) if g.is_exact(rgb) => "exact",
            Table::Sigmoid(_) if inside => "fitted",
            _ => "mapped",
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Table::Grid(_) => "grid",
            Table::Sigmoid(_) => "sigmoid",
        }
    }

    /// Reads a table file of either kind; `expected` says which the user asked for.
    pub fn read(path: &std::path::Path, expected: MethodKind, colorimeter: &Colorimeter) -> Result<Table> {
        let name = path.display().to_string();
        let (header, payload) = tetraspec::grid::file::read_table(path)?;
        check_conditions(&name, &header.illuminant, &header.observer, colorimeter)?;
        if header.colorimeter_fingerprint != colorimeter.fingerprint() {
            bail!(
                "{name}: the table was made for another spectrum of illuminant {} than the one given (fingerprint {} vs {})",
                header.illuminant,
                header.colorimeter_fingerprint,
                colorimeter.fingerprint()
            );
        }
        let table = match header.kind.as_str() {
            tetraspec::grid::KIND => Table::Grid(Box::new(Grid::from_table(header, payload, &name)?)),
            tetraspec::methods::sigmoid::KIND => {
                Table::Sigmoid(SigmoidTable::from_table(&header, payload, &name)?)
            }
            other => bail!("{name}: unknown table kind '{other}'"),
        };
        if table.name() != expected.name() {
            bail!("{name}: this is a {} table: use --method {}", table.name(), table.name());
        }
        Ok(table)
    }
}

/// What answers colours.
pub enum Engine {
    Tetra(Box<Upsampler>),
    Table { table: Box<Table>, to_rgb: DMat3, colorimeter: Box<Colorimeter> },
}

/// A spectrum for a colour, however made.
pub struct Answer {
    pub spectrum: Spectrum,
    pub status: &'static str,
    pub step: &'static str,
    pub input_xyz: Xyz,
    pub output_xyz: Xyz,
    pub delta_e2000: f64,
    pub vertices: Vec<Vertex>,
}

impl MethodArgs {
    /// The engine for `space` (the table's space when a table is baked).
    pub fn engine(&self, base: &BaseArgs, viewing: &ViewingArgs, space: RgbSpace) -> Result<Engine> {
        let colorimeter = viewing.colorimeter()?;
        if self.grid.is_some() && self.method == MethodKind::Tetra {
            bail!("--grid needs --method grid");
        }
        let table = match (self.method, &self.grid) {
            (MethodKind::Tetra, _) => return Ok(Engine::Tetra(Box::new(base.upsampler(viewing)?))),
            (kind, Some(path)) => {
                let table = Table::read(path, kind, &colorimeter)?;
                let table_space = table.lookup().space();
                if table_space != space {
                    bail!(
                        "{}: the table is for {table_space}, not {space}: pass --space {table_space}",
                        path.display()
                    );
                }
                table
            }
            (MethodKind::Grid, None) => {
                Table::bake_grid(&base.upsampler(viewing)?, space, self.grid_resolution)?
            }
            (MethodKind::Sigmoid, None) => Table::bake_sigmoid(&colorimeter, space, self.sigmoid_resolution)?,
        };
        Ok(Engine::table(table, colorimeter))
    }
}

/// Fails unless a table made for `illuminant` / `observer` matches `colorimeter`.
pub fn check_conditions(
    name: &str,
    illuminant: &str,
    observer: &str,
    colorimeter: &Colorimeter,
) -> Result<()> {
    if illuminant != colorimeter.illuminant().name() || observer != colorimeter.observer().name() {
        bail!(
            "{name}: the table was made for {illuminant} / {observer}, not {} / {}: pass --illuminant {illuminant} --observer {observer}",
            colorimeter.illuminant().name(),
            colorimeter.observer()
        );
    }
    Ok(())
}

impl Engine {
    /// The engine of a table for colours under `colorimeter`.
    pub fn table(table: Table, colorimeter: Colorimeter) -> Engine {
        let to_rgb = colorimeter.rgb_to_xyz(table.lookup().space()).inverse();
        Engine::Table { table: Box::new(table), to_rgb, colorimeter: Box::new(colorimeter) }
    }

    /// The errors of this engine on measured `references` (see [`tetraspec::eval`]).
    pub fn evaluate(&self, references: &[Spectrum]) -> Result<Errors> {
        Ok(match self {
            Engine::Tetra(up) => evaluate(up.as_ref(), up.colorimeter(), references)?,
            Engine::Table { table, colorimeter, .. } => {
                evaluate(&RgbTable::new(table.lookup(), colorimeter), colorimeter, references)?
            }
        })
    }

    /// The upsampler, for the direct method.
    pub fn upsampler(&self) -> Option<&Upsampler> {
        match self {
            Engine::Tetra(up) => Some(up),
            Engine::Table { .. } => None,
        }
    }

    pub fn colorimeter(&self) -> &Colorimeter {
        match self {
            Engine::Tetra(up) => up.colorimeter(),
            Engine::Table { colorimeter, .. } => colorimeter,
        }
    }

    /// The spectrum for `xyz`.
    pub fn answer(&self, xyz: Xyz) -> Result<Answer> {
        match self {
            Engine::Tetra(up) => {
                let c = up.upsample_xyz(xyz)?;
                Ok(Answer {
                    status: c.status.name(),
                    step: c.step.name(),
                    delta_e2000: c.delta_e2000(),
                    input_xyz: c.input_xyz,
                    output_xyz: c.output_xyz,
                    vertices: c.vertices().to_vec(),
                    spectrum: c.spectrum,
                })
            }
            Engine::Table { table, to_rgb, colorimeter } => {
                if !xyz.is_finite() {
                    bail!("XYZ {:?} has a non-finite component", xyz.to_array());
                }
                let rgb = (*to_rgb * DVec3::from(xyz)).to_array().map(|v| v as f32);
                let mut out = [0f32; SAMPLES];
                table.lookup().spectrum(rgb, &mut out);
                let spectrum = Spectrum::new(out.map(f64::from));
                let output = colorimeter.xyz(&spectrum);
                let white = colorimeter.white();
                Ok(Answer {
                    status: table.status(rgb),
                    step: table.name(),
                    delta_e2000: delta_e2000(Lab::from_xyz(xyz, white), Lab::from_xyz(output, white)),
                    input_xyz: xyz,
                    output_xyz: output,
                    vertices: Vec::new(),
                    spectrum,
                })
            }
        }
    }
}
