//! `jounce study` from the command line: a 2-factor grid and a 4-factor Latin hypercube
//! give the same bytes on 1, 2 and 4 threads; shards merged equal the single run; a
//! study killed mid-run (SIGKILL) and rerun gives the uninterrupted table and loses no
//! finished design; bad study files exit 2 naming the key, with no results written.

use jounce_testkit::edit::replaced;
use std::path::Path;
use std::process::{Command, Output};

fn jounce(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(args: &[&str]) -> String {
    let o = jounce(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stderr).unwrap()
}

const HEAD: &str = r#"
outputs = ["wk_rms.driver", "tire_dynamic.max", "strut_rms.max"]

[case]
model = "bicycle"
t_end = 2.0
skip = 0.5

[[seats]]
name = "driver"
x = 0.5
"#;

const GRID: &str = r#"
[[factors]]
key = "front.damper.c"
range = [1000.0, 6000.0]
levels = 4
[[factors]]
key = "rear.damper.c"
range = [1000.0, 6000.0]
levels = 3
[sampling]
type = "grid"
"#;

fn lhs(n: usize) -> String {
    format!(
        r#"
[[factors]]
key = "front.damper.c"
range = [1000.0, 6000.0]
[[factors]]
key = "rear.damper.c"
range = [1000.0, 6000.0]
[[factors]]
key = "body.mass"
range = [1100.0, 1500.0]
[[factors]]
key = "rear.spring.stiffness"
range = [20000.0, 40000.0]
[sampling]
type = "lhs"
n = {n}
seed = 11
"#
    )
}

fn write_study(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, format!("{HEAD}{body}")).unwrap();
    p.display().to_string()
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn grid_and_latin_hypercube_studies_are_the_same_bytes_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for (name, body) in [("grid.toml", GRID.to_string()), ("lhs.toml", lhs(10))] {
        let study = write_study(dir.path(), name, &body);
        let mut first: Option<(Vec<u8>, Vec<u8>)> = None;
        for threads in ["1", "2", "4"] {
            let out = dir.path().join(format!("{name}.{threads}.csv"));
            let msg = ok(&["study", "run", &study, "--threads", threads, "--batch", "3", "-o", out.to_str().unwrap()]);
            assert!(msg.contains("0 failed"), "{msg}");
            let got = (bytes(&out), bytes(&out.with_extension("parquet")));
            match &first {
                None => first = Some(got),
                Some(f) => assert!(f == &got, "{name}: {threads} threads differ from 1"),
            }
        }
        let csv = String::from_utf8(first.unwrap().0).unwrap();
        assert_eq!(csv.lines().count(), 1 + if name == "grid.toml" { 12 } else { 10 });
        assert_eq!(csv.lines().next().unwrap().split(',').count(), 1 + if name == "grid.toml" { 2 } else { 4 } + 3 + 1);
    }
    // The default results file is the study's name with .csv; pareto and plot read it.
    let study = write_study(dir.path(), "g.toml", GRID);
    ok(&["study", "run", &study]);
    assert!(dir.path().join("g.csv").exists() && dir.path().join("g.parquet").exists());
    let o = jounce(&["study", "pareto", &study, "--objectives", "wk_rms.driver,strut_rms.max"]);
    let front = String::from_utf8(o.stdout).unwrap();
    assert!(o.status.success() && front.starts_with("design,") && front.lines().count() >= 2, "{front}");
    let plots = dir.path().join("plots");
    std::fs::create_dir(&plots).unwrap();
    ok(&["study", "plot", &study, "--out-dir", plots.to_str().unwrap(), "--format", "svg"]);
    for f in ["pareto.svg", "carpet.svg", "effects.svg"] {
        assert!(plots.join(f).exists(), "{f}");
    }
}

#[test]
fn three_shards_merged_are_the_single_run() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "s.toml", &lhs(10));
    let single = dir.path().join("single.csv");
    ok(&["study", "run", &study, "-o", single.to_str().unwrap()]);
    let mut shards = vec![];
    for k in 1..=3 {
        let msg = ok(&["study", "run", &study, "--shard", &format!("{k}/3")]);
        assert!(msg.contains(&format!("in shard {k}/3")), "{msg}");
        shards.push(dir.path().join(format!("s.shard-{k}-of-3.csv")).display().to_string());
    }
    let merged = dir.path().join("merged.csv");
    let mut args = vec!["study", "merge", &study, "-o", merged.to_str().unwrap()];
    args.extend(shards.iter().map(String::as_str));
    ok(&args);
    assert!(bytes(&merged) == bytes(&single));
    assert!(bytes(&merged.with_extension("parquet")) == bytes(&single.with_extension("parquet")));
    // Two of three shards are not the study.
    let o = jounce(&["study", "merge", &study, "-o", merged.to_str().unwrap(), &shards[0], &shards[1]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("in no shard"));
}

