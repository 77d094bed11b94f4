//! Table files (a grid of constructions or a Jakob-Hanika sigmoid table, as `tetraspec bake`
//! writes them): loaded once, then looked up in a renderer's inner loop.

use std::ffi::{CString, c_char};
use std::path::Path;
use std::ptr;
use std::sync::Arc;

use tetraspec::cie::{Colorimeter, Illuminant};
use tetraspec::methods::RgbToSpectrum;
use tetraspec::spectrum::SAMPLES;
use tetraspec::tables::{self, Expected};

use crate::error::{
    Failure, TetraspecCode, TetraspecError, call, check_ptr, code_of, guarded, handle, path_arg, read_array,
};

/// A table loaded from a file. Immutable: share one across threads.
pub struct TetraspecTable {
    lookup: Arc<dyn RgbToSpectrum>,
    method: CString,
    space: CString,
    illuminant: CString,
    observer: CString,
    resolution: usize,
}

/// A name the library prints, as a C string (names never hold NUL bytes).
fn c_name(name: &str) -> CString {
    CString::new(name.replace('\0', "")).unwrap_or_default()
}

impl TetraspecTable {
    /// Reads the table at `path` for the conditions it was made for.
    pub(crate) fn load(path: &Path) -> Result<Self, Failure> {
        // The header names the illuminant and observer; `tables::read` then checks the file
        // against them, the illuminant's spectrum included. That reads the file twice, once
        // at load time, so that every check is the library's own.
        let (header, _) = tables::file::read_table(path)?;
        let illuminant = Illuminant::named(&header.illuminant).map_err(|_| {
            Failure::new(
                TetraspecCode::BadFile,
                format!(
                    "{}: the table was made for the illuminant '{}', which is not built in: bake it for a built-in illuminant",
                    path.display(),
                    header.illuminant
                ),
            )
        })?;
        let colorimeter = Colorimeter::new(illuminant, header.observer)?;
        let table = tables::read(path, &colorimeter, &Expected::default())?;
        let header = table.header();
        let kind = table.kind();
        let lookup = table.into_method().lookup(header.space)?;
        Ok(TetraspecTable {
            lookup,
            method: c_name(kind.name()),
            space: c_name(header.space.name()),
            illuminant: c_name(&header.illuminant),
            observer: c_name(header.observer.name()),
            resolution: header.resolution,
        })
    }
}

/// Fails unless every component is finite.
fn finite(values: &[f32], what: &str) -> Result<(), Failure> {
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Failure::new(
            TetraspecCode::InvalidColor,
            format!("{what} {values:?} has a NaN or infinite component"),
        ));
    }
    Ok(())
}

/// Loads a table file (`tetraspec bake` writes them) for the illuminant and observer it was
/// made for, which must be built in. Returns NULL on failure, with `*error` set when `error`
/// is not NULL: the file cannot be read (`TETRASPEC_CODE_IO`), is not a table, is truncated,
/// corrupted, or made for an illuminant that is not built in (`TETRASPEC_CODE_BAD_FILE`).
/// Free the table with `tetraspec_table_free`.
///
/// Thread safety: may be called from any thread.
///
/// # Safety
/// `path` must be NULL or a NUL-terminated string; `error` must be NULL or point to a
/// writable `TetraspecError *` (overwritten on failure, not freed: pass one holding NULL).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_load(
    path: *const c_char,
    error: *mut *mut TetraspecError,
) -> *mut TetraspecTable {
    call(error, || {
        // SAFETY: the caller promises a NUL-terminated string or NULL, which is refused.
        let path = unsafe { path_arg(path, "path") }?;
        Ok(Box::into_raw(Box::new(TetraspecTable::load(path)?)))
    })
    .unwrap_or(ptr::null_mut())
}

/// Frees a table. NULL is allowed and does nothing.
///
/// Thread safety: no other thread may be using the table.
///
/// # Safety
/// A non-null `table` must come from `tetraspec_table_load` and not be freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_free(table: *mut TetraspecTable) {
    guarded((), || {
        if check_ptr(table, "table").is_ok() {
            // SAFETY: the caller promises a table from `tetraspec_table_load` (a `Box`), not
            // yet freed.
            drop(unsafe { Box::from_raw(table) });
        }
        Ok(())
    })
}

