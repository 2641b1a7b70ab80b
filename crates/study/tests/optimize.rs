//! A study that searches (`[optimizer]`): every evaluation is a row of the results
//! table, the same bytes for any thread count, a stopped run resumes to the uninterrupted
//! bytes, a file of another search is refused, and bad `[optimizer]` sections are refused
//! by key before anything runs.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

use jounce_optimize::Outcome;
use jounce_study::optimize::{Generation, OptimizeOptions};
use jounce_study::{Study, StudyError};

/// The quarter car for 1.5 s (metrics from 0.2 s), its damper and spring searched for
/// comfort and road holding: 8 designs × 4 generations.
const SEARCH: &str = r#"
outputs = ["wk_rms.driver", "tire_dynamic.max", "strut_peak.max"]

[case]
model = "quarter"
t_end = 1.5
skip = 0.2

[[seats]]
name = "driver"
x = 0.0

[[factors]]
key = "front.damper.c"
range = [500.0, 8000.0]
scale = "log"

[[factors]]
key = "front.spring.stiffness"
range = [15000.0, 45000.0]

[optimizer]
type = "nsga2"
population = 8
generations = 3
seed = 5
minimize = ["wk_rms.driver", "tire_dynamic.max"]
"#;

fn study(text: &str) -> Result<Study, StudyError> {
    Study::from_toml(text, "search.toml", Path::new("."))
}

/// `text` with `from` replaced by `to` is refused, the error containing `needle`.
fn refused(text: &str, from: &str, to: &str, needle: &str) {
    let e = study(&text.replace(from, to)).unwrap_err().to_string();
    assert!(e.contains(needle), "{to}: {e}");
}

