//! Direct construction: a method built in memory from its options, answering XYZ or linear
//! RGB with a spectrum and how it was made.

use std::ffi::c_char;
use std::path::Path;
use std::ptr;
use std::sync::Arc;

use tetraspec::base::{BaseSet, Bouguer, SurfaceSpectra};
use tetraspec::cie::{Colorimeter, Illuminant, Observer};
use tetraspec::color::{RgbSpace, Xyz};
use tetraspec::construct::{Options, Upsampler};
use tetraspec::methods::{Answer, Method, MethodKind, Recipe, Status};
use tetraspec::spectrum::SAMPLES;

use crate::error::{
    Failure, TetraspecCode, TetraspecError, call, check_ptr, code_of, guarded, handle, optional_str,
    path_arg, read_array,
};

/// How `tetraspec_upsampler_new` builds its method. Fill it with
/// `tetraspec_upsampler_options_default`, then change what you need. A NULL string field
/// means its default.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct TetraspecUpsamplerOptions {
    /// `"tetra"` (the paper's construction, the default), `"maxent"` (the maximum-entropy
    /// blend), `"grid"` or `"sigmoid"` (a table baked in memory over sRGB at the default
    /// resolution: a fraction of a second to seconds). Case is ignored.
    pub method: *const c_char,
    /// A built-in illuminant: `"D65"` (the default), `"D50"`, `"A"`, `"F11"`, ... The XYZ the
    /// upsampler takes and the spectra's colours are under it.
    pub illuminant: *const c_char,
    /// `"cie1931"` (2 degree, the default) or `"cie1964"` (10 degree).
    pub observer: *const c_char,
    /// `base_file_count` paths of CSV files of measured reflectances added to the base set
    /// (a wavelength column and one column per spectrum); NULL when the count is 0.
    pub base_files: *const *const c_char,
    /// How many paths `base_files` holds.
    pub base_file_count: usize,
    /// Use only the `base_files`, not the embedded Munsell and TM-30 sets.
    pub no_default_base: bool,
}

/// A method built in memory. Immutable: share one across threads.
pub struct TetraspecUpsampler {
    method: Arc<dyn Method>,
}

/// How a colour was answered.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TetraspecStatus {
    /// The method's own rule answered with the colour asked for.
    Exact = 0,
    /// A later step of the construction's fallback chain answered, with the exact colour.
    Fallback = 1,
    /// The sigmoid table: close to the colour (its fit), never exact.
    Fitted = 2,
    /// No reflectance of the method has the colour: it was brought onto what the method
    /// reaches; `delta_e2000` says how far.
    Mapped = 3,
}

impl From<Status> for TetraspecStatus {
    fn from(s: Status) -> Self {
        match s {
            Status::Exact => TetraspecStatus::Exact,
            Status::Fallback => TetraspecStatus::Fallback,
            Status::Fitted => TetraspecStatus::Fitted,
            Status::Mapped => TetraspecStatus::Mapped,
        }
    }
}

/// How a spectrum was made, besides the spectrum.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TetraspecInfo {
    /// Exact, fallback, fitted or mapped.
    pub status: TetraspecStatus,
    /// CIEDE2000 between the colour asked for and the spectrum's colour (CIELAB relative to
    /// the illuminant's white): rounding noise unless the status is mapped or fitted.
    pub delta_e2000: f64,
    /// The spectrum's colour, XYZ under the upsampler's illuminant (white Y = 1).
    pub xyz: [f64; 3],
}

/// Fills `*options` with the defaults: tetra, D65, CIE 1931, the embedded base set. Returns
/// `TETRASPEC_CODE_OK`, or `_NULL_POINTER` / `_MISALIGNED_POINTER`.
///
/// Thread safety: may be called from any thread.
///
/// # Safety
/// A non-null aligned `options` must point to a writable `TetraspecUpsamplerOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_upsampler_options_default(
    options: *mut TetraspecUpsamplerOptions,
) -> TetraspecCode {
    code_of(call(ptr::null_mut(), || {
        check_ptr(options, "options")?;
        let defaults = TetraspecUpsamplerOptions {
            method: c"tetra".as_ptr(),
            illuminant: c"D65".as_ptr(),
            observer: c"cie1931".as_ptr(),
            base_files: ptr::null(),
            base_file_count: 0,
            no_default_base: false,
        };
        // SAFETY: checked non-null and aligned; the caller promises it is writable.
        unsafe { options.write(defaults) };
        Ok(())
    }))
}

