//! The library's error type.
//!
//! Every variant names the problem and, where there is one, the place (file, line, column or
//! field), so a front end can print it as one line.

use std::path::PathBuf;

/// Everything that can go wrong in the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said (part of the message, so not also a `source`).
        error: std::io::Error,
    },
    /// A file that is refused before it is read: not a regular file, larger than the limit,
    /// not UTF-8 text, an image with more pixels than the limit ([`crate::input`]).
    #[error("{}: {message}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// Why it is refused.
        message: String,
    },
    /// A CSV file (or text) is malformed at a known place.
    #[error("{file}:{line}: {}{message}", column.as_ref().map(|c| format!("column '{c}': ")).unwrap_or_default())]
    Csv {
        /// The file name, or a label such as `<embedded munsell>`.
        file: String,
        /// 1-based line number.
        line: u64,
        /// The column's header, or its 1-based number, when one is at fault.
        column: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// An illuminant name that is not built in.
    #[error("unknown illuminant '{name}' (known: {known})")]
    UnknownIlluminant {
        /// The name asked for.
        name: String,
        /// The built-in names, comma separated.
        known: String,
    },
    /// An observer name that is not built in.
    #[error("unknown observer '{0}' (known: cie1931, cie1964)")]
    UnknownObserver(String),
    /// Spectral samples that cannot make a spectrum.
    #[error("invalid spectrum: {0}")]
    InvalidSpectrum(String),
    /// A colour that cannot be used (NaN, infinite, negative XYZ, ...).
    #[error("invalid colour: {0}")]
    InvalidColor(String),
    /// A base set with no spectra, or one too small to span a volume.
    #[error("base set is unusable: {0}")]
    BadBaseSet(String),
    /// A table file that cannot be used (foreign, truncated, corrupted, mismatched).
    #[error("{0}")]
    BadTable(String),
    /// A table file made for other conditions than the caller's.
    #[error("{file}: the table was made for {field} {table}, not {expected}")]
    TableMismatch {
        /// The table file.
        file: String,
        /// What differs: `method`, `illuminant`, `illuminant spectrum`, `observer`, `space` or
        /// `base set`.
        field: String,
        /// The table's value (a fingerprint for the illuminant spectrum and the base set).
        table: String,
        /// The caller's.
        expected: String,
    },
    /// A parameter out of its range.
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
