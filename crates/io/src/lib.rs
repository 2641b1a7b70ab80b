//! # jounce-io — every file read and written one way
//!
//! **Reading.** Every input file of jounce (car configs, study files, road files, results
//! tables and shards, identities, a redrawn comparison) is opened through [`read_text`],
//! [`read_bytes`] or [`open`]: only a regular file is opened — a FIFO would block the
//! read until a writer came, a device such as `/dev/zero` would never end — and a file
//! longer than the bound its kind states is refused with its size, never read until
//! memory runs out. Errors name the file ([`ReadFailure`]).
//!
//! **Writing.** Every writer of jounce (the CLI's commands, a study's results, Python) goes through
//! [`write()`], so that what one command learned about files holds for all of them:
//!
//! - A regular file, or a path that does not exist yet, is written to
//!   `.jounce-XXXXXX.tmp` beside it, synced, and renamed into place only when the whole
//!   output succeeded: a failed or interrupted run leaves the old file, or nothing. An
//!   existing file keeps its permissions (a new one gets 0644, not the temporary file's
//!   private 0600).
//! - A symlink is followed: its target is written (atomically, beside the target), and
//!   the link stays a link. [`Written::via`] says which file was written.
//! - Anything else that exists — a device (`/dev/null`), a FIFO, `/dev/stdout` — is
//!   opened and written in place: renaming over it would replace a device node with a
//!   regular file.
//! - A read-only regular file is refused by name: a rename would replace it, which is
//!   not what its owner asked for.
//! - With [`clean_up_on_signals`] (the CLI's commands call it; a study run, which stops
//!   after its batch on Ctrl-C, and Python, whose Ctrl-C is its own, do not), SIGINT,
//!   SIGTERM and SIGHUP remove the temporary files of writes in progress before the
//!   process exits with 128 + the signal's number, and say so on stderr. SIGKILL cannot
//!   be caught: only it leaves a `.jounce-*.tmp` behind.
//!
//! The body's own error type passes through untouched (`E: From<Failure>`), so a
//! caller's error (a solver failure while streaming rows) keeps its type.

use std::fs::OpenOptions;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

/// A write that could not be made: the file, what was being done, and why.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {reason}")]
pub struct Failure {
    /// The file.
    pub path: String,
    /// Why (the system's error, or the refusal).
    pub reason: String,
}

fn failure(path: &Path, reason: impl ToString) -> Failure {
    Failure { path: path.display().to_string(), reason: reason.to_string() }
}

/// An input that could not be read: the file and why.
#[derive(Debug, thiserror::Error)]
#[error("cannot read {path}: {reason}")]
pub struct ReadFailure {
    /// The file.
    pub path: String,
    /// Why (the system's error, or the refusal).
    pub reason: String,
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes; `kind`
/// names what it should be in the refusal ("a road file"). The reader stops at `limit`
/// bytes even if the file grows while it is read.
pub fn open(path: &Path, limit: u64, kind: &str) -> Result<std::io::Take<std::fs::File>, ReadFailure> {
    use std::io::Read;
    let refuse = |reason: String| ReadFailure { path: path.display().to_string(), reason };
    let meta = std::fs::metadata(path).map_err(|e| refuse(e.to_string()))?;
    if !meta.is_file() {
        let what = if meta.is_dir() { "a folder" } else { "a device or a FIFO, not a regular file" };
        return Err(refuse(format!("it is {what}: give the path of {kind}")));
    }
    if meta.len() > limit {
        return Err(refuse(format!("{} bytes, more than {kind} may have ({limit} bytes)", meta.len())));
    }
    let f = std::fs::File::open(path).map_err(|e| refuse(e.to_string()))?;
    Ok(f.take(limit))
}

/// The bytes of `path`, opened as [`open`] does; a file that grew past `limit` while it
/// was read is refused rather than cut.
pub fn read_bytes(path: &Path, limit: u64, kind: &str) -> Result<Vec<u8>, ReadFailure> {
    use std::io::Read;
    let mut r = open(path, limit, kind)?;
    let mut bytes = vec![];
    // One byte past the bound tells a file that grew from one that fits exactly.
    r.set_limit(limit.saturating_add(1));
    r.read_to_end(&mut bytes).map_err(|e| ReadFailure { path: path.display().to_string(), reason: e.to_string() })?;
    if bytes.len() as u64 > limit {
        return Err(ReadFailure {
            path: path.display().to_string(),
            reason: format!("grew past {limit} bytes while being read"),
        });
    }
    Ok(bytes)
}

/// The text of `path` (UTF-8), read as [`read_bytes`] does.
pub fn read_text(path: &Path, limit: u64, kind: &str) -> Result<String, ReadFailure> {
    let bytes = read_bytes(path, limit, kind)?;
    String::from_utf8(bytes).map_err(|e| ReadFailure {
        path: path.display().to_string(),
        reason: format!("not UTF-8 text (byte {} is not): is it {kind}?", e.utf8_error().valid_up_to()),
    })
}

/// The largest configuration or study file read \[bytes\]: 16 MiB, far more than any
/// hand-written TOML (the reference car is 3 kB).
pub const CONFIG_LIMIT: u64 = 16 << 20;

/// What [`write()`] wrote.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Written {
    /// The file written: the path given, or a symlink's target.
    pub file: PathBuf,
    /// The symlink followed to it, if any.
    pub via: Option<PathBuf>,
}