fn optimize(
    s: &Study,
    dir: &Path,
    name: &str,
    threads: usize,
    stop_after: Option<usize>,
) -> Result<Vec<Generation>, StudyError> {
    let stop = AtomicBool::new(false);
    let progress = |g: &Generation| {
        if stop_after == Some(g.generation) {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let opts = OptimizeOptions { threads, progress: &progress, stop: Some(&stop), allow_large: false, evaluator: None };
    s.optimize(&dir.join(format!("{name}.csv")), &dir.join(format!("{name}.parquet")), &opts)
}

fn files(dir: &Path, name: &str) -> Vec<Vec<u8>> {
    ["csv", "parquet", "csv.convergence.csv"]
        .iter()
        .map(|e| std::fs::read(dir.join(format!("{name}.{e}"))).unwrap())
        .collect()
}

#[test]
fn a_search_is_rows_of_its_table_the_same_for_any_thread_count_and_after_a_stop() {
    let s = study(SEARCH).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let one = optimize(&s, d, "one", 1, None).unwrap();
    let two = optimize(&s, d, "two", 2, None).unwrap();
    assert_eq!(one, two);
    assert_eq!(files(d, "one"), files(d, "two"), "1 and 2 threads");
    assert_eq!(one.len(), 4);
    assert_eq!(one.last().unwrap().evaluations, 32);

    // Every evaluation is a row, design g·8 + k, with its factors in their ranges and the
    // outputs a design of these values gives when run alone.
    // Read as any study's table is (pareto, plot, Python), its identity checked.
    let t = s.read_results(&d.join("one.csv"), None).unwrap();
    assert_eq!(t, jounce_study::Results::read_file(&d.join("one.csv")).unwrap());
    assert_eq!(t.rows.len(), 32);
    for (i, r) in t.rows.iter().enumerate() {
        assert_eq!(r.design, i);
        assert!((500.0..=8000.0).contains(&r.factors[0]) && (15000.0..=45000.0).contains(&r.factors[1]), "{r:?}");
    }
    for i in [0, 13, 31] {
        let alone = jounce_study::run::evaluate(&s, &t.rows[i].factors, false, None).unwrap();
        assert_eq!(t.rows[i].outcome.as_ref().unwrap(), &alone, "design {i}");
    }
    // The search moved: the last generation's front dominates more of the objective
    // space than the first's (a hypervolume for the first generation's reference).
    let hv: Vec<f64> = one.iter().map(|g| g.hypervolume.unwrap()).collect();
    assert!(hv.windows(2).all(|w| w[1] >= w[0]) && hv[3] > hv[0], "{hv:?}");

    // Stopped after generation 1, then resumed: the same bytes as the uninterrupted run.
    let e = optimize(&s, d, "stopped", 1, Some(1)).unwrap_err();
    assert!(matches!(e, StudyError::Stopped { done: 16, total: 32 }), "{e}");
    let resumed = optimize(&s, d, "stopped", 2, None).unwrap();
    assert_eq!(resumed[0].resumed, 8);
    assert_eq!(resumed[1].resumed, 8);
    assert_eq!(resumed[2].resumed, 0);
    assert_eq!(files(d, "stopped"), files(d, "one"), "resumed after a stop");
    // Run again on its finished file: nothing runs, the same bytes.
    let again = optimize(&s, d, "one", 2, None).unwrap();
    assert!(again.iter().all(|g| g.resumed == 8));
    assert_eq!(files(d, "one"), files(d, "two"));

    // Another seed is another search: its file is refused, naming what differs.
    let other = study(&SEARCH.replace("seed = 5", "seed = 6")).unwrap();
    let e = optimize(&other, d, "one", 1, None).unwrap_err().to_string();
    assert!(e.contains("optimizer"), "{e}");
}

/// A search whose designs are evaluated elsewhere (as Python hands them to a Dask
/// cluster): the same bytes as the pool's; an evaluator that fails, or that loses a
/// design, stops the search with the generations before it saved, and a rerun on the
/// pool resumes from them.
#[test]
fn an_evaluator_elsewhere_gives_the_pools_bytes_and_its_failure_stops_the_search() {
    let s = study(SEARCH).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    optimize(&s, d, "pool", 1, None).unwrap();
    let calls = std::sync::Mutex::new(vec![]);
    let run = |evaluator: &jounce_study::optimize::Evaluator, name: &str| {
        let opts = OptimizeOptions {
            threads: 1,
            progress: &|_| {},
            stop: None,
            allow_large: false,
            evaluator: Some(evaluator),
        };
        s.optimize(&d.join(format!("{name}.csv")), &d.join(format!("{name}.parquet")), &opts)
    };
    let elsewhere = |x: &[Vec<f64>], check: bool| {
        calls.lock().unwrap().push((x.len(), check));
        // Cut in two batches, the second first, as a cluster may return them.
        let (a, b) = x.split_at(x.len() / 2);
        let later = s.evaluate_designs(b, check, false);
        Ok([s.evaluate_designs(a, check, false), later].concat())
    };
    let reports = run(&elsewhere, "elsewhere").unwrap();
    assert_eq!(files(d, "elsewhere"), files(d, "pool"));
    // Four generations of 8, all asked of the evaluator (SEARCH has no check).
    assert_eq!(*calls.lock().unwrap(), vec![(8, false); 4]);
    assert_eq!(reports.len(), 4);

    // Lost on the third generation: refused, the first two saved; the pool resumes them.
    let flaky = |x: &[Vec<f64>], check: bool| {
        if calls.lock().unwrap().len() == 6 {
            return Err("worker lost".to_string());
        }
        elsewhere(x, check)
    };
    let e = run(&flaky, "flaky").unwrap_err().to_string();
    assert!(e.contains("generation 2") && e.contains("worker lost"), "{e}");
    let resumed = optimize(&s, d, "flaky", 2, None).unwrap();
    assert_eq!(resumed.iter().map(|g| g.resumed).collect::<Vec<_>>(), [8, 8, 0, 0]);
    assert_eq!(files(d, "flaky"), files(d, "pool"));
    // Negative control: an evaluator that drops a design is refused, not read short.
    let short = |x: &[Vec<f64>], check: bool| Ok(s.evaluate_designs(&x[1..], check, false));
    let e = run(&short, "short").unwrap_err().to_string();
    assert!(e.contains("7 outcomes for 8 designs"), "{e}");
}

#[test]
fn constraints_are_violations_and_failures_lose() {
    let s = study(&SEARCH.replace(
        "minimize = [\"wk_rms.driver\", \"tire_dynamic.max\"]",
        "minimize = [\"wk_rms.driver\"]\nmaximize = [\"tire_dynamic.max\"]\n\
         constraints = [{ output = \"strut_peak.max\", max = 0.05 }, { output = \"wk_rms.driver\", min = 0.5 }]",
    ))
    .unwrap();
    let o = s.optimizer.as_ref().unwrap();
    // Outputs in column order: wk_rms.driver, tire_dynamic.max, strut_peak.max.
    assert_eq!(
        o.outcome(&Ok(vec![0.6, 0.2, 0.04])),
        Outcome::Evaluated { objectives: vec![0.6, -0.2], violation: 0.0 }
    );
    // travel 0.06 is 0.01 over 0.05 (0.2 of the bound); comfort 0.4 is 0.1 under 0.5 (0.2).
    match o.outcome(&Ok(vec![0.4, 0.2, 0.06])) {
        Outcome::Evaluated { violation, .. } => assert!((violation - 0.4).abs() < 1e-12, "{violation}"),
        other => panic!("{other:?}"),
    }
    assert_eq!(o.outcome(&Err("the run failed".into())), Outcome::Failed);
}

#[test]
fn bad_optimizer_sections_are_refused_by_key() {
    let bad = |from: &str, to: &str, needle: &str| refused(SEARCH, from, to, needle);
    bad("population = 8", "population = 5", "optimizer.population");
    bad(
        "minimize = [\"wk_rms.driver\", \"tire_dynamic.max\"]",
        "minimize = [\"wk_rms.nobody\"]",
        "optimizer.minimize[0]",
    );
    bad("minimize = [\"wk_rms.driver\", \"tire_dynamic.max\"]", "minimize = []", "at least one objective");
    bad("seed = 5", "seed = 5\nmaximize = [\"wk_rms.driver\"]", "already an objective");
    bad("seed = 5", "seed = 5\nconstraints = [{ output = \"strut_peak.max\" }]", "optimizer.constraints[0]");
    bad("seed = 5", "seed = 5\nreference = [1.0]", "optimizer.reference");
    bad("seed = 5", "seed = 5\nsteps = 3", "unknown field `steps`");
    bad("type = \"nsga2\"", "type = \"spea2\"", "unknown variant `spea2`");
    bad("type = \"nsga2\"", "type = \"cmaes\"", "one objective");
    bad("[optimizer]", "[sampling]\ntype = \"lhs\"\nn = 4\n[optimizer]", "not sampled");
    bad("range = [15000.0, 45000.0]", "values = [15000.0, 45000.0]", "needs a `range`");
    // A search is not run as a sampled study.
    let s = study(SEARCH).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let opts = jounce_study::RunOptions {
        threads: 1,
        shard: jounce_study::Shard::ALL,
        batch: 4,
        progress: &|_, _| {},
        stop: None,
        allow_large: false,
    };
    let e = s.run(&dir.path().join("r.csv"), &dir.path().join("r.parquet"), &opts).unwrap_err().to_string();
    assert!(e.contains("study optimize"), "{e}");
    assert!(!dir.path().join("r.csv").exists());
}

/// The quarter car on a short class-C road at 80 km/h, two dampers, three road seeds.
const ROADS: &str = r#"
outputs = ["mean:wk_rms.driver", "max:tire_dynamic.max", "q0.5:strut_peak.max"]

[case]
model = "quarter"
t_end = 2.0
skip = 0.5
speed_kmh = 80.0
[case.road]
left = { type = "iso8608", class = "C", length = 100.0, seed = 1 }

[[seats]]
name = "driver"
x = 0.0

[[factors]]
key = "front.damper.c"
values = [1500.0, 4000.0]

[scenarios]
vary = [{ key = "road.left.seed", values = [1, 2, 3] }]

[sampling]
type = "grid"
"#;

/// An aggregated output is its aggregate of the runs one by one: the same designs with
/// the seed a factor instead (a grid of 2 × 3 plain rows) give the rows' mean, worst
/// case and median, bit for bit.
#[test]
fn an_output_over_scenarios_is_the_aggregate_of_their_runs() {
    let s = study(ROADS).unwrap();
    assert_eq!(s.scenarios.len(), 3);
    let plain = study(
        &ROADS
            .replace(
                "outputs = [\"mean:wk_rms.driver\", \"max:tire_dynamic.max\", \"q0.5:strut_peak.max\"]",
                "outputs = [\"wk_rms.driver\", \"tire_dynamic.max\", \"strut_peak.max\"]",
            )
            .replace(
                "[scenarios]\nvary = [{ key = \"road.left.seed\", values = [1, 2, 3] }]",
                "[[factors]]\nkey = \"road.left.seed\"\nvalues = [1, 2, 3]",
            ),
    )
    .unwrap();
    assert_eq!(plain.points.len(), 6);
    for (i, p) in s.points.iter().enumerate() {
        let agg = jounce_study::run::evaluate(&s, p, false, None).unwrap();
        let runs: Vec<Vec<f64>> = (0..3)
            .map(|k| jounce_study::run::evaluate(&plain, &plain.points[3 * i + k], false, None).unwrap())
            .collect();
        let col = |j: usize| runs.iter().map(|r| r[j]).collect::<Vec<f64>>();
        assert_eq!(agg[0], col(0).iter().sum::<f64>() / 3.0, "the mean");
        assert_eq!(agg[1], col(1).iter().copied().fold(f64::NEG_INFINITY, f64::max), "the worst");
        let mut m = col(2);
        m.sort_by(f64::total_cmp);
        assert_eq!(agg[2], m[1], "the median");
        // The seeds differ: the runs are not one run three times (else the test is void).
        assert!(col(0)[0] != col(0)[1] && col(0)[1] != col(0)[2], "{:?}", col(0));
    }
    // A failed scenario fails the design, naming it.
    let bad = study(&ROADS.replace("values = [1500.0, 4000.0]", "values = [-5.0]")).unwrap();
    let e = jounce_study::run::evaluate(&bad, &bad.points[0], false, None).unwrap_err();
    assert_eq!(e.kind(), "infeasible");
    assert!(e.message().starts_with("scenario 0 (road.left.seed = 1)"), "{e}");
}

#[test]
fn bad_scenarios_are_refused_by_key() {
    let bad = |from: &str, to: &str, needle: &str| refused(ROADS, from, to, needle);
    bad("\"mean:wk_rms.driver\"", "\"wk_rms.driver\"", "say how it is aggregated");
    bad("\"mean:wk_rms.driver\"", "\"median:wk_rms.driver\"", "no aggregate");
    bad("values = [1, 2, 3]", "values = []", "scenarios.vary[0].values");
    bad("key = \"road.left.seed\"", "key = \"front.damper.c\"", "already a factor");
    bad("key = \"road.left.seed\"", "key = \"road.left.sead\"", "not all config keys");
    bad("vary = [{ key = \"road.left.seed\", values = [1, 2, 3] }]", "vary = []", "at least one key");
    bad("[scenarios]", "[scenarios]\nrepeat = 2", "unknown field `repeat`");
    // An aggregate needs scenarios.
    let e = study(&SEARCH.replace(
        "\"wk_rms.driver\", \"tire_dynamic.max\", \"strut",
        "\"mean:wk_rms.driver\", \"tire_dynamic.max\", \"strut",
    ))
    .unwrap_err()
    .to_string();
    assert!(e.contains("needs [scenarios]"), "{e}");
}

/// A search tuned on one road seed and checked on another: the final front's designs
/// are run again in the check's scenarios, and each row is what a study on the check's
/// seed gives for those values.
#[test]
fn the_final_front_is_checked_on_fresh_seeds() {
    let text = ROADS
        .replace(
            "[[factors]]\nkey = \"front.damper.c\"\nvalues = [1500.0, 4000.0]",
            "[[factors]]\nkey = \"front.damper.c\"\nrange = [500.0, 8000.0]\nscale = \"log\"",
        )
        .replace("[sampling]\ntype = \"grid\"\n", "")
        .replace(
            "vary = [{ key = \"road.left.seed\", values = [1, 2, 3] }]",
            "vary = [{ key = \"road.left.seed\", values = [1] }]\ncheck = [{ key = \"road.left.seed\", values = [7] }]",
        )
        + "[optimizer]\ntype = \"nsga2\"\npopulation = 8\ngenerations = 2\nminimize = [\"mean:wk_rms.driver\", \"max:tire_dynamic.max\"]\n";
    let s = study(&text).unwrap();
    assert_eq!(s.check, vec![vec![("road.left.seed".to_string(), toml::Value::Integer(7))]]);
    let dir = tempfile::tempdir().unwrap();
    optimize(&s, dir.path(), "c", 2, None).unwrap();
    // The check's table: the results table's columns, a row per front design.
    let text_check = std::fs::read_to_string(dir.path().join("c.csv.check.csv")).unwrap();
    let table = s.read_results(&dir.path().join("c.csv"), None).unwrap();
    // The same search tuned on seed 7 itself, without a check: what a row of the check is.
    let on_seven = study(&text.replace(
        "vary = [{ key = \"road.left.seed\", values = [1] }]\ncheck = [{ key = \"road.left.seed\", values = [7] }]",
        "vary = [{ key = \"road.left.seed\", values = [7] }]",
    ))
    .unwrap();
    assert!(on_seven.check.is_empty());
    let mut lines = text_check.lines();
    assert_eq!(lines.next().unwrap(), table.header().join(","));
    let mut n = 0;
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let design: usize = f[0].parse().unwrap();
        let row = &table.rows[design];
        assert_eq!(f[1].parse::<f64>().unwrap(), row.factors[0], "the design's values");
        let fresh = jounce_study::run::evaluate(&on_seven, &row.factors, false, None).unwrap();
        let got: Vec<f64> = f[2..5].iter().map(|v| v.parse().unwrap()).collect();
        assert_eq!(got, fresh, "design {design} on seed 7");
        assert_ne!(got, *row.outcome.as_ref().unwrap(), "seed 7 is another road");
        n += 1;
    }
    assert!(n >= 1, "the front was checked");
    // A check key that `vary` does not have is refused.
    let e = study(&text.replace("check = [{ key = \"road.left.seed\"", "check = [{ key = \"load\""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("scenarios.check[0].key"), "{e}");
}

/// `type = "cmaes"`: the best comfort with the dynamic tire load bounded, over the
/// front damper's coefficient. The grid of 48 levels of the same study is the
/// independent answer: CMA-ES's best is feasible and at least as good as the grid's best
/// feasible point (the grid's spacing costs it at most its step), and the convergence
/// reports the best objective. Bad CMA-ES sections are refused by key.
#[test]
fn cmaes_finds_the_best_feasible_design_a_grid_brackets() {
    let head = SEARCH
        .split("[optimizer]")
        .next()
        .unwrap()
        .replace("[[factors]]\nkey = \"front.spring.stiffness\"\nrange = [15000.0, 45000.0]\n", "");
    let cma = format!(
        "{head}[optimizer]\ntype = \"cmaes\"\npopulation = 6\ngenerations = 14\nseed = 4\nminimize = [\"wk_rms.driver\"]\n\
         constraints = [{{ output = \"tire_dynamic.max\", max = 0.2 }}]\n"
    );
    let s = study(&cma).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let gens = optimize(&s, dir.path(), "cma", 2, None).unwrap();
    assert!(gens.iter().all(|g| g.hypervolume.is_none()));
    let best = gens.last().unwrap().best.expect("a feasible design");
    assert!(gens.windows(2).all(|w| w[1].best.unwrap_or(f64::INFINITY) <= w[0].best.unwrap_or(f64::INFINITY)));
    let grid = study(&format!(
        "{}[sampling]\ntype = \"grid\"\n",
        head.replace(
            "range = [500.0, 8000.0]\nscale = \"log\"",
            "range = [500.0, 8000.0]\nscale = \"log\"\nlevels = 48"
        )
    ))
    .unwrap();
    let rows: Vec<Vec<f64>> =
        grid.points.iter().map(|p| jounce_study::run::evaluate(&grid, p, false, None).unwrap()).collect();
    let feasible: Vec<f64> = rows.iter().filter(|r| r[1] <= 0.2).map(|r| r[0]).collect();
    assert!(!feasible.is_empty() && feasible.len() < rows.len(), "the bound cuts the range: {}", feasible.len());
    let grid_best = feasible.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(best <= grid_best, "CMA-ES {best} against the grid's {grid_best}");
    // Its best row keeps the bound.
    let t = s.read_results(&dir.path().join("cma.csv"), None).unwrap();
    let row = t.rows.iter().find(|r| r.outcome.as_ref().is_ok_and(|v| v[0] == best)).unwrap();
    assert!(row.outcome.as_ref().unwrap()[1] <= 0.2);

    let bad = |from: &str, to: &str, needle: &str| refused(&cma, from, to, needle);
    bad("minimize = [\"wk_rms.driver\"]", "minimize = [\"wk_rms.driver\", \"tire_dynamic.max\"]", "one objective");
    bad("seed = 4", "seed = 4\nreference = [1.0]", "optimizer.reference");
    bad("population = 6", "population = 3", "optimizer.population");
    bad("seed = 4", "seed = 4\nsigma0 = 2.0", "optimizer.sigma0");
    let nsga = SEARCH.replace("seed = 5", "seed = 5\nsigma0 = 0.2");
    assert!(study(&nsga).unwrap_err().to_string().contains("optimizer.sigma0"));
}