/// SIGKILL mid-run: the journal beside the results holds whole batches only (each
/// appended and synced as one write); the rerun takes them in, skips them (it says how
/// many) and ends with the same bytes as an uninterrupted run, its journal gone. SIGINT:
/// the running batch is finished and the table written whole.
#[cfg(unix)]
#[test]
fn a_killed_study_resumes_to_the_uninterrupted_table() {
    let dir = tempfile::tempdir().unwrap();
    let n = 400;
    let study = write_study(dir.path(), "k.toml", &lhs(n));
    let whole = dir.path().join("whole.csv");
    ok(&["study", "run", &study, "--threads", "2", "-o", whole.to_str().unwrap()]);
    let results = dir.path().join("k.csv");
    let journal = dir.path().join("k.csv.journal");
    let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["study", "run", &study, "--threads", "1", "--batch", "8"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait for two batches on disk, then kill.
    let rows_of = |p: &Path| std::fs::read_to_string(p).map(|s| s.lines().count().saturating_sub(1)).unwrap_or(0);
    let start = std::time::Instant::now();
    while rows_of(&journal) < 16 {
        assert!(start.elapsed().as_secs() < 60, "no batch written in 60 s");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!results.exists(), "the table is written once, at the end");
    let at_kill = std::fs::read_to_string(&journal).unwrap();
    let done = at_kill.lines().count() - 1;
    assert!(!status.success() && done < n, "the run finished before the kill ({done} rows): make it longer");
    assert_eq!(done % 8, 0, "whole batches only: {done} rows");
    // Every row on disk at the kill is a row of the uninterrupted table.
    let whole_text = String::from_utf8(bytes(&whole)).unwrap();
    assert!(whole_text.starts_with(&at_kill), "the rows at the kill are the table's first rows");
    let msg = ok(&["study", "run", &study, "--threads", "2"]);
    assert!(msg.contains(&format!("{done} already done, {} run", n - done)), "{msg}");
    assert!(bytes(&results) == bytes(&whole));
    assert!(bytes(&results.with_extension("parquet")) == bytes(&whole.with_extension("parquet")));
    assert!(!journal.exists(), "the journal is removed once its rows are in the table");

    // Ctrl-C (SIGINT), a closed terminal (SIGHUP) and SIGTERM (docs/errors.md): the
    // running batch is finished and saved with the table, the process says so and exits
    // 1, and a rerun resumes to the same table.
    for signal in ["-INT", "-HUP", "-TERM"] {
        std::fs::remove_file(&results).unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_jounce"))
            .args(["study", "run", &study, "--threads", "1", "--batch", "8"])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        while rows_of(&journal) < 8 {
            assert!(start.elapsed().as_secs() < 240, "{signal}: no batch written");
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        assert!(Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success());
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let done = rows_of(&results);
        assert!(done < n, "{signal}: the run finished before the signal ({done} rows)");
        assert_eq!(out.status.code(), Some(1), "{signal}: {err}");
        assert!(err.contains(&format!("stopped after {done} of {n} designs")), "{signal}: {err}");
        assert_eq!(done % 8, 0, "{signal}: whole batches only: {done} rows");
        assert!(!journal.exists(), "{signal}: a stopped run writes its table and removes the journal");
        assert!(String::from_utf8(bytes(&whole)).unwrap().starts_with(&std::fs::read_to_string(&results).unwrap()));
        let msg = ok(&["study", "run", &study]);
        assert!(msg.contains(&format!("{done} already done")), "{signal}: {msg}");
        assert!(bytes(&results) == bytes(&whole), "{signal}");
    }
}

#[test]
fn bad_study_files_exit_2_naming_the_key_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    for (body, want) in [
        (replaced(GRID, &[("front.damper.c", "front.damper.k")]), "front.damper.k"),
        (replaced(GRID, &[("levels = 4", "levels = 1")]), "factors[0].levels = 1"),
        (lhs(0), "sampling.n = 0"),
        // A value of the wrong kind inside [sampling] is named by its key (serde reports
        // it at the table, having read the tagged table whole).
        (replaced(&lhs(4), &[("n = 4", "n = -1")]), "sampling.n = -1: TOML parse error"),
        (replaced(&lhs(4), &[("seed = 11", "seed = \"x\"")]), "sampling.seed = \"x\""),
        (
            replaced(GRID, &[("range = [1000.0, 6000.0]\nlevels = 3", "range = [6000.0, 1000.0]\nlevels = 3")]),
            "factors[1].range = [6000, 1000]: an empty range",
        ),
        // Accepted without a word before: the extra ends of a range, `n` on a grid.
        (
            replaced(
                GRID,
                &[("range = [1000.0, 6000.0]\nlevels = 3", "range = [1000.0, 6000.0, 7000.0, 8000.0]\nlevels = 3")],
            ),
            "factors[1].range = [1000.0, 6000.0, 7000.0, 8000.0]: a range is [low, high]: two numbers, not 4",
        ),
        (replaced(GRID, &[("type = \"grid\"", "type = \"grid\"\nn = 4")]), "unknown field `n`"),
        (
            replaced(GRID, &[("range = [1000.0, 6000.0]\nlevels = 3", "range = [-1e308, 1e308]\nlevels = 3")]),
            "factors[1].range = [-1e308, 1e308]: its width is beyond a double",
        ),
    ] {
        let study = write_study(dir.path(), "bad.toml", &body);
        let o = jounce(&["study", "run", &study]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(want), "{want}: {err}");
        assert!(!dir.path().join("bad.csv").exists() && !dir.path().join("bad.parquet").exists());
    }
    // A study file or base config that is not there is bad input too.
    let o = jounce(&["study", "run", dir.path().join("none.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let missing_base = write_study(dir.path(), "mb.toml", GRID);
    std::fs::write(&missing_base, format!("base = \"nope.toml\"\n{HEAD}{GRID}")).unwrap();
    let o = jounce(&["study", "run", &missing_base]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope.toml"));
    // A typo in the base car is the base car's: its file and key, not "the factors".
    let car = String::from_utf8(jounce(&["example-config"]).stdout).unwrap();
    std::fs::write(dir.path().join("typo.toml"), replaced(&car, &[("speed_kmh =", "sped_kmh =")])).unwrap();
    std::fs::write(&missing_base, format!("base = \"typo.toml\"\n{HEAD}{GRID}")).unwrap();
    let o = jounce(&["study", "run", &missing_base]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("typo.toml") && e.contains("sped_kmh") && !e.contains("the factors"), "{e}");
    // A seat off the body (50 m ahead of the CG: a Wk of 3e6 m/s² before), by its key.
    let far = write_study(dir.path(), "far.toml", GRID);
    std::fs::write(&far, replaced(&std::fs::read_to_string(&far).unwrap(), &[("x = 0.5", "x = 50.0")])).unwrap();
    let o = jounce(&["study", "run", &far]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("seats[0].x = 50: outside the body"), "{}", stderr(&o));
    for seats in [&["--seat", "a=50,0"][..], &["--seat", "a=0.5,0", "--seat", "a=0.2,0"]] {
        let mut args = vec!["ride", "--t-end", "2"];
        args.extend(seats);
        let o = jounce(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(e.contains("outside the body") || e.contains("given twice"), "{e}");
    }
    let o = jounce(&["study", "run", &write_study(dir.path(), "b.toml", GRID), "--shard", "4/3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a shard is k/n"));
}

/// The hostile-user findings on one results file: a rerun after the case changed is
/// refused naming the change (it used to keep the old rows: "4 already done, 4 run"); a
/// merge or run whose output is its own input or its other output is refused with the
/// inputs untouched; a second writer is refused at once while the first runs.
#[test]
fn a_changed_setup_an_output_over_an_input_and_a_second_writer_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path(), "s.toml", &lhs(8));
    let results = dir.path().join("s.csv");
    ok(&["study", "run", &study]);
    let before = std::fs::read(&results).unwrap();
    let refused = |args: &[&str], what: &str| {
        let o = jounce(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
    };
    std::fs::write(&study, replaced(&std::fs::read_to_string(&study).unwrap(), &[("t_end = 2.0", "t_end = 3.0")]))
        .unwrap();
    refused(&["study", "run", &study], "case.t_end (file: 2, now: 3)");
    refused(&["study", "merge", &study, results.to_str().unwrap(), "-o", "all.csv"], "case.t_end");
    assert_eq!(std::fs::read(&results).unwrap(), before, "the results are kept as they were");
    write_study(dir.path(), "s.toml", &lhs(8));
    let study_text = std::fs::read(&study).unwrap();
    refused(&["study", "merge", &study, results.to_str().unwrap(), "-o", &study], "is this command's input");
    refused(&["study", "merge", &study, results.to_str().unwrap(), "-o", results.to_str().unwrap()], "input");
    let pq = dir.path().join("r.parquet");
    refused(&["study", "run", &study, "-o", pq.to_str().unwrap()], "is also this command's output");
    assert_eq!(std::fs::read(&study).unwrap(), study_text);
    assert_eq!(std::fs::read(&results).unwrap(), before);

    // Two writers: the first runs a long study (one thread, 400 designs); the second
    // refuses at once, naming the first's pid.
    let long = write_study(dir.path(), "long.toml", &lhs(400));
    let mut first = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["study", "run", &long, "--threads", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let lock = dir.path().join("long.csv.lock");
    let start = std::time::Instant::now();
    while !lock.exists() {
        assert!(start.elapsed().as_secs() < 60, "no lock in 60 s");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let t = std::time::Instant::now();
    let o = jounce(&["study", "run", &long]);
    let err = String::from_utf8_lossy(&o.stderr);
    let still_running = first.try_wait().unwrap().is_none();
    first.kill().unwrap();
    let _ = first.wait();
    assert!(still_running, "the first run ended before the second started: make it longer");
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("(pid {})", first.id())) && err.contains("is writing it"), "{err}");
    assert!(t.elapsed().as_secs() < 20, "refused at once, not after the first");
}

/// The cost guards of a study, before anything runs or is allocated: each refusal
/// names the key, the value and the bound (docs/errors.md), exits 2 and writes nothing.
#[test]
fn studies_beyond_the_cost_guards_are_refused_before_they_start() {
    let dir = tempfile::tempdir().unwrap();
    let base = lhs(8);
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        // A 50 000-s bicycle: every running design would keep a 20 GB trace.
        (base.clone(), vec!["--threads", "2"], "trace"),
        (lhs(1_000_000_000), vec![], "more than a study's 1000000 designs"),
        (replaced(GRID, &[("levels = 3", "levels = 1000000000000000000")]), vec![], "more levels than"),
        (base.clone(), vec!["--threads", "100000"], "threads = 100000: at most 4 per core"),
    ];
    for (k, (body, extra, what)) in cases.into_iter().enumerate() {
        let name = format!("g{k}.toml");
        let study = write_study(dir.path(), &name, &body);
        if k == 0 {
            std::fs::write(
                &study,
                replaced(&std::fs::read_to_string(&study).unwrap(), &[("t_end = 2.0", "t_end = 50000.0")]),
            )
            .unwrap();
        }
        let mut args = vec!["study", "run", study.as_str()];
        args.extend(extra);
        let o = jounce(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(what), "{name}: {err}");
        assert!(!dir.path().join(format!("g{k}.csv")).exists(), "{name}: nothing written");
    }
    let o =
        jounce(&["study", "dampers", "--levels", "4294967296", "--out-dir", dir.path().join("d").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("at most 1000 scales"));
    assert!(!dir.path().join("d").exists(), "refused before its folder is made");
}

/// One option of the case (`record`, the channels a run keeps) reaches the CLI
/// (`simulate --record`) and a study file (`[case] record`, each design's trace beside
/// its results) from one field of `jounce_case::CaseSpec`: a study's design of the
/// reference car writes the bytes `jounce simulate --record` writes for it. (Python:
/// `test_the_case_records_the_channels_asked_for`.)
#[test]
fn the_recorded_channels_are_one_option_of_every_front_end() {
    let dir = tempfile::tempdir().unwrap();
    let study = |record: &str| {
        format!(
            "outputs = [\"strut_rms.max\"]\n[case]\nt_end = 2.0\nskip = 0.5\nrecord = {record}\n\
             [[factors]]\nkey = \"speed_kmh\"\nvalues = [60.0]\n[sampling]\ntype = \"grid\"\n"
        )
    };
    let path = dir.path().join("rec.toml");
    std::fs::write(&path, study("[\"body.pitch\", \"body.z\"]")).unwrap();
    let results = dir.path().join("rec.csv");
    ok(&["study", "run", path.to_str().unwrap(), "-o", results.to_str().unwrap()]);
    let trace = bytes(&dir.path().join("rec.csv.traces").join("design-0.csv"));
    let cli = jounce(&["simulate", "--t-end", "2", "--record", "body.pitch,body.z"]);
    assert!(cli.status.success(), "{}", stderr(&cli));
    assert_eq!(trace, cli.stdout, "the study's trace is the CLI's run");
    assert!(trace.starts_with(b"t,body.pitch,body.z\n"));
    assert_eq!(trace.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count(), 1 + 2001, "2 s at 1 ms, both ends");
    // Negative controls: a channel the car does not have is refused before any design
    // runs, naming the key, by the study and by the CLI.
    std::fs::write(&path, study("[\"body.roll\"]")).unwrap();
    let o = jounce(&["study", "run", path.to_str().unwrap(), "-o", dir.path().join("bad.csv").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("case.record = body.roll"), "{}", stderr(&o));
    assert!(!dir.path().join("bad.csv").exists() && !dir.path().join("bad.csv.traces").exists());
    let o = jounce(&["simulate", "--record", "body.roll"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--record = body.roll: not a channel of this model"), "{}", stderr(&o));
}

/// `study optimize` killed (SIGKILL) after some generations and rerun: the rerun finds
/// the journalled generations (it says so) and ends with the bytes of an uninterrupted
/// run on another thread count — table, Parquet and convergence.
#[cfg(unix)]
#[test]
fn a_killed_search_resumes_to_the_uninterrupted_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let body = r#"
[[factors]]
key = "front.damper.c"
range = [500.0, 8000.0]
scale = "log"
[[factors]]
key = "rear.damper.c"
range = [500.0, 8000.0]
scale = "log"
[optimizer]
type = "nsga2"
population = 16
generations = 40
seed = 2
minimize = ["wk_rms.driver", "tire_dynamic.max"]
constraints = [{ output = "strut_rms.max", max = 0.02 }]
"#;
    let study = write_study(dir.path(), "o.toml", body);
    let whole = dir.path().join("whole.csv");
    ok(&["study", "optimize", &study, "--threads", "2", "-o", whole.to_str().unwrap()]);
    let results = dir.path().join("o.csv");
    let journal = dir.path().join("o.csv.journal");
    let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["study", "optimize", &study, "--threads", "1"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let rows_of = |p: &Path| std::fs::read_to_string(p).map(|s| s.lines().count().saturating_sub(1)).unwrap_or(0);
    let start = std::time::Instant::now();
    while rows_of(&journal) < 48 {
        assert!(start.elapsed().as_secs() < 60, "no generation written in 60 s");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    let done = rows_of(&journal);
    assert!(!status.success() && done < 16 * 41, "the search finished before the kill: make it longer");
    assert_eq!(done % 16, 0, "whole generations only: {done} rows");
    let msg = ok(&["study", "optimize", &study, "--threads", "2"]);
    assert!(msg.contains("generation 2/40: 48 evaluations (16 from the results file)"), "{msg}");
    for ext in ["csv", "parquet", "csv.convergence.csv"] {
        assert!(bytes(&results.with_extension(ext)) == bytes(&whole.with_extension(ext)), "{ext}");
    }
    assert!(!journal.exists());
}

/// The runs a study makes (`Study::runs`, what decides how its structure's code is
/// compiled): each design in each scenario; a search's every generation, the initial
/// one included, and its front (at most a generation) in each scenario of its check.
#[test]
fn a_study_counts_the_runs_it_makes() {
    let dir = tempfile::tempdir().unwrap();
    let of = |head: &str, body: &str| {
        jounce::study::Study::from_toml(&format!("{head}{body}"), "s.toml", dir.path()).unwrap().runs()
    };
    // With scenarios, the outputs say how they are aggregated over them.
    let outputs = "outputs = [\"wk_rms.driver\", \"tire_dynamic.max\", \"strut_rms.max\"]";
    assert!(HEAD.contains(outputs));
    let over = HEAD.replace(outputs, "outputs = [\"max:wk_rms.driver\", \"max:tire_dynamic.max\"]");
    assert_eq!(of(HEAD, GRID), 4 * 3);
    assert_eq!(of(HEAD, &lhs(7)), 7);
    let scenarios = "[scenarios]\nvary = [{ key = \"speed_kmh\", values = [50.0, 60.0, 70.0] }]\n";
    assert_eq!(of(&over, &format!("{GRID}{scenarios}")), 4 * 3 * 3);
    let search = |objectives: &str| {
        format!(
            r#"
[[factors]]
key = "front.damper.c"
range = [500.0, 8000.0]
[optimizer]
type = "nsga2"
population = 16
generations = 40
seed = 2
minimize = [{objectives}]
"#
        )
    };
    assert_eq!(of(HEAD, &search("\"wk_rms.driver\", \"tire_dynamic.max\"")), 16 * 41);
    let checked = "[scenarios]\nvary = [{ key = \"speed_kmh\", values = [50.0, 60.0] }]\ncheck = [{ key = \"speed_kmh\", values = [55.0, 65.0] }]\n";
    let objectives = "\"max:wk_rms.driver\", \"max:tire_dynamic.max\"";
    assert_eq!(of(&over, &format!("{}{checked}", search(objectives))), 16 * 41 * 2 + 16 * 2);
}
