//! Studies end to end through the library: the factors reach the car, the table does not
//! depend on threads, batches, shards or interruptions, bad study files are refused
//! before anything runs, and designs the car cannot take are rows with their reason.

use jounce_testkit::edit::replaced;
use std::path::Path;

use jounce_study::{Results, RunOptions, Shard, Study, StudyError};

/// The reference bicycle for 2 s (the metrics from 0.5 s): short enough that a grid of
/// designs stays a unit test (docs/performance.md has what a design costs).
const CASE: &str = r#"
outputs = ["wk_rms.driver", "tire_dynamic.max", "strut_rms.front", "peak.body.z"]

[case]
model = "bicycle"
t_end = 2.0
skip = 0.5

[[seats]]
name = "driver"
x = 0.5
"#;

fn study(rest: &str) -> Study {
    try_study(rest).unwrap_or_else(|e| panic!("{e}"))
}

fn try_study(rest: &str) -> Result<Study, StudyError> {
    Study::from_toml(&format!("{CASE}\n{rest}"), "test.toml", Path::new("."))
}

const LHS4: &str = r#"
[[factors]]
key = "front.damper.c"
range = [1000.0, 6000.0]
[[factors]]
key = "rear.damper.c"
range = [1000.0, 6000.0]
scale = "log"
[[factors]]
key = "body.mass"
range = [1100.0, 1500.0]
[[factors]]
key = "front.spring.stiffness"
range = [20000.0, 40000.0]
[sampling]
type = "lhs"
n = 12
seed = 3
"#;

fn run(s: &Study, dir: &Path, name: &str, threads: usize, shard: Shard, batch: usize) -> (Vec<u8>, Vec<u8>) {
    let (csv, pq) = (dir.join(format!("{name}.csv")), dir.join(format!("{name}.parquet")));
    let opts = RunOptions { threads, shard, batch, progress: &|_, _| {}, stop: None, allow_large: false };
    s.run(&csv, &pq, &opts).unwrap_or_else(|e| panic!("{e}"));
    (std::fs::read(csv).unwrap(), std::fs::read(pq).unwrap())
}

/// A grid is every combination, the last factor fastest; each row's outputs are those
/// of the same car built by hand (the preset with the two dampers set) and run by
/// hand, bit for bit; and the factors matter (rows differ).
#[test]
fn a_grids_rows_are_the_cars_it_names() {
    let s = study(
        r#"
[[factors]]
key = "front.damper.c"
values = [1500.0, 4000.0]
[[factors]]
key = "rear.damper.c"
range = [1000.0, 3000.0]
levels = 3
[sampling]
type = "grid"
"#,
    );
    let want: Vec<Vec<f64>> =
        [1500.0, 4000.0].iter().flat_map(|&f| [1000.0, 2000.0, 3000.0].map(|r| vec![f, r])).collect();
    assert_eq!(s.points, want);
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), "grid", 2, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("grid.csv"), None).unwrap();
    assert_eq!(t.rows.len(), 6);
    for r in &t.rows {
        let mut spec = jounce_vehicles::reference_case();
        spec.front.damper = jounce_vehicles::spec::DamperSpec::Quadratic { c: r.factors[0] };
        spec.rear.damper = jounce_vehicles::spec::DamperSpec::Quadratic { c: r.factors[1] };
        let model = jounce_vehicles::build(&spec, jounce_vehicles::Layout::Bicycle).unwrap();
        let trace = jounce_solvers::Trace::record(&model, &mut jounce_solvers::Rk4::new(1e-3), 2.0).unwrap();
        let seat = jounce_ride::Seat::floor("driver", 0.5, 0.0);
        let m = jounce_ride::ride_metrics(&model, &trace, &[seat], 0.5).unwrap();
        let tire = m.tires.iter().map(|t| t.tire_dynamic).fold(f64::NEG_INFINITY, f64::max);
        let first = trace.rows.partition_point(|row| row[0] < 0.5);
        let z = model.channel_index("body.z").unwrap();
        let peak = trace.rows[first..].iter().fold(0.0f64, |a, row| a.max(row[z].abs()));
        let got = r.outcome.as_ref().unwrap();
        assert_eq!(got, &vec![m.seats[0].wk_rms, tire, m.struts[0].strut_rms, peak], "design {}", r.design);
        assert_eq!(m.struts[0].name, "front");
    }
    let comfort: Vec<f64> = t.rows.iter().map(|r| r.outcome.as_ref().unwrap()[0]).collect();
    assert!(comfort.windows(2).all(|w| w[0] != w[1]), "{comfort:?}");
}

