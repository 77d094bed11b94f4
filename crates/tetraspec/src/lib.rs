//! tetraspec: realistic reflectance spectra from colours, built from measured spectra.
//!
//! For a colour P, the construction ([`construct`]) finds the nearest measured reflectance in
//! each of the eight octants around P, takes the smallest of the paper's five tetrahedra of
//! those neighbours that contains P, and blends their spectra with the barycentric weights.
//! The colour comes back exactly, every value stays in [0, 1], and every result carries its
//! status (`exact`, `fallback`, `mapped`) and the spectra it blended.
//!
//! Upsample a colour:
//!
//! ```
//! use tetraspec::color::{RgbSpace, Xyz};
//! use tetraspec::construct::Upsampler;
//! use tetraspec::methods::Status;
//!
//! let up = Upsampler::default_d65(); // embedded Munsell + TM-30 base, D65, CIE 1931
//! let c = up.upsample_rgb(RgbSpace::Srgb, [0.6, 0.25, 0.1]).unwrap();
//! assert_eq!(c.status, Status::Exact);
//! assert!(c.delta_e2000() < 1e-6);
//! let (lo, hi) = c.spectrum.range();
//! assert!(lo >= 0.0 && hi <= 1.0);
//! let names: Vec<&str> = c.blend().iter().map(|v| up.base().name(v.index)).collect();
//! assert!(!names.is_empty());
//!
//! // XYZ under the illuminant, white Y = 1; a colour no reflectance can have is mapped.
//! let c = up.upsample_xyz(Xyz::new(0.6, 0.25, 0.0)).unwrap();
//! assert_eq!(c.status, Status::Mapped);
//! assert!(c.delta_e2000() > 0.0);
//! ```
//!
//! Every method (the construction, a grid table of it, the Jakob-Hanika sigmoid table) is a
//! [`methods::Method`]: the same calls, answers with a typed provenance ([`methods`]). In a
//! renderer's inner loop, a grid table ([`tables`]) answers one or four wavelengths in
//! constant time without allocating:
//!
//! ```
//! use tetraspec::methods::RgbToSpectrum;
//!
//! let grid = &*tetraspec::tables::grid::DEFAULT_SRGB; // baked on first use, about 0.3 s
//! let albedo = [0.8f32, 0.3, 0.1];                    // linear sRGB of a texel
//! let mut throughput = [1.0f32; 4];
//! let hero = [430.0, 530.0, 630.0, 730.0];            // a path's four wavelengths, nm
//! let mut r = [0.0f32; 4];
//! grid.values(albedo, &hero, &mut r);
//! for k in 0..4 {
//!     throughput[k] *= r[k];
//! }
//! assert!(r.iter().all(|v| (0.0..=1.0).contains(v)));
//! ```
//!
//! Use your own measured reflectances as the base (a CSV with a wavelength column and one
//! column per spectrum, on any wavelength grid):
//!
//! ```
//! use tetraspec::base::BaseSet;
//! use tetraspec::cie::Colorimeter;
//! use tetraspec::construct::{Options, Upsampler};
//! use tetraspec::spectrum::parse_spectra_csv;
//!
//! let csv = "wavelength,paint a,paint b,paint c,paint d,paint e\n\
//!            400,0.05,0.60,0.10,0.30,0.90\n\
//!            550,0.10,0.20,0.70,0.35,0.90\n\
//!            700,0.80,0.10,0.15,0.40,0.90\n";
//! let mut base = BaseSet::new();
//! base.add_measured("my paints", &parse_spectra_csv(csv, "paints.csv").unwrap());
//! let up = Upsampler::new(base, Colorimeter::default(), Options::default()).unwrap();
//! let grey = up.upsample_rgb(tetraspec::color::RgbSpace::Srgb, [0.3, 0.3, 0.3]).unwrap();
//! assert_eq!(up.base().source(grey.blend()[0].index).name, "my paints");
//! ```
//!
//! The same three as runnable programs: `cargo run --release -p tetraspec --example upsample
//! -- '#c0392b'`, `--example renderer_loop` and `--example custom_base -- my_paints.csv`
//! (`crates/tetraspec/examples/`).
//!
//! Modules: [`spectrum`] (the 380-780 nm / 5 nm grid, CSV), [`cie`] (observers,
//! illuminants, colorimetry, the object-colour solid), [`color`] (XYZ, CIELAB, CIEDE2000, RGB
//! spaces, adaptation), [`base`] (base sets, Bouguer generation, surface spectra),
//! [`construct`] (the construction), [`tables`] (the grid, the Jakob-Hanika sigmoid table,
//! their file format), [`methods`] (the one interface every method implements, with typed
//! provenance), [`eval`] (accuracy against measured spectra).

pub mod base;
pub mod cie;
pub mod color;
pub mod construct;
pub mod error;
pub mod eval;
pub mod input;
pub mod maxent;
pub mod methods;
pub mod random;
pub mod spectrum;
pub mod tables;

pub use error::{Error, Result};

/// The README's Rust example, compiled and run as a doctest so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeExample;
