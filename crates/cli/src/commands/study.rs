//! `jounce study run | merge | pareto | plot`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use jounce_study::{Results, Shard, Study};

use crate::args::{FormatArg, StudyCommand};
use crate::BadInput;

/// Where `study run` writes its results by default: beside the study file.
fn default_results(study: &Path, shard: Shard) -> PathBuf {
    if shard == Shard::ALL {
        study.with_extension("csv")
    } else {
        study.with_extension(format!("shard-{}-of-{}.csv", shard.index, shard.count))
    }
}

/// A progress bar over designs, with rate and ETA, on a terminal only.
fn progress(total: usize) -> indicatif::ProgressBar {
    crate::solver::progress_bar(
        total as u64,
        "{spinner} designs {pos}/{len} [{bar:40}] {per_sec} {elapsed} (eta {eta})",
    )
}

/// A flag that SIGINT, SIGTERM or SIGHUP (a closed terminal) sets: the study stops after
/// the batch it is running, with that batch and the table saved (exit 1, "stopped after
/// k of n designs"). A second signal ends the process at once with 128 + the signal (the
/// journal keeps every finished batch; a temporary file of a write in progress may
/// remain).
fn stop_on_interrupt() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    #[cfg(unix)]
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP] {
        // Registered first, so the first signal finds the flag down and only raises it.
        let _ = signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, flag.clone());
        let _ = signal_hook::flag::register(sig, flag.clone());
    }
    flag
}

