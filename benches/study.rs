//! Study throughput: designs per second of the reference case (bicycle, 5 s, RK4 at
//! 1 ms, the seat's Wk r.m.s., the worst tire's dynamic load and strut travel) and of a
//! ride case (the full car, 20 s on a class-C road at 80 km/h), on one thread and on
//! two, and the same designs as one `jounce ride` process each, the way a study is run
//! without a study tool. Criterion reports each as elements (designs) per second; the
//! ratios (2 threads over 1, study over processes) are what docs/studies.md quotes.

use std::path::Path;
use std::process::Command;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

#[path = "common/generic_run.rs"]
mod generic_run;
use jounce::study::{RunOptions, Shard, Study};

const DESIGNS: usize = 32;

fn study(dir: &Path, case: &str, outputs: &str) -> Study {
    let text = format!(
        r#"
outputs = [{outputs}]
{case}
[[seats]]
name = "driver"
x = 0.5
y = 0.0
[[factors]]
key = "front.damper.c"
range = [1000.0, 6000.0]
[[factors]]
key = "rear.damper.c"
range = [1000.0, 6000.0]
[sampling]
type = "lhs"
n = {DESIGNS}
seed = 1
"#
    );
    Study::from_toml(&text, "bench.toml", dir).unwrap()
}

fn run(s: &Study, dir: &Path, threads: usize) {
    let csv = dir.join("r.csv");
    let _ = std::fs::remove_file(&csv);
    let opts =
        RunOptions { threads, shard: Shard::ALL, batch: DESIGNS, progress: &|_, _| {}, stop: None, allow_large: false };
    s.run(&csv, &dir.join("r.parquet"), &opts).unwrap();
}

/// The reference case's study: bicycle, 5 s, the seat's Wk r.m.s., the worst tire's
/// dynamic load and strut travel.
fn reference_study(dir: &Path) -> Study {
    study(
        dir,
        "[case]\nmodel = \"bicycle\"\nt_end = 5.0\nskip = 1.0",
        "\"wk_rms.driver\", \"tire_dynamic.max\", \"strut_rms.max\"",
    )
}

/// A ride study: the full car for `t_end` \[s\] on a class-C road of `length` \[m\]
/// at 80 km/h, with `outputs`.
fn ride_study(dir: &Path, t_end: f64, length: f64, outputs: &str) -> Study {
    let case = format!(
        "[case]\nmodel = \"full\"\nt_end = {t_end:?}\nskip = 1.0\nspeed_kmh = 80.0\n\
         [case.road]\nleft = {{ type = \"iso8608\", class = \"C\", length = {length:?}, seed = 1 }}\n\
         right = {{ type = \"iso8608_parallel\" }}"
    );
    study(dir, &case, outputs)
}

fn throughput(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let reference = reference_study(dir.path());
    let ride = ride_study(dir.path(), 20.0, 600.0, "\"wk_rms.driver\", \"tire_dynamic.max\", \"strut_rms.max\"");
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.throughput(Throughput::Elements(DESIGNS as u64));
    for (name, s) in [("reference", &reference), ("ride_full_class_c", &ride)] {
        for threads in [1, 2] {
            g.bench_function(format!("{name}/{threads}_thread{}", if threads > 1 { "s" } else { "" }), |b| {
                b.iter(|| run(s, dir.path(), threads))
            });
        }
    }
    // The baseline: one `jounce ride` process per design (config written, process
    // started, model built and compiled, run, metrics printed as JSON), one at a time.
    let configs: Vec<std::path::PathBuf> = reference
        .points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let t = reference.table(p).unwrap();
            let path = dir.path().join(format!("design{i}.toml"));
            std::fs::write(&path, toml::to_string(&t).unwrap()).unwrap();
            path
        })
        .collect();
    g.bench_function("reference/one_process_per_design", |b| {
        b.iter(|| {
            for cfg in &configs {
                let o = Command::new(env!("CARGO_BIN_EXE_jounce"))
                    .args([
                        "ride",
                        "--config",
                        cfg.to_str().unwrap(),
                        "--seat",
                        "driver=0.5,0",
                        "--skip",
                        "1",
                        "--json",
                    ])
                    .output()
                    .unwrap();
                assert!(o.status.success());
            }
        })
    });
    g.finish();
}

/// Saving a study's results as it runs, without running designs: `n` rows of 4 factors
/// and 3 outputs saved in batches of 16 (`study run`'s default), as `Study::run` does it
/// (the journal: each batch appended and synced, the sorted table written once at the
/// end) and, as the baseline, as it did before (the whole table rewritten and renamed
/// after each batch). Elements are designs: the journal's time per design is flat from
/// 1 000 to 10 000 designs, the rewrite's grows with the design count.
fn table_writes(c: &mut Criterion) {
    use jounce::study::results::{write_atomic, Journal};
    use jounce::study::{Results, Row};
    const BATCH: usize = 16;
    let dir = tempfile::tempdir().unwrap();
    let empty = || Results {
        factors: (0..4).map(|k| format!("f{k}")).collect(),
        outputs: (0..3).map(|k| format!("o{k}")).collect(),
        rows: vec![],
    };
    let row = |i: usize| {
        let x = i as f64 / 7.0;
        Row { design: i, factors: vec![x, 2.0 * x, 1e3 + x, 1.0 / (1.0 + x)], outcome: Ok(vec![x.sin(), x.cos(), x]) }
    };
    let results = dir.path().join("r.csv");
    let mut g = c.benchmark_group("study_table");
    g.sample_size(10);
    for n in [1_000, 10_000] {
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("journal/{n}"), |b| {
            b.iter(|| {
                let mut table = empty();
                let mut journal = Journal::open(&results, &table).unwrap();
                for start in (0..n).step_by(BATCH) {
                    let rows: Vec<Row> = (start..(start + BATCH).min(n)).map(row).collect();
                    journal.append(&table, &rows).unwrap();
                    table.rows.extend(rows);
                }
                journal.finish(&results, &table).unwrap();
            })
        });
        g.bench_function(format!("rewrite_baseline/{n}"), |b| {
            b.iter(|| {
                let mut table = empty();
                for start in (0..n).step_by(BATCH) {
                    table.rows.extend((start..(start + BATCH).min(n)).map(row));
                    write_atomic(&results, &table.to_csv()).unwrap();
                }
            })
        });
    }
    g.finish();
}

