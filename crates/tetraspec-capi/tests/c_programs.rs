//! C programs against the built library: `examples/c/lookup.c`, `examples/c/upsample.c` and
//! `tests/c/api.c`, compiled
//! with the system C compiler (`$CC`, else `cc`) and linked with the static library that cargo
//! built for this test (`lookup.c` also with the shared one).

use std::path::{Path, PathBuf};
use std::process::Command;

use tetraspec::cie::{Colorimeter, Illuminant, Observer};
use tetraspec::color::RgbSpace;
use tetraspec::construct::Upsampler;
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::{self, Expected, Grid, SigmoidTable};

const CRATE: &str = env!("CARGO_MANIFEST_DIR");

/// The folder where cargo put the libraries for this test: beside its executable (`deps/`),
/// or one folder up for some builds.
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    [deps, deps.parent().unwrap()]
        .into_iter()
        .find(|d| d.join(STATIC_LIBRARY).is_file())
        .unwrap_or_else(|| {
            panic!("no {STATIC_LIBRARY} next to {}: cargo builds it with the tests", exe.display())
        })
        .to_path_buf()
}

const STATIC_LIBRARY: &str = if cfg!(windows) { "tetraspec_capi.lib" } else { "libtetraspec_capi.a" };

/// How a program is linked with the library.
#[derive(Clone, Copy, PartialEq)]
enum Link {
    /// The static library: the program stands alone.
    Static,
    /// The shared library, found at run time through `LD_LIBRARY_PATH`.
    Shared,
}