/// The method the options ask for.
///
/// # Safety
/// The options' pointers must be as `tetraspec_upsampler_new` says.
unsafe fn build(o: &TetraspecUpsamplerOptions) -> Result<Arc<dyn Method>, Failure> {
    // SAFETY (the three names): the caller promises NUL-terminated strings or NULL.
    let kind: MethodKind = unsafe { optional_str(o.method, "method") }?.unwrap_or("tetra").parse()?;
    let illuminant =
        Illuminant::named(unsafe { optional_str(o.illuminant, "illuminant") }?.unwrap_or("D65"))?;
    let observer: Observer = unsafe { optional_str(o.observer, "observer") }?.unwrap_or("cie1931").parse()?;
    let colorimeter = Colorimeter::new(illuminant, observer)?;
    let files: Vec<&Path> = match o.base_file_count {
        0 => Vec::new(),
        n => {
            check_ptr(o.base_files, "base_files")?;
            // SAFETY: checked non-null and aligned; the caller promises `n` string pointers.
            let paths = unsafe { std::slice::from_raw_parts(o.base_files, n) };
            paths
                .iter()
                .enumerate()
                // SAFETY: the caller promises each is a NUL-terminated string; NULL is refused.
                .map(|(i, p)| unsafe { path_arg(*p, &format!("base_files[{i}]")) })
                .collect::<Result<_, _>>()?
        }
    };
    if o.no_default_base && files.is_empty() && kind.uses_base() {
        return Err(Failure::invalid("no_default_base without base_files leaves no measured spectra"));
    }
    if !kind.uses_base() && (!files.is_empty() || o.no_default_base) {
        return Err(Failure::invalid(format!("the {kind} method uses no base set: drop the base options")));
    }
    Ok(Recipe::new(kind).build(&colorimeter, || {
        if files.is_empty() && !o.no_default_base {
            return Ok(Arc::new(Upsampler::with_defaults(colorimeter.clone())?));
        }
        // The default base's composition (measured spectra, their Bouguer generation, the
        // surface spectra), with the caller's files among the measured spectra.
        let mut measured = if o.no_default_base { BaseSet::new() } else { BaseSet::measured_default() };
        for path in &files {
            measured.extend(&BaseSet::from_csv(path)?);
        }
        measured.dedup();
        let mut base = measured.with_bouguer(&Bouguer::default());
        base.add_synthetic("surface", SurfaceSpectra::default().spectra(observer));
        Ok(Arc::new(Upsampler::new(base, colorimeter.clone(), Options::default())?))
    })?)
}

/// Builds a method from `*options` (NULL string fields: their defaults). Returns NULL on failure,
/// with `*error` set when `error` is not NULL: a NULL or misaligned pointer, an unknown
/// name or an unusable base set (`TETRASPEC_CODE_INVALID_ARGUMENT`), a base file that cannot
/// be read (`_IO`) or parsed (`_BAD_FILE`). Building takes a fraction of a second (the
/// embedded base set) to seconds (a sigmoid table). Free it with `tetraspec_upsampler_free`.
///
/// Thread safety: may be called from any thread.
///
/// # Safety
/// `options` must point to a `TetraspecUpsamplerOptions` (NULL is refused) whose strings
/// are NULL or NUL-terminated and whose `base_files` holds `base_file_count` such strings;
/// `error` must be NULL or point to a writable `TetraspecError *` (overwritten on failure).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_upsampler_new(
    options: *const TetraspecUpsamplerOptions,
    error: *mut *mut TetraspecError,
) -> *mut TetraspecUpsampler {
    call(error, || {
        // SAFETY: the caller promises valid options or NULL, which is refused.
        let options = unsafe { read_array::<TetraspecUpsamplerOptions, 1>(options, "options") }?[0];
        // SAFETY: the caller promises the options' pointers are valid.
        let method = unsafe { build(&options) }?;
        Ok(Box::into_raw(Box::new(TetraspecUpsampler { method })))
    })
    .unwrap_or(ptr::null_mut())
}

/// Frees an upsampler. NULL is allowed and does nothing.
///
/// Thread safety: no other thread may be using the upsampler.
///
/// # Safety
/// A non-null `up` must come from `tetraspec_upsampler_new` and not be freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_upsampler_free(up: *mut TetraspecUpsampler) {
    guarded((), || {
        if check_ptr(up, "up").is_ok() {
            // SAFETY: the caller promises an upsampler from `tetraspec_upsampler_new` (a
            // `Box`), not yet freed.
            drop(unsafe { Box::from_raw(up) });
        }
        Ok(())
    })
}