/// The issue "throughput"'s targets, each a ratio of two benches of this group:
/// - `reference_design/…`: one design of the reference study (bicycle, 5 s, RK4 at
///   1 ms, three outputs) as `study run` evaluates it (`jounce::study::run::evaluate`:
///   config, build, the structure's compiled code, run, metrics), against one run of the
///   same case in C (`c_o3_native`, benches/c-baseline: -O3 -march=native; and
///   `c_o3_native_unfused`, the same with `-ffp-contract=off`, no fused multiply-adds).
/// - `ride_design/…`: one design of a ride study (full car, 45 s on class C at 80 km/h,
///   a seat and the tires), against its right-hand side evaluations (RK4 at 1 ms: 4 a
///   step, 180 000) times one compiled evaluation of the same model (`rhs_compiled`,
///   ×180 000 in the ratio).
fn targets(c: &mut Criterion) {
    use jounce::study::run::evaluate;
    let dir = tempfile::tempdir().unwrap();
    let reference = reference_study(dir.path());
    let ride = ride_study(dir.path(), 45.0, 1100.0, "\"wk_rms.driver\", \"tire_dynamic.max\", \"lift_off.max\"");
    let mut g = c.benchmark_group("throughput");
    g.sample_size(20);
    let point = reference.points[0].clone();
    // Its structure compiled once, as in a study of many designs.
    evaluate(&reference, &point, false, None).unwrap();
    g.bench_function("reference_design/jounce", |b| b.iter(|| evaluate(&reference, &point, false, None).unwrap()));
    let x0 = {
        let m =
            jounce::vehicles::build(&jounce::vehicles::reference_case(), jounce::vehicles::Layout::Bicycle).unwrap();
        let mut x = [0.0; 8];
        x.copy_from_slice(&m.static_state());
        x
    };
    g.bench_function("reference_design/c_o3_native", |b| {
        b.iter(|| {
            let mut x = x0;
            jounce_c_baseline::run(&mut x, std::hint::black_box(1e-3), 5.0, None);
            x
        })
    });
    // The same C without fused multiply-adds: what C does with jounce's arithmetic.
    g.bench_function("reference_design/c_o3_native_unfused", |b| {
        b.iter(|| {
            let mut x = x0;
            jounce_c_baseline::run_unfused(&mut x, std::hint::black_box(1e-3), 5.0, None);
            x
        })
    });
    // Two parts of the design, each timed alone, for the floor under its ratio: the run
    // (the design's own model and compiled structure, RK4 at 1 ms for 5 s, no output
    // rows) and the Wk weighting of one 5-s signal at 1 kHz (the seat's; 5 001 samples,
    // transforms of 10 125 points). A design costs at least their sum, however its rows
    // and metrics are taken.
    let table = reference.table(&reference.points[0]).unwrap();
    let spec = jounce::vehicles::VehicleSpec::from_table(table, &reference.origin, &reference.dir).unwrap();
    let model = reference.case.case(spec, jounce::case::Record::Nothing).unwrap().model().unwrap();
    assert!(jounce_jit::compile_shared(&model));
    let x0 = model.static_state();
    g.bench_function("reference_design/part_run", |b| b.iter(|| generic_run::reference_run(&model, &x0)));
    let signal: Vec<f64> = (0..5001).map(|i| (0.0188 * f64::from(i)).sin()).collect();
    g.bench_function("reference_design/part_weighting", |b| {
        b.iter(|| jounce::ride::Weighting::WK.apply(std::hint::black_box(&signal), 1e-3))
    });
    g.sample_size(10);
    let point = ride.points[0].clone();
    evaluate(&ride, &point, false, None).unwrap();
    g.bench_function("ride_design/jounce", |b| b.iter(|| evaluate(&ride, &point, false, None).unwrap()));
    // One evaluation of the same design's model, compiled as the design runs it.
    let table = ride.table(&point).unwrap();
    let spec = jounce::vehicles::VehicleSpec::from_table(table, &ride.origin, &ride.dir).unwrap();
    let case = ride.case.case(spec, jounce::case::Record::Nothing).unwrap();
    let model = case.model().unwrap();
    assert!(jounce_jit::compile_shared(&model));
    let mut ws = model.workspace();
    let mut x = model.static_state();
    let n = model.ndof();
    x[n..].iter_mut().for_each(|v| *v = 0.05);
    let mut dx = vec![0.0; x.len()];
    let mut k = 0u32;
    g.bench_function("ride_design/rhs_compiled", |b| {
        b.iter(|| {
            // Along the road as a run goes, 1 to 41 s (its lookup is part of the cost).
            k = (k + 1) % 160_000;
            let t = 1.0 + 2.5e-4 * f64::from(k);
            model.rhs(&mut ws, std::hint::black_box(t), std::hint::black_box(&x), &mut dx);
            std::hint::black_box(&dx);
        })
    });
    g.finish();
}

criterion_group!(benches, throughput, table_writes, targets);
criterion_main!(benches);
