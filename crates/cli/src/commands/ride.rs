//! The `ride` command: comfort, road holding and working space of a run.

use std::path::{Path, PathBuf};

use anyhow::Result;
use jounce_figures::LogLog;
use jounce_ride::{ride_metrics, RideMetrics, Seat};

use crate::args::RunArgs;
use crate::{output, BadInput};

/// `jounce ride`: runs the case and prints its ride metrics (a table, or JSON); with
/// `plot_dir`, draws the road's PSD against the ISO 8608 classes, the weightings, and
/// each seat's acceleration PSD (run and prediction) there as SVG.
pub(crate) fn ride(
    args: RunArgs,
    seats: Vec<Seat>,
    skip: f64,
    json: bool,
    plot_dir: Option<PathBuf>,
    exposure_h: Option<f64>,
) -> Result<()> {
    if let Some(h) = exposure_h {
        if !(h.is_finite() && h > 0.0 && h <= 24.0) {
            return Err(
                BadInput(format!("--exposure-h = {h}: a daily exposure in hours, above 0 and at most 24")).into()
            );
        }
    }
    if let Some(d) = &plot_dir {
        crate::output::prepare_dir(d, "--plot-dir")?;
    }
    let case = args.case(None, Some(skip))?;
    let model = RunArgs::model(&case)?;
    // A seat the body cannot carry is refused before the run: off the body's footprint
    // (50 m ahead of the CG gave a Wk of 3e6 m/s²), a name given twice, a point the
    // model's body does not have.
    let spec = &case.car;
    let car_seats = Seat::of_config(spec);
    for (i, s) in seats.iter().enumerate() {
        spec.point_on_body(&format!("--seat {}", s.name), s.x, s.y).map_err(|e| BadInput(e.to_string()))?;
        if seats[..i].iter().any(|t| t.name == s.name) {
            return Err(BadInput(format!("--seat {}: given twice: each seat needs its own name", s.name)).into());
        }
        if car_seats.iter().any(|t| t.name == s.name) {
            return Err(BadInput(format!(
                "--seat {}: the car's config has a [[seat]] of that name: name the point otherwise",
                s.name
            ))
            .into());
        }
    }
    // The car's own seats on their cushions, then the points asked for; the body's
    // centre of mass where there is neither.
    let seats: Vec<Seat> = car_seats.into_iter().chain(seats).collect();
    let seats = if seats.is_empty() { vec![Seat::floor("cg", 0.0, 0.0)] } else { seats };
    jounce_ride::run::check_seats(&model, &seats).map_err(|e| BadInput(e.to_string()))?;
    let mut run = args.start(&case, &model, None, true, model.channels().len())?;
    let trace = crate::solver::record(&mut run, &model, case.t_end)?;
    let m = ride_metrics(&model, &trace, &seats, skip).map_err(|e| BadInput(e.to_string()))?;
    // One equivalent linearisation for the predicted metrics and the plotted PSDs.
    let psd_freqs: Vec<f64> =
        if plot_dir.is_some() { (0..=300).map(|k| 0.1 * (500f64).powf(k as f64 / 300.0)).collect() } else { vec![] };
    let predicted = prediction(spec, &model, &seats, &psd_freqs)?;
    if let Some(dir) = &plot_dir {
        let psd = match &predicted {
            Some(Ok(p)) => Some(&p.seat_psd),
            _ => None,
        };
        plots(spec, &model, &trace, &seats, skip, dir, psd.map(|p| (psd_freqs.as_slice(), p.as_slice())))?;
    }
    let health: Vec<(String, jounce_ride::health::Health)> = exposure_h
        .map(|h| {
            m.seats
                .iter()
                .map(|c| (c.seat.name.clone(), jounce_ride::health::health(c.wk_rms, c.vdv, m.duration + m.dt, h)))
                .collect()
        })
        .unwrap_or_default();
    if json {
        let mut v = to_json(&m);
        if exposure_h.is_some() {
            v["health"] = serde_json::Value::Array(
                health
                    .iter()
                    .map(|(n, h)| {
                        serde_json::json!({
                            // wk_rms as the metric; the day's VDV is not the window's `vdv`.
                            "name": n, "exposure_h": h.exposure_h, "wk_rms": h.wk_rms,
                            "rms_zone": [h.rms_zone.0, h.rms_zone.1], "rms_verdict": h.rms.name(),
                            "daily_vdv": h.vdv, "vdv_zone": [jounce_ride::health::VDV_ZONE.0, jounce_ride::health::VDV_ZONE.1],
                            "vdv_verdict": h.vdv_zone.name(),
                            "units": { "exposure_h": "h", "wk_rms": "m/s^2", "rms_zone": "m/s^2", "daily_vdv": "m/s^1.75", "vdv_zone": "m/s^1.75" },
                        })
                    })
                    .collect(),
            );
        }
        match &predicted {
            Some(Ok(p)) => {
                let seat_value = |n: &str| p.seat_values.iter().find(|s| s.0 == n).map(|s| s.1);
                v["frequency_domain"] = serde_json::json!({
                    "method": "statistical (Gaussian) equivalent linearisation: an approximation",
                    "iterations": p.linearisation.iterations,
                    // The metrics' own names (a prediction has their r.m.s. values).
                    "seats": p.seats.iter().map(|(n, v)| serde_json::json!({ "name": n, "wk_rms": v, "seat_value": seat_value(n) })).collect::<Vec<_>>(),
                    "tires": p.tires.iter().map(|(n, v)| serde_json::json!({ "name": n, "tire_dynamic": v })).collect::<Vec<_>>(),
                    "struts": p.struts.iter().map(|(n, v)| serde_json::json!({ "name": n, "strut_rms": v })).collect::<Vec<_>>(),
                });
            }
            // No number a script could read as a prediction: null, and why.
            Some(Err(reason)) => {
                v["frequency_domain"] = serde_json::Value::Null;
                v["frequency_domain_note"] = serde_json::Value::String(reason.clone());
            }
            None => {}
        }
        crate::output::stdout(&format!("{v}\n"))?;
    } else {
        let mut text = table(&m);
        if let Some(h) = exposure_h {
            use std::fmt::Write;
            let zone = jounce_ride::health::rms_zone(h);
            let _ = write!(
                text,
                "\nhealth guidance (ISO 2631-1 Annex B) for {h} h a day: the caution zone is {:.3}–{:.3} m/s2 \
                 r.m.s. (Eq. B.1) and {}–{} m/s1.75 VDV (Eq. B.2)\n",
                zone.0,
                zone.1,
                jounce_ride::health::VDV_ZONE.0,
                jounce_ride::health::VDV_ZONE.1
            );
            for (n, h) in &health {
                let _ = writeln!(
                    text,
                    "seat {n:<16} Wk rms {:.4} m/s2 ({})  VDV over the day {:.3} m/s1.75 ({})",
                    h.wk_rms,
                    h.rms.name(),
                    h.vdv,
                    h.vdv_zone.name()
                );
            }
        }
        if let Some(Err(reason)) = &predicted {
            use std::fmt::Write;
            let _ = write!(text, "\nfrequency domain: no prediction ({reason})\n");
        }
        if let Some(Ok(p)) = &predicted {
            use std::fmt::Write;
            let _ = write!(
                text,
                "\nfrequency domain (the road's ISO 8608 PSD; the car equivalently linearised on it, {} iterations: \
                 an approximation of a nonlinear car)\n",
                p.linearisation.iterations
            );
            for (n, v) in &p.seats {
                let seat = p.seat_values.iter().find(|s| &s.0 == n);
                let seat = seat.map_or_else(String::new, |s| format!("  seat_value {:.4}", s.1));
                let _ = writeln!(text, "seat  {n:<16} wk_rms {v:.4} m/s^2{seat}");
            }
            for (n, v) in &p.tires {
                let _ = writeln!(text, "tire  {n:<16} tire_dynamic {v:.4}");
            }
            for (n, v) in &p.struts {
                let _ = writeln!(text, "strut {n:<16} strut_rms {v:.4e} m");
            }
        }
        crate::output::stdout(&text)?;
    }
    Ok(())
}

