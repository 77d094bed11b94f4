//! The C API of tetraspec: reflectance spectra from colours for C and C++ programs, through
//! the Rust library (nothing here computes a spectrum itself).
//!
//! Two ways in, as in the Rust API:
//!
//! - **Tables** (as renderers use rgb2spec): `tetraspec_table_load` opens a table file that
//!   `tetraspec bake` wrote (a grid of constructions or a Jakob-Hanika sigmoid table), and
//!   `tetraspec_table_value`, `_values` and `_spectrum` look up linear RGB of the table's space
//!   at one wavelength, several, or the whole 380-780 nm / 5 nm grid, in constant time and
//!   without allocating.
//! - **Direct construction**: `tetraspec_upsampler_new` builds a method (the construction,
//!   the maximum-entropy blend, or a table in memory) for an illuminant, an observer and a base
//!   set; `tetraspec_upsample_xyz` and `_rgb` answer a colour with its spectrum and a
//!   `TetraspecInfo` (status, round-trip CIEDE2000, the spectrum's colour).
//!
//! Conventions, the same for every function:
//!
//! - **Errors**: a function that can fail returns a `TetraspecCode` (or NULL, for the ones that
//!   make an object). Those that take a last `TetraspecError **error` store a new error object
//!   there on failure, unless `error` is NULL; the caller reads it with
//!   `tetraspec_error_message` / `tetraspec_error_code` and frees it with
//!   `tetraspec_error_free`. The table lookups, meant for inner loops, make no error object: a
//!   code, or NaN from `tetraspec_table_value`.
//! - **Pointers**: a NULL or misaligned pointer argument is refused with
//!   `TETRASPEC_CODE_NULL_POINTER` or `TETRASPEC_CODE_MISALIGNED_POINTER` and never read,
//!   except where a function says NULL is allowed. Nothing is written on failure.
//! - **Colours**: a NaN or infinite component is refused (`TETRASPEC_CODE_INVALID_COLOR`).
//! - **Panics**: none crosses the boundary; a bug in tetraspec returns
//!   `TETRASPEC_CODE_INTERNAL`.
//! - **Ownership**: what `_load` / `_new` return belongs to the caller, who frees it with the
//!   matching `_free` (NULL allowed); strings that tetraspec returns live as long as the object
//!   they come from, and are never freed by the caller.
//! - **Threads**: tables and upsamplers are immutable; every function taking one by `const`
//!   pointer may be called from many threads at once. Only `_free` needs the object to be
//!   unused elsewhere.
//!
//! The header, `include/tetraspec.h`, is generated from this crate by cbindgen (see
//! `tests/header.rs`).

mod error;
mod table;
mod upsampler;

pub use error::{
    TetraspecCode, TetraspecError, tetraspec_error_code, tetraspec_error_free, tetraspec_error_message,
};
pub use table::{
    TetraspecTable, tetraspec_table_free, tetraspec_table_illuminant, tetraspec_table_load,
    tetraspec_table_method, tetraspec_table_observer, tetraspec_table_resolution, tetraspec_table_space,
    tetraspec_table_spectrum, tetraspec_table_value, tetraspec_table_values,
};
pub use upsampler::{
    TetraspecInfo, TetraspecStatus, TetraspecUpsampler, TetraspecUpsamplerOptions, tetraspec_upsample_rgb,
    tetraspec_upsample_xyz, tetraspec_upsampler_free, tetraspec_upsampler_new,
    tetraspec_upsampler_options_default,
};

use std::ffi::c_char;

use error::{call, check_ptr, code_of, guarded};

/// Samples of every spectrum: the canonical grid, 380 to 780 nm by 5 nm.
pub const TETRASPEC_SAMPLES: usize = 81;
/// The first wavelength of the canonical grid, nm.
pub const TETRASPEC_LAMBDA_MIN: f64 = 380.0;
/// The step of the canonical grid, nm.
pub const TETRASPEC_LAMBDA_STEP: f64 = 5.0;

// The header's numbers are literals (cbindgen cannot evaluate the library's constants): they
// must stay the library's.
const _: () = assert!(TETRASPEC_SAMPLES == tetraspec::spectrum::SAMPLES);
const _: () = assert!(TETRASPEC_LAMBDA_MIN == tetraspec::spectrum::LAMBDA_MIN);
const _: () = assert!(TETRASPEC_LAMBDA_STEP == tetraspec::spectrum::LAMBDA_STEP);

/// The version of tetraspec, as a NUL-terminated string that lives forever.
///
/// Thread safety: may be called from any thread.
#[unsafe(no_mangle)]
pub extern "C" fn tetraspec_version() -> *const c_char {
    const VERSION: &std::ffi::CStr =
        match std::ffi::CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
            Ok(v) => v,
            Err(_) => panic!("the version has no NUL byte"),
        };
    // Nothing here can panic; guarded all the same, like every entry point.
    guarded(VERSION.as_ptr(), || Ok(VERSION.as_ptr()))
}

/// Writes the wavelengths of the canonical grid (nm) to `out[TETRASPEC_SAMPLES]`: the
/// wavelengths of `tetraspec_table_spectrum` and of the upsamplers' spectra. Returns
/// `TETRASPEC_CODE_OK`, or `_NULL_POINTER` / `_MISALIGNED_POINTER`.
///
/// Thread safety: may be called from any thread.
///
/// # Safety
/// A non-null aligned `out` must point to `TETRASPEC_SAMPLES` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_wavelengths(out: *mut f64) -> TetraspecCode {
    code_of(call(std::ptr::null_mut(), || {
        check_ptr(out, "out")?;
        for i in 0..TETRASPEC_SAMPLES {
            // SAFETY: checked non-null and aligned; the caller promises SAMPLES writable doubles.
            unsafe { out.add(i).write(tetraspec::spectrum::wavelength(i)) };
        }
        Ok(())
    }))
}

/// `TETRASPEC_SAMPLES` of the library linked, for a program that checks it against the header
/// it was compiled with (a shared library can be another build than the header's).
///
/// Thread safety: may be called from any thread.
#[unsafe(no_mangle)]
pub extern "C" fn tetraspec_samples() -> usize {
    // Nothing here can panic; guarded all the same, like every entry point.
    guarded(TETRASPEC_SAMPLES, || Ok(TETRASPEC_SAMPLES))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn version_and_wavelengths() {
        // SAFETY: the version is a static NUL-terminated string.
        let v = unsafe { std::ffi::CStr::from_ptr(tetraspec_version()) };
        assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
        let mut w = [0.0; TETRASPEC_SAMPLES];
        // SAFETY: a writable local of the right size; NULL and misaligned pointers are refused.
        unsafe {
            assert_eq!(tetraspec_wavelengths(w.as_mut_ptr()), TetraspecCode::Ok);
            assert_eq!(tetraspec_wavelengths(std::ptr::null_mut()), TetraspecCode::NullPointer);
            let misaligned = w.as_mut_ptr().cast::<u8>().add(1).cast::<f64>();
            assert_eq!(tetraspec_wavelengths(misaligned), TetraspecCode::MisalignedPointer);
        }
        assert_eq!((w[0], w[1], w[80]), (380.0, 385.0, 780.0));
        assert_eq!(tetraspec_samples(), 81);
    }
}
