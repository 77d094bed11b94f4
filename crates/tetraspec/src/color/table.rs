//! CSV tables of colours, one colour a row: the batch input of `tetraspec upsample --input`.
//!
//! The header names the columns; the colour is in the columns named `X,Y,Z` (XYZ under the
//! caller's illuminant, white Y = 1) or `R,G,B` (RGB, linear or encoded as the caller says),
//! matched case-insensitively; other columns are ignored. Cells are trimmed. A header with both
//! sets, or one colour column twice, is refused: which would be used would be a guess. Every
//! value must be a finite number, and XYZ values must not be negative.

use crate::error::{Error, Result};
use crate::input::{MAX_ECHO, abbreviate};
use crate::spectrum::LineCounter;

/// Which colour columns a table has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorColumns {
    /// `X,Y,Z`: tristimulus values, white Y = 1.
    Xyz,
    /// `R,G,B`: RGB of the caller's working space.
    Rgb,
}

/// One colour of a table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColorRow {
    /// The 1-based line of the file it is on.
    pub line: u64,
    /// The three values, in the order of [`ColorTable::columns`].
    pub values: [f64; 3],
}

/// The colours of a CSV table.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorTable {
    /// Which columns they came from.
    pub columns: ColorColumns,
    /// The rows, in file order.
    pub rows: Vec<ColorRow>,
}

/// Parses a CSV table of colours; `file` names it in errors, which carry the line and the
/// column at fault.
///
/// ```
/// use tetraspec::color::{ColorColumns, parse_color_csv};
///
/// let t = parse_color_csv(b"name,r,g,b\nbrick,0.6,0.25,0.1\n", "colours.csv").unwrap();
/// assert_eq!(t.columns, ColorColumns::Rgb);
/// assert_eq!((t.rows[0].line, t.rows[0].values), (2, [0.6, 0.25, 0.1]));
///
/// let err = parse_color_csv(b"X,Y,Z\n0.2,-0.1,0.3\n", "c.csv").unwrap_err().to_string();
/// assert_eq!(err, "c.csv:2: column 'Y': XYZ values cannot be negative (-0.1)");
/// ```
pub fn parse_color_csv(text: &[u8], file: &str) -> Result<ColorTable> {
    let at = |line: u64, column: Option<&str>, message: String| Error::Csv {
        file: file.to_string(),
        line,
        column: column.map(str::to_string),
        message,
    };
    let mut lines = LineCounter::new(text);
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text);
    let header = reader.headers().map_err(|e| at(1, None, format!("cannot read the header: {e}")))?.clone();
    check_duplicates(&header).map_err(|m| at(1, None, m))?;
    let find = |names: [&str; 3]| -> Option<[usize; 3]> {
        let pos = names.map(|n| header.iter().position(|h| h.eq_ignore_ascii_case(n)));
        Some([pos[0]?, pos[1]?, pos[2]?])
    };
    let (indices, columns) = match (find(["X", "Y", "Z"]), find(["R", "G", "B"])) {
        (Some(_), Some(_)) => {
            return Err(at(1, None, "the header has both X,Y,Z and R,G,B columns; keep one set".into()));
        }
        (Some(c), None) => (c, ColorColumns::Xyz),
        (None, Some(c)) => (c, ColorColumns::Rgb),
        (None, None) => {
            let found = abbreviate(&header.iter().collect::<Vec<_>>().join(","), MAX_ECHO);
            return Err(at(1, None, format!("the header needs columns X,Y,Z or R,G,B (found: {found})")));
        }
    };
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| lines.line_at(p.byte()));
            at(line, None, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| lines.line_at(p.byte()));
        let mut values = [0.0; 3];
        for (k, &c) in indices.iter().enumerate() {
            let raw = record.get(c).unwrap_or("");
            let cell = abbreviate(raw, MAX_ECHO);
            let bad = |message: String| at(line, Some(&header[c]), message);
            values[k] = match raw.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                Ok(_) => return Err(bad(format!("'{cell}' is not a finite number"))),
                Err(_) if raw.is_empty() => return Err(bad("empty value".into())),
                Err(_) => return Err(bad(format!("'{cell}' is not a number"))),
            };
            if columns == ColorColumns::Xyz && values[k] < 0.0 {
                return Err(bad(format!("XYZ values cannot be negative ({cell})")));
            }
        }
        rows.push(ColorRow { line, values });
    }
    if rows.is_empty() {
        return Err(Error::Input { path: file.into(), message: "no colours after the header".into() });
    }
    Ok(ColorTable { columns, rows })
}