/// The frequency-domain prediction, where the case's road is an ISO 8608 road (its
/// second track the same, parallel on an isotropic surface, or independent); with a caveat where a damper has no damping at rest (a quadratic
/// damper's tangent is zero there, so its linearisation is undamped).
/// The frequency-domain prediction on an ISO 8608 road, or why there is none for this car.
type Prediction = std::result::Result<jounce_ride::spectral::Predicted, String>;

fn prediction(
    spec: &jounce_vehicles::VehicleSpec,
    model: &jounce_vehicles::CarModel,
    seats: &[Seat],
    psd_freqs: &[f64],
) -> Result<Option<Prediction>> {
    if !spec.road.left.is_iso8608() {
        return Ok(None);
    }
    let road = spec.road.left.iso8608("road.left")?;
    // The second track's coherence with the first: the same road (1), the parallel track
    // of an isotropic surface (u·K₁(u)), or an independent road of the same PSD (0).
    let width = spec.body.track_front;
    let coherence: Box<dyn Fn(f64) -> f64> = match &spec.road.right {
        None => Box::new(|_| 1.0),
        Some(r) if *r == spec.road.left => Box::new(|_| 1.0),
        Some(jounce_vehicles::spec::ProfileSpec::Iso8608Parallel { track_width }) => {
            let b = track_width.unwrap_or(width);
            Box::new(move |n| jounce_roads::iso8608::isotropic_coherence(n, b))
        }
        Some(r) if r.is_iso8608() => {
            let other = r.iso8608("road.right")?;
            if (jounce_roads::Iso8608 { seed: road.seed, ..other }) != road {
                return Ok(None);
            }
            Box::new(|_| 0.0)
        }
        Some(_) => return Ok(None),
    };
    if let Some(reason) = jounce_ride::spectral::no_prediction(model) {
        return Ok(Some(Err(reason)));
    }
    let band = (road.n_min, road.n_max);
    let p = jounce_ride::spectral::predict(model, |n| road.psd(n), coherence, band, seats, 20_000, psd_freqs)
        .map_err(|e| BadInput(e.to_string()))?;
    Ok(Some(Ok(p)))
}