/// Writes an answer's spectrum to `out` and its info to `info` (unless NULL).
///
/// # Safety
/// `out` must be checked writable for SAMPLES doubles and `info` NULL or checked writable.
unsafe fn write_answer(answer: &Answer, out: *mut f64, info: *mut TetraspecInfo) {
    // SAFETY: the caller checked `out`; copied from the answer, which overlaps nothing of the
    // caller's.
    unsafe { ptr::copy_nonoverlapping(answer.spectrum.values().as_ptr(), out, SAMPLES) };
    if !info.is_null() {
        let i = TetraspecInfo {
            status: answer.status().into(),
            delta_e2000: answer.delta_e2000(),
            xyz: answer.output_xyz.to_array(),
        };
        // SAFETY: the caller checked `info` aligned; it promises it is writable.
        unsafe { info.write(i) };
    }
}

/// Fails unless the output pointers can be written: `out` required, `info` optional.
fn check_outputs(out: *mut f64, info: *mut TetraspecInfo) -> Result<(), Failure> {
    check_ptr(out, "out")?;
    if !info.is_null() {
        check_ptr(info, "info")?;
    }
    Ok(())
}

/// The reflectance for `xyz[3]` (XYZ under the upsampler's illuminant, white Y = 1), written to
/// `out[TETRASPEC_SAMPLES]` (doubles in [0, 1] on the canonical grid), and how it was made to
/// `*info` unless `info` is NULL. Returns `TETRASPEC_CODE_OK`, or without writing anything:
/// `_NULL_POINTER` / `_MISALIGNED_POINTER`, `_INVALID_COLOR` (a NaN or infinite component).
/// A colour no reflectance has is not an error: it is mapped, and `info` says so.
///
/// Thread safety: may be called from any number of threads at once on the same upsampler.
///
/// # Safety
/// `up` must be NULL or a live upsampler; non-null aligned `xyz`, `out` and `info` must point
/// to 3 readable doubles, `TETRASPEC_SAMPLES` writable doubles and a writable
/// `TetraspecInfo`; `error` as for `tetraspec_upsampler_new`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_upsample_xyz(
    up: *const TetraspecUpsampler,
    xyz: *const f64,
    out: *mut f64,
    info: *mut TetraspecInfo,
    error: *mut *mut TetraspecError,
) -> TetraspecCode {
    code_of(call(error, || {
        // SAFETY: the caller promises a live upsampler and 3 doubles; NULL and misaligned
        // pointers are refused before any read.
        let (up, [x, y, z]) = unsafe { (handle(up, "up")?, read_array::<f64, 3>(xyz, "xyz")?) };
        check_outputs(out, info)?;
        let answer = up.method.answer_xyz(Xyz::new(x, y, z))?;
        // SAFETY: outputs checked above.
        unsafe { write_answer(&answer, out, info) };
        Ok(())
    }))
}

/// As `tetraspec_upsample_xyz`, for linear RGB `rgb[3]` of the working space `space`
/// (`"srgb"` when NULL; `"rec2020"`, `"display-p3"`, `"acescg"`, ...). Components outside
/// [0, 1] are colours outside the space's gamut. An unknown space is
/// `TETRASPEC_CODE_INVALID_ARGUMENT`.
///
/// Thread safety: may be called from any number of threads at once on the same upsampler.
///
/// # Safety
/// As `tetraspec_upsample_xyz`; `space` must be NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_upsample_rgb(
    up: *const TetraspecUpsampler,
    space: *const c_char,
    rgb: *const f64,
    out: *mut f64,
    info: *mut TetraspecInfo,
    error: *mut *mut TetraspecError,
) -> TetraspecCode {
    code_of(call(error, || {
        // SAFETY: as `tetraspec_upsample_xyz`; `space` is a C string or NULL.
        let (up, rgb, space) =
            unsafe { (handle(up, "up")?, read_array::<f64, 3>(rgb, "rgb")?, optional_str(space, "space")?) };
        let space: RgbSpace =
            space.unwrap_or("srgb").parse().map_err(|e| Failure::invalid(format!("{e}")))?;
        check_outputs(out, info)?;
        let answer = up.method.answer_rgb(space, rgb)?;
        // SAFETY: outputs checked above.
        unsafe { write_answer(&answer, out, info) };
        Ok(())
    }))
}

