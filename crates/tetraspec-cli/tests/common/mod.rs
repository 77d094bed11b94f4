//! Running the real binary, shared by the integration tests.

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
