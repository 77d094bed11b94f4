//! What surfaces do with light: diffuse (constant spectrum or RGB texture), mirror, smooth
//! metal, and the CD-ROM grating.
//!
//! A [`Material`] is what a scene holds; at a hit it becomes a [`Bsdf`] (textures looked up at
//! the path's wavelengths), which the integrator asks to sample, evaluate and give densities
//! ([`bsdf`]); it never looks inside. A new material is a variant here, its [`Bsdf`] and the
//! scene file's name for it.
//!
//! RGB colours and texels become reflectances through a tetraspec table
//! ([`tetraspec::methods::RgbToSpectrum`], the default sRGB grid unless the scene names
//! another): a texture is looked up per texel and per wavelength at every hit; a constant RGB
//! colour is looked up once on the canonical grid, which gives the same values (the table is
//! linear between its 5 nm samples).

pub mod bsdf;
pub mod conductor;
pub mod grating;

use std::sync::Arc;

use glam::Vec2;
use tetraspec::methods::RgbToSpectrum;

use crate::spectral::{Sampled, Spd, Wavelengths};
use crate::texture::Texture;

pub use bsdf::{Bsdf, BsdfSample, ShadingPoint};
pub use conductor::Metal;
pub use grating::Grating;

/// Where a reflectance comes from.
#[derive(Clone)]
#[allow(
    clippy::large_enum_variant,
    reason = "a scene has few materials; a box would add an indirection to every hit"
)]
pub enum Reflectance {
    /// A fixed spectrum.
    Spectrum(Spd),
    /// An RGB image through an RGB-to-spectrum table.
    Texture {
        /// The image (linear RGB in the table's working space).
        texture: Arc<Texture>,
        /// The table.
        table: Arc<dyn RgbToSpectrum>,
    },
}

impl std::fmt::Debug for Reflectance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reflectance::Spectrum(s) => f.debug_tuple("Spectrum").field(s).finish(),
            Reflectance::Texture { texture, .. } => {
                write!(f, "Texture({}x{})", texture.width(), texture.height())
            }
        }
    }
}

impl Reflectance {
    /// The reflectance at the path's wavelengths at texture coordinates `uv`.
    // Inlined into the integrators' loops: the constant spectrum's case is a few instructions.
    #[inline(always)]
    pub fn sample(&self, uv: Vec2, wl: &Wavelengths) -> Sampled {
        match self {
            Reflectance::Spectrum(s) => s.sample(wl),
            Reflectance::Texture { texture, table } => {
                let mut out = [0.0; 4];
                table.values(texture.lookup(uv), &wl.lambda, &mut out);
                Sampled::from_array(out)
            }
        }
    }

    /// An RGB colour through `table`, on the canonical grid.
    pub fn from_rgb(rgb: [f32; 3], table: &dyn RgbToSpectrum) -> Self {
        let mut s = [0.0; tetraspec::spectrum::SAMPLES];
        table.spectrum(rgb, &mut s);
        Reflectance::Spectrum(Spd::new(s))
    }
}

/// A surface's material.
#[derive(Clone, Debug)]
#[allow(
    clippy::large_enum_variant,
    reason = "a scene has few materials; a box would add an indirection to every hit"
)]
pub enum Material {
    /// Lambertian reflection, two-sided.
    Diffuse(Reflectance),
    /// A perfect mirror with a reflectance.
    Mirror(Spd),
    /// A smooth metal (Fresnel).
    Conductor(Metal),
    /// A CD-ROM: concentric tracks around the centre of the disk it is on.
    Grating(Box<Grating>),
    /// Absorbs everything (an emitter's back, say).
    Black,
}

impl Material {
    /// The material at a shading point for the path's wavelengths; `None` for one that
    /// absorbs everything.
    #[inline(always)]
    pub fn bsdf(&self, at: ShadingPoint, wl: &Wavelengths) -> Option<Bsdf<'_>> {
        Some(match self {
            Material::Diffuse(refl) => Bsdf::Diffuse { at, r: refl.sample(at.uv, wl) },
            Material::Mirror(s) => Bsdf::Mirror { at, r: s.sample(wl) },
            Material::Conductor(metal) => Bsdf::Conductor { at, metal },
            Material::Grating(grating) => Bsdf::Grating { at, grating },
            Material::Black => return None,
        })
    }
}
