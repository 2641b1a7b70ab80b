//! The `jounce` binary: the reference case by default, atomic output, and a clear
//! error with exit code 2 (and no output file) for every kind of bad config.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use jounce_testkit::edit::{replaced, with};

fn jounce(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn example_config() -> String {
    let o = jounce(&["example-config"]);
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

/// Writes `text` as a config in a fresh directory; returns (dir guard, config path, output path).
fn config(text: &str) -> (tempfile::TempDir, PathBuf, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("car.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out.csv");
    (dir, cfg, out)
}

/// Replaces exactly one line that starts with `prefix`.
fn edit(text: &str, prefix: &str, new_line: &str) -> String {
    let mut hits = 0;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with(prefix) && hits == 0 {
                hits += 1;
                new_line.to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    assert_eq!(hits, 1, "no line starts with {prefix}");
    lines.join("\n")
}

fn only_file_is(dir: &Path, name: &str) {
    let names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, vec![name.to_string()], "no output and no temporary file may be left behind");
}

#[test]
fn simulate_runs_the_reference_case_by_default() {
    let o = jounce(&["simulate"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..4], &["t", "body.z", "body.z_dot", "body.z_ddot"]);
    for name in [
        "body.pitch",
        "wheel.front.z",
        "wheel.rear.z_ddot",
        "spring.front.deflection",
        "damper.rear.rate",
        "tire.front.force",
        "tire.front.load",
        "bumper_jounce.rear.force",
        "bumper_rebound.front.force",
    ] {
        assert!(header.contains(&name), "missing {name}");
    }
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    // 0..5 s at 1 ms: 5001 rows.
    assert_eq!(rows.len(), 5001);
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[5000][0] - 5.0).abs() < 1e-12);
    // Same numbers as the library run (the CSV is a faithful, round-trip print).
    let model =
        jounce::vehicles::build(&jounce::vehicles::reference_case(), jounce::vehicles::Layout::Bicycle).unwrap();
    let tr = jounce::solvers::Trace::record(&model, &mut jounce::solvers::Rk4::new(1e-3), 5.0).unwrap();
    assert_eq!(tr.rows, rows);
}