/// The metrics as the table `jounce ride` prints (and the report shows): one block per
/// kind (seats, rotations, tires, struts), a column per metric of [`jounce_ride::METRICS`]
/// headed by its name and unit.
pub(crate) fn table(m: &RideMetrics) -> String {
    use jounce_ride::catalog::{of, Of};
    let mut s = format!(
        "ride metrics over {:.3} s from t = {:.3} s (ISO 2631-1; `jounce outputs` explains each)\n",
        m.duration, m.from
    );
    let items = m.items();
    for kind in Of::ALL {
        let rows: Vec<_> = items.iter().filter(|i| i.of == kind).collect();
        if rows.is_empty() {
            continue;
        }
        let heads: Vec<String> = of(kind).map(|d| format!("{} [{}]", d.name, d.unit)).collect();
        let width: Vec<usize> = heads.iter().map(|h| h.len().max(10)).collect();
        s += &format!("\n{:<16}", kind.plural());
        for (h, w) in heads.iter().zip(&width) {
            s += &format!(" {h:>w$}");
        }
        s += "\n";
        for r in rows {
            s += &format!("{:<16}", r.name);
            for ((_, v), w) in r.values.iter().zip(&width) {
                s += &format!(" {:>w$}", v.map_or_else(|| "-".to_string(), number));
            }
            s += "\n";
        }
    }
    if m.seats.iter().any(|c| c.seat.cushion) {
        s += "(a seat with a seat_value is the car's [[seat]], on its cushion; the others are points of the body)\n";
    }
    s
}

