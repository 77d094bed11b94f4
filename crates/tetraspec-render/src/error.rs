//! Errors of scene loading and rendering.

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What happened.
        message: String,
    },
    /// The scene file is not valid (the message names line and field).
    #[error("{path}: {message}")]
    Scene {
        /// The file.
        path: String,
        /// What is wrong, and where.
        message: String,
    },
    /// A texture could not be read.
    #[error("texture {path}: {message}")]
    Texture {
        /// The image file.
        path: String,
        /// What happened.
        message: String,
    },
    /// An error of the tetraspec library (a spectrum file, an illuminant name).
    #[error(transparent)]
    Tetraspec(#[from] tetraspec::Error),
}

/// Results of this crate.
pub type Result<T> = std::result::Result<T, Error>;
