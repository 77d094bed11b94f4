//! Colours given on the command line or in a CSV file: the input forms of `upsample` and
//! `plot`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use tetraspec::cie::Colorimeter;
use tetraspec::color::{ColorColumns, RgbSpace, Xyz, hex_to_linear_srgb, parse_color_csv, srgb_decode};
use tetraspec::input::abbreviate;

use crate::common::{MAX_ECHO, parse_triplet};

/// The colours to work on.
#[derive(Args, Clone, Debug)]
pub struct ColourArgs {
    /// An sRGB-encoded colour, #rrggbb or #rgb (repeatable).
    #[arg(long, value_name = "HEX")]
    pub hex: Vec<String>,
    /// Linear RGB of --space, "R,G,B" (repeatable); components outside [0, 1] are legal.
    #[arg(long, value_name = "R,G,B", allow_hyphen_values = true)]
    pub rgb: Vec<String>,
    /// XYZ under the illuminant with white Y = 1, "X,Y,Z" (repeatable).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub xyz: Vec<String>,
    /// A CSV of colours: a header with columns X,Y,Z or R,G,B (any case; others ignored).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["hex", "rgb", "xyz"])]
    pub input: Option<PathBuf>,
    /// RGB values (--rgb and CSV R,G,B) are sRGB transfer-encoded, not linear.
    #[arg(long)]
    pub encoded: bool,
    /// RGB working space of --rgb and CSV R,G,B.
    #[arg(long, default_value = "srgb", value_name = "SPACE")]
    pub space: String,
}

/// One colour, with how the user gave it.
pub struct Query {
    /// The colour as the user wrote it (`#c0392b`, `rgb 0.5,0.2,0.1`, `line 3`).
    pub label: String,
    /// Its XYZ under the colorimeter's illuminant, white Y = 1.
    pub xyz: Xyz,
    /// The line of the CSV file it was read from, if it was.
    pub line: Option<u64>,
}

impl Query {
    /// Where the colour was given, for errors: `FILE:LINE` for a line of `file`, else the label.
    pub fn place(&self, file: Option<&Path>) -> String {
        match (file, self.line) {
            (Some(f), Some(line)) => format!("{}:{line}", f.display()),
            _ => self.label.clone(),
        }
    }
}

impl ColourArgs {
    /// True when no colour is given at all.
    pub fn is_empty(&self) -> bool {
        self.input.is_none() && self.hex.is_empty() && self.rgb.is_empty() && self.xyz.is_empty()
    }

    /// The working space of `--rgb` and CSV R,G,B.
    pub fn space(&self) -> Result<RgbSpace> {
        Ok(self.space.parse()?)
    }

    /// The colours as XYZ under `colorimeter`; fails when none is given.
    pub fn queries(&self, colorimeter: &Colorimeter) -> Result<Vec<Query>> {
        let space = self.space()?;
        if self.is_empty() {
            bail!("no colour given: use --hex, --rgb, --xyz or --input FILE");
        }
        let to_xyz = |rgb: [f64; 3]| {
            let linear = if self.encoded { rgb.map(srgb_decode) } else { rgb };
            colorimeter.rgb_to_xyz_color(space, linear)
        };
        match &self.input {
            Some(path) => read_colours(path, &to_xyz),
            None => command_line_queries(self, colorimeter, &to_xyz),
        }
    }
}

fn command_line_queries(
    args: &ColourArgs,
    colorimeter: &Colorimeter,
    to_xyz: &dyn Fn([f64; 3]) -> Xyz,
) -> Result<Vec<Query>> {
    let mut queries = Vec::new();
    for hex in &args.hex {
        let linear = hex_to_linear_srgb(hex).with_context(|| "--hex".to_string())?;
        queries.push(Query {
            label: hex.clone(),
            xyz: colorimeter.rgb_to_xyz_color(RgbSpace::Srgb, linear),
            line: None,
        });
    }
    for rgb in &args.rgb {
        queries.push(Query {
            label: format!("rgb {rgb}"),
            xyz: to_xyz(parse_triplet(rgb, "--rgb")?),
            line: None,
        });
    }
    for xyz in &args.xyz {
        let v = parse_triplet(xyz, "--xyz")?;
        if v.iter().any(|c| *c < 0.0) {
            bail!("--xyz '{}': XYZ values cannot be negative", abbreviate(xyz, MAX_ECHO));
        }
        queries.push(Query { label: format!("xyz {xyz}"), xyz: Xyz::from(v), line: None });
    }
    Ok(queries)
}

/// Reads a CSV of colours ([`parse_color_csv`]: X,Y,Z or R,G,B columns found by header).
fn read_colours(path: &Path, to_xyz: &dyn Fn([f64; 3]) -> Xyz) -> Result<Vec<Query>> {
    let text = tetraspec::input::read_bytes(path)?;
    let table = parse_color_csv(&text, &path.display().to_string())?;
    Ok(table
        .rows
        .iter()
        .map(|row| Query {
            label: format!("line {}", row.line),
            xyz: match table.columns {
                ColorColumns::Xyz => Xyz::from(row.values),
                ColorColumns::Rgb => to_xyz(row.values),
            },
            line: Some(row.line),
        })
        .collect())
}