pub(crate) fn study(what: StudyCommand) -> Result<()> {
    match what {
        StudyCommand::Run { study, output, threads, shard, batch, allow_large } => {
            let s = Study::from_file(&study)?;
            let shard = shard.unwrap_or(Shard::ALL);
            if batch == 0 {
                return Err(BadInput("--batch = 0: a batch needs at least one design".into()).into());
            }
            let results = output.unwrap_or_else(|| default_results(&study, shard));
            let parquet = results.with_extension("parquet");
            let pb = progress(0);
            let report = |done: usize, total: usize| {
                pb.set_length(total as u64);
                pb.set_position(done as u64);
            };
            let stop = stop_on_interrupt();
            let opts =
                jounce_study::RunOptions { threads, shard, batch, progress: &report, stop: Some(&stop), allow_large };
            let sum = s.run(&results, &parquet, &opts);
            pb.finish_and_clear();
            let sum = sum?;
            crate::output::note(&format!(
                "{}: {} designs{}: {} already done, {} run, {} failed -> {}, {}",
                study.display(),
                sum.total,
                if shard == Shard::ALL { String::new() } else { format!(" in shard {}/{}", shard.index, shard.count) },
                sum.skipped,
                sum.ran,
                sum.failed,
                results.display(),
                parquet.display()
            ));
            Ok(())
        }
        StudyCommand::Optimize { study, output, threads, allow_large } => {
            let s = Study::from_file(&study)?;
            let results = output.unwrap_or_else(|| default_results(&study, Shard::ALL));
            let parquet = results.with_extension("parquet");
            let total = s.optimizer.as_ref().map_or(0, |o| o.spec.generations + 1);
            let report = |g: &jounce_study::optimize::Generation| {
                let hv = match (g.hypervolume, g.best) {
                    (Some(h), _) => format!("hypervolume {h:.6e}"),
                    (None, Some(b)) => format!("best {b:.6e}"),
                    (None, None) => "hypervolume n/a".to_string(),
                };
                crate::output::note(&format!(
                    "generation {}/{}: {} evaluations{}, {} failed, {} infeasible, front {}, {hv}",
                    g.generation,
                    total.saturating_sub(1),
                    g.evaluations,
                    if g.resumed > 0 { format!(" ({} from the results file)", g.resumed) } else { String::new() },
                    g.failed,
                    g.infeasible,
                    g.front
                ));
            };
            let stop = stop_on_interrupt();
            let opts = jounce_study::optimize::OptimizeOptions {
                threads,
                progress: &report,
                stop: Some(&stop),
                allow_large,
                evaluator: None,
            };
            let gens = s.optimize(&results, &parquet, &opts)?;
            let check = if s.check.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} (the front on the check's scenarios)",
                    jounce_study::optimize::check_path(&results).display()
                )
            };
            crate::output::note(&format!(
                "{}: {} generations, {} evaluations -> {}, {}, {}{check}",
                study.display(),
                gens.len(),
                gens.last().map_or(0, |g| g.evaluations),
                results.display(),
                parquet.display(),
                jounce_study::optimize::convergence_path(&results).display()
            ));
            Ok(())
        }
        StudyCommand::Merge { study, shards, output } => {
            let s = Study::from_file(&study)?;
            let paths: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
            let parquet = output.with_extension("parquet");
            let mut inputs = s.inputs.clone();
            inputs.extend(shards.iter().cloned());
            inputs.extend(shards.iter().map(|p| jounce_study::identity::identity_path(p)));
            jounce_study::run::distinct_outputs(&[&output, &parquet], &inputs)?;
            let t = s.merge(&paths)?;
            // The merged table is this study's whole run: it carries its identity too.
            jounce_study::results::write_atomic(
                &jounce_study::identity::identity_path(&output),
                s.identity().to_json().as_bytes(),
            )?;
            jounce_study::results::write_atomic(&output, &t.to_csv())?;
            jounce_study::results::write_atomic(&parquet, &t.to_parquet(&parquet)?)?;
            crate::output::note(&format!(
                "{} shards, {} designs -> {}, {}",
                shards.len(),
                t.rows.len(),
                output.display(),
                parquet.display()
            ));
            Ok(())
        }
        StudyCommand::Pareto { study, results, objectives } => {
            let (s, t) = load(&study, results)?;
            let obj = objectives_or_default(&s, objectives)?;
            let front = front(&s, &t, &obj);
            let shown = Results { rows: front.into_iter().map(|i| t.rows[i].clone()).collect(), ..t };
            crate::output::stdout(&String::from_utf8_lossy(&shown.to_csv()))?;
            Ok(())
        }
        StudyCommand::Plot { study, results, objectives, colour, carpet, out_dir, format } => {
            let path = results.clone().unwrap_or_else(|| default_results(&study, Shard::ALL));
            let (s, t) = load(&study, results)?;
            // A search's convergence, as `study optimize` wrote it beside its results.
            let convergence = match &s.optimizer {
                Some(_) => Some(read_convergence(&jounce_study::optimize::convergence_path(&path))?),
                None => None,
            };
            plot(&s, &t, objectives, colour, carpet, &out_dir, format, convergence)
        }
        StudyCommand::Dampers { out_dir, levels, threads, redraw } => dampers(&out_dir, levels, threads, redraw),
    }
}

