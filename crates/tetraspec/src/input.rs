//! Reading the files a user names: regular files only, within size limits checked before
//! anything is allocated, text that must be UTF-8 said to be so with the place where it is not.
//!
//! A spectral tool sits in pipelines that feed it files from anywhere, so no input is trusted
//! to be small or even a file: a device (`/dev/zero`), a pipe or a folder is refused, and so is
//! a file larger than [`Limits::file_bytes`], or an image with more pixels than
//! [`Limits::pixels`] (checked from its header by the image readers). The defaults are far
//! above what the data of the field need (the largest embedded set is 1 MB of CSV; a million
//! colours are 40 MB) and can be raised or lowered per process with the environment variables
//! [`FILE_BYTES_VAR`] and [`PIXELS_VAR`].

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// The environment variable that overrides [`Limits::file_bytes`] (a byte count).
pub const FILE_BYTES_VAR: &str = "TETRASPEC_MAX_FILE_BYTES";
/// The environment variable that overrides [`Limits::pixels`] (a pixel count).
pub const PIXELS_VAR: &str = "TETRASPEC_MAX_PIXELS";

/// How much one input may hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The largest file read whole, in bytes.
    pub file_bytes: u64,
    /// The most pixels an image input (a texture, an image to convert) may have.
    pub pixels: u64,
}

impl Default for Limits {
    /// 1 GiB a file, 2^28 pixels (16384 x 16384) an image.
    fn default() -> Self {
        Limits { file_bytes: 1 << 30, pixels: 1 << 28 }
    }
}

impl Limits {
    /// The defaults, with any of [`FILE_BYTES_VAR`] and [`PIXELS_VAR`] that are set.
    ///
    /// ```
    /// let limits = tetraspec::input::Limits::from_env().unwrap();
    /// assert!(limits.file_bytes >= 1);
    /// ```
    pub fn from_env() -> Result<Limits> {
        let mut limits = Limits::default();
        for (var, field) in [(FILE_BYTES_VAR, &mut limits.file_bytes), (PIXELS_VAR, &mut limits.pixels)] {
            if let Some(value) = std::env::var_os(var) {
                let text = value.to_string_lossy();
                *field = text.trim().parse().ok().filter(|&v: &u64| v > 0).ok_or_else(|| {
                    Error::InvalidParameter(format!("{var}={text}: must be a whole number above 0"))
                })?;
            }
        }
        Ok(limits)
    }

    /// Refuses an image of `width` x `height` pixels from `path` with more than
    /// [`Limits::pixels`], before it is decoded.
    pub fn check_image(&self, path: &Path, width: u64, height: u64) -> Result<()> {
        let pixels = width.saturating_mul(height);
        if pixels > self.pixels {
            return Err(refused(
                path,
                format!(
                    "the image is {width} x {height} pixels, more than the limit of {} (set {PIXELS_VAR} to allow more)",
                    self.pixels
                ),
            ));
        }
        Ok(())
    }
}

fn refused(path: &Path, message: String) -> Error {
    Error::Input { path: path.to_path_buf(), message }
}

/// Opens `path` for reading after checking that it is a regular file of at most
/// [`Limits::file_bytes`] bytes; returns the file and its size.
pub fn open(path: &Path, limits: &Limits) -> Result<(std::fs::File, u64)> {
    let file = std::fs::File::open(path).map_err(|e| refused(path, format!("cannot open: {e}")))?;
    // The checks look at the file opened, not at whatever the path names a moment later.
    let meta = file.metadata().map_err(|e| refused(path, format!("cannot open: {e}")))?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a folder" } else { "a device, pipe or socket" };
        return Err(refused(path, format!("is {what}, not a regular file")));
    }
    if meta.len() > limits.file_bytes {
        return Err(refused(
            path,
            format!(
                "is {} bytes, more than the limit of {} (set {FILE_BYTES_VAR} to allow more)",
                meta.len(),
                limits.file_bytes
            ),
        ));
    }
    Ok((file, meta.len()))
}

/// The bytes of the file at `path`, checked as [`open`] checks it.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let limits = Limits::from_env()?;
    let (file, len) = open(path, &limits)?;
    let mut bytes = Vec::with_capacity(len as usize);
    // A file that grows while it is read stops at the limit.
    file.take(limits.file_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| refused(path, format!("cannot read: {e}")))?;
    if bytes.len() as u64 > limits.file_bytes {
        return Err(refused(
            path,
            format!("grew beyond the limit of {} bytes while it was read", limits.file_bytes),
        ));
    }
    Ok(bytes)
}

/// The text of the file at `path`, which must be UTF-8: the error names the line and column of
/// the first byte that is not.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("tetraspec-doc-input-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("latin1.csv");
/// std::fs::write(&path, b"wavelength,a\n400,0.5\n410,caf\xe9\n").unwrap();
/// let err = tetraspec::input::read_text(&path).unwrap_err().to_string();
/// assert!(err.contains("line 3, column 8"), "{err}");
/// assert!(tetraspec::input::read_text(&dir).unwrap_err().to_string().contains("a folder"));
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn read_text(path: &Path) -> Result<String> {
    String::from_utf8(read_bytes(path)?).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = at - before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
        refused(path, format!("is not UTF-8 text: line {line}, column {column} (save it as UTF-8)"))
    })
}

/// The most characters of a user's input an error line echoes.
pub const MAX_ECHO: usize = 80;

/// `text` cut to at most `max` characters with an ellipsis, for echoing a user's input in an
/// error line without printing a 5 MB cell whole.
///
/// ```
/// assert_eq!(tetraspec::input::abbreviate("abcdef", 4), "abc…");
/// assert_eq!(tetraspec::input::abbreviate("abc", 4), "abc");
/// ```
pub fn abbreviate(text: &str, max: usize) -> String {
    match text.char_indices().nth(max.saturating_sub(1)) {
        Some((i, _)) if text.chars().count() > max => format!("{}…", &text[..i]),
        _ => text.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_folders_and_large_files_are_refused_before_they_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let big = dir.path().join("big.csv");
        std::fs::write(&big, vec![b'x'; 2000]).unwrap();
        let small = Limits { file_bytes: 1000, pixels: 10 };
        let err = open(&big, &small).unwrap_err().to_string();
        assert!(err.contains("2000 bytes") && err.contains(FILE_BYTES_VAR), "{err}");
        assert!(open(&big, &Limits::default()).is_ok());
        assert!(open(dir.path(), &small).unwrap_err().to_string().contains("a folder"));
        #[cfg(unix)]
        {
            let err = read_bytes(Path::new("/dev/zero")).unwrap_err().to_string();
            assert!(err.contains("not a regular file"), "{err}");
        }
        let err = small.check_image(&big, 4, 3).unwrap_err().to_string();
        assert!(err.contains("4 x 3 pixels") && err.contains(PIXELS_VAR), "{err}");
        assert!(small.check_image(&big, 5, 2).is_ok());
        assert!(small.check_image(&big, u64::MAX, u64::MAX).is_err());
    }

    #[test]
    fn abbreviation_keeps_whole_characters() {
        assert_eq!(abbreviate("ééééé", 3), "éé…");
        assert_eq!(abbreviate("", 3), "");
        assert_eq!(abbreviate("abcd", 4), "abcd");
    }
}
