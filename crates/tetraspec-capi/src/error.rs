//! Return codes, the error object, and the guard every entry point runs its body in: panics
//! caught, pointers checked before they are read, failures turned into a code and a message.

use std::any::Any;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

/// What a call returns: `TETRASPEC_CODE_OK`, or why it failed. An error object, where the call
/// takes one, carries the same code and a message naming the problem.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TetraspecCode {
    /// Success.
    Ok = 0,
    /// A pointer that must not be NULL was NULL; nothing was read or written through it.
    NullPointer = 1,
    /// A pointer was not aligned for its type; nothing was read or written through it.
    MisalignedPointer = 2,
    /// A name that is not known (method, illuminant, observer, RGB space), a string that is
    /// not UTF-8, a parameter out of range, a base set that cannot be used, overlapping
    /// buffers.
    InvalidArgument = 3,
    /// A colour or wavelength with a NaN or infinite component.
    InvalidColor = 4,
    /// A file could not be opened or read, or was refused before it was read (not a regular
    /// file, larger than the limit).
    Io = 5,
    /// A file that was read but cannot be used: not a table, truncated, corrupted, a table
    /// made for an illuminant that is not built in, a malformed CSV file.
    BadFile = 6,
    /// A bug in tetraspec: a panic, caught at the boundary; the message carries its own.
    Internal = 7,
}

/// An error: a code and a message. Made by tetraspec, owned by the caller, who frees it with
/// `tetraspec_error_free`.
#[derive(Debug)]
pub struct TetraspecError {
    code: TetraspecCode,
    message: CString,
}

/// A failure inside an entry point, before it becomes a code and an error object.
#[derive(Debug)]
pub(crate) struct Failure {
    pub code: TetraspecCode,
    pub message: String,
}

impl Failure {
    pub fn new(code: TetraspecCode, message: impl Into<String>) -> Self {
        Failure { code, message: message.into() }
    }

    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(TetraspecCode::InvalidArgument, message)
    }
}

impl From<tetraspec::Error> for Failure {
    fn from(e: tetraspec::Error) -> Self {
        use tetraspec::Error as E;
        // Exhaustive on purpose: a new kind of library error has to be given its code here.
        let code = match &e {
            E::Io { .. } | E::Input { .. } => TetraspecCode::Io,
            E::Csv { .. } | E::InvalidSpectrum(_) => TetraspecCode::BadFile,
            E::BadTable(_) | E::TableMismatch { .. } => TetraspecCode::BadFile,
            E::InvalidColor(_) => TetraspecCode::InvalidColor,
            E::UnknownIlluminant { .. }
            | E::UnknownObserver(_)
            | E::BadBaseSet(_)
            | E::InvalidParameter(_) => TetraspecCode::InvalidArgument,
        };
        Failure::new(code, e.to_string())
    }
}

/// Runs `body`, catching a panic. On failure stores an error object in `*error` (unless
/// `error` is NULL or misaligned) and returns the code.
pub(crate) fn call<T>(
    error: *mut *mut TetraspecError,
    body: impl FnOnce() -> Result<T, Failure>,
) -> Result<T, TetraspecCode> {
    let failure = match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(value)) => return Ok(value),
        Ok(Err(failure)) => failure,
        Err(payload) => Failure::new(
            TetraspecCode::Internal,
            format!("internal error in tetraspec (a panic): {}", panic_message(&*payload)),
        ),
    };
    let code = failure.code;
    if !error.is_null() && error.is_aligned() {
        // Interior NUL bytes (from a file name, say) would cut the message short in C.
        let message = CString::new(failure.message.replace('\0', "\\0")).unwrap_or_default();
        let object = Box::into_raw(Box::new(TetraspecError { code, message }));
        // SAFETY: `error` is non-null and aligned, and the caller promises it points to a
        // writable `TetraspecError *`; whatever it held is overwritten, not read.
        unsafe { error.write(object) };
    }
    Err(code)
}

/// [`call`] for entry points that return a code.
pub(crate) fn code_of(result: Result<(), TetraspecCode>) -> TetraspecCode {
    result.err().unwrap_or(TetraspecCode::Ok)
}

/// [`call`] for entry points without an error object, answering `fallback` on failure.
pub(crate) fn guarded<T>(fallback: T, body: impl FnOnce() -> Result<T, Failure>) -> T {
    call(ptr::null_mut(), body).unwrap_or(fallback)
}

fn panic_message(payload: &(dyn Any + Send)) -> &str {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s
    } else {
        "no message"
    }
}