/// The same bytes (CSV and Parquet) with 1, 2 or 3 threads and any batch size.
#[test]
fn threads_and_batches_do_not_change_the_bytes() {
    let s = study(LHS4);
    let dir = tempfile::tempdir().unwrap();
    let one = run(&s, dir.path(), "t1", 1, Shard::ALL, 16);
    assert_eq!(run(&s, dir.path(), "t2", 2, Shard::ALL, 5), one);
    assert_eq!(run(&s, dir.path(), "t3", 3, Shard::ALL, 1), one);
    // A Latin hypercube: each factor's 12 strata hold one design each.
    for (j, f) in s.factors.iter().enumerate() {
        let ([lo, hi], scale) = f.range.unwrap();
        let mut strata: Vec<usize> = s
            .points
            .iter()
            .map(|p| {
                let u = match scale {
                    jounce_study::spec::Scale::Linear => (p[j] - lo) / (hi - lo),
                    jounce_study::spec::Scale::Log => (p[j] / lo).ln() / (hi / lo).ln(),
                };
                (u * 12.0) as usize
            })
            .collect();
        strata.sort();
        assert_eq!(strata, (0..12).collect::<Vec<_>>(), "{}", f.key);
    }
}

/// Three shards merged are the single run, byte for byte; a shard's file holds only
/// its own designs; a merge with a shard missing, or a shard twice, is refused.
#[test]
fn shards_merge_into_the_single_run() {
    let s = study(LHS4);
    let dir = tempfile::tempdir().unwrap();
    let single = run(&s, dir.path(), "all", 2, Shard::ALL, 4);
    let mut paths = vec![];
    for k in 1..=3 {
        run(&s, dir.path(), &format!("s{k}"), 1, Shard { index: k, count: 3 }, 2);
        let p = dir.path().join(format!("s{k}.csv"));
        let t = s.read_results(&p, Some(Shard { index: k, count: 3 })).unwrap();
        assert_eq!(t.rows.iter().map(|r| r.design).collect::<Vec<_>>(), (k - 1..12).step_by(3).collect::<Vec<_>>());
        paths.push(p);
    }
    let refs: Vec<&Path> = paths.iter().map(|p| p.as_path()).collect();
    let merged = s.merge(&refs).unwrap();
    assert_eq!(merged.to_csv(), single.0);
    assert_eq!(merged.to_parquet(Path::new("m")).unwrap(), single.1);
    let e = s.merge(&refs[..2]).unwrap_err().to_string();
    assert!(e.contains("4 of 12 designs are in no shard"), "{e}");
    let e = s.merge(&[refs[0], refs[1], refs[2], refs[0]]).unwrap_err().to_string();
    assert!(e.contains("also in another shard"), "{e}");
}

