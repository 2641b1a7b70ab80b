//! Output files and folders. Files go through `jounce_io` (the one writer of every
//! command, the study crate and Python); this module adds the CLI's output folders.

use std::io::Write;
use std::path::Path;

use anyhow::Result;

pub(crate) use jounce_io::{directory_of, is_special};

/// Writes `text` to standard output, returning the error (a closed pipe is then a
/// quiet exit 0 and a full disk exit 1, in `crate::run`) where `print!` would panic.
/// Every command prints through this (clippy's `print_stdout` is denied in the crate).
pub(crate) fn stdout(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// A note on standard error (progress, what was written, a skipped figure); a closed or
/// full stderr loses it rather than panicking as `eprintln!` would.
pub(crate) fn note(text: &str) {
    let _ = writeln!(std::io::stderr(), "{text}");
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

/// Writes `path` with `body`, as every writer of jounce does (`jounce_io::write`:
/// atomically for regular files, through a symlink to its target, in place for devices
/// and FIFOs; a folder or a read-only file refused by name). Writing through a link is
/// said on stderr.
pub(crate) fn write_output(path: &Path, body: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    jounce_io::clean_up_on_signals();
    // A write error inside the body (ENOSPC while rows stream) names the file too; a
    // solver's failure keeps its own type (the exit code reads it) under that context.
    let w = jounce_io::write::<anyhow::Error>(path, |out| {
        body(out).map_err(|e| {
            if e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some()) {
                e.context(format!("cannot write {}", path.display()))
            } else {
                e
            }
        })
    })?;
    if let Some(via) = w.via {
        let _ = writeln!(std::io::stderr(), "{}: wrote its target {}", via.display(), w.file.display());
    }
    Ok(())
}