/// Fails unless `p` is non-null and aligned for `T`; `what` names the argument.
pub(crate) fn check_ptr<T>(p: *const T, what: &str) -> Result<(), Failure> {
    if p.is_null() {
        return Err(Failure::new(TetraspecCode::NullPointer, format!("{what} is a null pointer")));
    }
    if !p.is_aligned() {
        return Err(Failure::new(
            TetraspecCode::MisalignedPointer,
            format!("{what} is not aligned for {}", std::any::type_name::<T>()),
        ));
    }
    Ok(())
}

/// Reads `N` values from `p` after checking it.
///
/// # Safety
/// A non-null aligned `p` must point to `N` readable values.
pub(crate) unsafe fn read_array<T: Copy, const N: usize>(p: *const T, what: &str) -> Result<[T; N], Failure> {
    check_ptr(p, what)?;
    // SAFETY: checked non-null and aligned (an array has the alignment of its element); the
    // caller promises `N` readable values.
    Ok(unsafe { p.cast::<[T; N]>().read() })
}

/// The object behind a handle, after checking the pointer.
///
/// # Safety
/// A non-null aligned `p` must come from the matching `_new`/`_load` and not be freed yet.
pub(crate) unsafe fn handle<'a, T>(p: *const T, what: &str) -> Result<&'a T, Failure> {
    check_ptr(p, what)?;
    // SAFETY: checked non-null and aligned; the caller promises a live object made by us.
    Ok(unsafe { &*p })
}

/// A NUL-terminated UTF-8 string argument; `None` for NULL.
///
/// # Safety
/// A non-null `p` must point to a NUL-terminated string that outlives the call.
pub(crate) unsafe fn optional_str<'a>(p: *const c_char, what: &str) -> Result<Option<&'a str>, Failure> {
    if p.is_null() {
        return Ok(None);
    }
    // SAFETY: non-null (and `c_char` needs no alignment); the caller promises a NUL-terminated
    // string.
    let s = unsafe { CStr::from_ptr(p) };
    s.to_str().map(Some).map_err(|_| Failure::invalid(format!("{what} is not UTF-8")))
}

/// A NUL-terminated path argument, which must not be NULL. On Unix any bytes make a path;
/// elsewhere it must be UTF-8.
///
/// # Safety
/// A non-null `p` must point to a NUL-terminated string that outlives the call.
pub(crate) unsafe fn path_arg<'a>(p: *const c_char, what: &str) -> Result<&'a std::path::Path, Failure> {
    check_ptr(p, what)?;
    // SAFETY: checked non-null; the caller promises a NUL-terminated string.
    let s = unsafe { CStr::from_ptr(p) };
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        Ok(std::path::Path::new(std::ffi::OsStr::from_bytes(s.to_bytes())))
    }
    #[cfg(not(unix))]
    {
        s.to_str().map(std::path::Path::new).map_err(|_| Failure::invalid(format!("{what} is not UTF-8")))
    }
}

/// The message of an error object: a NUL-terminated UTF-8 string that lives as long as the
/// object. Never NULL: for a NULL (or misaligned) `error` it is a fixed text saying so.
///
/// Thread safety: may be called from any thread, concurrently with other reads of the same
/// object; not concurrently with `tetraspec_error_free` of it.
///
/// # Safety
/// A non-null aligned `error` must come from tetraspec and not be freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_error_message(error: *const TetraspecError) -> *const c_char {
    guarded(c"no error object (NULL or misaligned pointer)".as_ptr(), || {
        // SAFETY: the caller promises a live error object or NULL; `handle` refuses NULL.
        let e = unsafe { handle(error, "error") }?;
        Ok(e.message.as_ptr())
    })
}

/// The code of an error object; `TETRASPEC_CODE_NULL_POINTER` (or `_MISALIGNED_POINTER`)
/// for such an `error`.
///
/// Thread safety: as `tetraspec_error_message`.
///
/// # Safety
/// A non-null aligned `error` must come from tetraspec and not be freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_error_code(error: *const TetraspecError) -> TetraspecCode {
    match call(ptr::null_mut(), || {
        // SAFETY: the caller promises a live error object or NULL; `handle` refuses NULL.
        Ok(unsafe { handle(error, "error") }?.code)
    }) {
        Ok(code) | Err(code) => code,
    }
}