#[cfg(test)]
mod tests {
    use std::ffi::CString;
    use std::sync::LazyLock;

    use super::*;
    use crate::error::tests::take;

    #[test]
    fn statuses_map_one_to_one() {
        let all = [Status::Exact, Status::Fallback, Status::Fitted, Status::Mapped];
        let mapped: Vec<TetraspecStatus> = all.iter().map(|s| (*s).into()).collect();
        use TetraspecStatus as T;
        assert_eq!(mapped, [T::Exact, T::Fallback, T::Fitted, T::Mapped]);
    }

    /// The default upsampler, built once for the tests that only use it.
    struct Shared(*mut TetraspecUpsampler);
    // SAFETY: an upsampler is immutable and its method `Send + Sync`; the tests never free it.
    unsafe impl Send for Shared {}
    // SAFETY: as above.
    unsafe impl Sync for Shared {}
    static DEFAULT: LazyLock<Shared> = LazyLock::new(|| Shared(new(&defaults()).unwrap()));

    fn defaults() -> TetraspecUpsamplerOptions {
        let mut o = std::mem::MaybeUninit::uninit();
        // SAFETY: a writable local, filled by the call.
        unsafe {
            assert_eq!(tetraspec_upsampler_options_default(o.as_mut_ptr()), TetraspecCode::Ok);
            o.assume_init()
        }
    }

    fn new(o: &TetraspecUpsamplerOptions) -> Result<*mut TetraspecUpsampler, (TetraspecCode, String)> {
        let mut error = ptr::null_mut();
        // SAFETY: options with valid strings, a live error slot.
        let up = unsafe { tetraspec_upsampler_new(o, &mut error) };
        if up.is_null() { Err(take(error)) } else { Ok(up) }
    }

    fn xyz(
        up: *const TetraspecUpsampler,
        c: [f64; 3],
    ) -> Result<([f64; SAMPLES], TetraspecInfo), (TetraspecCode, String)> {
        let mut out = [0.0; SAMPLES];
        let mut info = TetraspecInfo { status: TetraspecStatus::Fitted, delta_e2000: -1.0, xyz: [0.0; 3] };
        let mut error = ptr::null_mut();
        // SAFETY: live upsampler and buffers.
        match unsafe { tetraspec_upsample_xyz(up, c.as_ptr(), out.as_mut_ptr(), &mut info, &mut error) } {
            TetraspecCode::Ok => Ok((out, info)),
            code => {
                let (c2, message) = take(error);
                assert_eq!(code, c2);
                Err((code, message))
            }
        }
    }

    #[test]
    fn the_default_upsampler_answers_like_the_rust_one() {
        let up = DEFAULT.0;
        let rust = Upsampler::default_d65();
        let c = [0.3, 0.25, 0.1];
        let (out, info) = xyz(up, c).unwrap();
        let want = rust.upsample_xyz(Xyz::new(c[0], c[1], c[2])).unwrap();
        assert_eq!(&out, want.spectrum.values());
        assert_eq!(info.status, TetraspecStatus::Exact);
        assert!(info.delta_e2000 < 1e-6);
        for (got, want) in info.xyz.iter().zip(c) {
            assert!((got - want).abs() < 1e-9, "{:?}", info.xyz);
        }
        // A colour no reflectance has: mapped, and said so.
        let (_, info) = xyz(up, [0.6, 0.25, 0.0]).unwrap();
        assert_eq!(info.status, TetraspecStatus::Mapped);
        assert!(info.delta_e2000 > 0.0);

        // RGB, and info is optional.
        let rgb = [0.6, 0.25, 0.1];
        let mut out = [0.0; SAMPLES];
        // SAFETY: live upsampler and buffers; `space` a C string.
        let code = unsafe {
            tetraspec_upsample_rgb(
                up,
                c"rec2020".as_ptr(),
                rgb.as_ptr(),
                out.as_mut_ptr(),
                ptr::null_mut(),
                ptr::null_mut(),
            )
        };
        assert_eq!(code, TetraspecCode::Ok);
        assert_eq!(&out, rust.upsample_rgb(RgbSpace::Rec2020, rgb).unwrap().spectrum.values());
        // SAFETY: as above, with the default space.
        let code = unsafe {
            tetraspec_upsample_rgb(
                up,
                ptr::null(),
                rgb.as_ptr(),
                out.as_mut_ptr(),
                ptr::null_mut(),
                ptr::null_mut(),
            )
        };
        assert_eq!(code, TetraspecCode::Ok);
        assert_eq!(&out, rust.upsample_rgb(RgbSpace::Srgb, rgb).unwrap().spectrum.values());
    }