/// A killed run's journal: its whole records are taken in, a torn last record is
/// dropped (that design runs again) and cut off before the next append; where a design
/// is in both the table and the journal (killed between the table's write and the
/// journal's removal) the table's row stands. Every path ends with the uninterrupted
/// table's bytes and no journal.
#[test]
fn a_journal_with_a_torn_record_resumes_to_the_uninterrupted_table() {
    use jounce_study::results::journal_path;
    let s = study(LHS4);
    let dir = tempfile::tempdir().unwrap();
    let full = run(&s, dir.path(), "full", 2, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("full.csv"), None).unwrap();
    let ident = |p: &Path| jounce_study::identity::identity_path(p);
    let opts =
        RunOptions { threads: 2, shard: Shard::ALL, batch: 4, progress: &|_, _| {}, stop: None, allow_large: false };
    let text = String::from_utf8(full.0.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // No table; a journal of the header, rows 0-4 and half of row 5.
    let p = dir.path().join("torn.csv");
    std::fs::copy(ident(&dir.path().join("full.csv")), ident(&p)).unwrap();
    let torn = format!("{}\n{}", lines[..6].join("\n"), &lines[6][..lines[6].len() / 2]);
    std::fs::write(journal_path(&p), &torn).unwrap();
    let read = s.read_results(&p, None).unwrap();
    assert_eq!(read.rows, t.rows[..5].to_vec(), "the whole records, not the torn one");
    let sum = s.run(&p, &dir.path().join("torn.parquet"), &opts).unwrap();
    assert_eq!((sum.skipped, sum.ran), (5, 7));
    assert_eq!(std::fs::read(&p).unwrap(), full.0);
    assert_eq!(std::fs::read(dir.path().join("torn.parquet")).unwrap(), full.1);
    assert!(!journal_path(&p).exists());
    // A table of rows 0-7 and a journal of rows 4-9 (the journal outlived the write).
    let q = dir.path().join("both.csv");
    std::fs::copy(ident(&dir.path().join("full.csv")), ident(&q)).unwrap();
    std::fs::write(&q, Results { rows: t.rows[..8].to_vec(), ..t.clone() }.to_csv()).unwrap();
    std::fs::write(journal_path(&q), format!("{}\n{}\n", lines[0], lines[5..11].join("\n"))).unwrap();
    assert_eq!(s.read_results(&q, None).unwrap().rows, t.rows[..10].to_vec());
    let sum = s.run(&q, &dir.path().join("both.parquet"), &opts).unwrap();
    assert_eq!((sum.skipped, sum.ran), (10, 2));
    assert_eq!(std::fs::read(&q).unwrap(), full.0);
    // A design twice in one journal is not a journal of one run.
    std::fs::write(journal_path(&q), format!("{}\n{}\n{}\n", lines[0], lines[1], lines[1])).unwrap();
    std::fs::remove_file(&q).unwrap();
    let e = s.read_results(&q, None).unwrap_err().to_string();
    assert!(e.contains("both.csv.journal") && e.contains("design 0 is in it twice"), "{e}");
}

/// A rerun skips what the file holds and ends with the uninterrupted table; a file of
/// another study (other values at a design, other columns) is refused, not overwritten.
#[test]
fn a_rerun_resumes_and_refuses_another_studys_file() {
    let s = study(LHS4);
    let dir = tempfile::tempdir().unwrap();
    let full = run(&s, dir.path(), "full", 2, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("full.csv"), None).unwrap();
    // As a killed run leaves it: the first batches' rows only.
    let partial = Results { rows: t.rows[..5].to_vec(), ..t.clone() };
    let p = dir.path().join("part.csv");
    std::fs::write(&p, partial.to_csv()).unwrap();
    let ident = |p: &Path| jounce_study::identity::identity_path(p);
    std::fs::copy(ident(&dir.path().join("full.csv")), ident(&p)).unwrap();
    let opts =
        RunOptions { threads: 2, shard: Shard::ALL, batch: 4, progress: &|_, _| {}, stop: None, allow_large: false };
    let sum = s.run(&p, &dir.path().join("part.parquet"), &opts).unwrap();
    assert_eq!((sum.total, sum.skipped, sum.ran, sum.failed), (12, 5, 7, 0));
    assert_eq!(std::fs::read(&p).unwrap(), full.0);
    assert_eq!(std::fs::read(dir.path().join("part.parquet")).unwrap(), full.1);
    // Another study's values at design 3.
    let mut other = partial.clone();
    other.rows[3].factors[0] += 1.0;
    std::fs::write(&p, other.to_csv()).unwrap();
    let e = s.run(&p, &dir.path().join("x.parquet"), &opts).unwrap_err().to_string();
    assert!(e.contains("design 3 has factor values"), "{e}");
    assert_eq!(std::fs::read(&p).unwrap(), other.to_csv(), "the file is left as it was");
    // Another study's columns.
    std::fs::write(&p, "design,a,error\n0,1,\n").unwrap();
    let e = s.run(&p, &dir.path().join("x.parquet"), &opts).unwrap_err().to_string();
    assert!(e.contains("its columns are not this study's"), "{e}");
}

/// A design the car cannot take is a row with the config's reason; one whose solver
/// fails (RK4 past its stability bound on a stiff tire) a row with the solver's; the
/// others run.
#[test]
fn designs_that_cannot_run_are_rows_with_their_reason() {
    let s = study(
        r#"
[[factors]]
key = "body.mass"
values = [1276.0, -5.0]
[[factors]]
key = "front.tire.stiffness"
values = [228000.0, 2.0e9]
[sampling]
type = "grid"
"#,
    );
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), "bad", 2, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("bad.csv"), None).unwrap();
    let e: Vec<String> = t.rows.iter().map(|r| r.outcome.clone().err().unwrap_or_default()).collect();
    assert_eq!(e[0], "", "the reference car runs");
    // A 2e9 N/m tire puts a mode beyond RK4's bound at 1 ms: refused before it runs, with
    // the stable step (it blew up mid-run before the case's guards were every run's).
    assert!(e[1].contains("beyond its stability bound") && e[1].contains("3.5502e-4 s"), "{}", e[1]);
    for k in [2, 3] {
        assert!(e[k].contains("body.mass") && e[k].contains("-5"), "{}", e[k]);
    }
    let csv = String::from_utf8(std::fs::read(dir.path().join("bad.csv")).unwrap()).unwrap();
    assert_eq!(csv.lines().count(), 5, "{csv}");
    // Each is a property of the design (an optimiser penalises it), with the row's text.
    for (k, text) in e.iter().enumerate().skip(1) {
        let f = jounce_study::run::evaluate(&s, &s.points[k], false, None).unwrap_err();
        assert_eq!((f.kind(), f.to_string()), ("infeasible", text.clone()));
    }
}