/// A value for the table: four decimals where that shows four digits, else scientific.
fn number(v: f64) -> String {
    if v == 0.0 || (1e-2..1e5).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

/// The metrics as JSON: `from`, `duration`, `dt` \[s\], per kind a list of items each with
/// its `name` and its metrics by their names in [`jounce_ride::METRICS`] (`null` where one
/// does not apply), a seat with its position and whether it is on a cushion, and `units`:
/// each metric's unit by name.
fn to_json(m: &RideMetrics) -> serde_json::Value {
    use jounce_ride::catalog::Of;
    use serde_json::{json, Map, Value};
    let mut out = Map::new();
    out.insert("from".into(), json!(m.from));
    out.insert("duration".into(), json!(m.duration));
    out.insert("dt".into(), json!(m.dt));
    let items = m.items();
    for kind in Of::ALL {
        let list: Vec<Value> = items
            .iter()
            .filter(|i| i.of == kind)
            .map(|i| {
                let mut o = Map::new();
                o.insert("name".into(), json!(i.name));
                if let Some(s) = m.seats.iter().find(|s| kind == Of::Seat && s.seat.name == i.name) {
                    o.insert("x".into(), json!(s.seat.x));
                    o.insert("y".into(), json!(s.seat.y));
                    o.insert("on_cushion".into(), json!(s.seat.cushion));
                }
                for (d, v) in &i.values {
                    o.insert(d.name.into(), json!(v));
                }
                Value::Object(o)
            })
            .collect();
        out.insert(kind.plural().into(), Value::Array(list));
    }
    let mut units: Map<String, Value> =
        jounce_ride::METRICS.iter().map(|d| (d.name.to_string(), json!(d.unit))).collect();
    for k in ["from", "duration", "dt"] {
        units.insert(k.into(), json!("s"));
    }
    for k in ["x", "y"] {
        units.insert(k.into(), json!("m"));
    }
    out.insert("units".into(), Value::Object(units));
    Value::Object(out)
}

/// The ride plots: `road_psd`, `weightings`, `seat_psd` (SVG and PNG) in `dir`; the
/// seats' predicted PSDs at their frequencies beside the run's, where there is a
/// prediction.
fn plots(
    spec: &jounce_vehicles::VehicleSpec,
    model: &jounce_vehicles::CarModel,
    trace: &jounce_solvers::Trace,
    seats: &[Seat],
    skip: f64,
    dir: &Path,
    predicted: Option<(&[f64], &[Vec<f64>])>,
) -> Result<()> {
    use jounce_ride::Weighting;
    use jounce_roads::spectrum::welch;
    let iso = if spec.road.left.is_iso8608() { Some(spec.road.left.iso8608("road.left")?) } else { None };
    // The road: each sampled track's Welch PSD, the class's Gd and the class boundaries.
    let mut lines = vec![];
    for (name, track) in ["left", "right"].iter().zip(model.tracks()) {
        if let jounce_mbd::Profile::Sampled(s) = track.profile() {
            let x = s.stations();
            let dx = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
            let (f, p) = welch(s.heights(), dx, 2048.min(x.len() / 4).max(4));
            // The generated band only (beyond it the spline's residue is ~1e-15 of it).
            let (lo, hi) = iso.as_ref().map_or((0.0, f64::INFINITY), |r| (r.n_min, r.n_max));
            let pts = f.into_iter().zip(p).filter(|(n, _)| (lo..=hi).contains(n)).collect();
            lines.push((format!("road.{name} (Welch)"), pts));
        }
    }
    if lines.is_empty() {
        crate::output::note("warning: no sampled road: road_psd.svg not drawn");
    } else {
        let (n0, n1) =
            iso.as_ref().map_or((jounce_roads::iso8608::N_MIN, jounce_roads::iso8608::N_MAX), |r| (r.n_min, r.n_max));
        let grid: Vec<f64> = (0..=60).map(|k| n0 * (n1 / n0).powf(k as f64 / 60.0)).collect();
        if let Some(r) = &iso {
            lines.push(("Gd(n) of the road".into(), grid.iter().map(|&n| (n, r.psd(n))).collect()));
        }
        // The boundaries around the road's class (all of them for a road file).
        let class = iso.as_ref().map(|r| (r.gd_n0 / 16e-6).log(4.0).round() as i64);
        for (k, pair) in ["A/B", "B/C", "C/D", "D/E", "E/F", "F/G", "G/H"].iter().enumerate() {
            if class.is_some_and(|c| k as i64 != c && k as i64 != c - 1) {
                continue;
            }
            let g = 32e-6 * 4f64.powi(k as i32);
            lines.push((format!("class boundary {pair}"), grid.iter().map(|&n| (n, g * (n / 0.1).powi(-2))).collect()));
        }
        let plot = LogLog {
            title: "road displacement PSD against the ISO 8608 classes".into(),
            x_label: "spatial frequency n [cycles/m]".into(),
            y_label: "Gd [m^3]".into(),
            lines,
        };
        write_svg(&dir.join("road_psd.svg"), &plot)?;
    }
    let freqs: Vec<f64> = (0..=400).map(|k| 0.05 * (4000f64).powf(k as f64 / 400.0)).collect();
    let plot = LogLog {
        title: "ISO 2631-1 frequency weightings".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "weighting factor [-]".into(),
        lines: [Weighting::WK, Weighting::WD, Weighting::WE, Weighting::WF]
            .iter()
            // Down to 1e-3: below it a weighting has stopped counting.
            .map(|w| (w.name.to_string(), freqs.iter().map(|&f| (f, w.factor(f))).filter(|p| p.1 >= 1e-3).collect()))
            .collect(),
    };
    write_svg(&dir.join("weightings.svg"), &plot)?;
    let mut lines = vec![];
    for (i, s) in seats.iter().enumerate() {
        let (a, dt) = jounce_ride::run::seat_signal(model, trace, s, skip).map_err(|e| BadInput(e.to_string()))?;
        let (f, p) = welch(&a, dt, 16384.min(a.len() / 4).max(4));
        let keep = |f: &f64| *f >= 0.1 && *f <= 50.0;
        lines.push((format!("seat {} (run)", s.name), f.into_iter().zip(p).filter(|q| keep(&q.0)).collect()));
        if let Some((fs, p)) = predicted {
            lines
                .push((format!("seat {} (equivalent linear)", s.name), fs.iter().copied().zip(p[i].clone()).collect()));
        }
    }
    let plot = LogLog {
        title: "seat vertical acceleration PSD".into(),
        x_label: "frequency [Hz]".into(),
        y_label: "PSD [(m/s^2)^2/Hz]".into(),
        lines,
    };
    write_svg(&dir.join("seat_psd.svg"), &plot)
}

/// The plot as `path` (SVG) and beside it as PNG.
fn write_svg(path: &Path, plot: &LogLog) -> Result<()> {
    let svg = plot.svg().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    output::write_output(path, |w| Ok(w.write_all(svg.as_bytes())?))?;
    let png = plot.png().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    output::write_output(&path.with_extension("png"), |w| Ok(w.write_all(&png)?))
}
