//! The input/output contract of every subcommand, as one table (docs/errors.md): each
//! command runs against a closed pipe and a full disk on standard output, an output in
//! a missing folder, onto a read-only file, a device node, a FIFO and a symlink, and an
//! input that is `/dev/zero` or a FIFO with no writer. Each case asserts no panic, no
//! hang (every run is killed after a bound and fails the test if it had to be), the
//! documented exit code, no file destroyed and no temporary file left.
//!
//! The table must have a row for every subcommand the CLI lists in its own help
//! (`jounce --help`, `jounce study --help`, `jounce bench --help`): a new command
//! without a row fails `every_subcommand_has_a_row`.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// The longest any case may take \[s\]: the slowest row (a debug-build validation of the
/// quarter car) takes a few seconds; a FIFO waited on would take for ever.
const BOUND: Duration = Duration::from_secs(120);

/// Where a command writes its product.
#[derive(Clone, Copy)]
enum Out {
    /// To a file named by this option.
    File(&'static str),
    /// Into a folder named by this option (made when missing).
    Dir(&'static str),
}

/// One subcommand: its words, the arguments of a small run of it (given the fixture's
/// folder), whether its product goes to standard output, where else it writes, and
/// the option that names its input file.
struct Row {
    words: &'static str,
    args: fn(&Path) -> Vec<String>,
    stdout: bool,
    out: Option<Out>,
    /// The option naming its input (`--config`), or "" for a positional first argument.
    input: Option<&'static str>,
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn p(d: &Path, name: &str) -> String {
    d.join(name).display().to_string()
}

fn table() -> Vec<Row> {
    vec![
        Row {
            words: "simulate",
            args: |_| s(&["--t-end", "0.5"]),
            stdout: true,
            out: Some(Out::File("-o")),
            input: Some("--config"),
        },
        Row {
            words: "plot",
            args: |_| s(&["--fig", "3", "--t-end", "0.5", "--format", "svg"]),
            stdout: false,
            out: Some(Out::Dir("--out-dir")),
            input: Some("--config"),
        },
        Row {
            words: "report",
            args: |_| s(&["--t-end", "0.5", "--no-validation"]),
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some("--config"),
        },
        Row {
            words: "ride",
            args: |_| s(&["--t-end", "1.5", "--skip", "0.2"]),
            stdout: true,
            out: Some(Out::Dir("--plot-dir")),
            input: Some("--config"),
        },
        Row {
            words: "road",
            args: |d| vec!["--config".into(), p(d, "iso.toml")],
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some("--config"),
        },
        Row {
            words: "fmu",
            // A stand-in for the FMU's shared library (its first bytes an ELF header's):
            // the contract is the command's, whichever library it packs.
            args: |d| vec!["--library".into(), p(d, "lib.so")],
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some("--config"),
        },
        Row { words: "channels", args: |_| vec![], stdout: true, out: None, input: Some("--config") },
        Row { words: "example-config", args: |_| vec![], stdout: true, out: None, input: None },
        Row { words: "outputs", args: |_| vec![], stdout: true, out: None, input: None },
        Row { words: "info", args: |_| vec![], stdout: true, out: None, input: Some("--config") },
        Row {
            words: "validate",
            args: |_| s(&["--model", "quarter"]),
            stdout: true,
            out: Some(Out::Dir("--out-dir")),
            input: Some("--config"),
        },
        Row { words: "modes", args: |_| vec![], stdout: true, out: None, input: Some("--config") },
        Row {
            words: "frf",
            args: |_| s(&["--points", "5", "--allow-undamped"]),
            stdout: true,
            out: None,
            input: Some("--config"),
        },
        Row {
            words: "bench work-precision",
            args: |_| s(&["--model", "quarter", "--t-end", "0.05"]),
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some("--config"),
        },
        Row {
            words: "study run",
            args: |d| vec![p(d, "s.toml")],
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some(""),
        },
        Row {
            words: "study optimize",
            args: |d| vec![p(d, "o.toml")],
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some(""),
        },
        Row {
            words: "study merge",
            args: |d| vec![p(d, "s.toml"), p(d, "done.csv")],
            stdout: false,
            out: Some(Out::File("-o")),
            input: Some(""),
        },
        Row {
            words: "study pareto",
            args: |d| vec![p(d, "s.toml"), "--results".into(), p(d, "done.csv")],
            stdout: true,
            out: None,
            input: Some(""),
        },
        Row {
            words: "study plot",
            args: |d| vec![p(d, "s.toml"), "--results".into(), p(d, "done.csv"), "--format".into(), "svg".into()],
            stdout: false,
            out: Some(Out::Dir("--out-dir")),
            input: Some(""),
        },
        Row {
            words: "study dampers",
            args: |_| s(&["--redraw"]),
            stdout: false,
            out: Some(Out::Dir("--out-dir")),
            input: None,
        },
    ]
}

/// The fixture: a car config, a generated-road config, a two-design study and its
/// finished results, and the committed damper comparison to redraw.
fn fixture() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let car = jounce(d, &["example-config"], None).stdout;
    std::fs::write(d.join("car.toml"), &car).unwrap();
    let iso = jounce_testkit::edit::with(
        &String::from_utf8(car).unwrap(),
        "road.left",
        "{ type = \"iso8608\", class = \"C\", length = 100.0, seed = 1 }",
    );
    std::fs::write(d.join("iso.toml"), iso).unwrap();
    std::fs::write(
        d.join("s.toml"),
        "outputs = [\"wk_rms.driver\", \"tire_dynamic.max\"]\n[case]\nmodel = \"quarter\"\nt_end = 1.5\nskip = 0.2\n\
         [[seats]]\nname = \"driver\"\nx = 0.0\n[[factors]]\nkey = \"front.damper.c\"\nvalues = [2000.0, 4000.0]\n\
         [sampling]\ntype = \"grid\"\n",
    )
    .unwrap();
    // A search of the same car: two generations of four designs.
    std::fs::write(
        d.join("o.toml"),
        "outputs = [\"wk_rms.driver\", \"tire_dynamic.max\"]\n[case]\nmodel = \"quarter\"\nt_end = 1.5\nskip = 0.2\n\
         [[seats]]\nname = \"driver\"\nx = 0.0\n[[factors]]\nkey = \"front.damper.c\"\nrange = [1000.0, 5000.0]\n\
         [optimizer]\ntype = \"nsga2\"\npopulation = 4\ngenerations = 1\nminimize = [\"wk_rms.driver\", \"tire_dynamic.max\"]\n",
    )
    .unwrap();
    let o = jounce(d, &["study", "run", &p(d, "s.toml"), "-o", &p(d, "done.csv")], None);
    assert!(o.status.success(), "the fixture's study: {}", text(&o.stderr));
    std::fs::write(d.join("lib.so"), b"\x7fELF\x02\x01\x01 a stand-in").unwrap();
    let redraw = d.join("out").join("dampers");
    std::fs::create_dir_all(&redraw).unwrap();
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/dampers/results.csv"), redraw.join("results.csv"))
        .unwrap();
    dir
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs `jounce args` in `dir` with standard output to `stdout` (captured when
/// `None`), killed after [`BOUND`] (a failure: a hang).
fn jounce(dir: &Path, args: &[&str], stdout: Option<Stdio>) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(stdout.unwrap_or(Stdio::piped()))
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    // Drain both pipes on threads, so a chatty command cannot fill one and stall.
    let out = child.stdout.take().map(|mut o| {
        std::thread::spawn(move || {
            let mut v = vec![];
            let _ = std::io::Read::read_to_end(&mut o, &mut v);
            v
        })
    });
    let mut e = child.stderr.take().unwrap();
    let err = std::thread::spawn(move || {
        let mut v = vec![];
        let _ = std::io::Read::read_to_end(&mut e, &mut v);
        v
    });
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > BOUND {
            let _ = child.kill();
            panic!("jounce {args:?} did not end within {BOUND:?}: a hang");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    Output { status, stdout: out.map(|t| t.join().unwrap()).unwrap_or_default(), stderr: err.join().unwrap() }
}

/// The row's full argument list, with its output option (if any) set to `out`.
fn argv(row: &Row, d: &Path, out: Option<&str>) -> Vec<String> {
    let mut a: Vec<String> = row.words.split(' ').map(String::from).collect();
    a.extend((row.args)(d));
    match (row.out, out) {
        (Some(Out::File(f) | Out::Dir(f)), Some(o)) => a.extend([f.to_string(), o.to_string()]),
        // A file output goes into the fixture when not under test, unless the product
        // is to go to standard output.
        (Some(Out::File(f)), None) if !row.stdout => {
            a.extend([f.to_string(), p(d, &format!("{}.out", row.words.replace(' ', "_")))])
        }
        (Some(Out::Dir(f)), None) => a.extend([f.to_string(), p(d, "out")]),
        _ => {}
    }
    a
}

fn refs(a: &[String]) -> Vec<&str> {
    a.iter().map(String::as_str).collect()
}

/// No panic, no Rust debug text, no backtrace: whatever went wrong is said in words.
fn sane(o: &Output, what: &str) {
    let e = text(&o.stderr);
    assert!(o.status.code().is_some_and(|c| c != 101), "{what}: exit {:?}: {e}", o.status);
    for debug in ["panicked", "RUST_BACKTRACE", "Os {", "Some(", "File {", "Kind("] {
        assert!(!e.contains(debug), "{what}: Rust's debug text `{debug}` in: {e}");
    }
}

/// No `.jounce-*.tmp` left anywhere under `d`.
fn no_temporary_files(d: &Path, what: &str) {
    fn walk(d: &Path, found: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).into_iter().flatten().flatten() {
            let path = e.path();
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                walk(&path, found);
            } else if path.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".jounce-")) {
                found.push(path);
            }
        }
    }
    let mut found = vec![];
    walk(d, &mut found);
    assert!(found.is_empty(), "{what}: temporary files left: {found:?}");
}

