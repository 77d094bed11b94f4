//! Spectra as CSV text.
//!
//! Two layouts are read, told apart by the header:
//! - **columns are spectra** (the layout of `data/`): the first column holds wavelengths in nm,
//!   each further column one spectrum named by its header. Chosen when the first header cell
//!   names a wavelength (`wavelength`, `lambda`, `nm`, ...) or when fewer than two header cells
//!   are wavelengths.
//! - **rows are spectra** (the layout `tetraspec upsample --output` writes): header cells that
//!   are numbers are wavelengths; the first non-numeric column names the spectrum; other
//!   non-numeric columns (`status`, `delta_e2000`, ...) are ignored.
//!
//! Every value must be a finite number. Errors name the file, the line and the column.

use std::io::Write;
use std::path::Path;

use super::Spectrum;
use crate::error::{Error, Result};

/// Named spectra, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SpectraTable {
    /// One name per spectrum.
    pub names: Vec<String>,
    /// The spectra, resampled onto the canonical grid.
    pub spectra: Vec<Spectrum>,
}

impl SpectraTable {
    /// Number of spectra.
    pub fn len(&self) -> usize {
        self.spectra.len()
    }

    /// Whether there are no spectra.
    pub fn is_empty(&self) -> bool {
        self.spectra.is_empty()
    }
}

/// Reads a CSV file of spectra (either layout, see the module docs).
pub fn read_spectra_csv(path: &Path) -> Result<SpectraTable> {
    let text = crate::input::read_text(path)?;
    parse_spectra_csv(&text, &path.display().to_string())
}

/// Parses CSV text of spectra; `file` labels error messages.
pub fn parse_spectra_csv(text: &str, file: &str) -> Result<SpectraTable> {
    let rows = read_rows(text, file)?;
    let Some((header_line, header)) = rows.first() else {
        return Err(csv_error(file, 1, None, "the file is empty"));
    };
    let numeric: Vec<Option<f64>> = header.iter().map(|c| parse_wavelength(c)).collect();
    let first = header[0].trim().to_ascii_lowercase();
    let names_wavelength = ["wavelength", "lambda", "nm", "wl"].iter().any(|p| first.starts_with(p));
    let wavelength_headers = numeric.iter().filter(|n| n.is_some()).count();
    let table = if !names_wavelength && wavelength_headers >= 2 {
        rows_layout(&rows, &numeric, file)?
    } else {
        columns_layout(&rows, file)?
    };
    if table.is_empty() {
        return Err(csv_error(file, *header_line, None, "no spectra in the file"));
    }
    Ok(table)
}

/// Fails unless the wavelengths `lo..=hi` of a file cover most of the visible range: a file in
/// micrometres, or with a single wavelength, would otherwise become flat spectra.
fn check_coverage(lo: f64, hi: f64, file: &str, line: u64) -> Result<()> {
    if lo > 420.0 || hi < 680.0 {
        return Err(csv_error(
            file,
            line,
            None,
            &format!("wavelengths {lo} to {hi} do not cover 420-680 nm (they must be in nm)"),
        ));
    }
    Ok(())
}

/// Writes spectra in the columns-are-spectra layout: `wavelength,<name>,...`.
pub fn write_spectra_csv(out: impl Write, table: &SpectraTable) -> std::io::Result<()> {
    let mut w = ::csv::Writer::from_writer(out);
    let mut header = vec!["wavelength".to_string()];
    header.extend(table.names.iter().cloned());
    w.write_record(&header)?;
    for i in 0..super::SAMPLES {
        let mut rec = vec![format!("{}", super::wavelength(i))];
        rec.extend(table.spectra.iter().map(|s| format!("{}", s.values()[i])));
        w.write_record(&rec)?;
    }
    w.flush()
}

type Rows = Vec<(u64, Vec<String>)>;

/// Line numbers from byte offsets, counted as a file is read front to back. (The csv crate's
/// own line count skips blank lines.) Lines end at LF, CRLF or a lone CR.
#[derive(Debug)]
pub struct LineCounter<'a> {
    text: &'a [u8],
    byte: usize,
    line: u64,
}

impl<'a> LineCounter<'a> {
    /// A counter over `text`, at line 1.
    pub fn new(text: &'a [u8]) -> Self {
        LineCounter { text, byte: 0, line: 1 }
    }