/// The Parquet table reads back (with the parquet crate's own reader) to the CSV's
/// values, bit for bit, with nulls where a design failed.
#[test]
fn the_parquet_table_reads_back() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let s = study(
        r#"
[[factors]]
key = "body.mass"
values = [1276.0, -5.0, 1400.0]
[sampling]
type = "grid"
"#,
    );
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), "pq", 1, Shard::ALL, 2);
    let t = s.read_results(&dir.path().join("pq.csv"), None).unwrap();
    let r = SerializedFileReader::new(std::fs::File::open(dir.path().join("pq.parquet")).unwrap()).unwrap();
    let names: Vec<String> =
        r.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    assert_eq!(names, t.header());
    let rows: Vec<parquet::record::Row> = r.get_row_iter(None).unwrap().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 3);
    for (row, want) in rows.iter().zip(&t.rows) {
        let f: Vec<&Field> = row.get_column_iter().map(|(_, f)| f).collect();
        assert_eq!(f[0], &Field::Long(want.design as i64));
        assert_eq!(f[1], &Field::Double(want.factors[0]));
        match &want.outcome {
            Ok(v) => {
                for (k, x) in v.iter().enumerate() {
                    assert_eq!(f[2 + k], &Field::Double(*x));
                }
                assert_eq!(f[f.len() - 1], &Field::Null);
            }
            Err(e) => {
                assert!(f[2..f.len() - 1].iter().all(|x| **x == Field::Null));
                assert_eq!(f[f.len() - 1], &Field::Str(e.clone()));
            }
        }
    }
}