#[test]
fn simulate_writes_files_and_honours_options() {
    let (dir, cfg, out) = config(&example_config());
    let o = jounce(&[
        "simulate",
        "--model",
        "full",
        "--config",
        cfg.to_str().unwrap(),
        "--dt",
        "0.002",
        "--t-end",
        "1",
        "--every",
        "10",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    // 1 s at 2 ms = 500 steps, every 10th plus t = 0: 51 rows and a header.
    assert_eq!(text.lines().count(), 52);
    assert!(text.lines().next().unwrap().contains("body.roll"));
    assert!(text.lines().next().unwrap().contains("wheel.rear_right.z"));
    drop(dir);
    let q = jounce(&["simulate", "--model", "quarter", "--corner", "rear", "--t-end", "0.2"]);
    assert!(q.status.success());
    assert!(String::from_utf8_lossy(&q.stdout).starts_with("t,body.z,body.z_dot,body.z_ddot,wheel.rear.z"));
}

#[test]
fn the_example_config_is_the_reference_case() {
    let (_dir, cfg, _) = config(&example_config());
    let from_file = jounce(&["simulate", "--config", cfg.to_str().unwrap(), "--t-end", "0.5"]);
    let preset = jounce(&["simulate", "--t-end", "0.5"]);
    assert!(from_file.status.success());
    assert_eq!(from_file.stdout, preset.stdout);
}

#[test]
fn info_and_channels_describe_the_model() {
    let o = jounce(&["info"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("degrees of freedom: 4"));
    // Static wheel load of the lumped front axle: M·g·b/wheelbase + 2·m'·g = 8202.370 N.
    assert!(text.contains("8202.370"), "{text}");
    // At the design position: held, level, and the springs' installed lengths solved.
    assert!(text.contains("static position: design position") && text.contains("pitch +0.000000000°"), "{text}");
    assert!(text.contains("spring.front") && text.contains("installed"), "{text}");
    let o = jounce(&["channels", "--model", "full"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("body.roll_ddot"));
    assert!(text.contains("rad/s^2"));
    assert!(text.contains("left side up positive"));
}

/// Each kind of bad config: exit code 2, a message naming key, value and reason, no file.
#[test]
fn bad_configs_are_refused_with_key_value_and_reason() {
    let ok = example_config();
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        ("negative mass", edit(&ok, "mass = 1276.0", "mass = -5.0"), vec!["body.mass", "-5", "must be positive"]),
        (
            "zero stiffness",
            edit(&ok, "spring = {", "spring = { type = \"linear\", stiffness = 0.0 }"),
            vec!["front.spring.stiffness", "0", "must be positive"],
        ),
        ("zero inertia", edit(&ok, "i_xx = 536.6", "i_xx = 0.0"), vec!["body.i_xx", "0", "must be positive"]),
        ("NaN", edit(&ok, "mass = 1276.0", "mass = nan"), vec!["body.mass", "NaN", "finite"]),
        ("infinity", edit(&ok, "i_yy = 1523.0", "i_yy = inf"), vec!["body.i_yy", "inf", "finite"]),
        (
            "negative gap",
            edit(&ok, "bumper_jounce = {", "bumper_jounce = { gap = -0.01, stiffness = 300000.0 }"),
            vec!["front.bumper_jounce.gap", "-0.01", "must not be negative"],
        ),
        (
            "geometry",
            edit(&ok, "a = 1.016", "a = 1.016\nb = 1.6"),
            vec!["body.wheelbase", "2.578", "does not add up", "2.616"],
        ),
        (
            "unknown key",
            edit(&ok, "gravity = 9.81", "gravity = 9.81\ncolour = \"red\""),
            vec!["unknown field `colour`", "line 11", "red"],
        ),
        (
            "unknown law key",
            edit(&ok, "damper = {", "damper = { type = \"quadratic\", c = 3000.0, k = 1.0 }"),
            vec!["unknown field `k`", "expected `c`"],
        ),
        ("missing field", edit(&ok, "i_yy = 1523.0", ""), vec!["missing field `i_yy`", "[body]"]),
        (
            "unknown law",
            edit(&ok, "damper = {", "damper = { type = \"magic\", c = 1.0 }"),
            vec!["magic", "unknown variant"],
        ),
        ("wrong type", edit(&ok, "mass = 1276.0", "mass = \"heavy\""), vec!["mass", "heavy", "invalid type"]),
        (
            "different roads on the bicycle",
            format!("{ok}\nright = {{ type = \"flat\" }}\n"),
            vec!["road.right", "type = \"flat\"", "use the full car"],
        ),
        (
            "payload outside the body",
            format!("{ok}\n[[payload]]\nmass = 80.0\nx = 2.5\n"),
            vec!["payload[0].x", "2.5", "outside the body"],
        ),
        (
            "a corner override for the bicycle",
            format!("{ok}\n[front_left]\nspring = {{ type = \"linear\", stiffness = 32000.0 }}\n"),
            vec!["front_left", "32000", "bicycle model cannot represent", "use the full car"],
        ),
        (
            "a roll angle for the bicycle",
            edit(&ok, "roll_deg = 0.0", "roll_deg = 1.0"),
            vec!["design.roll_deg", "1", "cannot represent a roll angle"],
        ),
        (
            "a design pitch too large",
            edit(&ok, "pitch_deg = 0.0", "pitch_deg = 30.0"),
            vec!["design.pitch_deg", "30", "10°"],
        ),
        (
            "a pitch with the attitude from gravity",
            edit(&edit(&ok, "attitude = \"given\"", "attitude = \"gravity\""), "pitch_deg = 0.0", "pitch_deg = 1.0"),
            vec!["design.pitch_deg", "1", "gravity sets the attitude"],
        ),
        (
            "an unknown attitude",
            edit(&ok, "attitude = \"given\"", "attitude = \"level\""),
            vec!["level", "unknown variant", "given", "gravity"],
        ),
    ];
    for (what, text, needles) in cases {
        let (dir, cfg, out) = config(&text);
        let o = jounce(&["simulate", "--config", cfg.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: `{n}` not in: {err}");
        }
        assert!(!err.contains("panicked"), "{what}: {err}");
        only_file_is(dir.path(), "car.toml");
    }
}

/// A design position the springs cannot reach: a 2.5 t load over the rear-right wheel
/// would need the front-left tire to pull.
#[test]
fn an_unreachable_design_position_is_refused_naming_the_design() {
    let text = format!("{}\n[[payload]]\nmass = 2500.0\nx = -1.5\ny = -0.75\n", example_config());
    let (dir, cfg, out) = config(&text);
    let o = jounce(&["simulate", "--model", "full", "--config", cfg.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("design.attitude") && err.contains("cannot hold the body"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    only_file_is(dir.path(), "car.toml");
}

/// `jounce info` of an asymmetric full car (lateral CG offset, a driver, an overridden
/// corner, a bar) prints the corner loads of closed-form statics to 1e-9 N, and the
/// body level.
#[test]
fn info_gives_the_closed_form_corner_loads_of_an_asymmetric_car() {
    let text = [
        ("body.y_cg", "0.04"),
        ("payload", "[{ mass = 90.0, x = 0.25, y = 0.37 }]"),
        ("front_left.spring", "{ type = \"linear\", stiffness = 32000.0 }"),
        ("front.antiroll", "15000.0"),
    ]
    .iter()
    .fold(example_config(), |t, (k, v)| with(&t, k, v));
    let spec = jounce::vehicles::VehicleSpec::from_toml(&text, "test").unwrap();
    assert!(
        spec.body.y_cg == 0.04 && spec.payload.len() == 1 && spec.front_left.is_some() && spec.front.antiroll.is_some()
    );
    let (_dir, cfg, _) = config(&text);
    let o = jounce(&["info", "--model", "full", "--config", cfg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let info = String::from_utf8(o.stdout).unwrap();
    assert!(info.contains("static attitude of body: pitch +0.000000000°, roll +0.000000000°"), "{info}");
    let loads = jounce::validation::checks::corner_loads(&spec, jounce::vehicles::Layout::Full).unwrap();
    let section = info.split("static wheel loads").nth(1).unwrap();
    for l in &loads {
        let line = section.lines().find(|x| x.trim_start().starts_with(&l.corner)).unwrap();
        let printed: f64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
        // Printed with 9 decimals (±5e-10 N); the solve agrees with statics to ~1e-12 N.
        assert!((printed - l.tire).abs() < 1e-9, "{}: {printed} vs {}", l.corner, l.tire);
    }
}

#[test]
fn a_run_that_fails_midway_leaves_no_file() {
    // RK4 at 50 ms is unstable for the wheel hop (ω·dt ≈ 4.3 > 2.8): the state blows up.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let o = jounce(&["simulate", "--dt", "0.05", "--allow-unstable", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("blew up"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // And a bad setting is refused before anything runs.
    let o = jounce(&["simulate", "--dt=-0.001", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("dt = -0.001"));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// The `--stats` object: the last line of stderr, parsed as JSON.
fn stats(o: &std::process::Output) -> serde_json::Value {
    let err = stderr(o);
    let line = err.lines().last().unwrap_or_default();
    serde_json::from_str(line).unwrap_or_else(|e| panic!("--stats is not JSON ({e}): {err}"))
}

#[test]
fn every_solver_runs_from_the_command_line_and_reports_statistics() {
    for solver in ["rk4", "trapezoid", "tsit45", "bdf", "esdirk34", "trbdf2"] {
        let o = jounce(&["simulate", "--solver", solver, "--t-end", "0.5", "--every", "10", "--stats"]);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
        // 0.5 s on a 10 ms grid: 51 rows and the header.
        assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 52, "{solver}");
        let st = stats(&o);
        assert_eq!(st["solver"], solver, "{st}");
        assert!(st["rhs_evals"].as_u64().is_some_and(|n| n > 0), "{st}");
    }
    // Events: a 12 cm bump engages the jounce stops; they appear in the statistics.
    let (dir, cfg, out) = config(&edit(
        &example_config(),
        "left = {",
        "left = { type = \"bump\", height = 0.12, length = 1.5, start = 3.0 }",
    ));
    let o = jounce(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--solver",
        "bdf",
        "--events",
        "--stats",
        "--t-end",
        "0.6",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let st = stats(&o);
    let events = st["event_list"].as_array().expect("an event list");
    assert!(events.iter().any(|e| e["element"] == "bumper_jounce.front" && e["t"].as_f64().is_some()), "{st}");
    drop(dir);
}

/// The self-adjustable damper from a config file through the command line: with
/// `--events`, its hole edges are located as events of `damper.front` (the event times
/// themselves are checked against the dense output in tests/dampers.rs), and
/// `jounce info` says it is measured from static.
#[test]
fn a_stepped_damper_from_the_command_line_reports_its_hole_edges_as_events() {
    let (dir, cfg, out) = config(&edit(
        &example_config(),
        "damper = {",
        "damper = { type = \"position_stepped\", law = \"quadratic\", holes = [-0.008, 0.002, 0.009], c = [4500.0, 3000.0, 2200.0, 1800.0] }",
    ));
    let cfg = cfg.to_str().unwrap();
    let o = jounce(&[
        "simulate",
        "--config",
        cfg,
        "--solver",
        "tsit45",
        "--events",
        "--stats",
        "--t-end",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let st = stats(&o);
    let front: Vec<f64> = st["event_list"]
        .as_array()
        .expect("an event list")
        .iter()
        .filter(|e| e["element"] == "damper.front")
        .map(|e| e["t"].as_f64().unwrap())
        .collect();
    // The front stroke crosses its three edges several times a second on the 3 Hz road.
    assert!(front.len() >= 6 && front.windows(2).all(|w| w[0] < w[1]), "{st}");
    let o = jounce(&["info", "--config", cfg]);
    let info = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(o.status.success(), "{}", stderr(&o));
    let line = info.lines().find(|l| l.contains("damper.front")).unwrap_or_default();
    assert!(line.contains("static"), "{line}\n{info}");
    drop(dir);
}

#[test]
fn a_skyhook_damper_from_the_command_line_lists_and_records_its_commands() {
    let (dir, cfg, out) = config(&edit(
        &example_config(),
        "damper = {",
        "damper = { type = \"skyhook\", law = \"linear\", rule = \"continuous\", c_min = 300.0, c_max = 3500.0, c_sky = 2500.0, sample_hz = 500.0, bandwidth_hz = 40.0 }",
    ));
    let cfg = cfg.to_str().unwrap();
    let o = jounce(&["channels", "--config", cfg]);
    assert!(o.status.success(), "{}", stderr(&o));
    let listing = String::from_utf8_lossy(&o.stdout).into_owned();
    for ch in ["damper.front.command", "damper.front.actual"] {
        let line = listing.lines().find(|l| l.starts_with(ch)).unwrap_or_else(|| panic!("{ch} in\n{listing}"));
        assert!(line.contains("N*s/m"), "{line}");
    }
    for solver in ["rk4", "tsit45"] {
        let o = jounce(&["simulate", "--config", cfg, "--solver", solver, "--t-end", "1", "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
        let csv = std::fs::read_to_string(&out).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let i = header.iter().position(|h| *h == "damper.front.command").expect("a command column");
        let values: std::collections::BTreeSet<String> =
            csv.lines().skip(1).map(|l| l.split(',').nth(i).unwrap().to_string()).collect();
        assert!(values.len() > 50, "{solver}: the command moves ({} values)", values.len());
    }
    let o = jounce(&["info", "--config", cfg]);
    let info = String::from_utf8_lossy(&o.stdout).into_owned();
    let line =
        info.lines().find(|l| l.trim_start().starts_with("damper.front ") && l.contains("Valve")).unwrap_or_default();
    assert!(line.contains("500.000000 Hz") && line.contains("[300, 3500] N*s/m"), "{line}\n{info}");
    // A controller sampling at 1 GHz for 16 s would stop the solver 1.6e10 times (and
    // list the stops first, 128 GB): the one cost guard refuses it, with the estimate,
    // on every command that runs the car (the front and rear controllers share their
    // period, so their samples are one list of stops: 16 s × 1e9 + 1).
    let fast = replaced(&std::fs::read_to_string(cfg).unwrap(), &[("sample_hz = 500.0", "sample_hz = 1e9")]);
    std::fs::write(cfg, fast).unwrap();
    std::fs::remove_file(&out).unwrap();
    let figs = dir.path().join("figs");
    for cmd in [
        &["simulate", "-o", out.to_str().unwrap()][..],
        &["ride"],
        &["plot", "--all", "--out-dir", figs.to_str().unwrap()],
    ] {
        let o = jounce(&[cmd, &["--config", cfg, "--t-end", "16"]].concat());
        assert_eq!(o.status.code(), Some(2), "{cmd:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("1.600e10 stops") && e.contains("1e7 stops") && e.contains("sample_hz"), "{cmd:?}: {e}");
    }
    assert!(!out.exists());
    drop(dir);
}

#[test]
fn the_stiff_preset_needs_an_implicit_solver() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("stiff.csv");
    // RK4 at 1 ms is refused before the run: the bushing mode (|λ| = 1.74e4 1/s) bounds
    // RK4's step at 0.164 ms (h·|λ| within RK4's stability region, 2.8 on the axes).
    let o = jounce(&["simulate", "--preset", "stiff", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("stability bound") && stderr(&o).contains("1.6362e-4 s"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    // Insisted on, it blows up, as the bound says.
    let o = jounce(&["simulate", "--preset", "stiff", "--allow-unstable", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "RK4 at 1 ms blows up on the stiff preset");
    assert!(stderr(&o).contains("blew up") && stderr(&o).contains("warning: RK4"), "{}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no half-written CSV");
    let o = jounce(&["simulate", "--preset", "stiff", "--solver", "bdf", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&out).unwrap().lines().count(), 5002);
    let cfg = String::from_utf8(jounce(&["example-config", "--preset", "stiff"]).stdout).unwrap();
    assert!(cfg.contains("top_mount = { mass = 1.0, stiffness = 3.0e8, damping = 3.0e4 }"));
}

#[test]
fn solver_failures_and_bad_settings_leave_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    let o = jounce(&["simulate", "--solver", "bdf", "--max-steps", "50", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("maximum number of timesteps") && stderr(&o).contains("last good state"),
        "{}",
        stderr(&o)
    );
    for bad in [
        vec!["--solver", "bdf", "--rtol", "0"],
        vec!["--solver", "rk4", "--events"],
        vec!["--solver", "bdf", "--atol=-1"],
    ] {
        let mut args = vec!["simulate", "-o", out.to_str().unwrap()];
        args.extend(bad.iter());
        let o = jounce(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn validate_prints_the_table_and_writes_json_and_markdown() {
    let dir = tempfile::tempdir().unwrap();
    let o = jounce(&["validate", "--model", "quarter", "--out-dir", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.contains("force-balance") && table.contains("0 failed"), "{table}");
    let json = std::fs::read_to_string(dir.path().join("validation.json")).unwrap();
    assert!(json.contains("\"id\": \"energy/balance\"") && json.contains("\"passed\": true"));
    let md = std::fs::read_to_string(dir.path().join("validation.md")).unwrap();
    assert!(md.starts_with("# Validation of the reference preset") && md.contains("## Tolerances"));
    // Modes and transmissibility from the same linearisation.
    let o = jounce(&["modes"]);
    let text = String::from_utf8(o.stdout).unwrap();
    // About the design position (level body); natural and damped frequencies labelled.
    assert!(text.contains("design position") && text.contains("f_n [Hz]") && text.contains("f_d [Hz]"), "{text}");
    assert!(text.contains("1.3790"), "bounce mode of the reference bicycle: {text}");
    // The reference car's quadratic dampers have no damping at rest: refused, with why.
    let o = jounce(&["frf", "--points", "3"]);
    assert!(o.status.code() == Some(2) && stderr(&o).contains("no damping at rest"), "{}", stderr(&o));
    let o = jounce(&["frf", "--points", "3", "--allow-undamped"]);
    let text = String::from_utf8(o.stdout).unwrap();
    // A comment saying what it is (and that it is undamped), the header with units, 3 rows.
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(text.starts_with('#') && text.contains("UNDAMPED") && text.contains("body.z |H| [m/m]"), "{text}");
    let o = jounce(&["frf", "--f-min", "0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn validate_runs_for_a_car_on_a_random_road_and_report_renders_for_it() {
    let dir = tempfile::tempdir().unwrap();
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/ride/linear_bicycle_class_c_80kmh.toml");
    // An --out-dir that does not exist is made, parents and all, before the work.
    let out = dir.path().join("a").join("b");
    let o = jounce(&["validate", "--config", config, "--out-dir", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(table.contains("0 failed, 0 could not run"), "{table}");
    // Linear dampers: the paper's exhibit does not apply, and the table says why.
    assert!(table.contains("paper ") && table.contains("n/a") && table.contains("quadratic dampers"), "{table}");
    assert!(out.join("validation.json").is_file() && out.join("validation.md").is_file());
    let html = dir.path().join("r.html");
    let o = jounce(&["report", "--config", config, "--t-end", "3", "-o", html.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(text.contains("0 failed, 0 could not run") && text.contains("class=\"na\""), "the validation table");
    // An --out-dir that is a file is refused before any check runs (exit 2, nothing written).
    let file = dir.path().join("f");
    std::fs::write(&file, "x").unwrap();
    let o = jounce(&["validate", "--model", "quarter", "--out-dir", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && stderr(&o).contains("not a directory"), "{}", stderr(&o));
}

#[test]
fn a_check_that_cannot_run_is_an_error_row_with_both_files_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["validate", "--model", "quarter", "--out-dir", dir.path().to_str().unwrap()])
        .env("JOUNCE_TEST_BREAK_CHECKS", "energy/balance")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let table = String::from_utf8(o.stdout).unwrap();
    assert!(
        table.contains("energy/balance") && table.contains("ERROR") && table.contains("1 could not run"),
        "{table}"
    );
    assert!(table.contains("force-balance") && table.contains("statics/residual"), "the other rows: {table}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("validation.json")).unwrap()).unwrap();
    let rows = json["results"].as_array().unwrap();
    assert!(rows.iter().any(|r| r["id"] == "energy/balance" && r["status"] == "error"));
    assert!(rows.iter().filter(|r| r["status"] == "pass").count() > 10);
    let md = std::fs::read_to_string(dir.path().join("validation.md")).unwrap();
    assert!(md.contains("**ERROR**") && md.contains("made to fail to run"), "{md}");
}

#[test]
fn work_precision_writes_csv_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("wp.csv"), dir.path().join("wp.svg"));
    let o = jounce(&[
        "bench",
        "work-precision",
        "--t-end",
        "0.2",
        "-o",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--plot",
        dir.path().join("wp.png").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(png_dims(&dir.path().join("wp.png")), (900, 600));
    let text = std::fs::read_to_string(&csv).unwrap();
    // 2 fixed-step methods × 5 steps + 4 adaptive × 8 tolerances, and the header.
    assert_eq!(text.lines().count(), 1 + 10 + 32);
    // solver, setting, error, wall time, RHS evaluations, and why a point is missing
    // (empty: every run of the reference case succeeds).
    assert!(text.lines().skip(1).all(|l| l.split(',').count() == 6 && l.ends_with(',')), "{text}");
    let plot = std::fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.trim_end().ends_with("</svg>") && plot.contains("polyline"));
}

fn png_dims(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes(b[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// The column `name` of a CSV text.
fn csv_column(text: &str, name: &str) -> Vec<f64> {
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = head.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name} in {head:?}"));
    lines.map(|l| l.split(',').nth(j).unwrap().parse().unwrap()).collect()
}

#[test]
fn plot_writes_every_figure_and_its_data_from_the_simulated_channels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = jounce(&["plot", "--all", "--data", "--out-dir", d]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stems = [
        "fig03_displacements",
        "fig04_accelerations",
        "fig05_pitch_angle",
        "fig06_pitch_rate",
        "fig07_front_forces",
        "fig08_rear_forces",
        "fig09_deflections",
        "fig10_damper_rates",
        "fig11_damping_law",
    ];
    let mut names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    let mut want: Vec<String> = stems.iter().flat_map(|s| ["csv", "png", "svg"].map(|e| format!("{s}.{e}"))).collect();
    want.sort();
    assert_eq!(names, want);
    // Fig. 3 has two rows, the body above the wheels (1100 × 64 + 2·340); Fig. 7 three.
    assert_eq!(png_dims(&dir.path().join("fig03_displacements.png")), (1100, 744));
    assert_eq!(png_dims(&dir.path().join("fig07_front_forces.png")), (1100, 1084));
    let svg = std::fs::read_to_string(dir.path().join("fig07_front_forces.svg")).unwrap();
    assert!(svg.contains("width=\"1100\"") && svg.contains("height=\"1084\""));
    // The data behind Fig. 3 is `jounce simulate`'s output, in SI as the channels are
    // (the drawing picks the axis's prefix: mm here).
    let sim = jounce(&["simulate"]);
    assert!(sim.status.success());
    let sim = String::from_utf8(sim.stdout).unwrap();
    let fig = std::fs::read_to_string(dir.path().join("fig03_displacements.csv")).unwrap();
    for ch in ["body.z", "wheel.front.z", "wheel.rear.z", "road.rear.z"] {
        assert_eq!(csv_column(&fig, &format!("{ch} [m]")), csv_column(&sim, ch), "{ch}");
    }
    assert_eq!(csv_column(&fig, "t [s]"), csv_column(&sim, "t"));

    // One figure, one format, another model and solver.
    let dir2 = tempfile::tempdir().unwrap();
    let d2 = dir2.path().to_str().unwrap();
    let o = jounce(&["plot", "--model", "full", "--solver", "bdf", "--fig", "7", "--format", "png", "--out-dir", d2]);
    assert!(o.status.success(), "{}", stderr(&o));
    only_file_is(dir2.path(), "fig07_front_forces.png");
    // Two corners side by side, three rows.
    assert_eq!(png_dims(&dir2.path().join("fig07_front_forces.png")), (1500, 1084));
}

#[test]
fn plot_refuses_bad_figure_numbers_and_unwritable_paths() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    for n in ["2", "12", "-3"] {
        let o = jounce(&["plot", "--fig", n, "--out-dir", d]);
        assert_eq!(o.status.code(), Some(2), "fig {n}");
        assert!(stderr(&o).contains(&format!("figure {n}: no such figure; the figures are 3–11")), "{}", stderr(&o));
    }
    let o = jounce(&["plot", "--model", "quarter", "--fig", "5", "--out-dir", d]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("figure 5 (pitch angle) does not apply to this model"), "{}", stderr(&o));
    // Refused before the run: on the stiff preset RK4 at 1 ms would blow up (exit 1).
    let o = jounce(&["plot", "--preset", "stiff", "--model", "quarter", "--fig", "6", "--out-dir", d]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("does not apply") && !stderr(&o).contains("simulation failed"));
    let o = jounce(&["plot", "--out-dir", d]);
    assert_eq!(o.status.code(), Some(2), "--fig or --all is required: {}", stderr(&o));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written");

    // A missing --out-dir is made (as every command with an output directory does).
    let missing = dir.path().join("no/such/dir");
    let o = jounce(&["plot", "--fig", "3", "--out-dir", missing.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(missing.join("fig03_displacements.svg").is_file());
    std::fs::remove_dir_all(dir.path().join("no")).unwrap();
    // A directory squatting on the output name: the write fails, naming the path, and
    // no temporary file stays behind.
    std::fs::create_dir(dir.path().join("fig03_displacements.svg")).unwrap();
    let o = jounce(&["plot", "--fig", "3", "--format", "svg", "--out-dir", d]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("fig03_displacements.svg"), "{}", stderr(&o));
    only_file_is(dir.path(), "fig03_displacements.svg");
}

#[test]
fn report_is_one_self_contained_html_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report.html");
    let o = jounce(&["report", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert_eq!(html.matches("<svg").count(), 9, "Figs. 3–11 inline");
    for part in [
        "id=\"validation\"",
        "force-balance",
        "damping-law/damper.front",
        "0 failed, 0 could not run, 0 not applicable",
        "RHS evaluations",
        "spring.front",
    ] {
        assert!(html.contains(part), "report lacks {part}");
    }
    // Nothing is fetched from elsewhere: no scripts, stylesheets, images or fonts by URL.
    for bad in ["<script", "<link", "<img", "src=", "url(", "@import"] {
        assert!(!html.contains(bad), "report contains {bad}");
    }
    for href in html.split("href=\"").skip(1) {
        assert!(href.starts_with('#'), "only in-page links: {}", &href[..href.len().min(40)]);
    }
    // The quarter car: six figures, and the three that do not apply say why.
    let out2 = dir.path().join("quarter.html");
    let o = jounce(&["report", "--model", "quarter", "--no-validation", "-o", out2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&out2).unwrap();
    assert_eq!(html.matches("<svg").count(), 6);
    assert_eq!(html.matches("does not apply to this model").count(), 3);
    assert!(!html.contains("id=\"validation\""));
}

#[test]
fn errors_say_each_cause_once() {
    let o = jounce(&["info", "--config", "/no/such/car.toml"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("cannot read /no/such/car.toml"), "{e}");
    assert_eq!(e.matches("No such file or directory").count(), 1, "{e}");
}

#[test]
fn the_stiff_preset_validates_and_an_unbuildable_car_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = jounce(&["validate", "--preset", "stiff", "--out-dir", d]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 failed"));
    // A bushing of 1e14 N/m: no static equilibrium is found; a clear error, exit 2.
    let cfg = String::from_utf8(jounce(&["example-config", "--preset", "stiff"]).stdout).unwrap();
    // With the attitude from gravity the body's own coordinates are unknowns of the
    // solve beside the bushing's, and Newton fails on the 1e14 conditioning.
    let cfg = [
        ("front.top_mount.stiffness", "1.0e14"),
        ("rear.top_mount.stiffness", "1.0e14"),
        ("design.attitude", "\"gravity\""),
    ]
    .iter()
    .fold(cfg, |t, (k, v)| with(&t, k, v));
    let (_dir, path, _) = config(&cfg);
    let o = jounce(&["validate", "--config", path.to_str().unwrap(), "--out-dir", d]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("static equilibrium not found") && !stderr(&o).contains("panicked"));
}

#[test]
fn progress_never_reaches_piped_output() {
    // stderr is a pipe here, as in any script: no progress bar, no control characters.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let o = jounce(&["simulate", "-o", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(o.stderr.is_empty(), "stderr: {:?}", stderr(&o));
    let o = jounce(&["simulate", "--t-end", "0.01"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("t,body.z,") && !text.contains('\r') && !text.contains('\u{1b}'));
    assert!(o.stderr.is_empty());
}

/// A generated road written by `jounce road` and read back as a road file gives the same
/// run, bit for bit; the relative path is taken from the config's folder.
#[test]
fn a_written_road_reproduces_the_run_bitwise() {
    let generated =
        edit(&example_config(), "left = {", "left = { type = \"iso8608\", class = \"C\", length = 200.0, seed = 7 }");
    let (dir, cfg, out) = config(&generated);
    let road = dir.path().join("road.csv");
    let o = jounce(&["road", "--config", cfg.to_str().unwrap(), "-o", road.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let from_file = dir.path().join("file.toml");
    std::fs::write(
        &from_file,
        edit(&generated, "left = {", "left = { type = \"file\", path = \"road.csv\", column = \"left\" }"),
    )
    .unwrap();
    let other = dir.path().join("other.csv");
    for (c, o) in [(&cfg, &out), (&from_file, &other)] {
        let r = jounce(&["simulate", "--config", c.to_str().unwrap(), "--t-end", "3", "-o", o.to_str().unwrap()]);
        assert!(r.status.success(), "{}", stderr(&r));
    }
    let (a, b) = (std::fs::read(&out).unwrap(), std::fs::read(&other).unwrap());
    assert!(a.len() > 1000 && a == b, "the runs differ");
    // Negative control: another seed is another road, and another run.
    let seed8 = dir.path().join("seed8.toml");
    std::fs::write(&seed8, with(&generated, "road.left.seed", "8")).unwrap();
    let r = jounce(&["simulate", "--config", seed8.to_str().unwrap(), "--t-end", "3", "-o", other.to_str().unwrap()]);
    assert!(r.status.success());
    assert_ne!(std::fs::read(&other).unwrap(), a);
}

/// A run past the end of a sampled road, a bad road file and a bad class are refused
/// (exit 2) with the file, the line and the reason, and no output file.
#[test]
fn bad_roads_are_refused() {
    let generated =
        edit(&example_config(), "left = {", "left = { type = \"iso8608\", class = \"C\", length = 200.0, seed = 7 }");
    let (dir, cfg, out) = config(&generated);
    let o = jounce(&["simulate", "--config", cfg.to_str().unwrap(), "--t-end", "20", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("runs from station 0 m to 200 m, but the run reaches 333.333 m")
            && stderr(&o).contains("at most 12"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    std::fs::write(dir.path().join("road.csv"), "station [m],left [m]\n0,0\n5,0.01\n5,0.02\n").unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, edit(&generated, "left = {", "left = { type = \"file\", path = \"road.csv\" }")).unwrap();
    let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "0.1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("road.left.path") && e.contains("road.csv:4: station [m] = 5") && e.contains("does not increase"),
        "{e}"
    );
    std::fs::write(&bad, with(&generated, "road.left.class", "\"K\"")).unwrap();
    let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "0.1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("road.left.class") && stderr(&o).contains("A, B, C"), "{}", stderr(&o));
    // Roads the car does not run on: a road file that starts ahead of the front wheel or
    // ends behind it (its "at most" time would be negative), and a bump the car never
    // reaches (at 1000 m, 16.7 m/s for 1 s) or has passed (behind the rear wheel at
    // -2.6 m). Each is refused (exit 2), saying what the car covers.
    let with_left = |left: &str| edit(&generated, "left = {", &format!("left = {left}"));
    std::fs::write(dir.path().join("ahead.csv"), "station [m],left [m]\n5,0\n500,0.01\n").unwrap();
    std::fs::write(dir.path().join("behind.csv"), "station [m],left [m]\n-100,0\n-50,0.01\n").unwrap();
    for (left, want) in [
        ("{ type = \"file\", path = \"ahead.csv\" }", "starts at 0.000 m: the car would run on a level road"),
        ("{ type = \"file\", path = \"behind.csv\" }", "starts at 0.000 m, past its end"),
        ("{ type = \"bump\", height = 0.05, length = 1.0, start = 1000.0 }", "no contact meets the uneven part"),
        ("{ type = \"bump\", height = 0.05, length = 1.0, start = -50.0 }", "is uneven from -50 to -49 m"),
    ] {
        std::fs::write(&bad, with_left(left)).unwrap();
        let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "1", "-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{left}: {}", stderr(&o));
        assert!(stderr(&o).contains(want) && !stderr(&o).contains("at most -"), "{left}: {}", stderr(&o));
        assert!(!out.exists());
    }
    // Messages in the config's words, not Rust's debug text: both `class` and `gd_n0`
    // (was `Some("C") and gd_n0 = Some(0.001)`), a second track on the bicycle (was
    // `Iso8608 { class: ... }`), `jounce road` on a sine (was `Sine { amplitude: ... }`).
    std::fs::write(&bad, with(&generated, "road.left.gd_n0", "0.001")).unwrap();
    let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "0.1"]);
    assert!(stderr(&o).contains("road.left.class = class = \"C\" and gd_n0 = 0.001"), "{}", stderr(&o));
    std::fs::write(&bad, with(&generated, "road.right", "{ type = \"flat\" }")).unwrap();
    let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "0.1"]);
    let e = stderr(&o);
    assert!(e.contains("road.right = { type = \"flat\" }: differs from road.left") && !e.contains("Flat"), "{e}");
    let o = jounce(&["road", "-o", out.to_str().unwrap()]);
    assert!(stderr(&o).contains("not a sampled road (it is sine)"), "{}", stderr(&o));
    // The same bump reached within the run is a run.
    std::fs::write(&bad, with_left("{ type = \"bump\", height = 0.05, length = 1.0, start = 10.0 }")).unwrap();
    let o = jounce(&["simulate", "--config", bad.to_str().unwrap(), "--t-end", "1", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `jounce ride` prints comfort, road holding and working space; `--json` parses, with
/// a seat per `--seat`; a seat the model cannot carry or a bad `--skip` exit 2.
#[test]
fn ride_prints_the_metrics() {
    let o = jounce(&["ride", "--model", "full", "--t-end", "3", "--seat", "driver=0.5,0.35"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("driver") && out.contains("rear_right") && out.contains("strut_compression [m]"), "{out}");
    let o = jounce(&["ride", "--t-end", "3", "--json", "--seat", "front=1.0,0", "--seat", "back=-1.2,0"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let seats = v["seats"].as_array().unwrap();
    assert_eq!(seats.len(), 2);
    assert!(seats.iter().all(|s| s["wk_rms"].as_f64().is_some_and(|a| a > 0.0 && a < 20.0)), "{v}");
    assert_eq!(v["tires"].as_array().unwrap().len(), 2, "the bicycle's two (lumped) tires");
    for args in [&["ride", "--seat", "a=0,0.3"][..], &["ride", "--skip", "9"], &["ride", "--seat", "nonsense"]] {
        let o = jounce(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    }
}

/// On an ISO 8608 road `jounce ride` also prints the frequency-domain prediction: for
/// quadratic dampers (undamped when linearised at rest) through the equivalent
/// linearisation, said so; for controlled dampers no number: `frequency_domain` is null
/// and `frequency_domain_note` says why.
#[test]
fn ride_predicts_in_the_frequency_domain_on_an_iso_road() {
    let text =
        edit(&example_config(), "left = {", "left = { type = \"iso8608\", class = \"C\", length = 300.0, seed = 3 }");
    let (_dir, cfg, _) = config(&text);
    let o = jounce(&["ride", "--config", cfg.to_str().unwrap(), "--t-end", "10", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fd = &v["frequency_domain"];
    assert!(fd["method"].as_str().unwrap().contains("equivalent linearisation"), "{v}");
    assert!(fd["iterations"].as_u64().is_some_and(|i| i > 1), "the quadratic dampers iterate: {v}");
    // A damped prediction: of the order of the run's, not an undamped resonance's.
    let (p, t) = (fd["seats"][0]["wk_rms"].as_f64().unwrap(), v["seats"][0]["wk_rms"].as_f64().unwrap());
    assert!((p / t - 1.0).abs() < 0.3, "{p} against {t}");
    let o = jounce(&["ride", "--config", cfg.to_str().unwrap(), "--t-end", "10"]);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(table.contains("equivalently linearised") && table.contains("seat  cg "), "{table}");
    // Linear dampers: a prediction, numbers and no note.
    let linear = ["front", "rear"]
        .iter()
        .fold(text.clone(), |t, axle| with(&t, &format!("{axle}.damper"), "{ type = \"linear\", c = 1500.0 }"));
    std::fs::write(&cfg, &linear).unwrap();
    let o = jounce(&["ride", "--config", cfg.to_str().unwrap(), "--t-end", "10", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["frequency_domain"]["seats"][0]["wk_rms"].as_f64().is_some_and(|a| a > 0.0), "{v}");
    assert!(v.get("frequency_domain_note").is_none(), "{v}");
    // Skyhook: controlled, no prediction.
    let skyhook = "{ type = \"skyhook\", law = \"linear\", rule = \"continuous\", c_min = 300.0, c_max = 3500.0, \
                   c_sky = 2500.0, sample_hz = 500.0, bandwidth_hz = 40.0 }";
    let sky = ["front", "rear"].iter().fold(text.clone(), |t, axle| with(&t, &format!("{axle}.damper"), skyhook));
    std::fs::write(&cfg, &sky).unwrap();
    let o = jounce(&["ride", "--config", cfg.to_str().unwrap(), "--t-end", "10", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["frequency_domain"].is_null(), "{v}");
    assert!(v["frequency_domain_note"].as_str().unwrap().contains("controlled"), "{v}");
    std::fs::write(&cfg, &text).unwrap();
    // The plots.
    let plots = tempfile::tempdir().unwrap();
    let o = jounce(&[
        "ride",
        "--config",
        cfg.to_str().unwrap(),
        "--t-end",
        "10",
        "--plot-dir",
        plots.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["road_psd", "weightings", "seat_psd"] {
        for ext in ["svg", "png"] {
            let p = plots.path().join(format!("{f}.{ext}"));
            assert!(std::fs::metadata(&p).is_ok_and(|m| m.len() > 1000), "{}", p.display());
        }
    }
    // Not on the sine road (no PSD).
    let o = jounce(&["ride", "--t-end", "3", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v.get("frequency_domain").is_none(), "{v}");
}

/// Tire enveloping: through a 0.3-m footprint the short waves of a class-C road are
/// filtered, so the tires' dynamic load falls (the road's long waves, which the body
/// feels, hardly change).
#[test]
fn a_footprint_filters_short_waves() {
    let ratio = |footprint: &str| {
        let road = format!("left = {{ type = \"iso8608\", class = \"C\", length = 300.0, seed = 3{footprint} }}");
        let (_dir, cfg, _) = config(&edit(&example_config(), "left = {", &road));
        let o = jounce(&["ride", "--config", cfg.to_str().unwrap(), "--t-end", "10", "--json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (v["tires"][0]["tire_dynamic"].as_f64().unwrap(), v["seats"][0]["wk_rms"].as_f64().unwrap())
    };
    let (point, enveloped) = (ratio(""), ratio(", footprint = 0.3"));
    assert!(enveloped.0 < 0.95 * point.0, "{point:?} vs {enveloped:?}");
    assert!((enveloped.1 / point.1 - 1.0).abs() < 0.1, "{point:?} vs {enveloped:?}");
}

/// The HTML report gets a ride section on a road made for it, and none on the sine.
#[test]
fn the_report_has_a_ride_section_on_a_random_road() {
    let text =
        edit(&example_config(), "left = {", "left = { type = \"iso8608\", class = \"C\", length = 300.0, seed = 3 }");
    let (dir, cfg, _) = config(&text);
    let out = dir.path().join("report.html");
    let o = jounce(&[
        "report",
        "--config",
        cfg.to_str().unwrap(),
        "--t-end",
        "4",
        "--no-validation",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&out).unwrap();
    assert!(html.contains("<h2 id=\"ride\">Ride</h2>") && html.contains("tire.front"), "no ride section");
    let o = jounce(&["report", "--t-end", "2", "--no-validation", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!std::fs::read_to_string(&out).unwrap().contains("id=\"ride\""));
}

/// The reference car with a load case `laden` (300 kg in the boot, 0.44 m behind the
/// rear axle) and `on_stop` (900 kg there: the rear struts settle 72 mm deep, on their
/// jounce stops, 60 mm beyond the design position).
fn with_load_cases() -> String {
    format!(
        "{}\n[[load_case]]\nname = \"laden\"\npayload = [{{ mass = 300.0, x = -2.0 }}]\n\n[[load_case]]\nname = \
         \"on_stop\"\npayload = [{{ mass = 900.0, x = -2.4 }}]\n",
        example_config()
    )
}

/// Every command that runs a case takes `--load-case`: a known name runs (the output is
/// the laden car's, not the design load's), an unknown one is refused with exit 2
/// listing the known names, and no file is left.
#[test]
fn every_case_command_takes_a_load_case() {
    let (dir, cfg, _) = config(&with_load_cases());
    let cfg = cfg.to_str().unwrap();
    let out = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let (csv, html, figs) = (out("run.csv"), out("report.html"), out("figs"));
    std::fs::create_dir(&figs).unwrap();
    let commands: Vec<Vec<&str>> = vec![
        vec!["simulate", "--t-end", "0.5", "-o", &csv],
        vec!["ride", "--t-end", "3", "--skip", "1"],
        vec!["info"],
        vec!["channels"],
        vec!["modes"],
        vec!["frf", "--points", "5", "--allow-undamped"],
        vec!["validate", "--out-dir", &figs],
        vec!["plot", "--fig", "3", "--t-end", "0.5", "--out-dir", &figs],
        vec!["report", "--t-end", "0.5", "-o", &html],
    ];
    for args in &commands {
        let bad = [&args[..], &["--config", cfg, "--load-case", "boot"]].concat();
        let o = jounce(&bad);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("--load-case = boot") && err.contains("design, laden, on_stop"), "{args:?}: {err}");
        assert!(!err.contains("panicked"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2, "{args:?}: no output beside car.toml and figs/");
        assert_eq!(std::fs::read_dir(&figs).unwrap().count(), 0, "{args:?}: nothing in figs/");
    }
    for args in &commands {
        let good = [&args[..], &["--config", cfg, "--load-case", "laden"]].concat();
        let o = jounce(&good);
        // Every check of validate passes for the laden car too.
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    }
    for model in [["--model", "full"], ["--model", "quarter"]] {
        let o = jounce(
            &[
                &["validate", "--out-dir", &figs, "--config", cfg, "--load-case", "laden"],
                &model[..],
                &["--corner", "rear"][..(if model[1] == "quarter" { 2 } else { 0 })],
            ]
            .concat(),
        );
        assert_eq!(o.status.code(), Some(0), "{model:?}: {}{}", String::from_utf8_lossy(&o.stdout), stderr(&o));
    }
    // The laden car's info has the load case's statics; the design load's has none.
    let laden = String::from_utf8(jounce(&["info", "--config", cfg, "--load-case", "laden"]).stdout).unwrap();
    assert!(laden.contains("load case `laden` (+300 kg)"), "{laden}");
    let design = String::from_utf8(jounce(&["info", "--config", cfg]).stdout).unwrap();
    assert!(!design.contains("load case"), "{design}");
    // A load case that rests on a bump stop runs, and says so.
    let o = jounce(&["simulate", "--t-end", "0.2", "--config", cfg, "--load-case", "on_stop", "-o", &csv]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning: the car rests on `bumper_jounce.rear`"), "{}", stderr(&o));
}

#[test]
fn a_load_case_that_lifts_a_wheel_or_leaves_the_body_is_refused() {
    for (payload, needles) in [
        ("{ mass = 3000.0, x = -2.46 }", vec!["load_case[0].payload", "tire of corner front", "lifts off"]),
        ("{ mass = 80.0, x = -2.7 }", vec!["load_case[0].payload[0].x", "-2.7", "outside the body"]),
        ("{ mass = -80.0, x = 0.0 }", vec!["load_case[0].payload[0].mass", "-80"]),
    ] {
        let text = format!("{}\n[[load_case]]\nname = \"bad\"\npayload = [{payload}]\n", example_config());
        let (dir, cfg, out) = config(&text);
        let o =
            jounce(&["simulate", "--config", cfg.to_str().unwrap(), "--load-case", "bad", "-o", out.to_str().unwrap()]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{payload}: {err}");
        for n in needles {
            assert!(err.contains(n), "{payload}: `{n}` not in {err}");
        }
        only_file_is(dir.path(), "car.toml");
    }
}

/// A seat of the car config (`[[seat]]`, an occupant on its cushion) is a body of the
/// model: `ride` reports it first, with its SEAT value (the table in %, JSON as a ratio),
/// beside the `--seat` points, which have none; `--exposure-h` adds the health guidance.
/// A `--seat` of the config seat's name, a bad exposure and a bad seat are refused
/// naming the key, exit 2.
#[test]
fn ride_reports_a_config_seat_and_its_health_guidance() {
    let seat = "\n[[seat]]\nname = \"driver_seat\"\nx = 0.5\nmass = 15.0\nstiffness = 45000.0\ndamping = 600.0\n\
                occupant = { mass = 45.0 }\n";
    let text =
        edit(&example_config(), "left = {", "left = { type = \"iso8608\", class = \"C\", length = 300.0, seed = 3 }");
    let (_dir, cfg, _) = config(&format!("{text}{seat}"));
    let cfg = cfg.to_str().unwrap();
    let o = jounce(&["ride", "--config", cfg, "--t-end", "10", "--seat", "floor=0.5,0", "--exposure-h", "8", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["seats"][0]["name"], "driver_seat", "{v}");
    assert_eq!(v["seats"][0]["on_cushion"], true, "{v}");
    let sv = v["seats"][0]["seat_value"].as_f64().unwrap();
    let ratio = v["seats"][0]["wk_rms"].as_f64().unwrap() / v["seats"][1]["wk_rms"].as_f64().unwrap();
    assert!((sv - ratio).abs() < 1e-12 && sv > 0.0, "SEAT is seat over floor: {sv} {ratio}");
    assert!(v["seats"][1]["seat_value"].is_null(), "{v}");
    let h = &v["health"][0];
    assert_eq!(h["rms_zone"], serde_json::json!([0.45, 0.9]), "{v}");
    // VDV carried to 8 h from the 9-s window (t = 1 … 10 s, 1-ms samples).
    let vdv = v["seats"][0]["vdv"].as_f64().unwrap();
    let expected = vdv * (8.0 * 3600.0 / 9.0f64).powf(0.25);
    assert!((h["daily_vdv"].as_f64().unwrap() / expected - 1.0).abs() < 1e-3, "{h}");
    let o = jounce(&["ride", "--config", cfg, "--t-end", "10", "--exposure-h", "8"]);
    let table = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(table.contains("seat_value [-]") && table.contains("health guidance (ISO 2631-1 Annex B)"), "{table}");
    for (args, needle) in [
        (&["--seat", "driver_seat=0.5,0"][..], "[[seat]] of that name"),
        (&["--exposure-h", "-1"], "--exposure-h"),
        (&["--exposure-h", "30"], "--exposure-h"),
    ] {
        let mut all = vec!["ride", "--config", cfg, "--t-end", "3"];
        all.extend_from_slice(args);
        let o = jounce(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
    for (bad, key) in
        [("mass = 15.0", "seat[0].mass"), ("stiffness = 45000.0", "seat[0].stiffness"), ("x = 0.5", "seat[0].x")]
    {
        let field =
            format!("{} = {}", bad.split(" =").next().unwrap(), if key.ends_with('x') { "9.0" } else { "-1.0" });
        let broken = replaced(seat, &[(bad, &field)]);
        let (_d, c, _) = config(&format!("{text}{broken}"));
        let o = jounce(&["ride", "--config", c.to_str().unwrap(), "--t-end", "3"]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
        assert!(stderr(&o).contains(key), "{key}: {}", stderr(&o));
    }
}

/// An ISO 8608 surface under the full car (a track and its coherent parallel one) written
/// by `jounce road` as an OpenCRG file and read back as two `crg` tracks gives the same
/// run, bit for bit (KDBI keeps the heights' bits; the tracks are the long sections at
/// v = ±half the track width). Negative control: the tracks swapped is another run.
#[test]
fn a_road_written_as_opencrg_reproduces_the_full_cars_run_bitwise() {
    let generated = edit(
        &example_config(),
        "left = {",
        "left = { type = \"iso8608\", class = \"C\", length = 200.0, seed = 7 }\nright = { type = \"iso8608_parallel\" }",
    );
    let (dir, cfg, out) = config(&generated);
    let road = dir.path().join("surface.crg");
    let o = jounce(&["road", "--model", "full", "--config", cfg.to_str().unwrap(), "-o", road.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&std::fs::read(&road).unwrap()).into_owned();
    assert!(text.starts_with("$CT") && text.contains("#:KDBI"), "an OpenCRG header");
    let half = 0.5 * 1.539; // the example config's track_front [m]
    let crg = |l: f64, r: f64| {
        format!("left = {{ type = \"crg\", path = \"surface.crg\", v = {l} }}\nright = {{ type = \"crg\", path = \"surface.crg\", v = {r} }}")
    };
    let run = |name: &str, text: &str| {
        let c = dir.path().join(format!("{name}.toml"));
        std::fs::write(&c, text).unwrap();
        let o = dir.path().join(format!("{name}.csv"));
        let r = jounce(&[
            "simulate",
            "--model",
            "full",
            "--config",
            c.to_str().unwrap(),
            "--t-end",
            "3",
            "-o",
            o.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
        std::fs::read(o).unwrap()
    };
    let generated_run = run("generated", &generated);
    let read_back = run("crg", &edit(&edit(&generated, "right = {", ""), "left = {", &crg(half, -half)));
    assert!(generated_run.len() > 1000 && generated_run == read_back, "the runs differ");
    let swapped = run("swapped", &edit(&edit(&generated, "right = {", ""), "left = {", &crg(-half, half)));
    assert_ne!(swapped, generated_run);
    let _ = out;
}
