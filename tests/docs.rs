//! The committed figures under docs/figures/ are what the code draws today for the
//! reference case (byte for byte: rendering is deterministic — IEEE arithmetic, an
//! embedded font, a pinned Cargo.lock), and the README shows every one of them.
//! A change to the physics, a solver or the plots that alters a figure fails here
//! until the figures are regenerated (the README gives the command).

use std::path::Path;

use jounce::figures::NUMBERS;

#[test]
fn committed_figures_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for (model, dir) in [("bicycle", "bicycle"), ("full", "full")] {
        // The README's command: `jounce plot --all`, RK4 at 1 ms over 0–5 s, with its caption.
        let out = tempfile::tempdir().unwrap();
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce"))
            .args(["plot", "--all", "--format", "png", "--model", model, "--out-dir", out.path().to_str().unwrap()])
            .current_dir(root)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let names = |d: &Path| -> Vec<String> {
            let mut v: Vec<String> =
                std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
            v.sort();
            v
        };
        let drawn = names(out.path());
        assert_eq!(drawn.len(), NUMBERS.len(), "{drawn:?}");
        assert_eq!(
            names(&root.join("docs/figures").join(dir)),
            drawn,
            "docs/figures/{dir} holds exactly the current figures"
        );
        for name in &drawn {
            let path = root.join("docs/figures").join(dir).join(name);
            let committed = std::fs::read(&path).unwrap();
            assert!(
                committed == std::fs::read(out.path().join(name)).unwrap(),
                "{} is stale: regenerate it (README, Figures)",
                path.display()
            );
            if dir == "bicycle" {
                assert!(readme.contains(&format!("docs/figures/{dir}/{name}")), "README shows {name}");
            }
        }
    }
}

/// The ride figures of docs/ride.md are what its one command draws from the committed
/// config, byte for byte (SVG and PNG), and docs/ride.md shows each.
#[test]
fn committed_ride_figures_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["ride", "--config", "docs/ride/linear_bicycle_class_c_80kmh.toml", "--t-end", "85", "--skip", "5"])
        .args(["--seat", "driver=0.5,0", "--plot-dir", dir.path().to_str().unwrap()])
        .current_dir(root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let doc = std::fs::read_to_string(root.join("docs/ride.md")).unwrap();
    for name in ["road_psd", "weightings", "seat_psd"] {
        for ext in ["svg", "png"] {
            let file = format!("{name}.{ext}");
            let committed = std::fs::read(root.join("docs/figures/ride").join(&file)).unwrap();
            let drawn = std::fs::read(dir.path().join(&file)).unwrap();
            assert!(committed == drawn, "docs/figures/ride/{file} is stale: regenerate it (docs/ride.md)");
        }
        assert!(doc.contains(&format!("figures/ride/{name}.png")), "docs/ride.md shows {name}");
    }
}

/// The worked study of docs/studies.md: its committed results (CSV and Parquet) are what
/// `jounce study run` gives today, byte for byte, and its figures what `jounce study
/// plot` draws from them; docs/studies.md shows each figure.
#[test]
fn committed_study_results_and_figures_are_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dampers_class_c.csv");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).current_dir(root).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    };
    let study = "docs/studies/dampers_class_c.toml";
    run(&["study", "run", study, "-o", out.to_str().unwrap()]);
    for ext in ["csv", "parquet", "csv.identity"] {
        let committed = std::fs::read(root.join("docs/studies").join(format!("dampers_class_c.{ext}"))).unwrap();
        let ran = std::fs::read(out.with_extension(ext)).unwrap();
        assert!(committed == ran, "docs/studies/dampers_class_c.{ext} is stale: rerun the study (docs/studies.md)");
    }
    run(&["study", "plot", study, "--out-dir", dir.path().to_str().unwrap()]);
    let doc = std::fs::read_to_string(root.join("docs/studies.md")).unwrap();
    for name in ["pareto", "carpet", "effects"] {
        for ext in ["svg", "png"] {
            let file = format!("{name}.{ext}");
            let committed = std::fs::read(root.join("docs/figures/studies").join(&file)).unwrap();
            let drawn = std::fs::read(dir.path().join(&file)).unwrap();
            assert!(committed == drawn, "docs/figures/studies/{file} is stale: regenerate it (docs/studies.md)");
        }
        assert!(doc.contains(&format!("figures/studies/{name}.png")), "docs/studies.md shows {name}");
    }
}

