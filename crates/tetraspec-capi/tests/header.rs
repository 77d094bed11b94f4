//! The checked-in header is what cbindgen makes of the source.

use std::path::Path;

#[test]
fn the_checked_in_header_is_cbindgens_output() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen reads the crate");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let path = dir.join("include/tetraspec.h");
    if std::env::var_os("TETRASPEC_WRITE_HEADER").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let checked_in = std::fs::read(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "{} is not what cbindgen makes of the source: regenerate it with \
         `TETRASPEC_WRITE_HEADER=1 cargo test -p tetraspec-capi --release --test header` and commit it",
        path.display()
    );
}
