//! Precomputed tables for constant-time lookups, side by side: the [`Grid`] of a direct
//! method's constructions and the Jakob-Hanika [`SigmoidTable`], in one file container
//! ([`file`]). Both have the same shape of API (`bake`, `write`, `header`, lookups through
//! [`RgbToSpectrum`], answers with provenance through [`Method`]), and [`read`] opens either,
//! checking it against what the caller uses.
//!
//! A table's lookups take linear RGB of its working space; RGB outside the unit cube (beyond
//! [`CUBE_TOLERANCE`]) is clamped onto it, and NaN counts as 0, so every lookup is a
//! reflectance in [0, 1]. Answers with provenance say `clamped` for such inputs.
//!
//! ```
//! use tetraspec::cie::Colorimeter;
//! use tetraspec::color::RgbSpace;
//! use tetraspec::construct::Upsampler;
//! use tetraspec::methods::{MethodKind, Method};
//! use tetraspec::tables::{self, Expected, Grid};
//!
//! let up = Upsampler::default_d65();
//! let grid = Grid::bake(&up, RgbSpace::Srgb, 4, &|_, _| {}).unwrap();
//! let path = std::env::temp_dir().join("tetraspec-doc-grid.tsgrid");
//! grid.write(std::fs::File::create(&path).unwrap()).unwrap();
//!
//! let table = tables::read(&path, &Colorimeter::default(), &Expected::default()).unwrap();
//! assert_eq!(table.kind(), MethodKind::Grid);
//! // Another illuminant than the table's is refused, saying what differs.
//! let a = Colorimeter::new(tetraspec::cie::Illuminant::named("A").unwrap(), Default::default()).unwrap();
//! let e = tables::read(&path, &a, &Expected::default()).unwrap_err().to_string();
//! assert!(e.contains("illuminant D65, not A"), "{e}");
//! # std::fs::remove_file(&path).ok();
//! ```

pub mod file;
pub mod grid;
pub mod sigmoid;

pub use grid::Grid;
pub use sigmoid::SigmoidTable;

use std::path::Path;
use std::sync::Arc;

use crate::cie::Colorimeter;
use crate::color::{RgbSpace, Xyz};
use crate::error::{Error, Result};
use crate::methods::{Answer, Method, MethodKind, Provenance, RgbToSpectrum, TableInput};
use crate::spectrum::{SAMPLES, Spectrum};
use file::TableHeader;

/// How far outside [0, 1] an RGB component may be and still count as inside the cube (what a
/// round trip through XYZ can leave).
pub const CUBE_TOLERANCE: f32 = 1e-6;

/// Whether linear `rgb` lies in the unit cube, to [`CUBE_TOLERANCE`].
pub fn inside_cube(rgb: [f32; 3]) -> bool {
    rgb.iter().all(|v| (-CUBE_TOLERANCE..=1.0 + CUBE_TOLERANCE).contains(v))
}

/// A table read from a file.
#[derive(Clone, Debug)]
pub enum Table {
    /// A grid of constructions.
    Grid(Grid),
    /// A sigmoid table.
    Sigmoid(SigmoidTable),
}

impl Table {
    /// Which method the table is.
    pub fn kind(&self) -> MethodKind {
        match self {
            Table::Grid(_) => MethodKind::Grid,
            Table::Sigmoid(_) => MethodKind::Sigmoid,
        }
    }

    /// The file header.
    pub fn header(&self) -> TableHeader {
        match self {
            Table::Grid(g) => g.header().clone(),
            Table::Sigmoid(s) => s.header(),
        }
    }

    /// Writes the table file.
    pub fn write(&self, out: impl std::io::Write) -> std::io::Result<()> {
        match self {
            Table::Grid(g) => g.write(out),
            Table::Sigmoid(s) => s.write(out),
        }
    }

    /// The table as a method.
    pub fn into_method(self) -> Arc<dyn Method> {
        match self {
            Table::Grid(g) => Arc::new(g),
            Table::Sigmoid(s) => Arc::new(s),
        }
    }
}

/// What a caller expects of a table file beyond its illuminant and observer; what is `None` is
/// not checked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Expected {
    /// The method (a grid or the sigmoid table).
    pub kind: Option<MethodKind>,
    /// The working space of the caller's RGB.
    pub space: Option<RgbSpace>,
    /// The fingerprint ([`Method::base_fingerprint`]) of the base set the caller built.
    pub base_fingerprint: Option<String>,
}

