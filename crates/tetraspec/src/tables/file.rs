//! The table file: a versioned little-endian container for precomputed spectral tables (the
//! grid of constructions, and the sigmoid table of the reference method).
//!
//! ```text
//! offset  size  content
//! 0       8     magic "TSPECTBL"
//! 8       4     format version, u32 (currently 3)
//! 12      4     header length H in bytes, u32
//! 16      H     header: UTF-8 JSON (TableHeader: kind and the fields of that kind, space,
//!               illuminant, observer, wavelength grid, resolution, parameters, payload length)
//! 16+H    4 N   payload: N f32 values, little-endian
//! end-4   4     CRC-32 (IEEE) of every byte before it, u32
//! ```
//!
//! A header of a grid reads, for example (parameters shortened):
//!
//! ```text
//! {"kind":"grid","construction":"tetra","base_fingerprint":"1f0c...","mapped_nodes":[],
//!  "space":"srgb","illuminant":"D65","observer":"cie1931","colorimeter_fingerprint":"9a3e...",
//!  "lambda_min":380.0,"lambda_step":5.0,"samples":81,"resolution":16,
//!  "parameters":{...},"payload_len":331776}
//! ```
//!
//! A file is refused, with an error that says why, when its magic is wrong (not a tetraspec
//! table), its version is not this reader's (an older file is to be baked again; a newer one
//! needs a newer tetraspec), it is shorter or longer than its header says (truncated), its
//! checksum does not match (corrupted), or its header does not parse.

use std::fmt::Display;
use std::io::Write;
use std::path::Path;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::cie::Observer;
use crate::color::RgbSpace;
use crate::error::{Error, Result};
use crate::methods::MethodKind;

/// The first eight bytes of every table file.
pub const MAGIC: &[u8; 8] = b"TSPECTBL";
/// The format version this code writes, and the only one it reads.
pub const VERSION: u32 = 3;

/// What a table file holds, with the header fields only that kind has.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Contents {
    /// A grid of spectra over the RGB cube ([`super::grid`]): `samples` f32 per node.
    Grid {
        /// The direct method that made the node spectra.
        #[serde(with = "by_name")]
        construction: MethodKind,
        /// [`crate::base::BaseSet::fingerprint`] of the base spectra the nodes blend (hex).
        base_fingerprint: String,
        /// Indices `(k * N + j) * N + i` of the nodes whose colour was mapped onto the hull,
        /// ascending.
        mapped_nodes: Vec<u32>,
    },
    /// Jakob-Hanika sigmoid coefficients ([`super::sigmoid`]).
    Sigmoid,
}

/// The header of a table file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableHeader {
    /// The kind of table and its own fields.
    #[serde(flatten)]
    pub contents: Contents,
    /// The RGB working space of the lookups.
    #[serde(with = "by_name")]
    pub space: RgbSpace,
    /// The name of the illuminant the table was made for.
    pub illuminant: String,
    /// The observer the table was made for.
    #[serde(with = "by_name")]
    pub observer: Observer,
    /// [`crate::cie::Colorimeter::fingerprint`] of the illuminant and observer it was made for.
    pub colorimeter_fingerprint: String,
    /// Shortest wavelength of the spectra, nm.
    pub lambda_min: f64,
    /// Wavelength step, nm.
    pub lambda_step: f64,
    /// Samples per spectrum (0 for the sigmoid table, whose spectra are analytic).
    pub samples: usize,
    /// Nodes per axis.
    pub resolution: usize,
    /// How the table was made (method options), for people: no reader depends on it.
    pub parameters: serde_json::Value,
    /// Number of f32 values in the payload.
    pub payload_len: usize,
}

impl TableHeader {
    /// The kind's name as the command line says it (`grid`, `sigmoid`).
    pub fn kind(&self) -> MethodKind {
        match self.contents {
            Contents::Grid { .. } => MethodKind::Grid,
            Contents::Sigmoid => MethodKind::Sigmoid,
        }
    }
}

/// Header fields written by name (`"srgb"`, `"cie1931"`, `"tetra"`) and parsed back by
/// [`FromStr`].
mod by_name {
    use super::*;

    pub fn serialize<T: Display, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(value)
    }

    pub fn deserialize<'de, T, D>(d: D) -> Result<T, D::Error>
    where
        T: FromStr,
        T::Err: Display,
        D: Deserializer<'de>,
    {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// Writes a table file to `out`.
pub fn write_table(mut out: impl Write, header: &TableHeader, payload: &[f32]) -> std::io::Result<()> {
    let mut header = header.clone();
    header.payload_len = payload.len();
    let json = serde_json::to_vec(&header).map_err(std::io::Error::other)?;
    let mut bytes = Vec::with_capacity(20 + json.len() + 4 * payload.len());
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&(json.len() as u32).to_le_bytes());
    bytes.extend_from_slice(&json);
    for v in payload {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let crc = crc32fast::hash(&bytes);
    bytes.extend_from_slice(&crc.to_le_bytes());
    out.write_all(&bytes)
}

/// Reads a table file from bytes; `name` labels errors.
pub fn parse_table(bytes: &[u8], name: &str) -> Result<(TableHeader, Vec<f32>)> {
    let bad = |msg: &str| Error::BadTable(format!("{name}: {msg}"));
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err(bad("not a tetraspec table file (wrong magic number)"));
    }
    if bytes.len() < 20 {
        return Err(bad("truncated (shorter than its fixed header)"));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version == 0 || version > VERSION {
        return Err(bad(&format!(
            "format version {version} is not supported (this build reads version {VERSION})"
        )));
    }
    if version < VERSION {
        return Err(bad(&format!(
            "format version {version} is no longer read: bake the table again with `tetraspec bake` (well under a second)"
        )));
    }
    let header_len = u32::from_le_bytes(bytes[12..16].try_into().expect("4 bytes")) as usize;
    if bytes.len() - 20 < header_len {
        return Err(bad("truncated (shorter than its header)"));
    }
    let (body, crc) = bytes.split_at(bytes.len() - 4);
    let header: TableHeader = serde_json::from_slice(&bytes[16..16 + header_len])
        .map_err(|e| bad(&format!("header is not valid: {e}")))?;
    let payload_bytes = &body[16 + header_len..];
    // The header's length is untrusted: compare counts of values, never a product that could
    // overflow.
    if payload_bytes.len() % 4 != 0 || payload_bytes.len() / 4 != header.payload_len {
        let what = if payload_bytes.len() / 4 < header.payload_len {
            "truncated"
        } else {
            "longer than its header says"
        };
        return Err(bad(&format!(
            "{what}: {} payload bytes, the header says {} values of 4 bytes",
            payload_bytes.len(),
            header.payload_len
        )));
    }
    if crc32fast::hash(body) != u32::from_le_bytes(crc.try_into().expect("4 bytes")) {
        return Err(bad("corrupted (checksum mismatch)"));
    }
    let payload =
        payload_bytes.chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().expect("4 bytes"))).collect();
    Ok((header, payload))
}

