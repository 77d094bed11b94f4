//! `--method` and `--table`: which [`Method`] makes the spectra, for every command that
//! makes them. A table file says what it is: `--table FILE` alone picks its kind.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, anyhow, bail};
use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use tetraspec::cie::Colorimeter;
use tetraspec::color::RgbSpace;
use tetraspec::construct::Upsampler;
use tetraspec::maxent::Options as MaxentOptions;
use tetraspec::methods::{Method, MethodKind, Recipe};
use tetraspec::tables::{self, Expected, SigmoidTable};

use crate::common::BaseArgs;

/// The parser of method names, listing them in `--help`.
pub fn method_parser() -> impl TypedValueParser<Value = MethodKind> {
    PossibleValuesParser::new(MethodKind::ALL.map(MethodKind::name)).try_map(|s| s.parse::<MethodKind>())
}

/// Choice of method and table.
#[derive(Args, Clone, Debug)]
pub struct MethodArgs {
    /// How spectra are made: tetra (the paper's construction), maxent (maximum-entropy blend
    /// of measured neighbours: smooth in the colour), grid (table of constructions) or sigmoid
    /// (Jakob-Hanika 2019) [default: tetra, or the kind of the --table file].
    #[arg(long, value_parser = method_parser(), value_name = "METHOD")]
    pub method: Option<MethodKind>,
    /// A table file from `tetraspec bake` (a grid or a sigmoid table); the file's kind decides
    /// the method. Without it a table method is baked in memory.
    #[arg(long, visible_alias = "grid", value_name = "FILE")]
    pub table: Option<PathBuf>,
    /// Nodes per axis of a grid baked in memory.
    #[arg(long, value_name = "N", default_value_t = tables::grid::DEFAULT_RESOLUTION, value_parser = crate::common::count_in(2..=tables::grid::MAX_RESOLUTION as u64))]
    pub grid_resolution: usize,
    /// The direct method whose constructions a grid baked in memory holds [default: the
    /// default direct method].
    #[arg(long, value_parser = method_parser(), value_name = "METHOD")]
    pub grid_construction: Option<MethodKind>,
    /// Nodes per axis of a sigmoid table baked in memory.
    #[arg(long, value_name = "N", default_value_t = SigmoidTable::DEFAULT_RESOLUTION, value_parser = crate::common::count_in(2..=SigmoidTable::MAX_RESOLUTION as u64))]
    pub sigmoid_resolution: usize,
    #[command(flatten)]
    pub maxent: MaxentArgs,
}

impl MethodArgs {
    /// The recipe for `kind` with these settings, for tables over `space`.
    pub fn recipe(&self, kind: MethodKind, space: RgbSpace) -> Result<Recipe> {
        let d = Recipe::new(kind);
        Ok(Recipe {
            space,
            grid_resolution: self.grid_resolution,
            grid_nodes: self.grid_construction.unwrap_or(d.grid_nodes),
            sigmoid_resolution: self.sigmoid_resolution,
            maxent: self.maxent.options()?,
            ..d
        })
    }

    /// The method for colours under `colorimeter` and RGB of `space`: the `--table` file, or
    /// the `--method` built in memory (from the base set of `base` where it needs one).
    pub fn build(
        &self,
        colorimeter: &Colorimeter,
        base: &BaseArgs,
        space: RgbSpace,
    ) -> Result<Arc<dyn Method>> {
        self.build_in(colorimeter, base, space, true)
    }

    /// [`MethodArgs::build`], refusing a `--table` file of another space than `space` only
    /// where `check_space` (a caller that converts its colours to the table's space does not
    /// need it to be `space`).
    pub fn build_in(
        &self,
        colorimeter: &Colorimeter,
        base: &BaseArgs,
        space: RgbSpace,
        check_space: bool,
    ) -> Result<Arc<dyn Method>> {
        let Some(path) = &self.table else {
            let recipe = self.recipe(self.method.unwrap_or(MethodKind::Tetra), space)?;
            let up = shared_upsampler(&[recipe.kind], colorimeter, base)?;
            return Ok(recipe.build(colorimeter, given(&up))?);
        };
        if let Some(kind) = self.method.filter(|k| !k.is_table()) {
            bail!(
                "--table {}: --method {kind} makes spectra directly, not from a table file: drop one of them",
                path.display()
            );
        }
        // A base set given along with a table must be the one the table was baked from.
        let base_fingerprint =
            if base.is_default() { None } else { base.upsampler(colorimeter)?.base_fingerprint() };
        let expected = Expected { kind: self.method, space: check_space.then_some(space), base_fingerprint };
        let table = tables::read(path, colorimeter, &expected).map_err(with_hint)?;
        Ok(table.into_method())
    }
}