/// `study dampers`: runs (or reads) the comparison, writes its table and figures.
fn dampers(out_dir: &Path, levels: usize, threads: usize, redraw: bool) -> Result<()> {
    jounce_study::run::check_threads(threads)?;
    use jounce_study::dampers::{self, Family, Load, Road};
    if !redraw {
        if levels == 0 {
            return Err(BadInput("--levels = 0: at least one scale per family".into()).into());
        }
        // 4 families × 2 loads × 2 roads runs per scale, each a 20-s full run.
        const MAX_LEVELS: usize = 1000;
        if levels > MAX_LEVELS {
            return Err(BadInput(format!(
                "--levels = {levels}: at most {MAX_LEVELS} scales per family (16 runs a scale; 1000 scales are ~3 min \
             on 2 cores)"
            ))
            .into());
        }
    }
    crate::output::prepare_dir(out_dir, "--out-dir")?;
    let (data, figs) = (out_dir.join("dampers"), out_dir.join("figures").join("dampers"));
    let csv_path = data.join("results.csv");
    let points = if redraw {
        let text = jounce_io::read_text(&csv_path, jounce_study::results::RESULTS_LIMIT, "a damper comparison table")
            .map_err(|e| BadInput(format!("--redraw: {e}")))?;
        dampers::from_csv(&text).map_err(|e| BadInput(format!("{}: {e}", csv_path.display())))?
    } else {
        let pb = progress(0);
        pb.set_message("damper comparison");
        let points = dampers::comparison(&dampers::scales(levels), threads).map_err(BadInput)?;
        pb.finish_and_clear();
        std::fs::create_dir_all(&data).with_context(|| format!("cannot create {}", data.display()))?;
        jounce_study::results::write_atomic(&csv_path, dampers::to_csv(&points).as_bytes())?;
        points
    };
    std::fs::create_dir_all(&figs).with_context(|| format!("cannot create {}", figs.display()))?;
    jounce_study::results::write_atomic(&data.join("table.md"), dampers::table(&points).as_bytes())?;
    for (load, road) in Load::ALL.iter().flat_map(|&l| Road::ALL.iter().map(move |&r| (l, r))) {
        let ok = |f: Family| {
            let mut pts: Vec<(f64, (f64, f64))> = points
                .iter()
                .filter(|p| p.family == f && p.road == road && p.load == load)
                .filter_map(|p| p.values.as_ref().ok().map(|v| (p.scale, (v[0], v[1]))))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            pts
        };
        let all: Vec<Vec<f64>> = Family::ALL.iter().flat_map(|&f| ok(f)).map(|(_, (x, y))| vec![x, y]).collect();
        let front = jounce_study::pareto::pareto_front(&all).into_iter().map(|i| (all[i][0], all[i][1])).collect();
        let fig = jounce_figures::study::Families {
            title: format!(
                "Dampers on the {}{}: road holding against comfort",
                match road {
                    Road::Sine => "reference sine (3 cm, 3 Hz, 60 km/h)",
                    Road::ClassC => "ISO 8608 class-C road (80 km/h)",
                },
                match load {
                    Load::Design => "",
                    Load::Laden => ", laden (+400 kg)",
                }
            ),
            x_label: "comfort: Wk r.m.s. at the driver's seat [m/s²]".into(),
            y_label: "road holding: dynamic tire load r.m.s. / static, worse axle".into(),
            families: Family::ALL
                .iter()
                .map(|&f| {
                    let pts = ok(f);
                    let nominal = pts.iter().find(|p| p.0 == 1.0).map(|p| p.1);
                    (f.name().to_string(), pts.into_iter().map(|p| p.1).collect(), nominal)
                })
                .collect(),
            front,
        };
        // The design load's figures keep their names; the laden car's are `_laden`.
        let stem = match load {
            Load::Design => figs.join(format!("pareto_{}", road.name())),
            Load::Laden => figs.join(format!("pareto_{}_laden", road.name())),
        };
        jounce_study::results::write_atomic(&stem.with_extension("svg"), fig.svg()?.as_bytes())?;
        jounce_study::results::write_atomic(&stem.with_extension("png"), &fig.png()?)?;
    }
    let failed = points.iter().filter(|p| p.values.is_err()).count();
    crate::output::note(&format!(
        "{} points ({failed} failed) -> {}, {}, {}",
        points.len(),
        csv_path.display(),
        data.join("table.md").display(),
        figs.display()
    ));
    Ok(())
}

/// The study and its results (by default where `study run` writes them).
fn load(study: &Path, results: Option<PathBuf>) -> Result<(Study, Results)> {
    let s = Study::from_file(study)?;
    let path = results.unwrap_or_else(|| default_results(study, Shard::ALL));
    if !path.exists() {
        return Err(
            BadInput(format!("{}: no results yet (`jounce study run {}`)", path.display(), study.display())).into()
        );
    }
    let t = s.read_results(&path, None)?;
    Ok((s, t))
}

