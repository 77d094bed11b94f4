//! The checks the fuzz targets run, shared with the corpus replay test of the workspace.
pub mod checks;
