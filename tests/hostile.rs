//! Hostile but realistic input, one test per class of failure (issue "hostile input"):
//! no panic, no hang, no destroyed or left-behind file, no nonsense written with exit 0.
//! Each test runs the example and one more.

use jounce_testkit::edit::{replaced, with};
use std::path::Path;
use std::process::{Command, Output, Stdio};

use proptest::prelude::*;

fn jounce(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn example() -> String {
    String::from_utf8(jounce(&["example-config"]).stdout).unwrap()
}

fn refused(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` not in: {e}");
    }
    assert!(!e.contains("panicked"), "{e}");
}

fn no_file_but(dir: &Path, keep: &[&str]) {
    let names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(names.iter().all(|n| keep.contains(&n.as_str())), "left behind: {names:?}");
}

#[cfg(unix)]
#[test]
fn outputs_that_are_not_regular_files_are_written_in_place_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    // /dev/null stays a character device (as root, a rename would have replaced it).
    let o = jounce(&["simulate", "--every", "100", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // A FIFO: the rows arrive through it and it stays a FIFO.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("rows");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = jounce(&["simulate", "--every", "100", "-o", fifo.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = reader.join().unwrap();
    assert_eq!(text.lines().count(), 1 + 51, "header and rows 0, 0.1, …, 5 s");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    no_file_but(dir.path(), &["rows"]);
}

#[cfg(unix)]
#[test]
fn a_terminating_signal_removes_the_partial_output() {
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("long.csv");
        // A 1000-s run writes for far longer than the half second before the signal.
        let child = Command::new(env!("CARGO_BIN_EXE_jounce"))
            .args(["simulate", "--t-end", "1000", "-o", out.to_str().unwrap()])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the temporary file exists, so the signal lands mid-write.
        let start = std::time::Instant::now();
        while std::fs::read_dir(dir.path()).unwrap().count() == 0 && start.elapsed().as_secs() < 20 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        assert!(Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(code), "{signal}: {}", stderr(&o));
        assert!(stderr(&o).contains("interrupted: removed the partial output"), "{}", stderr(&o));
        no_file_but(dir.path(), &[]);
    }
}

#[test]
fn a_closed_pipe_is_a_quiet_success_and_a_full_disk_an_error() {
    for args in [&["info"][..], &["example-config"], &["channels", "--model", "full"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away before anything is written
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).is_empty(), "{args:?}: {}", stderr(&o));
    }
    if Path::new("/dev/full").exists() {
        for args in [&["example-config"][..], &["info"]] {
            let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
            let o = Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).stdout(full).output().unwrap();
            assert_eq!(o.status.code(), Some(1), "{args:?}");
            assert!(stderr(&o).contains("No space left") && !stderr(&o).contains("panicked"), "{}", stderr(&o));
        }
    }
}

/// The one cost guard's estimate, against its definition on a car with two 500-Hz
/// controllers of one period (the bicycle's skyhook dampers): for 2 s at RK4 1 ms,
/// 2000 steps, 2001 rows, ⌈2 · 500⌉ + 1 = 1001 stops for the shared sample times plus
/// the road's breakpoints inside (0, 2 s), and (1 + channels + states) · 8 bytes a
/// row. Each limit refuses just past itself and `allow_large` lifts every one.
#[test]
fn the_cost_estimate_is_its_definition() {
    use jounce::solvers::cost::{Plan, RunCost, MAX_ROWS, MAX_STEPS, MAX_STOPS, MAX_TRACE_BYTES};
    use jounce::vehicles::{build, Layout, VehicleSpec};
    let skyhook = "{ type = \"skyhook\", law = \"linear\", rule = \"continuous\", c_min = 300.0, c_max = 3500.0, \
                   c_sky = 2500.0, sample_hz = 500.0, bandwidth_hz = 40.0 }";
    let text = ["front", "rear"]
        .iter()
        .fold(jounce::vehicles::REFERENCE_TOML.to_string(), |t, a| with(&t, &format!("{a}.damper"), skyhook));
    let m = build(&VehicleSpec::from_toml(&text, "skyhook").unwrap(), Layout::Bicycle).unwrap();
    assert_eq!(m.sample_periods().len(), 1, "the two controllers share their period");
    let plan = Plan { fixed_dt: Some(1e-3), dt_out: 1e-3, t_end: 2.0, keep_trace: true };
    let c = RunCost::of(&m, &plan);
    let inside = m.breakpoint_times().iter().filter(|&&b| b > 0.0 && b < 2.0).count() as f64;
    assert_eq!(c.steps, Some(2000.0));
    assert_eq!(c.rows, 2001.0);
    assert_eq!(c.stops, 1001.0 + inside);
    assert_eq!(c.row_bytes, 8.0 * (1 + m.channels().len() + m.nstates()) as f64);
    assert_eq!(c.trace_bytes(), 2001.0 * c.row_bytes);
    assert!(c.check(false).is_ok());
    let over = |c: RunCost, what: &str| {
        let e = c.check(false).unwrap_err().to_string();
        assert!(e.contains(what) && e.contains("--allow-large"), "{e}");
        assert!(c.check(true).is_ok());
    };
    over(RunCost { steps: Some(MAX_STEPS * (1.0 + 1e-12)), ..c }, "1e8 steps");
    over(RunCost { rows: MAX_ROWS + 1.0, ..c }, "1e7 rows");
    over(RunCost { stops: MAX_STOPS + 1.0, ..c }, "1e7 stops");
    over(RunCost { row_bytes: MAX_TRACE_BYTES, ..c }, "GB of trace");
    // A streamed run keeps no trace: its bytes do not count.
    assert!(RunCost { row_bytes: MAX_TRACE_BYTES, keep_trace: false, ..c }.check(false).is_ok());
    // At a limit exactly, it runs (streamed: 1e7 kept rows would be over the trace's).
    let at = RunCost { steps: Some(MAX_STEPS), rows: MAX_ROWS, stops: MAX_STOPS, keep_trace: false, ..c };
    assert!(at.check(false).is_ok());
}

#[test]
fn runs_that_could_not_finish_are_refused_with_their_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let o = out.to_str().unwrap();
    refused(&jounce(&["simulate", "--dt", "5e-324", "-o", o]), &["below the time's resolution"]);
    refused(&jounce(&["simulate", "--dt", "1e-12", "--t-end", "1", "-o", o]), &["1.000e12 steps"]);
    refused(&jounce(&["simulate", "--t-end", "1e9", "-o", o]), &["1.000e12 steps"]);
    refused(&jounce(&["simulate", "--solver", "bdf", "--dt", "1e-9", "-o", o]), &["5.000e9 rows"]);
    refused(&jounce(&["bench", "work-precision", "--t-end", "1e6", "-o", o]), &["6.400e10 steps", "--allow-large"]);
    // One more: 2e7 rows to stdout is over the row limit, and --allow-large lifts it
    // (checked with a run small enough to finish: the limit is what is tested).
    refused(&jounce(&["simulate", "--dt", "1e-5", "--t-end", "200"]), &["2.000e7 steps", "--allow-large"]);
    no_file_but(dir.path(), &[]);
}

#[test]
fn tolerances_and_steps_that_give_nonsense_are_refused() {
    refused(&jounce(&["simulate", "--solver", "tsit45", "--rtol", "1e10"]), &["rtol = 10000000000", "[1e-12, 1e-2]"]);
    refused(&jounce(&["simulate", "--solver", "bdf", "--atol", "1"]), &["atol = 1", "[1e-15, 1e-2]"]);
    // RK4 beyond its stability bound: the stiff preset at 0.2 ms (bound 0.164 ms), and
    // the reference car at 30 ms (its wheel hop bounds the step near 30 ms).
    refused(&jounce(&["simulate", "--preset", "stiff", "--dt", "2e-4"]), &["stability bound", "1.6362e-4 s"]);
    let o = jounce(&["simulate", "--dt", "0.04"]);
    refused(&o, &["stability bound", "--allow-unstable"]);
    // The trapezoid is A-stable: the same step is accepted.
    let o = jounce(&["simulate", "--preset", "stiff", "--solver", "trapezoid", "--dt", "2e-4", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn static_states_that_no_car_has_are_refused() {
    let soft = with(&example(), "front.spring.stiffness", "1.0");
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("given", soft.clone()),
        ("gravity", with(&soft, "design.attitude", "\"gravity\"")),
        ("soft tire", with(&example(), "front.tire.stiffness", "100.0")),
    ] {
        let cfg = dir.path().join(format!("{}.toml", name.replace(' ', "_")));
        std::fs::write(&cfg, text).unwrap();
        let o =
            jounce(&["simulate", "--config", cfg.to_str().unwrap(), "-o", dir.path().join("o.csv").to_str().unwrap()]);
        if name == "soft tire" {
            refused(&o, &["front.tire.stiffness", "sinks into the road"]);
        } else {
            refused(&o, &["front.spring", "compressed by more than any suspension spring is long"]);
        }
        let o = jounce(&["modes", "--config", cfg.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: modes refuses it too");
    }
    no_file_but(dir.path(), &["given.toml", "gravity.toml", "soft_tire.toml"]);
}

#[test]
fn work_precision_says_why_a_point_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("wp.csv");
    let svg = dir.path().join("wp.svg");
    let o = jounce(&[
        "bench",
        "work-precision",
        "--preset",
        "stiff",
        "--model",
        "quarter",
        "--t-end",
        "0.05",
        "-o",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The case's own refusal (the ladder's rungs are guarded as any run is).
    assert!(
        stderr(&o).contains("warning: rk4 dt 1e-3: no point (RK4 at dt = 1e-3 s is beyond its stability bound"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    for line in text.lines().filter(|l| l.contains("NaN")) {
        assert!(line.contains("beyond its stability bound") || line.contains('"'), "NaN without a reason: {line}");
    }
    assert!(text.lines().any(|l| l.starts_with("rk4,") && l.contains("NaN")), "{text}");
}

#[test]
fn keys_and_options_are_never_silently_ignored_or_misnamed() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let flat = write("flat.toml", with(&example(), "road.left", "{ type = \"flat\", colour = 1 }"));
    refused(&jounce(&["info", "--config", flat.to_str().unwrap()]), &["unknown field `colour`"]);
    let both = write("both.toml", with(&example(), "road.left.wavelength", "2.0"));
    let o = jounce(&["info", "--config", both.to_str().unwrap()]);
    refused(&o, &["road.left.frequency", "3 Hz and wavelength = 2 m"]);
    assert!(!stderr(&o).contains("Some("), "{}", stderr(&o));
    let three = write("three.toml", with(&example(), "road.left", "3"));
    let o = jounce(&["info", "--config", three.to_str().unwrap()]);
    refused(&o, &["a road profile table"]);
    assert!(!stderr(&o).contains("internally tagged"), "{}", stderr(&o));
    // Options that do not apply: a warning, once, and the run goes on.
    let o = jounce(&["simulate", "--rtol", "1e-3", "--backend", "faer", "-o", "/dev/null"]);
    assert!(o.status.success());
    assert_eq!(
        stderr(&o).matches("warning: --rtol, --backend apply only to the adaptive solvers").count(),
        1,
        "{}",
        stderr(&o)
    );
    let o = jounce(&["info", "--corner", "rear"]);
    assert!(o.status.success() && stderr(&o).contains("--corner only applies to --model quarter"), "{}", stderr(&o));
    // Negative numbers in the space-separated form reach the range check.
    refused(&jounce(&["simulate", "--dt", "-0.001"]), &["dt = -0.001", "positive"]);
    refused(&jounce(&["frf", "--f-min", "-1"]), &["f_min = -1"]);
    // The real culprit named.
    refused(&jounce(&["frf", "--points", "0"]), &["points = 0"]);
    let heavy = write("heavy.toml", with(&example(), "body.mass", "1e300"));
    refused(
        &jounce(&["info", "--config", heavy.to_str().unwrap()]),
        &["body.mass = 1e300", "heavier than any road vehicle"],
    );
    // The same bound on every corner, an override's too (one check in the corner's validation).
    let heavy_corner = write("heavy_corner.toml", format!("{}\n[front_left]\nunsprung_mass = 1e300\n", example()));
    refused(
        &jounce(&["info", "--model", "full", "--config", heavy_corner.to_str().unwrap()]),
        &["front_left.unsprung_mass = 1e300", "heavier than any road vehicle"],
    );
    let stiff = String::from_utf8(jounce(&["example-config", "--preset", "stiff"]).stdout).unwrap();
    let stiff = write(
        "stiff.toml",
        [
            ("front.top_mount.stiffness", "1.0e14"),
            ("rear.top_mount.stiffness", "1.0e14"),
            ("design.attitude", "\"gravity\""),
        ]
        .iter()
        .fold(stiff, |t, (k, v)| with(&t, k, v)),
    );
    refused(&jounce(&["info", "--config", stiff.to_str().unwrap()]), &["the stiffest element is `bushing.front`"]);
    let file = write("a_file", String::new());
    refused(&jounce(&["plot", "--all", "--out-dir", file.to_str().unwrap()]), &["exists and is not a directory"]);
    // A 100 000-point table refused: its value is cut, with its length said.
    let xs: Vec<String> = (0..100_000).map(|i| format!("{}", i as f64 * 1e-6)).collect();
    let fs: Vec<String> = (0..100_000).map(|i| format!("{}", if i == 5 { 1.0 } else { -(i as f64) })).collect();
    let table =
        format!("spring = {{ type = \"table\", extension = [{}], force = [{}] }}", xs.join(", "), fs.join(", "));
    let big =
        write("big.toml", replaced(&example(), &[("spring = { type = \"linear\", stiffness = 30570.0 }", &table)]));
    let o = jounce(&["info", "--config", big.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", &stderr(&o)[..stderr(&o).len().min(500)]);
    assert!(stderr(&o).len() < 2000, "{} bytes of message", stderr(&o).len());
    // The layout in the config's words.
    let o = jounce(&["validate", "--model", "quarter", "--out-dir", dir.path().to_str().unwrap()]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("(quarter car (front))") && !table.contains("Quarter(Front)"), "{table}");
}

/// Mutations of the example config (numbers replaced by extreme values, lines dropped
/// or doubled): parsing, building every layout, `info` and a short run never panic.
fn mutate(text: &str, line: usize, kind: u8, value: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let i = line % lines.len();
    match kind % 3 {
        0 => {
            // The first number on the line becomes `value`.
            let l = &lines[i];
            if let Some(start) = l.find(|c: char| c.is_ascii_digit()) {
                let end = l[start..]
                    .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                    .map_or(l.len(), |e| start + e);
                lines[i] = format!("{}{value}{}", &l[..start], &l[end..]);
            }
        }
        1 => {
            lines.remove(i);
        }
        _ => {
            let l = lines[i].clone();
            lines.insert(i, l);
        }
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..jounce_testkit::config(400) })]
    #[test]
    fn mutated_configs_never_panic(
        edits in proptest::collection::vec((0usize..200, 0u8..3, prop::sample::select(vec![
            "0", "-1", "1e300", "-1e300", "1e-300", "nan", "inf", "-inf", "1e14", "0.0", "3", "1e6", "-0.0", "\"x\"",
        ])), 1..4)
    ) {
        use jounce::vehicles::{build, Axle, Layout, VehicleSpec};
        let mut text = String::from(jounce::vehicles::REFERENCE_TOML);
        for (line, kind, value) in &edits {
            text = mutate(&text, *line, *kind, value);
        }
        let r = std::panic::catch_unwind(|| {
            if let Ok(spec) = VehicleSpec::from_toml(&text, "fuzz") {
                for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
                    if let Ok(m) = build(&spec, layout) {
                        let _ = jounce::vehicles::info(&m);
                        let _ = jounce::solvers::Trace::record(&m, &mut jounce::solvers::Rk4::new(1e-3), 0.02);
                    }
                }
            }
        });
        prop_assert!(r.is_ok(), "panicked on:\n{text}");
    }
}

const FUZZ_STUDY: &str = "outputs = [\"wk_rms.driver\", \"tire_dynamic.max\"]
[case]
model = \"quarter\"
t_end = 1.5
skip = 0.2
dt = 0.001
[[seats]]
name = \"driver\"
x = 0.0
[[factors]]
key = \"front.damper.c\"
range = [1000.0, 6000.0]
scale = \"log\"
[[factors]]
key = \"front.spring.stiffness\"
values = [20000.0, 30000.0, 40000.0]
[sampling]
type = \"lhs\"
n = 3
seed = 2
";

fn fuzz_values() -> impl Strategy<Value = Vec<(usize, u8, &'static str)>> {
    proptest::collection::vec(
        (
            0usize..200,
            0u8..3,
            prop::sample::select(vec![
                "0",
                "-1",
                "1e300",
                "-1e300",
                "1e-300",
                "nan",
                "inf",
                "-inf",
                "1e19",
                "0.0",
                "3",
                "1e6",
                "-0.0",
                "\"x\"",
                "18446744073709551616",
                ",",
                "\"",
            ]),
        ),
        1..4,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..jounce_testkit::config(300) })]
    /// Study files, road files and results files mutated as the configs above are:
    /// reading them (a study checked against its base car and its design made, a road
    /// file parsed into a profile, a results file checked against its study) never
    /// panics; each is read or refused with an error.
    #[test]
    fn mutated_study_road_and_results_files_never_panic(edits in fuzz_values()) {
        use jounce::study::Study;
        let dir = tempfile::tempdir().unwrap();
        let mut study_text = FUZZ_STUDY.to_string();
        let mut road = String::from("station [m],left [m],right [m]\n0,0,0\n0.05,0.001,-0.002\n0.1,0.003,0.001\n0.15,-0.001,0\n");
        let study = Study::from_toml(FUZZ_STUDY, "fuzz.toml", dir.path()).unwrap();
        let mut table = study.empty_table();
        table.rows = (0..3).map(|i| jounce::study::Row {
            design: i,
            factors: study.points[i].clone(),
            outcome: if i == 1 { Err("the run failed".into()) } else { Ok(vec![0.5 + i as f64, 0.1]) },
        }).collect();
        let mut results = String::from_utf8(table.to_csv()).unwrap();
        for (line, kind, value) in &edits {
            study_text = mutate(&study_text, *line, *kind, value);
            road = mutate(&road, *line, *kind, value);
            results = mutate(&results, *line, *kind, value);
        }
        let path = dir.path().join("r.csv");
        std::fs::write(&path, &results).unwrap();
        std::fs::write(jounce::study::identity::identity_path(&path), study.identity().to_json()).unwrap();
        let r = std::panic::catch_unwind(|| {
            if let Ok(s) = Study::from_toml(&study_text, "fuzz.toml", dir.path()) {
                let _ = s.table(&s.points[0]);
            }
            let _ = jounce::roads::file::read_from(road.as_bytes(), "fuzz.csv", None);
            let _ = jounce::roads::file::read_from(road.as_bytes(), "fuzz.csv", Some("right"));
            let _ = study.read_results(&path, None);
        });
        prop_assert!(r.is_ok(), "panicked on:\n{study_text}\n---\n{road}\n---\n{results}");
    }
}

/// An adaptive solver stops a run that blows up, as the fixed-step ones do: ẋ = x from
/// 1 passes 1e6 (`BLOW_UP`) at t = ln 1e6 = 13.8 s, long before it overflows.
#[test]
fn adaptive_runs_that_blow_up_stop_with_an_error() {
    use jounce::solvers::{Adaptive, Method, OdeSystem, Solver, SolverError};
    struct Growth;
    impl OdeSystem for Growth {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[0];
        }
        fn jacobian(&mut self, _t: f64, _x: &[f64], jac: &mut [f64]) {
            jac[0] = 1.0;
        }
    }
    for method in [Method::Tsit45, Method::Bdf] {
        let mut s = Adaptive::new(method);
        s.dt_out = 0.1;
        let mut x = [1.0];
        let mut last = 0.0;
        let mut obs = |t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
            last = t;
            Ok(())
        };
        let e = s.solve(&mut Growth, 0.0, 30.0, &mut x, &mut obs).unwrap_err();
        assert!(matches!(e, SolverError::NonFinite { .. }), "{method:?}: {e}");
        // Stopped near ln 1e6, not at 30 s (e^30 = 1e13 would have been written).
        assert!((13.0..14.5).contains(&last), "{method:?}: last output at {last} s");
    }
}

/// `validate` accepts what `simulate` accepts: a soft tire (25 kN/m, deflecting 16 cm)
/// once failed the frequency-response check because its slow body modes had not
/// settled within the check's run.
#[test]
fn validate_agrees_with_simulate_on_a_soft_tire() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("soft_tire.toml");
    let soft = ["front", "rear"].iter().fold(example(), |t, a| with(&t, &format!("{a}.tire.stiffness"), "25000.0"));
    std::fs::write(&cfg, soft).unwrap();
    let c = cfg.to_str().unwrap();
    let o = jounce(&["simulate", "--config", c, "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = jounce(&["validate", "--config", c, "--out-dir", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}\n{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..jounce_testkit::config(48) })]
    /// Argument vectors over every quick subcommand and option, with extreme values:
    /// the binary exits 0, 1 or 2 and never panics.
    #[test]
    fn arbitrary_arguments_never_panic(
        command in prop::sample::select(vec!["simulate", "info", "channels", "modes", "frf", "example-config"]),
        options in proptest::collection::vec((
            prop::sample::select(vec![
                "--dt", "--t-end", "--every", "--rtol", "--atol", "--h0", "--max-steps", "--solver", "--model",
                "--corner", "--points", "--f-min", "--f-max", "--preset", "--backend",
            ]),
            prop::sample::select(vec![
                "0", "-1", "1e-3", "2e-2", "0.5", "3", "nan", "inf", "-inf", "1e300", "1e-300", "5e-324", "rk4",
                "bdf", "tsit45", "trapezoid", "full", "quarter", "rear", "stiff", "faer", "", "x",
            ]),
        ), 0..5)
    ) {
        let mut args: Vec<String> = vec![command.to_string()];
        for (k, v) in &options {
            args.push(k.to_string());
            args.push(v.to_string());
        }
        if command == "simulate" {
            args.extend(["-o".to_string(), "/dev/null".to_string()]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_jounce")).args(&args).output().unwrap();
        let e = stderr(&o);
        prop_assert!(matches!(o.status.code(), Some(0..=2)), "{args:?}: {:?} {e}", o.status.code());
        prop_assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
}

/// Every writer follows a symlink to its target (the link stays a link, and the command
/// says which file it wrote), and refuses a read-only file by name, leaving it as it was
/// — `simulate -o` and `study run -o` alike, through the one writer (crates/io).
#[cfg(unix)]
#[test]
fn outputs_through_symlinks_reach_their_target_and_read_only_files_are_kept() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let o = jounce(&["simulate", "--t-end", "0.01", "-o", link.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("t"), "the target has the table");
    assert!(stderr(&o).contains("wrote its target"), "{}", stderr(&o));
    let ro = dir.path().join("ro.csv");
    std::fs::write(&ro, "keep").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    let o = jounce(&["simulate", "--t-end", "0.01", "-o", ro.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("ro.csv") && stderr(&o).contains("read-only"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep");
    // A study's results through a link: the target gets the table, the link stays.
    let study = dir.path().join("s.toml");
    std::fs::write(
        &study,
        "outputs = [\"peak.body.z\"]\n[case]\nmodel = \"quarter\"\nt_end = 1.0\nskip = 0.5\n[[factors]]\nkey = \"front.damper.c\"\nvalues = [1000.0, 2000.0]\n[sampling]\ntype = \"grid\"\n",
    )
    .unwrap();
    let rlink = dir.path().join("r.csv");
    std::os::unix::fs::symlink("real.csv", &rlink).unwrap();
    let o = jounce(&["study", "run", study.to_str().unwrap(), "-o", rlink.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&rlink).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(dir.path().join("real.csv")).unwrap().starts_with("design,"));
}