/// Reads a table file of either kind for colours under `colorimeter`: refuses a file made for
/// another illuminant (by name or by spectrum) or observer, and one that differs from
/// `expected`, with an [`Error::TableMismatch`] that says what differs.
pub fn read(path: &Path, colorimeter: &Colorimeter, expected: &Expected) -> Result<Table> {
    let (header, payload) = file::read_table(path)?;
    let name = path.display().to_string();
    check(&header, &name, colorimeter, expected)?;
    Ok(match header.kind() {
        MethodKind::Grid => Table::Grid(Grid::from_table(header, payload, &name, colorimeter)?),
        _ => Table::Sigmoid(SigmoidTable::from_table(&header, payload, &name, colorimeter)?),
    })
}

/// Fails unless `header` was made for `colorimeter` and meets `expected`.
fn check(header: &TableHeader, name: &str, colorimeter: &Colorimeter, expected: &Expected) -> Result<()> {
    let mismatch = |field: &str, table: String, wanted: String| {
        Err(Error::TableMismatch {
            file: name.to_string(),
            field: field.to_string(),
            table,
            expected: wanted,
        })
    };
    if let Some(kind) = expected.kind.filter(|k| *k != header.kind()) {
        return mismatch("method", header.kind().to_string(), kind.to_string());
    }
    if header.illuminant != colorimeter.illuminant().name() {
        return mismatch("illuminant", header.illuminant.clone(), colorimeter.illuminant().name().into());
    }
    if header.observer != colorimeter.observer() {
        return mismatch("observer", header.observer.to_string(), colorimeter.observer().to_string());
    }
    if header.colorimeter_fingerprint != colorimeter.fingerprint() {
        return mismatch(
            "illuminant spectrum",
            header.colorimeter_fingerprint.clone(),
            colorimeter.fingerprint(),
        );
    }
    if let Some(space) = expected.space.filter(|s| *s != header.space) {
        return mismatch("space", header.space.to_string(), space.to_string());
    }
    if let (Some(want), file::Contents::Grid { base_fingerprint, .. }) =
        (&expected.base_fingerprint, &header.contents)
    {
        if want != base_fingerprint {
            return mismatch("base set", base_fingerprint.clone(), want.clone());
        }
    }
    Ok(())
}

/// The answer of `table`, a table in linear RGB of `space`, for the colour `xyz`, looked up at
/// `rgb` (the colour's linear RGB), with `provenance` for where `rgb` lay.
fn answer(
    table: &dyn RgbToSpectrum,
    colorimeter: &Colorimeter,
    xyz: Xyz,
    rgb: [f32; 3],
    provenance: Provenance,
) -> Answer {
    let mut out = [0f32; SAMPLES];
    table.spectrum(rgb, &mut out);
    Answer::new(colorimeter, xyz, Spectrum::new(out.map(f64::from)), provenance, Vec::new())
}

/// The linear RGB of `space` a table looks up for `xyz`, which must be finite.
fn table_rgb(colorimeter: &Colorimeter, space: RgbSpace, xyz: Xyz) -> Result<[f32; 3]> {
    if !xyz.is_finite() {
        return Err(Error::InvalidColor(format!("XYZ {:?} has a non-finite component", xyz.to_array())));
    }
    Ok(colorimeter.xyz_to_rgb_color(space, xyz).map(|v| v as f32))
}

/// Where a table's input lay, given whether its grid cell holds mapped nodes.
fn table_input(rgb: [f32; 3], mapped_cell: bool) -> TableInput {
    if !inside_cube(rgb) {
        TableInput::Clamped
    } else if mapped_cell {
        TableInput::MappedCell
    } else {
        TableInput::Inside
    }
}