/// The reflectance, in [0, 1], at `wavelength` (nm) for linear RGB `rgb[3]` of the table's
/// space; RGB outside the unit cube is clamped onto it. Outside 380-780 nm a grid gives its
/// end values, the sigmoid table its curve's continuation. Constant time, no allocation.
/// Returns NaN, and reads nothing, when `table` or `rgb` is NULL or misaligned, or when `rgb`
/// or `wavelength` is NaN or infinite.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table; a non-null aligned `rgb` must point to 3 floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_value(
    table: *const TetraspecTable,
    rgb: *const f32,
    wavelength: f32,
) -> f32 {
    guarded(f32::NAN, || {
        // SAFETY: the caller promises a live table and 3 floats at `rgb`; NULL and
        // misaligned pointers are refused before any read.
        let (table, rgb) = unsafe { (handle(table, "table")?, read_array::<f32, 3>(rgb, "rgb")?) };
        finite(&rgb, "rgb")?;
        finite(&[wavelength], "wavelength")?;
        Ok(table.lookup.value(rgb, wavelength))
    })
}

/// Reflectances at `n` wavelengths (`wavelengths[n]`, nm: a path's hero wavelengths, say) for
/// linear RGB `rgb[3]`, written to `out[n]`; as `tetraspec_table_value` for each. Returns
/// `TETRASPEC_CODE_OK`, or without writing anything: `_NULL_POINTER` / `_MISALIGNED_POINTER`
/// (NULL `wavelengths` and `out` are allowed when `n` is 0), `_INVALID_COLOR` (NaN or
/// infinite RGB or wavelength), `_INVALID_ARGUMENT` (`out` overlaps `wavelengths`).
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// `table` must be NULL or a live table; non-null aligned `rgb`, `wavelengths` and `out`
/// must point to 3, `n` and `n` floats (`out` writable).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_values(
    table: *const TetraspecTable,
    rgb: *const f32,
    wavelengths: *const f32,
    n: usize,
    out: *mut f32,
) -> TetraspecCode {
    code_of(call(ptr::null_mut(), || {
        // SAFETY: as `tetraspec_table_value`.
        let (table, rgb) = unsafe { (handle(table, "table")?, read_array::<f32, 3>(rgb, "rgb")?) };
        finite(&rgb, "rgb")?;
        if n == 0 {
            return Ok(());
        }
        check_ptr(wavelengths, "wavelengths")?;
        check_ptr(out, "out")?;
        if n > isize::MAX as usize / size_of::<f32>() {
            return Err(Failure::invalid(format!("{n} wavelengths are more than memory holds")));
        }
        let (w, o) = (wavelengths as usize, out as usize);
        let bytes = n * size_of::<f32>();
        if w < o.saturating_add(bytes) && o < w.saturating_add(bytes) {
            return Err(Failure::invalid("out overlaps wavelengths"));
        }
        // SAFETY: both checked non-null and aligned, `n` values in size, not overlapping;
        // the caller promises `n` readable and `n` writable floats.
        let (lambdas, out) =
            unsafe { (std::slice::from_raw_parts(wavelengths, n), std::slice::from_raw_parts_mut(out, n)) };
        finite(lambdas, "wavelengths")?;
        table.lookup.values(rgb, lambdas, out);
        Ok(())
    }))
}

/// The reflectance on the canonical grid (`TETRASPEC_SAMPLES` values from
/// `TETRASPEC_LAMBDA_MIN` nm by `TETRASPEC_LAMBDA_STEP` nm: see `tetraspec_wavelengths`)
/// for linear RGB `rgb[3]`, written to `out[TETRASPEC_SAMPLES]`. Returns codes as
/// `tetraspec_table_values`, writing nothing on failure.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// `table` must be NULL or a live table; non-null aligned `rgb` and `out` must point to 3
/// readable and `TETRASPEC_SAMPLES` writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_spectrum(
    table: *const TetraspecTable,
    rgb: *const f32,
    out: *mut f32,
) -> TetraspecCode {
    code_of(call(ptr::null_mut(), || {
        // SAFETY: as `tetraspec_table_value`.
        let (table, rgb) = unsafe { (handle(table, "table")?, read_array::<f32, 3>(rgb, "rgb")?) };
        finite(&rgb, "rgb")?;
        check_ptr(out, "out")?;
        let mut spectrum = [0f32; SAMPLES];
        table.lookup.spectrum(rgb, &mut spectrum);
        // SAFETY: `out` checked non-null and aligned; the caller promises SAMPLES writable
        // floats. Copied from a local, so `out` may overlap `rgb`.
        unsafe { ptr::copy_nonoverlapping(spectrum.as_ptr(), out, SAMPLES) };
        Ok(())
    }))
}