/// Frees an error object. NULL is allowed and does nothing (a misaligned pointer, which
/// tetraspec never made, is left alone too).
///
/// Thread safety: the object must not be in use by another thread.
///
/// # Safety
/// A non-null aligned `error` must come from tetraspec and not be freed yet.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tetraspec_error_free(error: *mut TetraspecError) {
    guarded((), || {
        if check_ptr(error, "error").is_ok() {
            // SAFETY: the caller promises an object made by `call` (a `Box`) and not yet freed.
            drop(unsafe { Box::from_raw(error) });
        }
        Ok(())
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The code and message of an error object, freeing it.
    pub fn take(error: *mut TetraspecError) -> (TetraspecCode, String) {
        assert!(!error.is_null(), "no error object was made");
        // SAFETY: `error` came from `call` and is freed only here.
        unsafe {
            let message = CStr::from_ptr(tetraspec_error_message(error)).to_str().unwrap().to_string();
            let code = tetraspec_error_code(error);
            tetraspec_error_free(error);
            (code, message)
        }
    }

    #[test]
    fn failures_and_panics_become_codes_and_messages() {
        let mut error = ptr::null_mut();
        let r: Result<(), _> = call(&mut error, || Err(Failure::invalid("bad\0name")));
        assert_eq!(r, Err(TetraspecCode::InvalidArgument));
        assert_eq!(take(error), (TetraspecCode::InvalidArgument, "bad\\0name".to_string()));

        let mut error = ptr::null_mut();
        let r: Result<(), _> = call(&mut error, || panic!("a bug"));
        assert_eq!(r, Err(TetraspecCode::Internal));
        let (code, message) = take(error);
        assert_eq!(code, TetraspecCode::Internal);
        assert!(message.contains("a bug"), "{message}");

        // No error object asked for: the code alone.
        assert_eq!(
            call::<()>(ptr::null_mut(), || Err(Failure::invalid("x"))),
            Err(TetraspecCode::InvalidArgument)
        );
        assert_eq!(guarded(7, || panic!("caught")), 7);
    }

    #[test]
    fn library_errors_get_their_codes() {
        let e = tetraspec::cie::Illuminant::named("D66").unwrap_err();
        assert_eq!(Failure::from(e).code, TetraspecCode::InvalidArgument);
        let e =
            tetraspec::tables::file::read_table(std::path::Path::new("/nonexistent/t.tsgrid")).unwrap_err();
        assert_eq!(Failure::from(e).code, TetraspecCode::Io);
        let e = tetraspec::tables::file::parse_table(b"not a table", "x").unwrap_err();
        assert_eq!(Failure::from(e).code, TetraspecCode::BadFile);
    }

    #[test]
    fn error_accessors_refuse_null_and_misaligned_pointers() {
        // SAFETY: NULL and a misaligned pointer are refused before any read.
        unsafe {
            let misaligned = ptr::without_provenance::<TetraspecError>(1);
            assert_eq!(tetraspec_error_code(ptr::null()), TetraspecCode::NullPointer);
            assert_eq!(tetraspec_error_code(misaligned), TetraspecCode::MisalignedPointer);
            let m = CStr::from_ptr(tetraspec_error_message(ptr::null())).to_str().unwrap();
            assert!(m.contains("no error object"), "{m}");
            assert!(!tetraspec_error_message(misaligned).is_null());
            tetraspec_error_free(ptr::null_mut());
            tetraspec_error_free(misaligned.cast_mut());
        }
        // An error pointer that is itself misaligned gets no object, only the code.
        let misaligned = ptr::without_provenance_mut::<*mut TetraspecError>(1);
        assert_eq!(
            call::<()>(misaligned, || Err(Failure::invalid("x"))),
            Err(TetraspecCode::InvalidArgument)
        );
    }

    #[test]
    fn pointer_and_string_checks() {
        let v = [1.0f32, 2.0, 3.0, 4.0];
        // SAFETY: `v` holds four floats; the misaligned pointer is refused before any read.
        unsafe {
            assert_eq!(read_array::<f32, 3>(v.as_ptr(), "rgb").unwrap(), [1.0, 2.0, 3.0]);
            let misaligned = v.as_ptr().cast::<u8>().add(1).cast::<f32>();
            let e = read_array::<f32, 3>(misaligned, "rgb").unwrap_err();
            assert_eq!(e.code, TetraspecCode::MisalignedPointer);
            assert!(e.message.contains("rgb"), "{}", e.message);
            assert_eq!(
                read_array::<f32, 3>(ptr::null(), "rgb").unwrap_err().code,
                TetraspecCode::NullPointer
            );
            assert_eq!(optional_str(ptr::null(), "name").unwrap(), None);
            assert_eq!(optional_str(c"D65".as_ptr(), "name").unwrap(), Some("D65"));
            let bad = [0xffu8, 0];
            let e = optional_str(bad.as_ptr().cast(), "name").unwrap_err();
            assert_eq!(e.code, TetraspecCode::InvalidArgument);
            assert_eq!(path_arg(ptr::null(), "path").unwrap_err().code, TetraspecCode::NullPointer);
        }
    }
}