/// Fails unless `space` is the table's own.
fn check_lookup_space(kind: MethodKind, own: RgbSpace, space: RgbSpace) -> Result<()> {
    if own != space {
        return Err(Error::InvalidParameter(format!(
            "the {kind} table takes linear {own}, not {space}: bake one for {space}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::construct::Upsampler;

    fn temp_table(dir: &Path, name: &str, write: impl FnOnce(&mut std::fs::File)) -> std::path::PathBuf {
        let path = dir.join(name);
        write(&mut std::fs::File::create(&path).unwrap());
        path
    }

    #[test]
    fn read_detects_the_kind_and_checks_what_the_caller_uses() {
        let dir = tempfile::tempdir().unwrap();
        let up = Upsampler::default_d65();
        let c = up.colorimeter().clone();
        let grid = Grid::bake(&up, RgbSpace::Srgb, 3, &|_, _| {}).unwrap();
        let g = temp_table(dir.path(), "g.tsgrid", |f| grid.write(f).unwrap());
        let sigmoid = SigmoidTable::bake(&c, RgbSpace::Rec2020, 4, &|_, _| {}).unwrap();
        let s = temp_table(dir.path(), "s.tsgrid", |f| sigmoid.write(f).unwrap());

        assert_eq!(read(&g, &c, &Expected::default()).unwrap().kind(), MethodKind::Grid);
        assert_eq!(read(&s, &c, &Expected::default()).unwrap().kind(), MethodKind::Sigmoid);
        let fingerprint = up.base_fingerprint();
        let ok = Expected { base_fingerprint: fingerprint.clone(), ..Default::default() };
        assert!(read(&g, &c, &ok).is_ok());
        // The sigmoid table has no base: a caller's base does not matter to it.
        assert!(read(&s, &c, &ok).is_ok());

        let err = |path: &Path, c: &Colorimeter, e: Expected| read(path, c, &e).unwrap_err().to_string();
        let a = Colorimeter::new(crate::cie::Illuminant::named("A").unwrap(), Default::default()).unwrap();
        assert!(err(&g, &a, Expected::default()).contains("illuminant D65, not A"));
        let ten = Colorimeter::new(crate::cie::Illuminant::d65(), crate::cie::Observer::Cie1964).unwrap();
        assert!(err(&s, &ten, Expected::default()).contains("observer cie1931, not cie1964"));
        let fake = Colorimeter::new(
            crate::cie::Illuminant::custom("D65", Spectrum::constant(1.0)),
            Default::default(),
        )
        .unwrap();
        assert!(err(&g, &fake, Expected::default()).contains("illuminant spectrum"));
        let space = Expected { space: Some(RgbSpace::Srgb), ..Default::default() };
        assert!(err(&s, &c, space).contains("space rec2020, not srgb"));
        let kind = Expected { kind: Some(MethodKind::Grid), ..Default::default() };
        assert!(err(&s, &c, kind).contains("method sigmoid, not grid"));
        let other = Expected { base_fingerprint: Some("0123".into()), ..Default::default() };
        let e = err(&g, &c, other);
        assert!(e.contains("base set") && e.contains("g.tsgrid"), "{e}");
    }

    #[test]
    fn tables_answer_with_provenance_and_refuse_other_lookup_spaces() {
        let up = Upsampler::default_d65();
        let c = up.colorimeter().clone();
        let grid: Arc<dyn Method> = Arc::new(Grid::bake(&up, RgbSpace::Srgb, 5, &|_, _| {}).unwrap());
        let sigmoid: Arc<dyn Method> =
            Arc::new(SigmoidTable::bake(&c, RgbSpace::Srgb, 8, &|_, _| {}).unwrap());
        for (m, inside) in
            [(&grid, crate::methods::Status::Exact), (&sigmoid, crate::methods::Status::Fitted)]
        {
            let a = m.answer_rgb(RgbSpace::Srgb, [0.4, 0.5, 0.3]).unwrap();
            assert_eq!(a.status(), inside);
            assert!(a.blend.is_empty());
            let clamped = m.answer_rgb(RgbSpace::Srgb, [1.4, 0.5, 0.3]).unwrap();
            assert_eq!(clamped.status(), crate::methods::Status::Mapped);
            assert!(clamped.delta_e2000() > 0.1);
            assert!(m.answer_xyz(Xyz::new(f64::NAN, 0.0, 0.0)).is_err());
            // Through XYZ or straight from RGB of the table's space: the same lookup.
            let xyz = c.rgb_to_xyz_color(RgbSpace::Srgb, [0.4, 0.5, 0.3]);
            let b = m.answer_xyz(xyz).unwrap();
            assert!(a.spectrum.rmse(&b.spectrum, 380.0, 780.0) < 1e-6);
            let e = Arc::clone(m).lookup(RgbSpace::Rec2020).err().unwrap().to_string();
            assert!(e.contains("not rec2020"), "{e}");
            assert!(Arc::clone(m).lookup(RgbSpace::Srgb).is_ok());
        }
    }
}
