//! Output files: written atomically when they are regular files, directly when they
//! are not, and never left half-written behind an interrupted run.
//!
//! - A regular file (or a path that does not exist yet) is written to a temporary
//!   file beside it and renamed into place only when the whole output succeeded, so a
//!   failed run leaves the old file, or nothing.
//! - Anything else that exists — a device (`/dev/null`), a FIFO, `/dev/stdout` — is
//!   opened and written in place: renaming a temporary file over it would replace a
//!   device node with a regular file (as root it can).
//! - SIGINT, SIGTERM and SIGHUP remove the temporary files of writes in progress
//!   before the process exits with 128 + the signal's number, and say so on stderr.
//!   SIGKILL cannot be caught: only it leaves a `.jounce-*.tmp` behind.

use std::fs::OpenOptions;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use anyhow::{Context, Result};

/// Temporary files of writes in progress, removed on a terminating signal.
static IN_PROGRESS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: OnceLock<()> = OnceLock::new();

/// Starts, once, the thread that cleans up after SIGINT, SIGTERM and SIGHUP.
fn install_signal_cleanup() {
    HANDLER.get_or_init(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
            // If the handler cannot be installed the default behaviour stays (the
            // process dies and may leave a temporary file): no worse than before.
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
                std::thread::spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        let files = std::mem::take(&mut *IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner()));
                        for f in &files {
                            let _ = std::fs::remove_file(f);
                            let _ =
                                writeln!(std::io::stderr(), "interrupted: removed the partial output {}", f.display());
                        }
                        std::process::exit(128 + sig);
                    }
                });
            }
        }
    });
}

struct Registered(PathBuf);

impl Registered {
    fn new(path: &Path) -> Self {
        install_signal_cleanup();
        IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner()).push(path.to_path_buf());
        Registered(path.to_path_buf())
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| *p != self.0);
    }
}

/// Whether `path` exists and is not a regular file (a device, a FIFO, a socket; links
/// are followed, so `/dev/stdout` is whatever standard output is).
pub(crate) fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// The directory a file at `path` lands in (`.` for a bare file name).
pub(crate) fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Makes `dir` ready to be written into by a command's `flag` (`--out-dir`,
/// `--plot-dir`), before any work: created with its parents if missing, refused by name
/// if it exists and is not a directory. Every command with an output directory calls
/// this first, so none finds out after its runs that it has nowhere to write.
pub(crate) fn prepare_dir(dir: &Path, flag: &str) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(crate::BadInput(format!("{flag} {} exists and is not a directory", dir.display())).into());
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| crate::BadInput(format!("{flag} {}: cannot create it: {e}", dir.display())))?;
    Ok(())
}

/// Writes `path` with `body`: atomically for regular files, in place for anything else
/// (see the module docs). A directory is refused by name.
pub(crate) fn write_output(path: &Path, body: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    if path.is_dir() {
        return Err(anyhow::anyhow!("cannot write {}: it is a directory", path.display()));
    }
    if is_special(path) {
        let f =
            OpenOptions::new().write(true).open(path).with_context(|| format!("cannot write {}", path.display()))?;
        let mut w = BufWriter::new(f);
        body(&mut w)?;
        w.flush().with_context(|| format!("cannot write {}", path.display()))?;
        return Ok(());
    }
    let dir = directory_of(path);
    if !dir.is_dir() {
        return Err(anyhow::anyhow!("cannot write {}: {} is not a directory", path.display(), dir.display()));
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".jounce-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .with_context(|| format!("cannot create a file in {}", dir.display()))?;
    let guard = Registered::new(tmp.path());
    {
        let mut w = BufWriter::new(&mut tmp);
        body(&mut w)?;
        w.flush()?;
    }
    // A temporary file is private (0600); the result is an ordinary output file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644))?;
    }
    tmp.persist(path).with_context(|| format!("cannot write {}", path.display()))?;
    drop(guard);
    Ok(())
}