/// Temporary files of writes in progress, removed on a terminating signal.
static IN_PROGRESS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static HANDLER: OnceLock<()> = OnceLock::new();

/// Starts, once, the thread that cleans up after SIGINT, SIGTERM and SIGHUP: the
/// temporary files of writes in progress are removed and the process exits with 128 +
/// the signal. A process that handles those signals itself does not call this.
pub fn clean_up_on_signals() {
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
        IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner()).push(path.to_path_buf());
        Registered(path.to_path_buf())
    }
}

impl Drop for Registered {
    fn drop(&mut self) {
        IN_PROGRESS.lock().unwrap_or_else(|e| e.into_inner()).retain(|p| *p != self.0);
    }
}

/// Whether `path` exists and is not a regular file or a folder (a device, a FIFO, a
/// socket; links are followed, so `/dev/stdout` is whatever standard output is).
pub fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// The directory a file at `path` lands in (`.` for a bare file name).
pub fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Writes `path` with `body` (see the crate docs): atomically for regular files and new
/// paths, through a symlink to its target, in place for devices and FIFOs; a folder or
/// a read-only file is refused by name.
pub fn write<E: From<Failure>>(path: &Path, body: impl FnOnce(&mut dyn Write) -> Result<(), E>) -> Result<Written, E> {
    let link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    let (file, via) = if link {
        // A dangling link is written through too: its target is made.
        let target = std::fs::read_link(path).map_err(|e| failure(path, e))?;
        let target = if target.is_absolute() { target } else { directory_of(path).join(target) };
        (target, Some(path.to_path_buf()))
    } else {
        (path.to_path_buf(), None)
    };
    let written = Written { file: file.clone(), via };
    if file.is_dir() {
        return Err(failure(&file, "it is a directory").into());
    }
    if is_special(&file) {
        let f = OpenOptions::new().write(true).open(&file).map_err(|e| failure(&file, e))?;
        let mut w = BufWriter::new(f);
        body(&mut w)?;
        w.flush().map_err(|e| failure(&file, e))?;
        return Ok(written);
    }
    let old = std::fs::metadata(&file).ok();
    if old.as_ref().is_some_and(|m| m.permissions().readonly()) {
        return Err(failure(&file, "it is read-only: make it writable, or write elsewhere").into());
    }
    let dir = directory_of(&file);
    if !dir.is_dir() {
        return Err(failure(&file, format!("{} is not a directory", dir.display())).into());
    }
    let mut tmp = tempfile::Builder::new()
        .prefix(".jounce-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| failure(&file, format!("cannot create a file in {}: {e}", dir.display())))?;
    let guard = Registered::new(tmp.path());
    {
        let mut w = BufWriter::new(&mut tmp);
        body(&mut w)?;
        w.flush().map_err(|e| failure(&file, e))?;
    }
    // A temporary file is private (0600); the result keeps the old file's mode, or is an
    // ordinary output file.
    let perms = match &old {
        Some(m) => m.permissions(),
        None => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                std::fs::Permissions::from_mode(0o644)
            }
            #[cfg(not(unix))]
            {
                tmp.as_file().metadata().map_err(|e| failure(&file, e))?.permissions()
            }
        }
    };
    tmp.as_file().set_permissions(perms).map_err(|e| failure(&file, e))?;
    tmp.as_file().sync_all().map_err(|e| failure(&file, e))?;
    tmp.persist(&file).map_err(|e| failure(&file, e.error))?;
    drop(guard);
    Ok(written)
}