/// Accessors for the table's names: NULL for a NULL or misaligned table.
fn name_of(table: *const TetraspecTable, get: impl FnOnce(&TetraspecTable) -> &CString) -> *const c_char {
    guarded(ptr::null(), || {
        // SAFETY: the callers' callers promise a live table or NULL, which is refused.
        Ok(get(unsafe { handle(table, "table") }?).as_ptr())
    })
}

/// The table's method: `"grid"` or `"sigmoid"`. The string lives as long as the table; NULL
/// for a NULL or misaligned `table`.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_method(table: *const TetraspecTable) -> *const c_char {
    name_of(table, |t| &t.method)
}

/// The working space whose linear RGB the lookups take: `"srgb"`, `"display-p3"`,
/// `"rec2020"`, `"acescg"` or `"adobe-rgb"`. The string lives as long as the table; NULL for
/// a NULL or misaligned `table`.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_space(table: *const TetraspecTable) -> *const c_char {
    name_of(table, |t| &t.space)
}

/// The illuminant the table was made for (`"D65"`, ...). The string lives as long as the
/// table; NULL for a NULL or misaligned `table`.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_illuminant(table: *const TetraspecTable) -> *const c_char {
    name_of(table, |t| &t.illuminant)
}

/// The observer the table was made for (`"cie1931"` or `"cie1964"`). The string lives as
/// long as the table; NULL for a NULL or misaligned `table`.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_observer(table: *const TetraspecTable) -> *const c_char {
    name_of(table, |t| &t.observer)
}

/// Nodes per axis of the table's RGB cube; 0 for a NULL or misaligned `table`.
///
/// Thread safety: may be called from any number of threads at once on the same table.
///
/// # Safety
/// A non-null `table` must be a live table.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_table_resolution(table: *const TetraspecTable) -> usize {
    guarded(0, || {
        // SAFETY: the caller promises a live table or NULL, which is refused.
        Ok(unsafe { handle(table, "table") }?.resolution)
    })
}

#[cfg(test)]
mod tests {
    use std::ffi::CStr;

    use tetraspec::color::RgbSpace;
    use tetraspec::construct::Upsampler;
    use tetraspec::tables::{Grid, SigmoidTable};

    use super::*;
    use crate::error::tests::take;

    struct Baked {
        _dir: tempfile::TempDir,
        grid: std::path::PathBuf,
        sigmoid: std::path::PathBuf,
        grid_rust: Grid,
    }

    fn bake() -> Baked {
        let dir = tempfile::tempdir().unwrap();
        let up = Upsampler::default_d65();
        let grid_rust = Grid::bake(&up, RgbSpace::Srgb, 4, &|_, _| {}).unwrap();
        let grid = dir.path().join("g.tsgrid");
        grid_rust.write(std::fs::File::create(&grid).unwrap()).unwrap();
        let a = Colorimeter::new(Illuminant::named("A").unwrap(), tetraspec::cie::Observer::Cie1964).unwrap();
        let sigmoid_rust = SigmoidTable::bake(&a, RgbSpace::Rec2020, 3, &|_, _| {}).unwrap();
        let sigmoid = dir.path().join("s.tsgrid");
        sigmoid_rust.write(std::fs::File::create(&sigmoid).unwrap()).unwrap();
        Baked { _dir: dir, grid, sigmoid, grid_rust }
    }

    fn c_path(p: &Path) -> CString {
        CString::new(p.to_str().unwrap()).unwrap()
    }

    fn text(p: *const c_char) -> String {
        assert!(!p.is_null());
        // SAFETY: the accessors return NUL-terminated strings that live with the table.
        unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
    }