fn objectives_or_default(s: &Study, given: Vec<String>) -> Result<Vec<String>> {
    let names = s.output_names();
    // A search's own objectives, else the first two outputs.
    let searched: Option<Vec<String>> =
        s.optimizer.as_ref().map(|o| o.objectives.iter().map(|&(c, _)| names[c].clone()).collect());
    let obj = match (given.is_empty(), searched) {
        (true, Some(o)) => o,
        (true, None) => names.iter().take(2).cloned().collect(),
        (false, _) => given,
    };
    for o in &obj {
        if !names.contains(o) {
            return Err(
                BadInput(format!("--objectives {o}: not an output of this study (has: {})", names.join(", "))).into()
            );
        }
    }
    Ok(obj)
}

/// The rows (indices into `t.rows`) no other row dominates over `obj` (as
/// [`Study::front`] takes them).
fn front(s: &Study, t: &Results, obj: &[String]) -> Vec<usize> {
    let cols: Vec<usize> = obj.iter().map(|o| t.outputs.iter().position(|n| n == o).expect("checked")).collect();
    s.front(t, &cols)
}

fn factor_index(s: &Study, key: &str, option: &str) -> Result<usize> {
    s.keys().iter().position(|k| k == key).ok_or_else(|| {
        BadInput(format!("{option} {key}: not a factor of this study (has: {})", s.keys().join(", "))).into()
    })
}

/// A search's convergence table: (evaluations, hypervolume) per generation with one, or
/// (evaluations, best objective) for a one-objective search; and which it is.
fn read_convergence(path: &Path) -> Result<(Vec<(f64, f64)>, &'static str)> {
    let text = jounce_io::read_text(path, jounce_io::CONFIG_LIMIT, "a convergence table")
        .map_err(|e| BadInput(format!("{}: {} (`jounce study optimize` writes it)", path.display(), e.reason)))?;
    let bad = |line: usize| BadInput(format!("{} line {line}: not a convergence row", path.display()));
    let (mut points, mut what) = (vec![], "hypervolume of the feasible front");
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 7 {
            return Err(bad(i + 1).into());
        }
        let n: f64 = f[1].parse().map_err(|_| bad(i + 1))?;
        let value = match (f[5], f[6]) {
            ("", "") => continue,
            ("", best) => {
                what = "best feasible objective";
                best
            }
            (hv, _) => hv,
        };
        points.push((n, value.parse().map_err(|_| bad(i + 1))?));
    }
    Ok((points, what))
}

