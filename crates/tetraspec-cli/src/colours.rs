//! Colours given on the command line or in a CSV file: the input forms of `upsample` and
//! `plot`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use tetraspec::cie::Colorimeter;
use tetraspec::color::{RgbSpace, Xyz, hex_to_linear_srgb, srgb_decode};
use tetraspec::input::abbreviate;
use tetraspec::spectrum::LineCounter;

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

/// Reads a CSV of colours: X,Y,Z or R,G,B columns found by header, case-insensitive.
fn read_colours(path: &Path, to_xyz: &dyn Fn([f64; 3]) -> Xyz) -> Result<Vec<Query>> {
    let file = path.display().to_string();
    let text = tetraspec::input::read_bytes(path)?;
    let mut lines = LineCounter::new(&text);
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_slice());
    let header = reader.headers().with_context(|| format!("{file}:1: cannot read the header"))?.clone();
    check_duplicates(&file, &header)?;
    let find = |names: [&str; 3]| -> Option<[usize; 3]> {
        let pos = names.map(|n| header.iter().position(|h| h.eq_ignore_ascii_case(n)));
        Some([pos[0]?, pos[1]?, pos[2]?])
    };
    let (columns, is_xyz) = match (find(["X", "Y", "Z"]), find(["R", "G", "B"])) {
        (Some(_), Some(_)) => {
            bail!("{file}:1: the header has both X,Y,Z and R,G,B columns; keep one set")
        }
        (Some(c), None) => (c, true),
        (None, Some(c)) => (c, false),
        (None, None) => bail!(
            "{file}:1: the header needs columns X,Y,Z or R,G,B (found: {})",
            abbreviate(&header.iter().collect::<Vec<_>>().join(","), MAX_ECHO)
        ),
    };
    let mut queries = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| lines.line_at(p.byte()));
            anyhow::anyhow!("{file}:{line}: {e}")
        })?;
        let line = record.position().map_or(0, |p| lines.line_at(p.byte()));
        let mut v = [0.0; 3];
        for (k, &c) in columns.iter().enumerate() {
            let raw = record.get(c).unwrap_or("");
            let cell = abbreviate(raw, MAX_ECHO);
            let name = &header[c];
            v[k] = match raw.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                Ok(_) => bail!("{file}:{line}: column '{name}': '{cell}' is not a finite number"),
                Err(_) if raw.is_empty() => bail!("{file}:{line}: column '{name}': empty value"),
                Err(_) => bail!("{file}:{line}: column '{name}': '{cell}' is not a number"),
            };
            if is_xyz && v[k] < 0.0 {
                bail!("{file}:{line}: column '{name}': XYZ values cannot be negative ({cell})");
            }
        }
        let xyz = if is_xyz { Xyz::from(v) } else { to_xyz(v) };
        queries.push(Query { label: format!("line {line}"), xyz, line: Some(line) });
    }
    if queries.is_empty() {
        bail!("{file}: no colours after the header");
    }
    Ok(queries)
}

/// Refuses a header naming one of the colour columns twice (any case): which would be used is
/// a guess.
fn check_duplicates(file: &str, header: &csv::StringRecord) -> Result<()> {
    for name in ["X", "Y", "Z", "R", "G", "B"] {
        let found: Vec<(usize, &str)> =
            header.iter().enumerate().filter(|(_, h)| h.eq_ignore_ascii_case(name)).collect();
        if found.len() > 1 {
            let list: Vec<String> = found.iter().map(|(i, h)| format!("{} '{h}'", i + 1)).collect();
            bail!(
                "{file}:1: column {name} appears {} times (columns {}); keep one",
                found.len(),
                list.join(", ")
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(s: &str) -> csv::StringRecord {
        csv::StringRecord::from(s.split(',').collect::<Vec<_>>())
    }

    #[test]
    fn duplicate_colour_columns_are_refused_in_any_case() {
        let err = check_duplicates("c.csv", &header("R,G,B,R")).unwrap_err().to_string();
        assert!(err.starts_with("c.csv:1: column R appears 2 times (columns 1 'R', 4 'R')"), "{err}");
        let err = check_duplicates("c.csv", &header("R,G,B,r,g,b")).unwrap_err().to_string();
        assert!(err.contains("column R") && err.contains("4 'r'"), "{err}");
        assert!(check_duplicates("c.csv", &header("R,G,B,name,x2")).is_ok());
    }
}
