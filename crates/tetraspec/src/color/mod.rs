//! Colour spaces and colour differences.
//!
//! - `xyz`: CIE XYZ tristimulus values, xyY and chromaticities ([`Xyz`], [`Xyy`],
//!   [`Chromaticity`]).
//! - `lab`: CIE 1976 L\*a\*b\* ([`Lab`]).
//! - `ciede2000`: the CIEDE2000 colour difference ([`delta_e2000`]).
//! - `adapt`: Bradford chromatic adaptation ([`bradford`]).
//! - `rgb`: linear RGB working spaces ([`RgbSpace`], [`rgb_to_xyz_matrix`]).
//! - `transfer`: the sRGB transfer function and hex codes ([`srgb_encode`], [`parse_hex`]).
//! - `table`: CSV tables of colours ([`parse_color_csv`]).

mod adapt;
mod ciede2000;
mod lab;
mod rgb;
mod table;
mod transfer;
mod xyz;

pub use adapt::{BRADFORD_MATRIX, bradford, von_kries};
pub use ciede2000::{HUE_TIE, delta_e2000};
pub use lab::{CIE_EPSILON, CIE_KAPPA, Lab};
pub use rgb::{RgbSpace, UnknownSpace, rgb_to_xyz_matrix};
pub use table::{ColorColumns, ColorRow, ColorTable, parse_color_csv};
pub use transfer::{HexError, hex_to_linear_srgb, parse_hex, srgb_decode, srgb_encode};
pub use xyz::{Chromaticity, Xyy, Xyz};