/// Exists and is neither a regular file nor a folder (a device, a FIFO).
fn special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

fn mkfifo(path: &Path) {
    assert!(Command::new("mkfifo").arg(path).status().unwrap().success());
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| text(&o.stdout).trim() == "0")
}

/// The subcommands the CLI lists in its own help.
fn listed(words: &[&str]) -> Vec<String> {
    let o = Command::new(env!("CARGO_BIN_EXE_jounce")).args(words).arg("--help").output().unwrap();
    let help = text(&o.stdout);
    let commands = help.split("Commands:").nth(1).unwrap_or_default().split("Options:").next().unwrap_or_default();
    commands
        .lines()
        .filter_map(|l| l.strip_prefix("  ").and_then(|l| l.split_whitespace().next()))
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

#[test]
fn every_subcommand_has_a_row() {
    let mut cli = BTreeSet::new();
    for c in listed(&[]) {
        let sub = listed(&[c.as_str()]);
        if sub.is_empty() {
            cli.insert(c);
        } else {
            cli.extend(sub.into_iter().map(|s| format!("{c} {s}")));
        }
    }
    let rows: BTreeSet<String> = table().iter().map(|r| r.words.to_string()).collect();
    assert!(cli.len() >= 17, "the help lists {cli:?}");
    assert_eq!(rows, cli, "a subcommand without a row in the contract table, or a row of no subcommand");
}

/// Standard output closed before anything is written is the reader's choice (exit 0,
/// nothing on stderr but the command's own notes); a full disk is an error (exit 1)
/// that says so.
#[test]
fn standard_output_closed_or_full() {
    let fx = fixture();
    let d = fx.path();
    for row in table().iter().filter(|r| r.stdout) {
        let a = argv(row, d, None);
        // A pipe whose reader is gone before the command starts.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = jounce(d, &refs(&a), Some(writer.into()));
        sane(&o, &format!("{a:?} on a closed pipe"));
        assert_eq!(o.status.code(), Some(0), "{a:?} on a closed pipe: {}", text(&o.stderr));
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let o = jounce(d, &refs(&a), Some(full.into()));
        sane(&o, &format!("{a:?} onto /dev/full"));
        assert_eq!(o.status.code(), Some(1), "{a:?} onto /dev/full: {}", text(&o.stderr));
        assert!(text(&o.stderr).contains("No space left"), "{a:?} onto /dev/full: {}", text(&o.stderr));
    }
    no_temporary_files(d, "stdout");
}

/// Outputs: a file in a missing folder is refused naming it (a folder option makes it);
/// a read-only file is kept and refused; a device node stays a device; a FIFO is
/// written in place (a reader gets the bytes); a symlink stays a link and its target
/// gets the product; a read-only folder (where the user is not root) is refused.
#[test]
fn outputs_of_every_kind() {
    let fx = fixture();
    let d = fx.path();
    let root = is_root();
    for row in table().iter().filter(|r| r.out.is_some()) {
        let name = row.words.replace(' ', "_");
        let run = |out: &str| jounce(d, &refs(&argv(row, d, Some(out))), None);
        match row.out.unwrap() {
            Out::File(_) => {
                let missing = p(d, &format!("none/{name}.out"));
                let o = run(&missing);
                sane(&o, &format!("{name} into a missing folder"));
                assert!(!o.status.success() && text(&o.stderr).contains("none"), "{name}: {}", text(&o.stderr));
                assert!(!d.join("none").exists(), "{name}: no folder made for a file");

                let ro = d.join(format!("{name}.ro"));
                std::fs::write(&ro, "keep").unwrap();
                use std::os::unix::fs::PermissionsExt;
                std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
                let o = run(ro.to_str().unwrap());
                sane(&o, &format!("{name} onto a read-only file"));
                // Refused by name (`study run` finds it is no results of this study first).
                assert!(!o.status.success() && text(&o.stderr).contains(".ro"), "{name}: {}", text(&o.stderr));
                assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep", "{name}: the read-only file is kept");

                let o = run("/dev/null");
                sane(&o, &format!("{name} to /dev/null"));
                let resumable = row.words == "study run" || row.words == "study optimize";
                if resumable {
                    // Results are read back, journalled and locked beside themselves.
                    assert_eq!(o.status.code(), Some(2), "{name} to /dev/null: {}", text(&o.stderr));
                    assert!(text(&o.stderr).contains("a device or a FIFO"), "{}", text(&o.stderr));
                } else {
                    assert!(o.status.success(), "{name} to /dev/null: {}", text(&o.stderr));
                }
                assert!(special(Path::new("/dev/null")), "/dev/null is still a device");
                if !resumable {
                    // A full disk names the file it could not write (ENOSPC said no name before).
                    let o = run("/dev/full");
                    sane(&o, &format!("{name} to /dev/full"));
                    let e = text(&o.stderr);
                    assert_eq!(o.status.code(), Some(1), "{name} to /dev/full: {e}");
                    assert!(e.contains("/dev/full") && e.contains("No space left"), "{name} to /dev/full: {e}");
                }

                let fifo = d.join(format!("{name}.fifo"));
                mkfifo(&fifo);
                if resumable {
                    let o = run(fifo.to_str().unwrap());
                    assert_eq!(o.status.code(), Some(2), "{name} into a FIFO: {}", text(&o.stderr));
                    assert!(special(&fifo), "{name}: the FIFO is still a FIFO");
                    continue;
                }
                let reader = {
                    let f = fifo.clone();
                    std::thread::spawn(move || std::fs::read(f).unwrap().len())
                };
                let o = run(fifo.to_str().unwrap());
                sane(&o, &format!("{name} into a FIFO"));
                assert!(o.status.success(), "{name} into a FIFO: {}", text(&o.stderr));
                assert!(reader.join().unwrap() > 0, "{name}: the FIFO's reader got the product");
                assert!(special(&fifo), "{name}: the FIFO is still a FIFO");

                let (target, link) = (d.join(format!("{name}.target")), d.join(format!("{name}.link")));
                std::fs::write(&target, "old").unwrap();
                std::os::unix::fs::symlink(&target, &link).unwrap();
                let o = run(link.to_str().unwrap());
                sane(&o, &format!("{name} through a symlink"));
                assert!(o.status.success(), "{name} through a symlink: {}", text(&o.stderr));
                assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "{name}: still a link");
                assert_ne!(std::fs::read_to_string(&target).unwrap_or_default(), "old", "{name}: the target written");
            }
            Out::Dir(_) => {
                let made = d.join(format!("{name}_made/a/b"));
                let o = run(made.to_str().unwrap());
                sane(&o, &format!("{name} into a missing folder"));
                if row.words == "study dampers" {
                    // --redraw reads its table from inside the folder: none there.
                    assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o.stderr));
                } else {
                    assert!(o.status.success(), "{name} into a missing folder: {}", text(&o.stderr));
                    assert!(std::fs::read_dir(&made).unwrap().count() > 0, "{name}: the folder made and written");
                }
                let file = d.join(format!("{name}.notadir"));
                std::fs::write(&file, "keep").unwrap();
                let o = run(file.to_str().unwrap());
                sane(&o, &format!("{name} into a file as folder"));
                assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o.stderr));
                assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
                if !root && row.words != "study dampers" {
                    let ro = d.join(format!("{name}_ro"));
                    std::fs::create_dir(&ro).unwrap();
                    use std::os::unix::fs::PermissionsExt;
                    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
                    let o = run(ro.to_str().unwrap());
                    sane(&o, &format!("{name} into a read-only folder"));
                    assert!(!o.status.success(), "{name} into a read-only folder");
                }
            }
        }
    }
    no_temporary_files(d, "outputs");
}