#[allow(clippy::too_many_arguments)]
fn plot(
    s: &Study,
    t: &Results,
    objectives: Vec<String>,
    colour: Option<String>,
    carpet: Vec<String>,
    out_dir: &Path,
    format: FormatArg,
    convergence: Option<(Vec<(f64, f64)>, &'static str)>,
) -> Result<()> {
    use jounce_figures::study::{Carpet, Convergence, Effects, Scatter};
    crate::output::prepare_dir(out_dir, "--out-dir")?;
    let obj = objectives_or_default(s, objectives)?;
    let keys = s.keys();
    let colour = factor_index(s, colour.as_deref().unwrap_or(&keys[0]), "--colour")?;
    let ran: Vec<(&[f64], &[f64])> =
        t.rows.iter().filter_map(|r| r.outcome.as_ref().ok().map(|o| (r.factors.as_slice(), o.as_slice()))).collect();
    if ran.is_empty() {
        return Err(BadInput("no design of the results ran: nothing to plot".into()).into());
    }
    let col = |o: &str| t.outputs.iter().position(|n| n == o).expect("checked");
    // Axes labelled by what the output is and its unit (the metric table's), titles by
    // what is plotted; a factor sampled on a log scale gets a log axis.
    let label = |o: &str| s.labels[s.output_names().iter().position(|n| n == o).expect("checked")].clone();
    let is_log = |i: usize| matches!(s.factors[i].range, Some((_, jounce_study::spec::Scale::Log)));
    let mut written = vec![];
    let mut save = |stem: &str, svg: String, png: Vec<u8>| -> Result<()> {
        if format != FormatArg::Png {
            let p = out_dir.join(format!("{stem}.svg"));
            crate::output::write_output(&p, |w| Ok(w.write_all(svg.as_bytes())?))?;
            written.push(p);
        }
        if format != FormatArg::Svg {
            let p = out_dir.join(format!("{stem}.png"));
            crate::output::write_output(&p, |w| Ok(w.write_all(&png)?))?;
            written.push(p);
        }
        Ok(())
    };
    if obj.len() >= 2 {
        let (a, b) = (col(&obj[0]), col(&obj[1]));
        let front: Vec<(f64, f64)> = front(s, t, &obj[..2])
            .into_iter()
            .filter_map(|i| t.rows[i].outcome.as_ref().ok().map(|o| (o[a], o[b])))
            .collect();
        let sc = Scatter {
            title: format!("{} against {} ({} designs; ringed: the non-dominated)", obj[1], obj[0], ran.len()),
            x_label: label(&obj[0]),
            y_label: label(&obj[1]),
            colour_label: keys[colour].clone(),
            points: ran.iter().map(|(f, o)| (o[a], o[b], f[colour])).collect(),
            colour_log: is_log(colour),
            front,
        };
        save("pareto", sc.svg()?, sc.png()?)?;
    }
    if keys.len() >= 2 {
        let pair = if carpet.is_empty() { vec![keys[0].clone(), keys[1].clone()] } else { carpet };
        if pair.len() != 2 {
            return Err(BadInput(format!("--carpet {}: two factors, comma-separated", pair.join(","))).into());
        }
        let (i, j) = (factor_index(s, &pair[0], "--carpet")?, factor_index(s, &pair[1], "--carpet")?);
        let k = col(&obj[0]);
        let c = Carpet {
            title: format!("{} over {} and {}", obj[0], pair[0], pair[1]),
            x_label: pair[0].clone(),
            y_label: pair[1].clone(),
            value_label: format!("{} [{}]", obj[0], unit_of(&label(&obj[0]))),
            points: ran.iter().map(|(f, o)| (f[i], f[j], o[k])).collect(),
            x_log: is_log(i),
            y_log: is_log(j),
        };
        save("carpet", c.svg()?, c.png()?)?;
    }
    let curves = obj
        .iter()
        .map(|o| {
            let k = col(o);
            (0..keys.len())
                .map(|j| {
                    let x: Vec<f64> = ran.iter().map(|(f, _)| f[j]).collect();
                    let y: Vec<f64> = ran.iter().map(|(_, v)| v[k]).collect();
                    jounce_study::effects::main_effect(&x, &y, 8)
                })
                .collect()
        })
        .collect();
    let e = Effects {
        title: format!("main effects ({} designs)", ran.len()),
        factors: keys.clone(),
        outputs: obj.iter().map(|o| format!("{o} [{}]", unit_of(&label(o)))).collect(),
        curves,
        factor_log: (0..keys.len()).map(is_log).collect(),
    };
    save("effects", e.svg()?, e.png()?)?;
    if let Some((points, what)) = convergence {
        let c = Convergence {
            title: format!("convergence ({} generations)", points.len()),
            y_label: what.to_string(),
            points,
        };
        save("convergence", c.svg()?, c.png()?)?;
    }
    let list: String = written.iter().map(|p| format!("{}\n", p.display())).collect();
    crate::output::stdout(&list)?;
    Ok(())
}

/// The unit in a label's last `[...]`.
fn unit_of(label: &str) -> &str {
    label.rsplit_once('[').and_then(|(_, u)| u.strip_suffix(']')).unwrap_or("")
}