/// The searched dampers of docs/dampers.md (linear, quadratic, skyhook, stepped; on class C
/// and on classes B–D): `jounce study optimize` run afresh on two threads gives each
/// committed table, Parquet, identity, convergence and check byte for byte, and `jounce
/// study plot` the committed trade-off and convergence figures of the quadratic one.
#[test]
fn committed_optimisation_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("optimize_quadratic.csv");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).current_dir(root).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    };
    // The four families searched (docs/dampers.md's tables), on class C and on classes
    // B–D, each a function of its file.
    for family in
        ["linear_bcd", "skyhook_bcd", "stepped_bcd", "quadratic_bcd", "linear", "skyhook", "stepped", "quadratic"]
    {
        let study = format!("docs/studies/optimize_{family}.toml");
        let out = dir.path().join(format!("optimize_{family}.csv"));
        run(&["study", "optimize", &study, "-o", out.to_str().unwrap(), "--threads", "2"]);
        for ext in ["csv", "parquet", "csv.identity", "csv.convergence.csv", "csv.check.csv"] {
            let committed = std::fs::read(root.join("docs/studies").join(format!("optimize_{family}.{ext}"))).unwrap();
            let ran = std::fs::read(out.with_extension(ext)).unwrap();
            assert!(
                committed == ran,
                "docs/studies/optimize_{family}.{ext} is stale: rerun `jounce study optimize {study}`"
            );
        }
    }
    let study = "docs/studies/optimize_quadratic.toml";
    let figures = dir.path().join("figures");
    run(&[
        "study",
        "plot",
        study,
        "--results",
        out.to_str().unwrap(),
        "--colour",
        "rear.damper.compression",
        "--out-dir",
        figures.to_str().unwrap(),
    ]);
    let doc = std::fs::read_to_string(root.join("docs/dampers.md")).unwrap();
    for name in ["pareto", "convergence"] {
        for ext in ["svg", "png"] {
            let committed = std::fs::read(root.join(format!("docs/figures/optimize/{name}.{ext}"))).unwrap();
            let drawn = std::fs::read(figures.join(format!("{name}.{ext}"))).unwrap();
            assert!(committed == drawn, "docs/figures/optimize/{name}.{ext} is stale: redraw it (docs/dampers.md)");
        }
        assert!(doc.contains(&format!("figures/optimize/{name}.png")), "docs/dampers.md shows {name}");
    }
}

/// The damper comparison of docs/dampers.md: `jounce study dampers` run afresh (on one
/// thread and on two) gives the committed results byte for byte, its table is the one in
/// docs/dampers.md, and its figures are the committed ones.
#[test]
fn committed_damper_comparison_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce")).args(args).current_dir(root).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    };
    let doc = std::fs::read_to_string(root.join("docs/dampers.md")).unwrap();
    for threads in ["1", "2"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().to_str().unwrap();
        run(&["study", "dampers", "--out-dir", out, "--threads", threads]);
        for file in ["dampers/results.csv", "dampers/table.md"] {
            let committed = std::fs::read(root.join("docs").join(file)).unwrap();
            let ran = std::fs::read(dir.path().join(file)).unwrap();
            assert!(committed == ran, "docs/{file} is stale ({threads} thread(s)): rerun `jounce study dampers`");
        }
        for road in ["sine", "class_c", "sine_laden", "class_c_laden"] {
            for ext in ["svg", "png"] {
                let file = format!("figures/dampers/pareto_{road}.{ext}");
                let committed = std::fs::read(root.join("docs").join(&file)).unwrap();
                let drawn = std::fs::read(dir.path().join(&file)).unwrap();
                assert!(committed == drawn, "docs/{file} is stale: rerun `jounce study dampers`");
            }
            assert!(doc.contains(&format!("figures/dampers/pareto_{road}.png")), "docs/dampers.md shows {road}");
        }
    }
    let table = std::fs::read_to_string(root.join("docs/dampers/table.md")).unwrap();
    assert!(doc.contains(&table), "docs/dampers.md holds docs/dampers/table.md as it is");
}