    #[test]
    fn a_loaded_table_says_what_it_is_and_looks_up_like_the_rust_table() {
        let baked = bake();
        let mut error = ptr::null_mut();
        // SAFETY: valid paths, pointers to live locals; the tables are freed once.
        unsafe {
            let t = tetraspec_table_load(c_path(&baked.grid).as_ptr(), &mut error);
            assert!(!t.is_null() && error.is_null());
            assert_eq!(text(tetraspec_table_method(t)), "grid");
            assert_eq!(text(tetraspec_table_space(t)), "srgb");
            assert_eq!(text(tetraspec_table_illuminant(t)), "D65");
            assert_eq!(text(tetraspec_table_observer(t)), "cie1931");
            assert_eq!(tetraspec_table_resolution(t), 4);

            let rgb = [0.8f32, 0.3, 0.1];
            let want = baked.grid_rust.value(rgb, 551.5);
            assert_eq!(tetraspec_table_value(t, rgb.as_ptr(), 551.5), want);
            let hero = [430.0f32, 530.0, 630.0, 730.0];
            let mut out = [0f32; 4];
            assert_eq!(
                tetraspec_table_values(t, rgb.as_ptr(), hero.as_ptr(), 4, out.as_mut_ptr()),
                TetraspecCode::Ok
            );
            let mut want = [0f32; 4];
            baked.grid_rust.values(rgb, &hero, &mut want);
            assert_eq!(out, want);
            let mut s = [0f32; SAMPLES];
            assert_eq!(tetraspec_table_spectrum(t, rgb.as_ptr(), s.as_mut_ptr()), TetraspecCode::Ok);
            let mut want = [0f32; SAMPLES];
            baked.grid_rust.spectrum(rgb, &mut want);
            assert_eq!(s, want);
            // Outside the cube: clamped, still a reflectance.
            let v = tetraspec_table_value(t, [2.0f32, -1.0, 0.5].as_ptr(), 600.0);
            assert!((0.0..=1.0).contains(&v));
            tetraspec_table_free(t);

            let t = tetraspec_table_load(c_path(&baked.sigmoid).as_ptr(), ptr::null_mut());
            assert!(!t.is_null());
            assert_eq!(text(tetraspec_table_method(t)), "sigmoid");
            assert_eq!(text(tetraspec_table_space(t)), "rec2020");
            assert_eq!(text(tetraspec_table_illuminant(t)), "A");
            assert_eq!(text(tetraspec_table_observer(t)), "cie1964");
            assert_eq!(tetraspec_table_resolution(t), 3);
            assert!((0.0..=1.0).contains(&tetraspec_table_value(t, rgb.as_ptr(), 500.0)));
            tetraspec_table_free(t);
        }
    }

    #[test]
    fn loading_refuses_missing_foreign_and_corrupted_files_and_null_paths() {
        let baked = bake();
        let dir = baked.grid.parent().unwrap();
        let load = |path: *const c_char| {
            let mut error = ptr::null_mut();
            // SAFETY: `path` is NULL or a live C string; `error` a live local.
            let t = unsafe { tetraspec_table_load(path, &mut error) };
            assert!(t.is_null());
            take(error)
        };
        let missing = dir.join("missing.tsgrid");
        let (code, message) = load(c_path(&missing).as_ptr());
        assert_eq!(code, TetraspecCode::Io);
        assert!(message.contains("missing.tsgrid"), "{message}");

        let foreign = dir.join("foreign.tsgrid");
        std::fs::write(&foreign, b"P6 not a table").unwrap();
        let (code, message) = load(c_path(&foreign).as_ptr());
        assert_eq!(code, TetraspecCode::BadFile);
        assert!(message.contains("not a tetraspec table"), "{message}");

        let mut bytes = std::fs::read(&baked.grid).unwrap();
        let mid = bytes.len() / 2;
        bytes[mid] ^= 0x40;
        let corrupted = dir.join("corrupted.tsgrid");
        std::fs::write(&corrupted, bytes).unwrap();
        let (code, message) = load(c_path(&corrupted).as_ptr());
        assert_eq!(code, TetraspecCode::BadFile);
        assert!(message.contains("corrupted"), "{message}");

        // An illuminant from a CSV file has no built-in spectrum to check the table against.
        let spd = tetraspec::spectrum::Spectrum::constant(1.0);
        let custom = Colorimeter::new(Illuminant::custom("lamp.csv:E", spd), Default::default()).unwrap();
        let table = SigmoidTable::bake(&custom, RgbSpace::Srgb, 2, &|_, _| {}).unwrap();
        let path = dir.join("custom.tsgrid");
        table.write(std::fs::File::create(&path).unwrap()).unwrap();
        let (code, message) = load(c_path(&path).as_ptr());
        assert_eq!(code, TetraspecCode::BadFile);
        assert!(message.contains("'lamp.csv:E', which is not built in"), "{message}");

        let (code, message) = load(ptr::null());
        assert_eq!(code, TetraspecCode::NullPointer);
        assert!(message.contains("path"), "{message}");
    }