/// Study files that are wrong are refused before anything runs, naming the key.
#[test]
fn bad_study_files_are_refused_naming_the_key() {
    let grid = "[sampling]\ntype = \"grid\"\n";
    let cases: [(String, &str); 11] = [
        (format!("[[factors]]\nkey = \"front.damper.cc\"\nvalues = [1.0]\n{grid}"), "front.damper.cc"),
        (format!("[[factors]]\nkey = \"front.damper.c\"\nrange = [3000.0, 3000.0]\nlevels = 2\n{grid}"), "factors[0].range = [3000, 3000]: an empty range"),
        ("[[factors]]\nkey = \"front.damper.c\"\nrange = [1.0, 2.0]\n[sampling]\ntype = \"lhs\"\nn = 0\n".into(), "sampling.n = 0"),
        (format!("[[factors]]\nkey = \"front.damper.c\"\nrange = [1.0, 2.0]\n{grid}"), "factors[0].levels"),
        (format!("[[factors]]\nkey = \"front.damper.c\"\nvalues = []\n{grid}"), "factors[0].values = []"),
        (format!("[[factors]]\nkey = \"front.damper\"\nvalues = [1.0]\n{grid}"), "front.damper"),
        (format!("[[factors]]\nkey = \"front.damper.c\"\nvalues = [1.0]\nstep = 2\n{grid}"), "unknown field `step`"),
        ("[[factors]]\nkey = \"front.damper.c\"\nrange = [-1.0, 2.0]\nscale = \"log\"\n[sampling]\ntype = \"sobol\"\nn = 4\n".into(), "log scale"),
        (grid.into(), "missing field `factors`"),
        // `[design]` is a car's design position; a study's sampling is `[sampling]`, and
        // the old name is refused pointing to it (the negative control: none at all).
        (
            "[[factors]]\nkey = \"front.damper.c\"\nvalues = [1.0]\n[design]\ntype = \"grid\"\n".into(),
            "design = [design]: a study's sampling is `[sampling]`",
        ),
        ("[[factors]]\nkey = \"front.damper.c\"\nvalues = [1.0]\n".into(), "sampling: missing"),
    ];
    for (text, want) in cases {
        let e = try_study(&text).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
    let e = Study::from_toml(&format!("factors = []\n{CASE}\n{grid}"), "t", Path::new(".")).unwrap_err();
    assert!(e.to_string().contains("at least one factor"), "{e}");
    // Outputs and seats are checked against the car.
    let f = "[[factors]]\nkey = \"front.damper.c\"\nvalues = [1.0]\n[sampling]\ntype = \"grid\"\n";
    let text = replaced(&format!("{CASE}\n{f}"), &[("\"peak.body.z\"", "\"peak.body.zz\"")]);
    let e = Study::from_toml(&text, "t", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("outputs[3] = peak.body.zz: no channel"), "{e}");
    let text = replaced(&format!("{CASE}\n{f}"), &[("wk_rms.driver", "wk_rms.rear")]);
    let e = Study::from_toml(&text, "t", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("no seat `rear`"), "{e}");
    let text = replaced(&format!("{CASE}\n{f}"), &[("strut_rms.front", "strut_rms.front_left")]);
    let e = Study::from_toml(&text, "t", Path::new(".")).unwrap_err().to_string();
    assert!(e.contains("no corner `front_left` in this model (has: front, rear, or max)"), "{e}");
    // A valid one passes (the control of the above).
    assert!(try_study(f).is_ok());
}

/// A factor can be one element of an array: a stepped damper's zone coefficient or hole
/// edge (`front.damper.c.1`, `front.damper.holes.0`). The element reaches the car; an
/// index past the array or a word where an index goes is refused naming the key.
#[test]
fn an_array_element_is_a_factor() {
    let dir = tempfile::tempdir().unwrap();
    let base = jounce_testkit::edit::with(
        jounce_vehicles::PRESETS[0].1,
        "front.damper",
        "{ type = \"position_stepped\", law = \"quadratic\", holes = [-0.008, 0.002, 0.009], c = [4500.0, 3000.0, 2200.0, 1800.0] }",
    );
    std::fs::write(dir.path().join("stepped.toml"), base).unwrap();
    let factors = |key: &str| {
        format!(
            "base = \"stepped.toml\"\n{CASE}\n[[factors]]\nkey = \"{key}\"\nvalues = [2000.0, 3500.0]\n\
             [[factors]]\nkey = \"front.damper.holes.0\"\nvalues = [-0.01, -0.005]\n[sampling]\ntype = \"grid\"\n"
        )
    };
    let s = Study::from_toml(&factors("front.damper.c.1"), "t.toml", dir.path()).unwrap();
    let t = s.table(&[3500.0, -0.005]).unwrap();
    let spec = jounce_vehicles::VehicleSpec::from_table(t, "t", dir.path()).unwrap();
    match &spec.front.damper {
        jounce_vehicles::spec::DamperSpec::PositionStepped { holes, c, .. } => {
            assert_eq!(c, &[4500.0, 3500.0, 2200.0, 1800.0]);
            assert_eq!(holes, &[-0.005, 0.002, 0.009]);
        }
        other => panic!("{other:?}"),
    }
    let (csv, _) = run(&s, dir.path(), "arrays", 1, Shard::ALL, 4);
    let text = String::from_utf8(csv).unwrap();
    assert_eq!(text.lines().count(), 5, "{text}");
    assert!(text.lines().skip(1).all(|l| l.ends_with(',')), "every design ran: {text}");
    for (key, want) in [
        ("front.damper.c.9", "`front.damper.c` has 4 values: there is no index 9"),
        ("front.damper.c.one", "`front.damper.c` is an array: index it by number"),
        // `c.01` would be `c.1` again under another name: two factors on one element.
        ("front.damper.c.01", "write the index `01` as 1: an index has no leading zeros"),
    ] {
        let e = Study::from_toml(&factors(key), "t.toml", dir.path()).unwrap_err().to_string();
        assert!(e.contains(want), "{key}: {e}");
    }
}

/// A factor of an integer key (a road's seed) takes whole numbers within ±2^53: a range
/// [1e19, 1e30] (which saturated at i64::MAX before: one seed for every design, four
/// in the table) and a value of 2.5 are refused by key; within the bound every design
/// gets the rounded value its row shows, and different seeds give different rows.
#[test]
fn an_integer_factor_takes_whole_numbers_a_double_holds() {
    let dir = tempfile::tempdir().unwrap();
    let base = jounce_testkit::edit::with(
        jounce_vehicles::PRESETS[0].1,
        "road.left",
        "{ type = \"iso8608\", class = \"C\", length = 200.0, seed = 1 }",
    );
    std::fs::write(dir.path().join("iso.toml"), base).unwrap();
    let text = |factor: &str, design: &str| {
        format!("base = \"iso.toml\"\n{CASE}\n[[factors]]\nkey = \"road.left.seed\"\n{factor}\n[sampling]\n{design}\n")
    };
    for (factor, design, want) in [
        ("range = [1e19, 1e30]", "type = \"lhs\"\nn = 4", "factors[0].range = 10000000000000000000: the base"),
        (
            "values = [1.0, 2.5]",
            "type = \"grid\"",
            "factors[0].values = 2.5: the base config's `road.left.seed` is an integer",
        ),
        ("range = [-1e308, 1e308]", "type = \"lhs\"\nn = 4", "its width is beyond a double"),
    ] {
        let e = Study::from_toml(&text(factor, design), "t.toml", dir.path()).unwrap_err().to_string();
        assert!(e.contains(want), "{factor}: {e}");
    }
    let s = Study::from_toml(&text("range = [1.0, 1000.0]", "type = \"lhs\"\nn = 4\nseed = 2"), "t.toml", dir.path())
        .unwrap();
    assert!(s.points.iter().all(|p| p[0].fract() == 0.0), "{:?}", s.points);
    let (csv, _) = run(&s, dir.path(), "seeds", 1, Shard::ALL, 4);
    let text = String::from_utf8(csv).unwrap();
    let rows: std::collections::BTreeSet<&str> = text.lines().skip(1).map(|l| l.split_once(',').unwrap().1).collect();
    assert_eq!(rows.len(), 4, "four seeds, four rows: {text}");
}

/// A categorical factor: `load` over named load cases of the base config. Each row is
/// the car carrying that load case, bit for bit the run built by hand; a misspelt name
/// is refused before anything runs, naming the factor and the known cases.
#[test]
fn a_load_case_is_a_categorical_factor() {
    let dir = tempfile::tempdir().unwrap();
    let base = format!(
        "{}\n[[load_case]]\nname = \"laden\"\npayload = [{{ mass = 300.0, x = -2.0 }}, {{ mass = 150.0, x = -0.5 }}]\n",
        jounce_vehicles::REFERENCE_TOML
    );
    std::fs::write(dir.path().join("car.toml"), &base).unwrap();
    let text = |names: &str| {
        format!(
            "base = \"car.toml\"\n{CASE}\n[[factors]]\nkey = \"load\"\nnames = {names}\n[[factors]]\nkey = \
             \"rear.damper.c\"\nvalues = [2000.0, 4000.0]\n[sampling]\ntype = \"grid\"\n"
        )
    };
    let s = Study::from_toml(&text("[\"design\", \"laden\"]"), "test.toml", dir.path()).unwrap();
    assert_eq!(s.points, vec![vec![0.0, 2000.0], vec![0.0, 4000.0], vec![1.0, 2000.0], vec![1.0, 4000.0]]);
    run(&s, dir.path(), "loads", 2, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("loads.csv"), None).unwrap();
    let mut peaks = vec![];
    for r in &t.rows {
        let mut spec = jounce_vehicles::VehicleSpec::from_toml(&base, "car").unwrap();
        spec.load = Some(["design", "laden"][r.factors[0] as usize].into());
        spec.rear.damper = jounce_vehicles::spec::DamperSpec::Quadratic { c: r.factors[1] };
        let model = jounce_vehicles::build(&spec, jounce_vehicles::Layout::Bicycle).unwrap();
        let trace = jounce_solvers::Trace::record(&model, &mut jounce_solvers::Rk4::new(1e-3), 2.0).unwrap();
        let seat = jounce_ride::Seat::floor("driver", 0.5, 0.0);
        let m = jounce_ride::ride_metrics(&model, &trace, &[seat], 0.5).unwrap();
        let got = r.outcome.as_ref().unwrap();
        assert_eq!(got[0], m.seats[0].wk_rms, "design {}", r.design);
        peaks.push(got[3]);
    }
    // The load matters: the laden car's body moves otherwise.
    assert_ne!(peaks[0], peaks[2]);
    let e = Study::from_toml(&text("[\"design\", \"ladne\"]"), "test.toml", dir.path()).unwrap_err().to_string();
    assert!(e.contains("factors[0].names") && e.contains("ladne") && e.contains("design, laden"), "{e}");
    let e = Study::from_toml(&text("[\"laden\", \"laden\"]"), "test.toml", dir.path()).unwrap_err().to_string();
    assert!(e.contains("listed twice"), "{e}");
}

/// A resume or a merge of results made by another setup is refused, naming what
/// differs — the case, the seats, the base car (whatever a row depends on besides its
/// factor values) — and so is a results file without its identity; a factor's own base
/// value, which no row sees, is not a difference.
#[test]
fn results_of_another_setup_are_refused_naming_what_differs() {
    let s = study(LHS4);
    let dir = tempfile::tempdir().unwrap();
    run(&s, dir.path(), "r", 2, Shard::ALL, 4);
    let r = dir.path().join("r.csv");
    let opts =
        RunOptions { threads: 2, shard: Shard::ALL, batch: 4, progress: &|_, _| {}, stop: None, allow_large: false };
    let before = std::fs::read(&r).unwrap();
    let refused = |other: &Study, what: &str| {
        let e = other.run(&r, &dir.path().join("r.parquet"), &opts).unwrap_err().to_string();
        assert!(e.contains("made by another setup") && e.contains(what), "{what}: {e}");
        let e = other.merge(&[&r]).unwrap_err().to_string();
        assert!(e.contains(what), "merge, {what}: {e}");
        assert_eq!(std::fs::read(&r).unwrap(), before, "the results are left as they were");
    };
    refused(&study(LHS4).clone_with(|c| c.case.t_end = 3.0), "case.t_end (file: 2, now: 3)");
    refused(&study(LHS4).clone_with(|c| c.seats[0].x = 0.4), "seats (file: driver@0.5,0, now: driver@0.4,0)");
    refused(&study(LHS4).clone_with(|c| c.case.solver = "trapezoid".into()), "case.solver");
    refused(
        &study(LHS4).clone_with(|c| {
            c.base.insert("speed_kmh".into(), toml::Value::Float(80.0));
        }),
        "car.speed_kmh (file: 60.0, now: 80.0)",
    );
    // The base value of a factor's own key reaches no row: the same setup.
    let same = study(LHS4).clone_with(|c| {
        let front = c.base.get_mut("front").unwrap().as_table_mut().unwrap();
        front.get_mut("damper").unwrap().as_table_mut().unwrap().insert("c".into(), toml::Value::Float(1.0));
    });
    assert_eq!(same.identity(), s.identity());
    assert_eq!(same.run(&r, &dir.path().join("r.parquet"), &opts).unwrap().skipped, 12);
    // Without its identity file, nothing says which setup made the rows.
    std::fs::remove_file(jounce_study::identity::identity_path(&r)).unwrap();
    let e = s.run(&r, &dir.path().join("r.parquet"), &opts).unwrap_err().to_string();
    assert!(e.contains("identity file") && e.contains("cannot be read"), "{e}");
}

/// A results file and its Parquet twin are two files, and neither is an input.
#[test]
fn an_output_that_is_an_input_or_the_other_output_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let base = dir.path().join("car.toml");
    std::fs::write(&base, jounce_vehicles::PRESETS.iter().find(|(n, _)| *n == "reference").unwrap().1).unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, format!("base = \"car.toml\"\n{CASE}\n{LHS4}")).unwrap();
    let s = Study::from_file(&file).unwrap();
    assert_eq!(s.inputs, vec![file.clone(), base.clone()]);
    let opts =
        RunOptions { threads: 1, shard: Shard::ALL, batch: 4, progress: &|_, _| {}, stop: None, allow_large: false };
    let text = |p: &Path| std::fs::read(p).unwrap();
    let (t0, b0) = (text(&file), text(&base));
    for (csv, pq, what) in [
        (file.clone(), dir.path().join("x.parquet"), "is this command's input"),
        (dir.path().join("x.csv"), base.clone(), "is this command's input"),
        (dir.path().join("y.csv"), dir.path().join("./y.csv"), "is also this command's output"),
    ] {
        let e = s.run(&csv, &pq, &opts).unwrap_err().to_string();
        assert!(e.contains(what), "{e}");
    }
    assert!(text(&file) == t0 && text(&base) == b0, "inputs untouched");
}