/// Inputs that are not files: `/dev/zero` is refused, not read until memory runs out; a
/// FIFO with no writer is refused, not waited on; each exit 2, naming the file, and an
/// output file that existed is left as it was.
#[test]
fn inputs_that_are_not_files() {
    let fx = fixture();
    let d = fx.path();
    let fifo = d.join("in.fifo");
    mkfifo(&fifo);
    let mut rows: Vec<(String, Vec<String>)> = vec![];
    for row in table().iter().filter(|r| r.input.is_some()) {
        for bad in ["/dev/zero", fifo.to_str().unwrap()] {
            let mut a = argv(row, d, None);
            match row.input.unwrap() {
                "" => {
                    let at = row.words.split(' ').count();
                    a[at] = bad.to_string();
                }
                flag => match a.iter().position(|x| x == flag) {
                    Some(i) => a[i + 1] = bad.to_string(),
                    None => a.extend([flag.to_string(), bad.to_string()]),
                },
            }
            rows.push((row.words.to_string(), a));
        }
    }
    // study dampers --redraw reads DIR/dampers/results.csv: make it a FIFO.
    let redraw = d.join("fifo_out/dampers");
    std::fs::create_dir_all(&redraw).unwrap();
    mkfifo(&redraw.join("results.csv"));
    rows.push(("study dampers".into(), s(&["study", "dampers", "--redraw", "--out-dir", &p(d, "fifo_out")])));
    let before: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| (e.path(), std::fs::read(e.path()).unwrap()))
        .collect();
    for (words, a) in rows {
        let o = jounce(d, &refs(&a), None);
        sane(&o, &format!("{a:?}"));
        assert_eq!(o.status.code(), Some(2), "{words}: {a:?}: {}", text(&o.stderr));
        let e = text(&o.stderr);
        assert!(e.contains("/dev/zero") || e.contains("fifo") || e.contains("results.csv"), "{words}: {e}");
    }
    for (path, bytes) in before {
        assert_eq!(std::fs::read(&path).unwrap(), bytes, "{} changed", path.display());
    }
    no_temporary_files(d, "inputs");
}
