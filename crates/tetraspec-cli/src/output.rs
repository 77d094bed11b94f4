//! Output files: written whole or not at all, never over a user's file unless asked.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::{Mutex, MutexGuard};

use anyhow::{Context, Result, bail};

/// An output that could not be written (exit code 1, not a bad input).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct WriteFailure(pub String);

/// The temporary files being written, each with the output it becomes: what an interruption
/// removes.
static UNFINISHED: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

/// The registry, usable even if a thread panicked while holding it (it is a plain list).
fn unfinished() -> MutexGuard<'static, Vec<(PathBuf, PathBuf)>> {
    UNFINISHED.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// A temporary file's place in the registry, left when it is dropped (written or abandoned).
struct Registered(PathBuf);

impl Registered {
    fn new(tmp: &Path, output: &Path) -> Self {
        unfinished().push((tmp.to_path_buf(), output.to_path_buf()));
        Registered(tmp.to_path_buf())
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        unfinished().retain(|(t, _)| t != &self.0);
    }
}

/// Whether the next SIGINT or SIGTERM only asks the work to stop ([`defer_interruption`]).
static DEFER: AtomicBool = AtomicBool::new(false);
/// The signal that asked the work to stop, 0 for none yet.
static DEFERRED: AtomicI32 = AtomicI32::new(0);
/// Set when a deferred signal arrives: the work checks it and stops.
pub static STOP: AtomicBool = AtomicBool::new(false);

/// From now on, the first SIGINT or SIGTERM sets [`STOP`] (and says so) instead of ending the
/// process, so that the work can save what it finished; a second one ends it as usual.
pub fn defer_interruption() {
    DEFER.store(true, Ordering::SeqCst);
}

/// The signal that set [`STOP`], if one did.
pub fn deferred_signal() -> Option<i32> {
    Some(DEFERRED.load(Ordering::SeqCst)).filter(|&s| s != 0)
}

/// On SIGINT or SIGTERM: removes every temporary file being written, says so on one line and
/// exits with 128 plus the signal's number (130, 143). The registry stays locked until the
/// exit, so no temporary file is moved into place after the removal. While interruption is
/// deferred, the first signal only sets [`STOP`].
pub fn remove_unfinished_on_signal() -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::Builder::new().name("signals".into()).spawn(move || {
        for signal in signals.forever() {
            if DEFER.load(Ordering::SeqCst) && DEFERRED.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst).is_ok() {
                STOP.store(true, Ordering::SeqCst);
                let _ = writeln!(
                    std::io::stderr(),
                    "tetraspec: interrupted; finishing the tiles under way to write them (interrupt again to quit)"
                );
                continue;
            }
            let list = unfinished();
            for (tmp, _) in list.iter() {
                let _ = std::fs::remove_file(tmp);
            }
            let outputs: Vec<String> = list.iter().map(|(_, out)| out.display().to_string()).collect();
            let mut err = std::io::stderr().lock();
            let _ = match outputs.is_empty() {
                true => writeln!(err, "tetraspec: interrupted"),
                false => {
                    writeln!(err, "tetraspec: interrupted; removed the unfinished {}", outputs.join(", "))
                }
            };
            std::process::exit(128 + signal);
        }
    })?;
    Ok(())
}

/// Fails when `output` is one of `inputs`, even with `--force`: a command never writes over a
/// file it reads. Compared as canonical paths; an output that does not exist yet is no input.
pub fn refuse_inputs(output: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out) = output.canonicalize() else { return Ok(()) };
    if let Some(input) = inputs.iter().find(|i| i.canonicalize().is_ok_and(|i| i == out)) {
        bail!(
            "{}: is an input of the command ({}); outputs never replace inputs, not even with --force",
            output.display(),
            input.display()
        );
    }
    Ok(())
}

/// Fails when `path` exists and `force` is not set.
pub fn check_writable(path: &Path, force: bool) -> Result<()> {
    if let Ok(meta) = std::fs::symlink_metadata(path) {
        // A device, folder or link is never replaced by a rename, not even with --force.
        if !meta.file_type().is_file() {
            bail!("{}: exists and is not a regular file; give a file name", path.display());
        }
        if !force {
            bail!("{}: output file exists (use --force to overwrite it)", path.display());
        }
    }
    Ok(())
}

/// The writer an output file is filled through: buffered and seekable.
pub type OutFile<'a> = std::io::BufWriter<&'a mut std::fs::File>;

/// Writes `path` through a temporary file in the same folder, renamed into place when
/// complete: readers see the old file or the whole new one, never a part. An error of `fill`
/// is returned as it is (the temporary file is removed); failing to create, flush or move the
/// file is a [`WriteFailure`]. The file gets the permissions of any new file (0o666 less the
/// umask), not the owner-only ones of a temporary file.
pub fn write_file_atomically(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut OutFile<'_>) -> Result<()>,
) -> Result<()> {
    check_writable(path, force)?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let fail =
        |what: &str, e: &dyn std::fmt::Display| WriteFailure(format!("{}: {what}: {e}", path.display()));
    let mut builder = tempfile::Builder::new();
    builder.prefix(".tetraspec-").suffix(".tmp");
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder.tempfile_in(dir).map_err(|e| fail("cannot create a file in its folder", &e))?;
    let registered = Registered::new(tmp.path(), path);
    {
        let mut out = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut out)?;
        out.flush().map_err(|e| fail("write failed", &e))?;
    }
    tmp.as_file().sync_all().map_err(|e| fail("write failed", &e))?;
    // Under the registry's lock: an interruption either removes the file before or finds the
    // output complete.
    let mut list = unfinished();
    let result = if force { tmp.persist(path).map(|_| ()) } else { tmp.persist_noclobber(path).map(|_| ()) };
    list.retain(|(t, _)| t != &registered.0);
    drop(list);
    result
        .map_err(|e| fail("cannot move the finished file into place", &e.error))
        .context("output not written")?;
    Ok(())
}

/// [`write_file_atomically`] for a `fill` whose only errors are I/O errors of the output.
pub fn write_atomically(
    path: &Path,
    force: bool,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    write_file_atomically(path, force, |out| {
        fill(out).map_err(|e| WriteFailure(format!("{}: write failed: {e}", path.display())).into())
    })
}

/// Prints one line on stdout. When stdout is closed early (`tetraspec ... | head`), exits
/// quietly with status 0, as a command killed by SIGPIPE would, instead of panicking.
pub fn print_line(args: std::fmt::Arguments<'_>) {
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}") {
        quit_on_broken_pipe(&e);
        eprintln!("tetraspec: error: writing to stdout: {e}");
        std::process::exit(1);
    }
}

/// Exits with status 0 if `e` says the reader of stdout has gone.
pub fn quit_on_broken_pipe(e: &std::io::Error) {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        std::process::exit(0);
    }
}

/// `println!` that survives a closed stdout (see [`print_line`]).
macro_rules! outln {
    () => { $crate::output::print_line(format_args!("")) };
    ($($arg:tt)*) => { $crate::output::print_line(format_args!($($arg)*)) };
}
pub(crate) use outln;