/// A study changed in place (the test's stand-in for an edited study file).
trait With {
    fn clone_with(&self, f: impl FnOnce(&mut Study)) -> Study;
}

impl With for Study {
    fn clone_with(&self, f: impl FnOnce(&mut Study)) -> Study {
        let mut c = self.clone();
        f(&mut c);
        c
    }
}

/// The cost estimate: steps and trace bytes from the case and the car's channels; the
/// guard refuses beyond its limits and lets `allow_large` through.
#[test]
fn the_cost_guard_estimates_and_refuses_or_lets_through() {
    let s = study(LHS4);
    let c = s.cost(12, 1).unwrap();
    // 2 s at RK4 1 ms: 2000 steps, 2001 rows of every channel and state (and time).
    assert_eq!(c.steps_per_design, 2000.0);
    assert!(c.trace_bytes > 2001.0 * 8.0 * 40.0 && c.trace_bytes < 2001.0 * 8.0 * 200.0, "{}", c.trace_bytes);
    assert!(c.check(false).is_ok());
    let huge = jounce_study::run::Cost { designs: 1_000_000, steps_per_design: 1e5, ..c.clone() };
    assert!(huge.check(false).unwrap_err().to_string().contains("1.000e11 steps in all"));
    assert!(huge.check(true).is_ok());
    let wide = jounce_study::run::Cost { trace_bytes: 3e9, threads: 2, ..c };
    assert!(wide.check(false).unwrap_err().to_string().contains("6.0 GB on 2 threads"));
    assert!(s.cost(12, 10_000).is_err());
}

