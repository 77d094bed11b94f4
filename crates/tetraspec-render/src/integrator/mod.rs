//! Light transport: the choice between unidirectional path tracing ([`path`]) and
//! bidirectional path tracing ([`bdpt`]).
//!
//! Both estimate the same measurement, the radiance arriving at each pixel averaged over the
//! pixel's area on the film, and converge to the same image; they differ in how the paths are
//! found. [`Integrator::Path`] traces from the camera only and samples the area lights at every
//! diffuse vertex: the faster choice for most scenes. [`Integrator::Bdpt`] also traces from the
//! lights and connects every prefix of the one to every prefix of the other: it finds light
//! that reaches a diffuse surface through a delta lobe (a caustic of a mirror or a grating seen
//! on a diffuse surface), which the path tracer reaches only by hitting a light by chance.

pub mod bdpt;
pub mod path;

pub use path::radiance;

/// Which estimator renders the image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// Unidirectional path tracing with next-event estimation ([`path`]).
    #[default]
    Path,
    /// Bidirectional path tracing with every connection strategy ([`bdpt`]).
    Bdpt,
}

impl Integrator {
    /// Every integrator, by name.
    pub const ALL: [Integrator; 2] = [Integrator::Path, Integrator::Bdpt];

    /// The name the scene file and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Path => "path",
            Integrator::Bdpt => "bdpt",
        }
    }

    /// The integrator of a name (`path` or `bdpt`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Whether a part of the image can be rendered alone with the same values as in the full
    /// render: not with light tracing, whose paths add to pixels anywhere in the image.
    pub fn renders_tiles(self) -> bool {
        self == Integrator::Path
    }
}

impl std::fmt::Display for Integrator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
