//! What every parser of user input must do with any bytes at all: answer `Ok` or `Err`, never
//! panic, never allocate without bound; and what it accepts must hold up (finite spectra,
//! lookups in [0, 1]). The fuzz targets call these on the fuzzer's inputs; the workspace's
//! corpus test calls them on every file of `fuzz/corpus/`, so that CI guards the contract on
//! stable.

use std::path::{Path, PathBuf};

use tetraspec::cie::Colorimeter;
use tetraspec::input::Limits;
use tetraspec::methods::RgbToSpectrum;
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::{self, Expected, Table};

/// Image inputs are fuzzed under a small pixel limit, so that an accepted header can never ask
/// for more memory than the fuzzer allows.
const FUZZ_LIMITS: Limits = Limits { file_bytes: 1 << 24, pixels: 1 << 20 };

/// A file of this thread's own in the temporary folder, holding `data`.
fn scratch(name: &str, data: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "tetraspec-fuzz-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let path = dir.join(name);
    std::fs::write(&path, data).expect("a scratch file");
    path
}

/// The spectra CSV reader (base sets, references, illuminants): accepted spectra are finite.
/// Each check returns whether the input was accepted.
pub fn spectra_csv(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else { return false };
    let Ok(table) = tetraspec::spectrum::parse_spectra_csv(text, "fuzz.csv") else { return false };
    for s in &table.spectra {
        assert!(s.values().iter().all(|v| v.is_finite()), "an accepted spectrum is finite");
    }
    true
}

/// The colour CSV reader (`upsample --input`): accepted rows are finite, XYZ is not negative,
/// and the lines they name are lines of the text, in increasing order.
pub fn colour_csv(data: &[u8]) -> bool {
    let Ok(table) = tetraspec::color::parse_color_csv(data, "fuzz.csv") else { return false };
    let lines = data.iter().filter(|&&b| b == b'\n' || b == b'\r').count() as u64 + 1;
    let mut previous = 2;
    for row in &table.rows {
        assert!(row.values.iter().all(|v| v.is_finite()), "an accepted colour is finite");
        if table.columns == tetraspec::color::ColorColumns::Xyz {
            assert!(row.values.iter().all(|v| *v >= 0.0), "accepted XYZ is not negative");
        }
        assert!(row.line >= previous && row.line <= lines, "line {} of {lines}", row.line);
        previous = row.line;
    }
    !table.rows.is_empty()
}

/// The table file reader: an accepted table answers every colour with values in [0, 1].
pub fn table_file(data: &[u8]) -> bool {
    let path = scratch("fuzz.tspec", data);
    let Ok(table) = tables::read(&path, &Colorimeter::default(), &Expected::default()) else { return false };
    let lookup: &dyn RgbToSpectrum = match &table {
        Table::Grid(g) => g,
        Table::Sigmoid(s) => s,
    };
    let mut out = [0.0_f32; SAMPLES];
    for rgb in [[0.0, 0.0, 0.0], [0.5, 0.25, 0.75], [1.0, 1.0, 1.0], [2.0, -1.0, f32::NAN]] {
        lookup.spectrum(rgb, &mut out);
        assert!(out.iter().all(|v| (0.0..=1.0).contains(v)), "lookups of an accepted table lie in [0, 1]");
    }
    true
}

/// The scene loader on a scene file's text (its references to other files find nothing).
pub fn scene_toml(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else { return false };
    tetraspec_render::scene::file::parse(text, Path::new("/nonexistent/fuzz.toml")).is_ok()
}

/// The OBJ loader, through a scene whose one mesh is the fuzzed file.
pub fn obj_mesh(data: &[u8]) -> bool {
    let mesh = scratch("fuzz.obj", data);
    let scene = format!(
        "[camera]\nposition = [0, 0, 3]\nlook_at = [0, 0, 0]\nfov = 40\n\n[materials.m]\ntype = \"diffuse\"\nrgb = [0.5, 0.5, 0.5]\n\n\
         [[shapes]]\ntype = \"mesh\"\nfile = {:?}\nmaterial = \"m\"\n",
        mesh.display().to_string()
    );
    tetraspec_render::scene::file::parse(&scene, &mesh.with_extension("toml")).is_ok()
}

/// Image input (PNG, JPEG, OpenEXR) of `convert` and textures, under [`FUZZ_LIMITS`]: an
/// accepted image is within the limits, has as many pixels as its size says, all finite.
pub fn image(data: &[u8]) -> bool {
    let path = scratch("fuzz.img", data);
    let Ok(img) = tetraspec_render::texture::read_rgba(&path, &FUZZ_LIMITS) else { return false };
    assert!((img.width * img.height) as u64 <= FUZZ_LIMITS.pixels);
    assert_eq!(img.pixels.len(), img.width * img.height);
    assert!(img.pixels.iter().flatten().all(|v| v.is_finite()), "accepted pixels are finite");
    true
}