    #[test]
    fn upsampling_refuses_null_misaligned_and_non_finite_arguments() {
        let up = DEFAULT.0;
        for bad in [[f64::NAN, 0.2, 0.2], [0.2, f64::INFINITY, 0.2]] {
            let (code, message) = xyz(up, bad).unwrap_err();
            assert_eq!(code, TetraspecCode::InvalidColor);
            assert!(message.contains("non-finite"), "{message}");
        }
        assert_eq!(xyz(ptr::null(), [0.2; 3]).unwrap_err().0, TetraspecCode::NullPointer);
        let mut out = [7.0; SAMPLES + 1];
        let mut info = std::mem::MaybeUninit::<TetraspecInfo>::uninit();
        let c = [0.2f64; 4];
        // SAFETY: live buffers; NULL and misaligned pointers are refused unread.
        unsafe {
            let misaligned = c.as_ptr().cast::<u8>().add(4).cast::<f64>();
            let call = |x, o, i| tetraspec_upsample_xyz(up, x, o, i, ptr::null_mut());
            assert_eq!(call(ptr::null(), out.as_mut_ptr(), info.as_mut_ptr()), TetraspecCode::NullPointer);
            assert_eq!(
                call(misaligned, out.as_mut_ptr(), info.as_mut_ptr()),
                TetraspecCode::MisalignedPointer
            );
            assert_eq!(call(c.as_ptr(), ptr::null_mut(), info.as_mut_ptr()), TetraspecCode::NullPointer);
            assert_eq!(
                call(c.as_ptr(), misaligned.cast_mut(), info.as_mut_ptr()),
                TetraspecCode::MisalignedPointer
            );
            let info_misaligned = out.as_mut_ptr().cast::<u8>().add(1).cast::<TetraspecInfo>();
            assert_eq!(call(c.as_ptr(), out.as_mut_ptr(), info_misaligned), TetraspecCode::MisalignedPointer);
            assert!(out.iter().all(|v| *v == 7.0), "nothing is written on failure");

            let rgb = |space, c: &[f64; 3]| {
                let mut error = ptr::null_mut();
                let mut o = [0.0; SAMPLES];
                let code = tetraspec_upsample_rgb(
                    up,
                    space,
                    c.as_ptr(),
                    o.as_mut_ptr(),
                    ptr::null_mut(),
                    &mut error,
                );
                (code, if error.is_null() { String::new() } else { take(error).1 })
            };
            let (code, message) = rgb(c"prophoto".as_ptr(), &[0.2; 3]);
            assert_eq!(code, TetraspecCode::InvalidArgument);
            assert!(message.contains("prophoto"), "{message}");
            let (code, message) = rgb(ptr::null(), &[0.2, f64::NAN, 0.2]);
            assert_eq!(code, TetraspecCode::InvalidColor, "{message}");
            let mut o = [0.0; SAMPLES];
            let code = tetraspec_upsample_rgb(
                ptr::null(),
                ptr::null(),
                c.as_ptr(),
                o.as_mut_ptr(),
                ptr::null_mut(),
                ptr::null_mut(),
            );
            assert_eq!(code, TetraspecCode::NullPointer);
            tetraspec_upsampler_free(ptr::null_mut());
            assert_eq!(tetraspec_upsampler_options_default(ptr::null_mut()), TetraspecCode::NullPointer);
        }
    }