    /// The 1-based line of the record that starts at byte offset `byte` (as the csv crate
    /// reports it: before any blank lines the record follows); offsets must not decrease.
    pub fn line_at(&mut self, byte: u64) -> u64 {
        let mut byte = (byte as usize).min(self.text.len());
        while byte < self.text.len() && matches!(self.text[byte], b'\n' | b'\r') {
            byte += 1;
        }
        if byte >= self.byte {
            // A line ends at LF, CRLF or a lone CR, as the csv crate's records do.
            let text = self.text;
            let ends = (self.byte..byte)
                .filter(|&i| text[i] == b'\n' || (text[i] == b'\r' && text.get(i + 1) != Some(&b'\n')))
                .count();
            self.line += ends as u64;
            self.byte = byte;
        }
        self.line
    }
}

fn read_rows(text: &str, file: &str) -> Result<Rows> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut rows: Rows = Vec::new();
    let mut lines = LineCounter::new(text.as_bytes());
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| lines.line_at(p.byte()));
            csv_error(file, line, None, &e.to_string())
        })?;
        let line = record.position().map_or(0, |p| lines.line_at(p.byte()));
        if record.iter().all(|c| c.is_empty()) {
            continue;
        }
        rows.push((line, record.iter().map(str::to_string).collect()));
    }
    if let Some((_, header)) = rows.first() {
        let width = header.len();
        for (line, row) in &rows[1..] {
            if row.len() != width {
                return Err(csv_error(
                    file,
                    *line,
                    None,
                    &format!("{} fields, but the header has {width}", row.len()),
                ));
            }
        }
    }
    Ok(rows)
}

fn columns_layout(rows: &Rows, file: &str) -> Result<SpectraTable> {
    let (_, header) = &rows[0];
    let names: Vec<String> = header[1..].to_vec();
    let mut samples: Vec<Vec<(f64, f64)>> = vec![Vec::with_capacity(rows.len()); names.len()];
    let mut previous: Option<f64> = None;
    for (line, row) in &rows[1..] {
        let lambda = parse_cell(&row[0], file, *line, &header[0])?;
        if previous.is_some_and(|p| lambda <= p) {
            return Err(csv_error(
                file,
                *line,
                Some(&header[0]),
                &format!("wavelengths must increase, but {lambda} follows {}", previous.unwrap()),
            ));
        }
        previous = Some(lambda);
        for (k, cell) in row[1..].iter().enumerate() {
            let value = parse_cell(cell, file, *line, &column_label(header, k + 1))?;
            samples[k].push((lambda, value));
        }
    }
    let Some((first_line, _)) = rows.get(1) else {
        return Err(csv_error(file, rows[0].0, None, "a header but no data rows"));
    };
    if names.is_empty() {
        return Err(csv_error(file, rows[0].0, None, "no spectra in the file"));
    }
    let first = samples[0].first().map_or(0.0, |s| s.0);
    check_coverage(first, previous.unwrap_or(first), file, *first_line)?;
    let line = rows[0].0;
    let spectra = samples
        .iter()
        .map(|s| Spectrum::from_samples(s).map_err(|e| csv_error(file, line, None, &e.to_string())))
        .collect::<Result<_>>()?;
    Ok(SpectraTable { names, spectra })
}

fn rows_layout(rows: &Rows, numeric: &[Option<f64>], file: &str) -> Result<SpectraTable> {
    let (header_line, header) = &rows[0];
    let columns: Vec<(usize, f64)> =
        numeric.iter().enumerate().filter_map(|(k, n)| n.map(|l| (k, l))).collect();
    for pair in columns.windows(2) {
        if pair[1].1 <= pair[0].1 {
            return Err(csv_error(
                file,
                *header_line,
                Some(&header[pair[1].0]),
                "wavelength columns must increase from left to right",
            ));
        }
    }
    if let (Some(first), Some(last)) = (columns.first(), columns.last()) {
        check_coverage(first.1, last.1, file, *header_line)?;
    }
    let name_column = numeric.iter().position(Option::is_none);
    let mut table = SpectraTable::default();
    for (index, (line, row)) in rows[1..].iter().enumerate() {
        let samples = columns
            .iter()
            .map(|&(k, lambda)| Ok((lambda, parse_cell(&row[k], file, *line, &header[k])?)))
            .collect::<Result<Vec<_>>>()?;
        table.spectra.push(
            Spectrum::from_samples(&samples).map_err(|e| csv_error(file, *line, None, &e.to_string()))?,
        );
        table.names.push(match name_column {
            Some(k) => row[k].clone(),
            None => format!("row {}", index + 1),
        });
    }
    Ok(table)
}

