//! Replays every file of the fuzz corpora (`fuzz/corpus/TARGET/`, seeds and the crashes the
//! fuzzers found) through the checks the fuzz targets run, so that the contract (no panic,
//! bounded memory, sound results for accepted inputs) is guarded on stable, without a fuzzer.

#[path = "../../../fuzz/src/checks.rs"]
mod checks;

use std::path::Path;

/// A fuzz target's check: whether the input was accepted.
type Check = fn(&[u8]) -> bool;

/// Every file of one target's corpus through `check`; returns how many were accepted.
fn replay(target: &str, check: Check) -> (usize, usize) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus").join(target);
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("corpus entry").path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "the {target} corpus is empty");
    let accepted = files.iter().filter(|f| check(&std::fs::read(f).expect("corpus file"))).count();
    (files.len(), accepted)
}

#[test]
fn every_corpus_file_keeps_the_contract() {
    let targets: [(&str, Check); 6] = [
        ("spectra_csv", checks::spectra_csv),
        ("colour_csv", checks::colour_csv),
        ("table_file", checks::table_file),
        ("scene_toml", checks::scene_toml),
        ("obj_mesh", checks::obj_mesh),
        ("image", checks::image),
    ];
    for (target, check) in targets {
        let (files, accepted) = replay(target, check);
        // The seeds include valid inputs: a harness that refuses everything tests nothing.
        assert!(accepted > 0 && accepted <= files, "{target}: {accepted} of {files} accepted");
    }
}

#[test]
fn the_harnesses_accept_the_project_s_own_files_and_refuse_crafted_ones() {
    let read = |p: &str| std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(p)).unwrap();
    assert!(checks::obj_mesh(&read("scenes/meshes/box.obj")), "the mesh harness builds a valid scene");
    assert!(checks::scene_toml(&read("scenes/cornell-box.toml")));
    assert!(checks::image(&read("fuzz/corpus/image/tiny.png")));
    assert!(!checks::image(&read("fuzz/corpus/image/claims_20000x20000.png")));
    assert!(!checks::image(&read("fuzz/corpus/image/claims_100000x100000.exr")));
    assert!(
        !checks::obj_mesh(&read("fuzz/corpus/obj_mesh/nan_texcoords.obj")),
        "non-finite texture coordinates"
    );
}