/// The committed validation of the reference preset (docs/validation/, what
/// `jounce validate --out-dir docs/validation` writes) is today's: the same checks in
/// the same order with the same claims, tolerances and verdicts, and each measured
/// figure equal to 1e-3 relative (round-off figures, ~1e-16, to 1e-12 absolute: their
/// last bits are the CPU's, not the physics'). The markdown is the JSON's table. And the
/// command, run in a checkout as the README says, writes into its own folder (ignored
/// by git), not the working folder.
#[test]
fn committed_validation_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let work = tempfile::tempdir().unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_jounce"))
        .arg("validate")
        .current_dir(work.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let listed: Vec<String> = std::fs::read_dir(work.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(listed, ["jounce-validation"], "only its own folder in the working folder");
    let ignore = std::fs::read_to_string(root.join(".gitignore")).unwrap();
    assert!(ignore.lines().any(|l| l == "/jounce-validation/"), "git ignores it");
    let read = |p: &Path| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let (now, committed) = (
        read(&work.path().join("jounce-validation/validation.json")),
        read(&root.join("docs/validation/validation.json")),
    );
    let (a, b) = (now["results"].as_array().unwrap(), committed["results"].as_array().unwrap());
    let ids = |v: &[serde_json::Value]| v.iter().map(|r| r["id"].as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(ids(a), ids(b), "docs/validation is stale: jounce validate --out-dir docs/validation");
    for (x, y) in a.iter().zip(b) {
        for key in ["claim", "tolerance", "tolerance_reason", "unit", "comparison", "status", "reference"] {
            assert_eq!(x[key], y[key], "{} {key}: regenerate docs/validation", x["id"]);
        }
        let (m, n) = (x["measured"].as_f64().unwrap(), y["measured"].as_f64().unwrap());
        assert!((m - n).abs() <= 1e-3 * m.abs().max(n.abs()) + 1e-12, "{}: {m} against {n}", x["id"]);
    }
    let md = std::fs::read_to_string(root.join("docs/validation/validation.md")).unwrap();
    for id in ids(b) {
        assert!(md.contains(&format!("`{id}`")), "the markdown lists {id}");
    }
}

/// docs/studies.md's outputs table is the metric table's own Markdown
/// (`jounce_ride::catalog::markdown`), so a metric's name, unit and meaning read there
/// are the ones the CLI, a study and Python use.
#[test]
fn the_outputs_table_is_the_metric_table() {
    let doc =
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/studies.md")).unwrap();
    let (open, close) = ("<!-- outputs:", "<!-- /outputs -->");
    let start = doc.find(open).expect("the outputs markers");
    let body = &doc[start..doc.find(close).expect("the closing marker")];
    let table: String =
        body.lines().skip(1).filter(|l| !l.trim().is_empty()).map(|l| format!("{}\n", l.trim_start())).collect();
    let want = jounce::ride::catalog::markdown();
    assert!(table == want, "docs/studies.md's outputs table is stale; it must read (indented by two spaces):\n{want}");
}

/// The figure gallery (docs/figures.md and docs/figures/gallery/) is what
/// `cargo run --release --example gallery` draws today, byte for byte, and every figure
/// the page shows exists.
#[test]
fn the_figure_gallery_is_current() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = jounce::gallery::files().unwrap();
    for (name, bytes) in &files {
        let committed = std::fs::read(root.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(committed == *bytes, "{name} is stale: run `cargo run --release --example gallery`");
    }
    let page = std::fs::read_to_string(root.join("docs/figures.md")).unwrap();
    for link in page.split("](").skip(1).filter_map(|s| s.split(')').next()) {
        assert!(root.join("docs").join(link).is_file(), "docs/figures.md shows {link}, which is missing");
    }
    let mut present: Vec<String> = std::fs::read_dir(root.join(jounce::gallery::DIR).join("full_class_c"))
        .unwrap()
        .map(|e| format!("{}/full_class_c/{}", jounce::gallery::DIR, e.unwrap().file_name().to_string_lossy()))
        .collect();
    present.sort();
    let mut made: Vec<String> = files.iter().map(|f| f.0.clone()).filter(|f| f.contains("/full_class_c/")).collect();
    made.sort();
    assert_eq!(present, made, "the gallery's folder holds exactly its figures");
}

/// One family's search, as docs/dampers.md's tables read it.
struct Searched {
    family: &'static str,
    study: jounce_study::Study,
    table: jounce_study::Results,
    check: jounce_study::Results,
}

impl Searched {
    fn read(root: &Path, file: &str, family: &'static str) -> Searched {
        let path = root.join("docs/studies").join(format!("{file}.toml"));
        let study = jounce_study::Study::from_file(&path).unwrap();
        let results = path.with_extension("csv");
        let table = study.read_results(&results, None).unwrap();
        let mut check = study.empty_table();
        check.read_csv(&jounce_study::optimize::check_path(&results)).unwrap();
        Searched { family, study, table, check }
    }

    /// The (comfort, road holding, strut peak) of each design of `t` on the search's
    /// feasible front, in design order.
    fn front(&self, t: &jounce_study::Results) -> Vec<[f64; 3]> {
        let col = |name: &str| t.outputs.iter().position(|o| o == name).unwrap();
        let (c, r, s) = (col("mean:wk_rms.driver"), col("max:tire_dynamic.max"), col("max:strut_peak.max"));
        self.study
            .front(t, &[c, r])
            .into_iter()
            .map(|i| {
                let v = t.rows[i].outcome.as_ref().unwrap();
                [v[c], v[r], v[s]]
            })
            .collect()
    }
}

/// A front's hypervolume over (comfort, road holding) for `reference`.
fn hypervolume(front: &[[f64; 3]], reference: [f64; 2]) -> f64 {
    let pts: Vec<&[f64]> = front.iter().map(|p| &p[..2]).collect();
    jounce_optimize::hypervolume::hypervolume(&pts, &reference).unwrap()
}

/// The best comfort on a front at no worse road holding than `holding`, and its change
/// against `comfort` (the reference damper's).
fn at_equal_holding(front: &[[f64; 3]], comfort: f64, holding: f64) -> String {
    match front.iter().filter(|p| p[1] <= holding).map(|p| p[0]).min_by(f64::total_cmp) {
        Some(c) => format!("{c:.3} ({:+.1} %)", 100.0 * (c / comfort - 1.0)).replace('-', "−"),
        None => "none".into(),
    }
}

/// The reference damper (the quadratic family's design with 3000 N s^2/m^2 everywhere)
/// run in the searches' scenarios and in their check's: its outputs in the searches'
/// order (comfort, road holding, strut peak, lift-off), tuned and checked.
fn reference_damper(searches: &[Searched]) -> (Vec<f64>, Vec<f64>) {
    let quadratic = &searches.iter().find(|s| s.family == "passive quadratic").unwrap().study;
    let reference = vec![3000.0; 4];
    let tuned = jounce_study::run::evaluate(quadratic, &reference, false, None).unwrap();
    let checked = quadratic.evaluate_designs(&[reference], true, false).remove(0).unwrap();
    (tuned, checked)
}

/// docs/dampers.md's tables of the searched fronts, computed from the committed tables:
/// for each family its front, the front's hypervolume for `point`, the comfort it reaches
/// at the reference damper's road holding (that damper run in the same scenarios), its
/// best road holding and how many of its points each other front dominates; then the
/// same on the check's fresh roads. `(tuned, checked)` is the reference damper
/// ([`reference_damper`]).
fn searched_tables(searches: &[Searched], point: [f64; 2], (tuned, checked): &(Vec<f64>, Vec<f64>)) -> String {
    let (rc, rh) = (tuned[0], tuned[1]);
    let fronts: Vec<Vec<[f64; 3]>> = searches.iter().map(|s| s.front(&s.table)).collect();
    let dominates = |a: &[f64; 3], b: &[f64; 3]| jounce_study::pareto::dominates(&a[..2], &b[..2]);
    let mut out = format!(
        "reference damper: comfort {rc:.4} m/s², road holding {rh:.4}, strut peak {:.1} mm; hypervolume for ({}, {})\n\n",
        1e3 * tuned[2],
        point[0],
        point[1]
    );
    out += "| family | front | hypervolume | comfort at the reference's road holding | best road holding | its points dominated by |\n";
    out += "|---|---:|---:|---:|---:|---|\n";
    for (k, s) in searches.iter().enumerate() {
        let by: Vec<String> = searches
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != k)
            .map(|(j, o)| {
                let n = fronts[k].iter().filter(|p| fronts[j].iter().any(|q| dominates(q, p))).count();
                format!("{} {n}", o.family.trim_start_matches("passive "))
            })
            .collect();
        out += &format!(
            "| {} | {} | {:.4} | {} | {:.4} | {} |\n",
            s.family,
            fronts[k].len(),
            hypervolume(&fronts[k], point),
            at_equal_holding(&fronts[k], rc, rh),
            fronts[k].iter().map(|p| p[1]).fold(f64::INFINITY, f64::min),
            by.join(", ")
        );
    }
    let (cc, ch) = (checked[0], checked[1]);
    out += &format!(
        "\nOn the check's roads the reference damper gives {cc:.4} m/s², {ch:.4} and {:.1} mm.\n\n",
        1e3 * checked[2]
    );
    out += "| family | front checked | keep the 60-mm travel | worst strut peak [mm] | hypervolume of those keeping it | comfort at the reference's road holding, travel aside | designs that dominate the reference |\n";
    out += "|---|---:|---:|---:|---:|---:|---:|\n";
    for s in searches {
        // Every checked design, feasible or not: the check is not a search.
        let col = |name: &str| s.check.outputs.iter().position(|o| o == name).unwrap();
        let (c, r, t) = (col("mean:wk_rms.driver"), col("max:tire_dynamic.max"), col("max:strut_peak.max"));
        let pts: Vec<[f64; 3]> =
            s.check.rows.iter().filter_map(|row| row.outcome.as_ref().ok()).map(|v| [v[c], v[r], v[t]]).collect();
        let undominated = |among: &[[f64; 3]]| -> Vec<[f64; 3]> {
            among.iter().copied().filter(|p| !among.iter().any(|q| dominates(q, p))).collect()
        };
        let keep: Vec<[f64; 3]> = pts.iter().copied().filter(|p| p[2] <= 0.06).collect();
        let hv =
            if keep.is_empty() { "—".to_string() } else { format!("{:.4}", hypervolume(&undominated(&keep), point)) };
        out += &format!(
            "| {} | {} | {} | {:.1} | {hv} | {} | {} |\n",
            s.family,
            s.check.rows.len(),
            keep.len(),
            1e3 * pts.iter().map(|p| p[2]).fold(0.0, f64::max),
            at_equal_holding(&undominated(&pts), cc, ch),
            pts.iter().filter(|p| dominates(p, &[cc, ch, 0.0])).count(),
        );
    }
    out
}

/// The searched fronts of every family on one plane, with the reference damper: what
/// docs/dampers.md shows beside its tables. Each family's front is its line (sorted by
/// comfort), the non-dominated points of all fronts are ringed.
fn fronts_figure(searches: &[Searched], title: &str, reference: &[f64]) -> jounce_figures::study::Families {
    let mut families: Vec<jounce_figures::study::Family> = searches
        .iter()
        .map(|s| {
            let mut pts: Vec<(f64, f64)> = s.front(&s.table).iter().map(|p| (p[0], p[1])).collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (format!("{}, searched", s.family), pts, None)
        })
        .collect();
    let all: Vec<Vec<f64>> = families.iter().flat_map(|f| f.1.iter().map(|&(x, y)| vec![x, y])).collect();
    let front = jounce_study::pareto::pareto_front(&all).into_iter().map(|i| (all[i][0], all[i][1])).collect();
    let r = (reference[0], reference[1]);
    let label = format!("the reference damper (quadratic, 3000 N s²/m²; strut peak {:.0} mm)", 1e3 * reference[2]);
    families.push((label, vec![r], Some(r)));
    jounce_figures::study::Families {
        title: title.into(),
        x_label: "comfort: the driver's Wk r.m.s., mean over the scenarios [m/s²]".into(),
        y_label: "road holding: dynamic tire load r.m.s. / static, worse axle, worst scenario".into(),
        families,
        front,
    }
}

/// docs/dampers.md's tables of the searched fronts (class C, and classes B–D) are what the
/// committed tables give (`searched_tables`); on a mismatch the expected tables are
/// printed, to be pasted. Its figures of the fronts are what `fronts_figure` draws (a
/// stale one is written beside the temporary folder's `jounce-stale/`, to be copied).
#[test]
fn searched_fronts_in_docs_are_the_committed_results() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/dampers.md")).unwrap();
    let families = [
        ("quadratic", "passive quadratic"),
        ("linear", "passive linear"),
        ("skyhook", "skyhook"),
        ("stepped", "stepped"),
    ];
    let mut missing = String::new();
    let mut stale = vec![];
    let sets = [
        ("", [1.0, 0.40], "fronts_class_c", "The dampers searched: class C at 80 km/h, design load and laden"),
        (
            "_bcd",
            [1.6, 0.8],
            "fronts_classes_b_d",
            "The dampers searched: classes B, C and D at 80 km/h, design load and laden",
        ),
    ];
    for (suffix, point, figure, title) in sets {
        let searches: Vec<Searched> =
            families.iter().map(|&(f, name)| Searched::read(root, &format!("optimize_{f}{suffix}"), name)).collect();
        let reference = reference_damper(&searches);
        let tables = searched_tables(&searches, point, &reference);
        if !doc.contains(&tables) {
            missing += &format!("(optimize_*{suffix}):\n{tables}\n");
        }
        let fig = fronts_figure(&searches, title, &reference.0);
        for (ext, drawn) in [("svg", fig.svg().unwrap().into_bytes()), ("png", fig.png().unwrap())] {
            let name = format!("{figure}.{ext}");
            if std::fs::read(root.join("docs/figures/optimize").join(&name)).ok().as_deref() != Some(&drawn[..]) {
                let dir = std::env::temp_dir().join("jounce-stale");
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join(&name), &drawn).unwrap();
                stale.push(dir.join(&name).display().to_string());
            }
        }
        assert!(doc.contains(&format!("figures/optimize/{figure}.png")), "docs/dampers.md shows {figure}");
    }
    assert!(missing.is_empty(), "docs/dampers.md lacks the searches' tables {missing}");
    assert!(stale.is_empty(), "docs/figures/optimize/ has stale figures; the drawn ones: {stale:?}");
}