    #[test]
    fn lookups_refuse_null_misaligned_and_non_finite_arguments() {
        let baked = bake();
        // SAFETY: live table and buffers; NULL and misaligned pointers are refused unread.
        unsafe {
            let t = tetraspec_table_load(c_path(&baked.grid).as_ptr(), ptr::null_mut());
            let rgb = [0.5f32, 0.5, 0.5];
            let buf = [0f32; 8];
            let misaligned = buf.as_ptr().cast::<u8>().add(1).cast::<f32>();
            assert!(tetraspec_table_value(ptr::null(), rgb.as_ptr(), 550.0).is_nan());
            assert!(tetraspec_table_value(t, ptr::null(), 550.0).is_nan());
            assert!(tetraspec_table_value(t, misaligned, 550.0).is_nan());
            assert!(tetraspec_table_value(t, [f32::NAN, 0.5, 0.5].as_ptr(), 550.0).is_nan());
            assert!(tetraspec_table_value(t, [f32::INFINITY, 0.5, 0.5].as_ptr(), 550.0).is_nan());
            assert!(tetraspec_table_value(t, rgb.as_ptr(), f32::NAN).is_nan());

            let hero = [450.0f32, 550.0];
            let mut out = [-1f32; 2];
            let values = |t, rgb, w, n, o| tetraspec_table_values(t, rgb, w, n, o);
            assert_eq!(
                values(ptr::null(), rgb.as_ptr(), hero.as_ptr(), 2, out.as_mut_ptr()),
                TetraspecCode::NullPointer
            );
            assert_eq!(values(t, rgb.as_ptr(), ptr::null(), 2, out.as_mut_ptr()), TetraspecCode::NullPointer);
            assert_eq!(
                values(t, rgb.as_ptr(), hero.as_ptr(), 2, ptr::null_mut()),
                TetraspecCode::NullPointer
            );
            assert_eq!(
                values(t, rgb.as_ptr(), misaligned, 2, out.as_mut_ptr()),
                TetraspecCode::MisalignedPointer
            );
            assert_eq!(
                values(t, [0.5, f32::NAN, 0.5].as_ptr(), hero.as_ptr(), 2, out.as_mut_ptr()),
                TetraspecCode::InvalidColor
            );
            assert_eq!(
                values(t, rgb.as_ptr(), [450.0, f32::NEG_INFINITY].as_ptr(), 2, out.as_mut_ptr()),
                TetraspecCode::InvalidColor
            );
            assert_eq!(out, [-1.0; 2], "nothing is written on failure");
            let mut inplace = [450.0f32, 550.0];
            let p = inplace.as_mut_ptr();
            assert_eq!(values(t, rgb.as_ptr(), p, 2, p), TetraspecCode::InvalidArgument);
            assert_eq!(values(t, rgb.as_ptr(), ptr::null(), 0, ptr::null_mut()), TetraspecCode::Ok);
            assert_eq!(
                values(t, rgb.as_ptr(), hero.as_ptr(), usize::MAX, out.as_mut_ptr()),
                TetraspecCode::InvalidArgument
            );

            let mut s = [0f32; SAMPLES];
            assert_eq!(
                tetraspec_table_spectrum(ptr::null(), rgb.as_ptr(), s.as_mut_ptr()),
                TetraspecCode::NullPointer
            );
            assert_eq!(
                tetraspec_table_spectrum(t, rgb.as_ptr(), ptr::null_mut()),
                TetraspecCode::NullPointer
            );
            assert_eq!(
                tetraspec_table_spectrum(t, rgb.as_ptr(), misaligned.cast_mut()),
                TetraspecCode::MisalignedPointer
            );
            assert_eq!(
                tetraspec_table_spectrum(t, [0.0, 0.0, f32::NAN].as_ptr(), s.as_mut_ptr()),
                TetraspecCode::InvalidColor
            );

            assert!(tetraspec_table_method(ptr::null()).is_null());
            assert!(tetraspec_table_space(misaligned.cast()).is_null());
            assert!(tetraspec_table_illuminant(ptr::null()).is_null());
            assert!(tetraspec_table_observer(ptr::null()).is_null());
            assert_eq!(tetraspec_table_resolution(ptr::null()), 0);
            tetraspec_table_free(ptr::null_mut());
            tetraspec_table_free(t);
        }
    }

    #[test]
    fn a_table_is_shared_across_threads() {
        let baked = bake();
        // SAFETY: a live table, freed after every thread has ended.
        let t = unsafe { tetraspec_table_load(c_path(&baked.grid).as_ptr(), ptr::null_mut()) };
        let shared = t as usize;
        let values: Vec<f32> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4)
                .map(|k| {
                    s.spawn(move || {
                        let rgb = [0.1 * k as f32, 0.5, 0.3];
                        // SAFETY: the table outlives the scope.
                        unsafe { tetraspec_table_value(shared as *const TetraspecTable, rgb.as_ptr(), 600.0) }
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (k, v) in values.iter().enumerate() {
            assert_eq!(*v, baked.grid_rust.value([0.1 * k as f32, 0.5, 0.3], 600.0));
        }
        // SAFETY: freed once, no thread uses it any more.
        unsafe { tetraspec_table_free(t) };
    }
}