fn column_label(header: &[String], k: usize) -> String {
    match header.get(k) {
        Some(h) if !h.is_empty() => h.clone(),
        _ => format!("#{}", k + 1),
    }
}

fn parse_wavelength(cell: &str) -> Option<f64> {
    cell.trim().parse::<f64>().ok().filter(|l| (200.0..=2500.0).contains(l))
}

fn parse_cell(cell: &str, file: &str, line: u64, column: &str) -> Result<f64> {
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(csv_error(file, line, Some(column), &format!("'{cell}' is not a finite number"))),
        Err(_) if cell.is_empty() => Err(csv_error(file, line, Some(column), "empty value")),
        Err(_) => Err(csv_error(file, line, Some(column), &format!("'{cell}' is not a number"))),
    }
}

fn csv_error(file: &str, line: u64, column: Option<&str>, message: &str) -> Error {
    Error::Csv {
        file: file.to_string(),
        line,
        column: column.map(str::to_string),
        message: message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_columns_layout() {
        let text = "wavelength,red,blue\n380,0.1,0.9\n780,0.9,0.1\n";
        let t = parse_spectra_csv(text, "t.csv").unwrap();
        assert_eq!(t.names, ["red", "blue"]);
        assert_eq!(t.spectra[0].values()[0], 0.1);
        assert!((t.spectra[1].values()[40] - 0.5).abs() < 1e-12);
    }

    #[test]
    fn reads_rows_layout_and_ignores_other_columns() {
        let text = "name,status,400,700\nchip,exact,0.2,0.4\n";
        let t = parse_spectra_csv(text, "t.csv").unwrap();
        assert_eq!(t.names, ["chip"]);
        assert_eq!(t.spectra[0].values()[0], 0.2);
        assert_eq!(t.spectra[0].values()[80], 0.4);
    }

    #[test]
    fn written_table_reads_back() {
        let table = SpectraTable {
            names: vec!["a".into(), "b".into()],
            spectra: vec![Spectrum::new(std::array::from_fn(|i| i as f64 / 80.0)), Spectrum::constant(0.25)],
        };
        let mut buf = Vec::new();
        write_spectra_csv(&mut buf, &table).unwrap();
        let back = parse_spectra_csv(std::str::from_utf8(&buf).unwrap(), "mem").unwrap();
        assert_eq!(back, table);
    }

    #[test]
    fn errors_name_line_and_column() {
        let err = parse_spectra_csv("wavelength,a,b\n400,0.1,0.2\n410,0.1,x\n", "f.csv").unwrap_err();
        assert_eq!(err.to_string(), "f.csv:3: column 'b': 'x' is not a number");
        let err = parse_spectra_csv("wavelength,a\n400,0.1\n400,0.2\n", "f.csv").unwrap_err();
        assert!(err.to_string().starts_with("f.csv:3: column 'wavelength': wavelengths must increase"));
        let err = parse_spectra_csv("wavelength,a\n400,0.1,0.3\n", "f.csv").unwrap_err();
        assert_eq!(err.to_string(), "f.csv:2: 3 fields, but the header has 2");
        let err = parse_spectra_csv("wavelength,a\n400,nan\n", "f.csv").unwrap_err();
        assert!(err.to_string().contains("not a finite number"));
        assert!(parse_spectra_csv("", "f.csv").is_err());
        assert!(parse_spectra_csv("wavelength\n400\n", "f.csv").is_err());
        // Micrometres, a single wavelength, a header alone.
        let err = parse_spectra_csv("wavelength,a\n0.38,0.1\n0.78,0.2\n", "f.csv").unwrap_err();
        assert!(err.to_string().contains("must be in nm"), "{err}");
        assert!(parse_spectra_csv("wavelength,a\n550,0.3\n", "f.csv").is_err());
        assert!(
            parse_spectra_csv("wavelength,a,b\n", "f.csv").unwrap_err().to_string().contains("no data rows")
        );
        // Line numbers count blank lines.
        let err = parse_spectra_csv("wavelength,a\n380,0.1\n\n400,x\n", "f.csv").unwrap_err();
        assert!(err.to_string().starts_with("f.csv:4:"), "{err}");
    }
}