    #[test]
    fn options_name_the_method_illuminant_and_observer() {
        // A grid (baked in memory, the quickest method that is not the default) under A and
        // the 10 degree observer: the same spectra as the Rust recipe's, to the bit.
        let o = TetraspecUpsamplerOptions {
            method: c"GRID".as_ptr(),
            illuminant: c"a".as_ptr(),
            observer: c"cie1964".as_ptr(),
            ..defaults()
        };
        let up = new(&o).unwrap();
        let a = Colorimeter::new(Illuminant::named("A").unwrap(), Observer::Cie1964).unwrap();
        let rust = Recipe::new(MethodKind::Grid)
            .build(&a, || Ok(Arc::new(Upsampler::with_defaults(a.clone())?)))
            .unwrap();
        let c = [0.3, 0.3, 0.1];
        let (out, info) = xyz(up, c).unwrap();
        let want = rust.answer_xyz(Xyz::new(c[0], c[1], c[2])).unwrap();
        assert_eq!(&out, want.spectrum.values());
        assert_eq!(info.status, want.status().into());
        assert_eq!(info.delta_e2000, want.delta_e2000());
        // SAFETY: made above, freed once.
        unsafe { tetraspec_upsampler_free(up) };

        let bad = |o: TetraspecUpsamplerOptions, needle: &str| {
            let (code, message) = new(&o).err().unwrap();
            assert_eq!(code, TetraspecCode::InvalidArgument, "{message}");
            assert!(message.contains(needle), "{message}");
        };
        bad(TetraspecUpsamplerOptions { method: c"lut".as_ptr(), ..defaults() }, "'lut'");
        bad(TetraspecUpsamplerOptions { illuminant: c"D66".as_ptr(), ..defaults() }, "'D66'");
        bad(TetraspecUpsamplerOptions { observer: c"cie2000".as_ptr(), ..defaults() }, "cie2000");
        bad(TetraspecUpsamplerOptions { no_default_base: true, ..defaults() }, "no measured spectra");
        let sigmoid_with_base =
            TetraspecUpsamplerOptions { method: c"sigmoid".as_ptr(), no_default_base: true, ..defaults() };
        bad(sigmoid_with_base, "uses no base set");
        let (code, _) = new(&TetraspecUpsamplerOptions { base_file_count: 2, ..defaults() }).err().unwrap();
        assert_eq!(code, TetraspecCode::NullPointer);
        let mut error = ptr::null_mut();
        // SAFETY: NULL options are refused.
        assert!(unsafe { tetraspec_upsampler_new(ptr::null(), &mut error) }.is_null());
        assert_eq!(take(error).0, TetraspecCode::NullPointer);
    }

    #[test]
    fn base_files_make_the_base_set() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("paints.csv");
        std::fs::write(
            &csv,
            "wavelength,a,b,c,d,e\n400,0.05,0.60,0.10,0.30,0.90\n550,0.10,0.20,0.70,0.35,0.90\n700,0.80,0.10,0.15,0.40,0.90\n",
        )
        .unwrap();
        let path = CString::new(csv.to_str().unwrap()).unwrap();
        let files = [path.as_ptr()];
        let o = TetraspecUpsamplerOptions {
            base_files: files.as_ptr(),
            base_file_count: 1,
            no_default_base: true,
            ..defaults()
        };
        let up = new(&o).unwrap();
        // Only the paints and what is made from them: a grey is blended from them.
        let mut base = BaseSet::from_csv(&csv).unwrap();
        base.dedup();
        let mut base = base.with_bouguer(&Bouguer::default());
        base.add_synthetic("surface", SurfaceSpectra::default().spectra(Observer::Cie1931));
        let rust = Upsampler::new(base, Colorimeter::default(), Options::default()).unwrap();
        let (out, _) = xyz(up, [0.2, 0.2, 0.2]).unwrap();
        assert_eq!(&out, rust.upsample_xyz(Xyz::new(0.2, 0.2, 0.2)).unwrap().spectrum.values());
        // SAFETY: made above, freed once.
        unsafe { tetraspec_upsampler_free(up) };

        let missing = c"/nonexistent/paints.csv";
        let files = [missing.as_ptr()];
        let (code, message) =
            new(&TetraspecUpsamplerOptions { base_files: files.as_ptr(), base_file_count: 1, ..defaults() })
                .err()
                .unwrap();
        assert_eq!(code, TetraspecCode::Io);
        assert!(message.contains("/nonexistent/paints.csv"), "{message}");
        let files = [ptr::null()];
        let (code, message) =
            new(&TetraspecUpsamplerOptions { base_files: files.as_ptr(), base_file_count: 1, ..defaults() })
                .err()
                .unwrap();
        assert_eq!(code, TetraspecCode::NullPointer);
        assert!(message.contains("base_files[0]"), "{message}");
    }

    #[test]
    fn an_upsampler_is_shared_across_threads() {
        let up = DEFAULT.0 as usize;
        let rust = Upsampler::default_d65();
        std::thread::scope(|s| {
            for k in 0..4 {
                let rust = &rust;
                s.spawn(move || {
                    let c = [0.1 + 0.05 * k as f64, 0.2, 0.15];
                    let (out, _) = xyz(up as *const TetraspecUpsampler, c).unwrap();
                    assert_eq!(
                        &out,
                        rust.upsample_xyz(Xyz::new(c[0], c[1], c[2])).unwrap().spectrum.values()
                    );
                });
            }
        });
    }
}