/// Compiles `source` into `dir`, returning the executable.
fn compile(source: &Path, dir: &Path, link: Link) -> PathBuf {
    let suffix = if link == Link::Shared { "-shared" } else { "" };
    let exe = dir.join(format!("{}{suffix}", source.file_stem().unwrap().to_str().unwrap()));
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let mut command = Command::new(&cc);
    command
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1"])
        .arg("-I")
        .arg(Path::new(CRATE).join("include"))
        .arg(source);
    match link {
        Link::Static => {
            command.arg(library_dir().join(STATIC_LIBRARY));
            // What the Rust standard library needs from the system, linked statically.
            if cfg!(target_os = "linux") {
                command.args(["-lm", "-lpthread", "-ldl"]);
            }
        }
        Link::Shared => {
            command.arg("-L").arg(library_dir()).arg("-ltetraspec_capi");
        }
    }
    command.arg("-o").arg(&exe);
    let output = command.output().unwrap_or_else(|e| panic!("cannot run the C compiler '{cc}': {e}"));
    assert!(
        output.status.success(),
        "{cc} failed on {}:\n{}",
        source.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    exe
}

fn run(exe: &Path, args: &[&Path]) -> (bool, String, String) {
    let output = Command::new(exe).args(args).env("LD_LIBRARY_PATH", library_dir()).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (output.status.success(), text(output.stdout), text(output.stderr))
}

/// Checks lookup.c's output for the table at `path` against the Rust table's lookups, value
/// for value (the same code computes both, so to the bit).
fn check_lookups(stdout: &str, path: &Path, colorimeter: &Colorimeter, description: &str) {
    let mut lines = stdout.lines();
    assert_eq!(lines.next(), Some(description));
    let table = tables::read(path, colorimeter, &Expected::default()).unwrap();
    let space = table.header().space;
    let lookup = table.into_method().lookup(space).unwrap();
    let mut counts = [0; 3];
    for line in lines {
        let (head, values) = line.split_once(" : ").unwrap_or_else(|| panic!("unexpected line {line:?}"));
        let mut head = head.split(' ');
        let kind = head.next().unwrap();
        let rgb: Vec<f32> = head.map(|v| v.parse().unwrap()).collect();
        let rgb: [f32; 3] = rgb.try_into().unwrap();
        let got: Vec<f32> = values.split(' ').map(|v| v.parse().unwrap()).collect();
        let want = match kind {
            "value" => vec![lookup.value(rgb, 550.0)],
            "values" => {
                let mut r = [0f32; 4];
                lookup.values(rgb, &[430.0, 530.0, 630.0, 730.0], &mut r);
                r.to_vec()
            }
            "spectrum" => {
                let mut s = [0f32; SAMPLES];
                lookup.spectrum(rgb, &mut s);
                s.to_vec()
            }
            _ => panic!("unexpected line {line:?}"),
        };
        assert_eq!(got, want, "{line}");
        counts[["value", "values", "spectrum"].iter().position(|k| *k == kind).unwrap()] += 1;
    }
    assert_eq!(counts, [4, 4, 4], "one line of each kind per colour:\n{stdout}");
}

#[test]
fn lookup_c_prints_the_rust_tables_values() {
    let dir = tempfile::tempdir().unwrap();
    let lookup = compile(&Path::new(CRATE).join("examples/c/lookup.c"), dir.path(), Link::Static);

    let up = Upsampler::default_d65();
    let grid = dir.path().join("grid.tsgrid");
    Grid::bake(&up, RgbSpace::Srgb, 4, &|_, _| {})
        .unwrap()
        .write(std::fs::File::create(&grid).unwrap())
        .unwrap();
    let (ok, stdout, stderr) = run(&lookup, &[&grid]);
    assert!(ok, "{stderr}");
    let description = "table grid, space srgb, illuminant D65, observer cie1931, resolution 4";
    check_lookups(&stdout, &grid, up.colorimeter(), description);

    let d50 = Colorimeter::new(Illuminant::named("D50").unwrap(), Observer::Cie1964).unwrap();
    let sigmoid = dir.path().join("sigmoid.tsgrid");
    SigmoidTable::bake(&d50, RgbSpace::Rec2020, 3, &|_, _| {})
        .unwrap()
        .write(std::fs::File::create(&sigmoid).unwrap())
        .unwrap();
    let (ok, stdout, stderr) = run(&lookup, &[&sigmoid]);
    assert!(ok, "{stderr}");
    let description = "table sigmoid, space rec2020, illuminant D50, observer cie1964, resolution 3";
    check_lookups(&stdout, &sigmoid, &d50, description);

    // Linked with the shared library, the same program prints the same.
    if cfg!(target_os = "linux") {
        let shared = compile(&Path::new(CRATE).join("examples/c/lookup.c"), dir.path(), Link::Shared);
        let (ok, shared_stdout, stderr) = run(&shared, &[&sigmoid]);
        assert!(ok, "{stderr}");
        assert_eq!(shared_stdout, stdout);
    }

    // A file that is not there: a message naming it, and exit status 1.
    let missing = dir.path().join("missing.tsgrid");
    let (ok, stdout, stderr) = run(&lookup, &[&missing]);
    assert!(!ok && stdout.is_empty());
    assert!(stderr.starts_with("lookup: ") && stderr.contains("missing.tsgrid"), "{stderr}");
}

#[test]
fn upsample_c_prints_the_rust_construction() {
    let dir = tempfile::tempdir().unwrap();
    let upsample = compile(&Path::new(CRATE).join("examples/c/upsample.c"), dir.path(), Link::Static);
    let output = Command::new(&upsample).args(["0.6", "0.25", "0.1"]).output().unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let stdout = String::from_utf8(output.stdout).unwrap();
    let mut lines = stdout.lines();
    let status = lines.next().unwrap();
    assert!(status.starts_with("status exact, dE2000 "), "{status}");
    let want = Upsampler::default_d65().upsample_rgb(RgbSpace::Srgb, [0.6, 0.25, 0.1]).unwrap();
    let got: Vec<(f64, f64)> = lines
        .map(|l| {
            let (w, v) = l.split_once(' ').unwrap();
            (w.parse().unwrap(), v.parse().unwrap())
        })
        .collect();
    assert_eq!(got.len(), SAMPLES);
    for (i, (w, v)) in got.into_iter().enumerate() {
        assert_eq!(w, tetraspec::spectrum::wavelength(i));
        assert_eq!(v, want.spectrum.values()[i], "at {w} nm");
    }
}

#[test]
fn the_c_api_refuses_bad_arguments_as_c_sees_it() {
    let dir = tempfile::tempdir().unwrap();
    let api = compile(&Path::new(CRATE).join("tests/c/api.c"), dir.path(), Link::Static);
    let grid = dir.path().join("grid.tsgrid");
    Grid::bake(&Upsampler::default_d65(), RgbSpace::Srgb, 3, &|_, _| {})
        .unwrap()
        .write(std::fs::File::create(&grid).unwrap())
        .unwrap();
    let (ok, stdout, stderr) = run(&api, &[&grid, &dir.path().join("missing.tsgrid")]);
    assert!(ok, "{stdout}{stderr}");
    assert_eq!(stdout, "ok\n");
}