/// Writes `bytes` to `path` as [`write()`] does.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<Written, Failure> {
    write(path, |w| w.write_all(bytes).map_err(|e| failure(path, e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(p: &Path) -> String {
        std::fs::read_to_string(p).unwrap()
    }

    /// A regular file is replaced whole; a failed body leaves the old bytes and no
    /// temporary file; a new file is 0644 and an old one keeps its mode.
    #[test]
    fn regular_files_are_replaced_whole_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.csv");
        write_bytes(&p, b"one").unwrap();
        assert_eq!(read(&p), "one");
        let r: Result<Written, Failure> = write(&p, |w| {
            w.write_all(b"half").unwrap();
            Err(failure(&p, "the run failed"))
        });
        assert!(r.is_err());
        assert_eq!(read(&p), "one", "the old file stays");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "no temporary file left");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o644);
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
            write_bytes(&p, b"two").unwrap();
            assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o640, "mode kept");
        }
    }

    /// A symlink stays a link and its target gets the bytes; a read-only file and a
    /// folder are refused by name.
    #[cfg(unix)]
    #[test]
    fn symlinks_are_followed_and_read_only_files_refused() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("target.csv");
        std::fs::write(&target, "old").unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink("target.csv", &link).unwrap();
        let w = write_bytes(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "still a link");
        assert_eq!(read(&target), "new");
        assert_eq!((w.file, w.via), (dir.path().join("target.csv"), Some(link)));
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o444)).unwrap();
        let e = write_bytes(&target, b"x").unwrap_err().to_string();
        assert!(e.contains("target.csv") && e.contains("read-only"), "{e}");
        assert_eq!(read(&target), "new");
        let e = write_bytes(dir.path(), b"x").unwrap_err().to_string();
        assert!(e.contains("it is a directory"), "{e}");
    }

    /// Only a regular file within its bound is read: a FIFO is refused without blocking,
    /// `/dev/zero` without reading it, a folder and a long file by name; a file of
    /// exactly the bound is read whole.
    #[cfg(unix)]
    #[test]
    fn reads_are_bounded_and_never_block() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("car.toml");
        std::fs::write(&p, "12345").unwrap();
        assert_eq!(read_text(&p, 5, "a car").unwrap(), "12345");
        let e = read_text(&p, 4, "a car").unwrap_err().to_string();
        assert!(e.contains("car.toml") && e.contains("5 bytes, more than a car may have (4 bytes)"), "{e}");
        let e = read_text(Path::new("/dev/zero"), 4, "a car").unwrap_err().to_string();
        assert!(e.contains("/dev/zero") && e.contains("not a regular file"), "{e}");
        let fifo = dir.path().join("fifo");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let e = read_text(&fifo, 4, "a car").unwrap_err().to_string();
        assert!(e.contains("FIFO"), "{e}");
        let e = read_text(dir.path(), 4, "a car").unwrap_err().to_string();
        assert!(e.contains("it is a folder: give the path of a car"), "{e}");
        let e = read_text(&dir.path().join("none"), 4, "a car").unwrap_err().to_string();
        assert!(e.contains("none") && e.contains("No such file"), "{e}");
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        let e = read_text(&p, 4, "a car").unwrap_err().to_string();
        assert!(e.contains("not UTF-8"), "{e}");
    }

    /// A device is written in place (a rename would replace the node).
    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place() {
        let w = write_bytes(Path::new("/dev/null"), b"gone").unwrap();
        assert_eq!(w.file, Path::new("/dev/null"));
        assert!(is_special(Path::new("/dev/null")));
    }
}