/// Reads a table file.
pub fn read_table(path: &Path) -> Result<(TableHeader, Vec<f32>)> {
    let bytes = crate::input::read_bytes(path)?;
    parse_table(&bytes, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> (TableHeader, Vec<f32>) {
        let header = TableHeader {
            contents: Contents::Grid {
                construction: MethodKind::Tetra,
                base_fingerprint: "00ff".into(),
                mapped_nodes: vec![3, 7],
            },
            space: RgbSpace::Srgb,
            illuminant: "D65".into(),
            observer: Observer::Cie1931,
            colorimeter_fingerprint: "ab".into(),
            lambda_min: 380.0,
            lambda_step: 5.0,
            samples: 81,
            resolution: 2,
            parameters: serde_json::json!({"x": 1}),
            payload_len: 0,
        };
        (header, (0..100).map(|i| i as f32 * 0.25).collect())
    }

    fn bytes() -> Vec<u8> {
        let (h, p) = sample();
        let mut out = Vec::new();
        write_table(&mut out, &h, &p).unwrap();
        out
    }

    /// `bytes` with the header replaced by `json` and the checksum made to match.
    fn with_header(json: &str) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(json.as_bytes());
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    #[test]
    fn round_trip() {
        let (h, p) = parse_table(&bytes(), "t").unwrap();
        assert_eq!(p, sample().1);
        assert_eq!(h.payload_len, 100);
        assert_eq!(h.kind(), MethodKind::Grid);
        assert_eq!(h.contents, sample().0.contents);
        assert_eq!((h.space, h.observer), (RgbSpace::Srgb, Observer::Cie1931));
        let json = String::from_utf8_lossy(&bytes()[16..400]).into_owned();
        assert!(json.starts_with(r#"{"kind":"grid","construction":"tetra""#), "{json}");
    }

    #[test]
    fn refuses_foreign_truncated_corrupted_old_and_future_files() {
        let good = bytes();
        let err = |b: &[u8]| parse_table(b, "t").unwrap_err().to_string();
        assert!(err(b"PNG\x0d\x0a\x1a\x0a rest").contains("not a tetraspec table"));
        assert!(err(&good[..good.len() - 10]).contains("truncated"));
        assert!(err(&good[..30]).contains("truncated"));
        let mut flipped = good.clone();
        let n = flipped.len();
        flipped[n - 20] ^= 0x40;
        assert!(err(&flipped).contains("corrupted"));
        let mut future = good.clone();
        future[8] = 9;
        assert!(err(&future).contains("version 9"));
        let mut old = good.clone();
        old[8] = 1;
        let e = err(&old);
        assert!(e.contains("version 1") && e.contains("bake the table again"), "{e}");
        let mut longer = good.clone();
        longer.splice(n - 4..n - 4, [0u8; 8]);
        assert!(err(&longer).contains("longer"));
        assert!(err(&[]).contains("not a tetraspec table"));
    }

    #[test]
    fn header_fields_are_typed_and_required() {
        let (h, _) = sample();
        let json = serde_json::to_value(&h).unwrap();
        // A grid without its mapped nodes would call every cell exact: refused.
        let mut no_mapped = json.clone();
        no_mapped.as_object_mut().unwrap().remove("mapped_nodes");
        let e = parse_table(&with_header(&no_mapped.to_string()), "t").unwrap_err().to_string();
        assert!(e.contains("mapped_nodes"), "{e}");
        for (field, value, why) in [
            ("space", "cmyk", "unknown RGB space"),
            ("observer", "cie2006", "unknown observer"),
            ("construction", "magic", "unknown method"),
            ("kind", "lut", "unknown variant"),
        ] {
            let mut v = json.clone();
            v[field] = serde_json::Value::from(value);
            let e = parse_table(&with_header(&v.to_string()), "t").unwrap_err().to_string();
            assert!(e.contains("header is not valid") && e.contains(why), "{field}: {e}");
        }
    }

    #[test]
    fn an_enormous_payload_length_is_refused_without_overflow() {
        let (mut h, _) = sample();
        h.payload_len = 1 << 62;
        let json = serde_json::to_string(&h).unwrap();
        let e = parse_table(&with_header(&json), "t").unwrap_err().to_string();
        assert!(e.contains("truncated") && e.contains(&(1u64 << 62).to_string()), "{e}");
    }
}