/// Refuses a header naming one of the colour columns twice (any case).
fn check_duplicates(header: &csv::StringRecord) -> std::result::Result<(), String> {
    for name in ["X", "Y", "Z", "R", "G", "B"] {
        let found: Vec<(usize, &str)> =
            header.iter().enumerate().filter(|(_, h)| h.eq_ignore_ascii_case(name)).collect();
        if found.len() > 1 {
            let list: Vec<String> = found.iter().map(|(i, h)| format!("{} '{h}'", i + 1)).collect();
            return Err(format!(
                "column {name} appears {} times (columns {}); keep one",
                found.len(),
                list.join(", ")
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse_color_csv(text.as_bytes(), "c.csv").unwrap_err().to_string()
    }

    #[test]
    fn duplicate_colour_columns_are_refused_in_any_case() {
        assert!(
            err("R,G,B,R\n1,2,3,4\n").starts_with("c.csv:1: column R appears 2 times (columns 1 'R', 4 'R')")
        );
        let e = err("R,G,B,r,g,b\n1,2,3,4,5,6\n");
        assert!(e.contains("column R") && e.contains("4 'r'"), "{e}");
        assert!(parse_color_csv(b"R,G,B,name,x2\n1,2,3,a,b\n", "c.csv").is_ok());
    }

    #[test]
    fn rows_keep_their_lines_and_columns_their_order() {
        let t = parse_color_csv(b"z, Y ,x,label\n\n0.3,0.2,0.1,a\n0.6,0.5,0.4,b\n", "c.csv").unwrap();
        assert_eq!(t.columns, ColorColumns::Xyz);
        assert_eq!(
            t.rows,
            vec![
                ColorRow { line: 3, values: [0.1, 0.2, 0.3] },
                ColorRow { line: 4, values: [0.4, 0.5, 0.6] },
            ]
        );
        // Lines ended by a lone CR or by CRLF count the same as by LF.
        for text in ["X,Y,Z\r\r1,2,3\r4,5,6\r", "X,Y,Z\r\n\r\n1,2,3\r\n4,5,6\r\n"] {
            let lines: Vec<u64> =
                parse_color_csv(text.as_bytes(), "c.csv").unwrap().rows.iter().map(|r| r.line).collect();
            assert_eq!(lines, [3, 4], "{text:?}");
        }
    }

    #[test]
    fn each_malformation_names_its_line_and_column() {
        assert_eq!(err("X,Y,Z\n1,2,3\n1,,3\n"), "c.csv:3: column 'Y': empty value");
        assert_eq!(err("R,G,B\n1,2,inf\n"), "c.csv:2: column 'B': 'inf' is not a finite number");
        assert_eq!(err("R,G,B\n1,2,three\n"), "c.csv:2: column 'B': 'three' is not a number");
        assert!(err("X,Y,Z,R,G,B\n").starts_with("c.csv:1: the header has both"));
        assert_eq!(err("a,b\n1,2\n"), "c.csv:1: the header needs columns X,Y,Z or R,G,B (found: a,b)");
        assert_eq!(err("R,G,B\n"), "c.csv: no colours after the header");
        assert!(err("R,G,B\n1,2,3\n1,2\n").starts_with("c.csv:3: "), "{}", err("R,G,B\n1,2,3\n1,2\n"));
        let long = format!("R,G,B\n1,2,{}\n", "9x".repeat(5000));
        assert!(err(&long).chars().count() < 200, "a long cell is abbreviated");
    }
}
