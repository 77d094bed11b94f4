//! Running the real binary, shared by the integration tests.

use std::path::Path;
use std::process::{Command, Output};

/// Runs `tetraspec ARGS` in the crate folder.
#[allow(dead_code)]
pub fn tetraspec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetraspec"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the tetraspec binary starts")
}

/// Runs `tetraspec ARGS` in `dir`.
#[allow(dead_code)]
pub fn tetraspec_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tetraspec"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary starts")
}

/// Runs `tetraspec ARGS` in `dir` and requires success.
#[allow(dead_code)]
pub fn ok_in(dir: &Path, args: &[&str]) -> Output {
    let out = tetraspec_in(dir, args);
    assert_eq!(out.status.code(), Some(0), "{}", describe(args, &out));
    out
}

/// The first layer of the OpenEXR file at `path`: every channel's samples, and the attributes.
#[allow(dead_code)]
pub fn read_exr(
    path: &Path,
) -> exr::image::Image<exr::image::Layer<exr::image::AnyChannels<exr::image::FlatSamples>>> {
    use exr::prelude::{ReadChannels, ReadLayers};
    exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// What a run did, for assertion messages.
pub fn describe(args: &[&str], out: &Output) -> String {
    format!(
        "tetraspec {args:?}\nexit: {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Requires a bad-input failure: exit 2, one line on stderr holding every one of `needles`,
/// no panic.
pub fn assert_bad_input(args: &[&str], out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{}", describe(args, out));
    assert_eq!(err.lines().count(), 1, "{}", describe(args, out));
    assert!(!err.contains("panicked"), "{}", describe(args, out));
    for n in needles {
        assert!(err.contains(n), "stderr lacks '{n}': {}", describe(args, out));
    }
}