/// The settings of the maximum-entropy blend (`maxent`), each the library's default unless
/// given.
#[derive(Args, Clone, Debug, Default)]
pub struct MaxentArgs {
    /// maxent: where distances are taken (xyz, lab or a linear RGB space).
    #[arg(long, value_name = "SPACE")]
    pub maxent_space: Option<String>,
    /// maxent: the neighbour count k that sets the radius.
    #[arg(long, value_name = "K", value_parser = crate::common::count_in(1..=1024))]
    pub neighbours: Option<usize>,
    /// maxent: the radius factor c (radius = c times the scale).
    #[arg(long, value_name = "C")]
    pub radius: Option<f64>,
    /// maxent: how the radius's scale is found: kth (the k-th nearest distance) or smooth (a
    /// smooth neighbour count).
    #[arg(long, value_name = "RULE")]
    pub radius_scale: Option<String>,
    /// maxent: the prior kernel: triweight, biweight or smooth:A.
    #[arg(long, value_name = "KERNEL")]
    pub kernel: Option<String>,
    /// maxent: the prior factor of the synthetic surface spectra (0: only when widened).
    #[arg(long, value_name = "T")]
    pub surface_weight: Option<f64>,
    /// maxent: the neighbour count of the surface spectra's radius.
    #[arg(long, value_name = "K", value_parser = crate::common::count_in(1..=1024))]
    pub surface_neighbours: Option<usize>,
    /// maxent: the radius factor of the surface spectra.
    #[arg(long, value_name = "C")]
    pub surface_radius: Option<f64>,
    /// maxent: blend every N-th of the synthetic surface spectra (1: all).
    #[arg(long, value_name = "N", value_parser = crate::common::count_in(1..=1000))]
    pub surface_stride: Option<usize>,
    /// maxent: whether the Bouguer spectra are blended (true or false).
    #[arg(long, value_name = "BOOL")]
    pub blend_bouguer: Option<bool>,
}

impl MaxentArgs {
    /// The options: the library's defaults for what is not given.
    pub fn options(&self) -> Result<MaxentOptions> {
        let d = MaxentOptions::default();
        Ok(MaxentOptions {
            space: self.maxent_space.as_deref().map(str::parse).transpose()?.unwrap_or(d.space),
            neighbours: self.neighbours.unwrap_or(d.neighbours),
            radius: self.radius.unwrap_or(d.radius),
            scale: self.radius_scale.as_deref().map(str::parse).transpose()?.unwrap_or(d.scale),
            kernel: self.kernel.as_deref().map(str::parse).transpose()?.unwrap_or(d.kernel),
            surface_weight: self.surface_weight.unwrap_or(d.surface_weight),
            surface_neighbours: self.surface_neighbours.unwrap_or(d.surface_neighbours),
            surface_radius: self.surface_radius.unwrap_or(d.surface_radius),
            bouguer: self.blend_bouguer.unwrap_or(d.bouguer),
            surface_stride: self.surface_stride.unwrap_or(d.surface_stride),
            widen: d.widen,
        })
    }
}

/// The upsampler of `base` under `colorimeter` when one of `kinds` needs one (the sigmoid
/// table needs none), built once for all of them.
pub fn shared_upsampler(
    kinds: &[MethodKind],
    colorimeter: &Colorimeter,
    base: &BaseArgs,
) -> Result<Option<Arc<Upsampler>>> {
    Ok(match kinds.iter().any(|k| k.uses_base()) {
        true => Some(Arc::new(base.upsampler(colorimeter)?)),
        false => None,
    })
}

/// Hands a [`Recipe`] the upsampler [`shared_upsampler`] built.
pub fn given(up: &Option<Arc<Upsampler>>) -> impl FnOnce() -> tetraspec::Result<Arc<Upsampler>> + '_ {
    move || up.clone().ok_or_else(|| tetraspec::Error::InvalidParameter("no base set was built".into()))
}

/// A table error with what to do about it, when the table was made for other conditions.
pub fn with_hint(e: tetraspec::Error) -> anyhow::Error {
    let tetraspec::Error::TableMismatch { field, table, .. } = &e else {
        return e.into();
    };
    let hint = match field.as_str() {
        "method" => format!("use --method {table}, or no --method: the file says what it is"),
        "illuminant" => format!("pass --illuminant {table}"),
        "observer" => format!("pass --observer {table}"),
        "space" => format!("pass --space {table}"),
        "base set" => "bake it again with these base options, or drop them".to_string(),
        _ => "bake it again under this illuminant".to_string(),
    };
    anyhow!("{e}: {hint}")
}
