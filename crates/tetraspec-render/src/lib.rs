//! tetraspec-render: a spectral path tracer whose RGB colours and textures become measured-like
//! reflectances through tetraspec.
//!
//! - [`scene`]: the scene (shapes in a [`geometry::Bvh`], [`material`]s, area emitters, a
//!   background, the [`camera`]) and its TOML file format ([`scene::file`], `docs/scenes.md`);
//! - [`integrator`]: unidirectional path tracing with next-event estimation and MIS, and
//!   bidirectional path tracing (light subpaths, every connection, splats onto the film);
//! - [`spectral`]: hero-wavelength sampling (four wavelengths per path) and spectra;
//! - [`material`]: diffuse (spectrum, RGB, or RGB texture through a tetraspec table), mirror,
//!   smooth metal, and the CD-ROM diffraction grating;
//! - [`render`](mod@render) and [`film`]: tiles in parallel, deterministic per seed, CIE XYZ
//!   per pixel and optional spectral bands.
//!
//! ```
//! use tetraspec_render::scene::file;
//!
//! let scene = file::parse(r##"
//!     [render]
//!     width = 16
//!     height = 16
//!     spp = 4
//!     [camera]
//!     position = [0, 0, 3]
//!     look_at = [0, 0, 0]
//!     fov = 40
//!     [materials.red]
//!     type = "diffuse"
//!     hex = "#c0392b"
//!     [[shapes]]
//!     type = "sphere"
//!     center = [0, 0, 0]
//!     radius = 1
//!     material = "red"
//!     [background]
//!     illuminant = "D65"
//! "##, std::path::Path::new("inline.toml")).unwrap();
//! let image = tetraspec_render::render::render(&scene, None, &|_| {});
//! let [r, g, b] = image.mean_linear_srgb();
//! assert!(r > g && r > b); // a red sphere under white light
//! ```

pub mod camera;
pub mod error;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod material;
pub mod render;
pub mod sampler;
pub mod scene;
pub mod spectral;
pub mod texture;

pub use error::{Error, Result};