/// A seat of the base car (`[[seat]]`, on its cushion) is a seat of the study's outputs,
/// and its cushion a factor (`seat.0.stiffness`): each row is the car with that cushion
/// built and run by hand, bit for bit, its SEAT value the seat's Wk r.m.s. over its
/// floor's; `seat_value.` of a study's point of the body (no cushion) is refused, as is
/// a study seat named as the car's.
#[test]
fn a_car_seat_is_an_output_and_its_cushion_a_factor() {
    let dir = tempfile::tempdir().unwrap();
    let car = format!(
        "{}\n[[seat]]\nname = \"cushion\"\nx = 0.5\nmass = 15.0\nstiffness = 45000.0\ndamping = 600.0\n\
         occupant = {{ mass = 45.0 }}\n",
        jounce_vehicles::REFERENCE_TOML
    );
    std::fs::write(dir.path().join("car.toml"), &car).unwrap();
    let text = |outputs: &str, seat: &str| {
        format!(
            "base = \"car.toml\"\noutputs = [{outputs}]\n[case]\nmodel = \"bicycle\"\nt_end = 2.0\nskip = 0.5\n\
             [[seats]]\nname = \"{seat}\"\nx = 0.5\n[[factors]]\nkey = \"seat.0.stiffness\"\n\
             values = [22500.0, 90000.0]\n[sampling]\ntype = \"grid\"\n"
        )
    };
    let s = Study::from_toml(&text("\"wk_rms.cushion\", \"seat_value.cushion\"", "driver"), "s.toml", dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    run(&s, dir.path(), "seat", 1, Shard::ALL, 4);
    let t = s.read_results(&dir.path().join("seat.csv"), None).unwrap();
    let mut values = vec![];
    for r in &t.rows {
        let mut spec = jounce_vehicles::VehicleSpec::from_toml(&car, "car").unwrap();
        spec.seat[0].stiffness = r.factors[0];
        let model = jounce_vehicles::build(&spec, jounce_vehicles::Layout::Bicycle).unwrap();
        let trace = jounce_solvers::Trace::record(&model, &mut jounce_solvers::Rk4::new(1e-3), 2.0).unwrap();
        let seats = [jounce_ride::Seat::floor("driver", 0.5, 0.0), jounce_ride::Seat::of_config(&spec).remove(0)];
        let m = jounce_ride::ride_metrics(&model, &trace, &seats, 0.5).unwrap();
        let got = r.outcome.as_ref().unwrap();
        assert_eq!(got, &vec![m.seats[1].wk_rms, m.seats[1].seat_value.unwrap()], "design {}", r.design);
        assert!((got[1] - m.seats[1].wk_rms / m.seats[0].wk_rms).abs() < 1e-12);
        values.push(got[1]);
    }
    assert!(values[0] != values[1], "the cushion matters: {values:?}");
    let e = Study::from_toml(&text("\"seat_value.driver\"", "driver"), "s.toml", dir.path()).unwrap_err().to_string();
    assert!(e.contains("not a seat on a cushion"), "{e}");
    let e = Study::from_toml(&text("\"wk_rms.cushion\"", "cushion"), "s.toml", dir.path()).unwrap_err().to_string();
    assert!(e.contains("seats[0].name") && e.contains("[[seat]] of that name"), "{e}");
}
