//! `jounce bench work-precision`: for each solver a ladder of tolerances (or steps),
//! the error against a tight reference, the wall time (median of 3 runs) and the RHS
//! evaluations; CSV and a log–log diagram (error against time) in plain SVG.

use std::f64::consts::LN_10;
use std::fmt::Write as _;
use std::time::Duration;

use jounce_mbd::Model;
use jounce_solvers::{Adaptive, Atol, Method, Rk4, Solver, SolverError, Trace, Trapezoid};

/// One point of the diagram.
#[derive(Clone, Debug)]
pub struct Point {
    /// Solver name.
    pub solver: &'static str,
    /// `rtol 1e-6` or `dt 1e-3`.
    pub setting: String,
    /// Largest position error against the reference on a 10 ms grid [m or rad]; NaN if the run failed.
    pub error: f64,
    /// Median wall time of 3 runs [s].
    pub wall: f64,
    /// RHS evaluations.
    pub rhs: u64,
}

const GRID: f64 = 1e-2;

fn positions(model: &Model, tr: &Trace) -> Vec<Vec<f64>> {
    tr.states.iter().map(|s| s[..model.ndof()].to_vec()).collect()
}

fn timed<S: Solver + Clone>(model: &Model, solver: &S, t_end: f64) -> Option<(Trace, Duration)> {
    let mut times = vec![];
    let mut last = None;
    for _ in 0..3 {
        let mut s = solver.clone();
        let start = std::time::Instant::now();
        let tr = Trace::record(model, &mut s, t_end).ok()?;
        times.push(start.elapsed());
        last = Some(tr);
    }
    times.sort();
    Some((last?, times[1]))
}

/// Runs the ladders on `model` over `[0, t_end]`.
pub fn run(model: &Model, t_end: f64) -> Result<Vec<Point>, SolverError> {
    // Reference: RK4 at 1/64 ms (stable even for the stiff preset, whose limit is 0.145 ms),
    // reported on the same 10 ms grid as every run.
    // A model too stiff for it gets the solver's error, not an empty diagram.
    let reference = Trace::record(model, &mut Rk4::new(1e-3 / 64.0).with_every(640), t_end)?;
    let ref_pos = positions(model, &reference);
    let err = |tr: &Trace| -> f64 {
        let p = positions(model, tr);
        p.iter().zip(&ref_pos).flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)
    };
    let mut out = vec![];
    let mut push = |solver: &'static str, setting: String, r: Option<(Trace, Duration)>| {
        let (error, wall, rhs) = match r {
            Some((tr, t)) => (err(&tr), t.as_secs_f64(), tr.stats.rhs_evals),
            None => (f64::NAN, f64::NAN, 0),
        };
        out.push(Point { solver, setting, error, wall, rhs });
    };
    for dt in [4e-3, 2e-3, 1e-3, 5e-4, 2.5e-4] {
        let every = (GRID / dt).round() as usize;
        push("rk4", format!("dt {dt:e}"), timed(model, &Rk4::new(dt).with_every(every), t_end));
        let mut t = Trapezoid::new(dt);
        t.every = every;
        push("trapezoid", format!("dt {dt:e}"), timed(model, &t, t_end));
    }
    for method in [Method::Tsit45, Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
        for k in 3..=10 {
            let rtol = 10f64.powi(-k);
            let mut s = Adaptive::new(method);
            s.rtol = rtol;
            s.atol = Atol::Scalar(1e-2 * rtol);
            s.dt_out = GRID;
            push(method.name(), format!("rtol {rtol:e}"), timed(model, &s, t_end));
        }
    }
    Ok(out)
}

/// The points as CSV.
pub fn csv(points: &[Point]) -> String {
    let mut s = String::from("solver,setting,error,wall_time_s,rhs_evals\n");
    for p in points {
        let _ = writeln!(s, "{},{},{:e},{:e},{}", p.solver, p.setting, p.error, p.wall, p.rhs);
    }
    s
}

/// A log–log work-precision diagram: error (x) against wall time (y), one line per solver.
pub fn svg(points: &[Point], title: &str) -> String {
    let ok: Vec<&Point> = points.iter().filter(|p| p.error.is_finite() && p.error > 0.0 && p.wall > 0.0).collect();
    let (w, h, l, r, t, b) = (820.0, 560.0, 90.0, 170.0, 50.0, 70.0);
    let lg = |v: f64| v.ln() / LN_10;
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in &ok {
        x0 = x0.min(lg(p.error).floor());
        x1 = x1.max(lg(p.error).ceil());
        y0 = y0.min(lg(p.wall).floor());
        y1 = y1.max(lg(p.wall).ceil());
    }
    if ok.is_empty() {
        (x0, x1, y0, y1) = (-10.0, 0.0, -4.0, 0.0);
    }
    let px = |e: f64| l + (lg(e) - x0) / (x1 - x0).max(1.0) * (w - l - r);
    let py = |s: f64| h - b - (lg(s) - y0) / (y1 - y0).max(1.0) * (h - t - b);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" y=\"28\" text-anchor=\"middle\" font-size=\"16\">{title}</text>\n",
        (l + w - r) / 2.0
    );
    for d in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(d));
        let _ = writeln!(s, "<line x1=\"{x:.1}\" y1=\"{t}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{}\" text-anchor=\"middle\">1e{d}</text>", h - b, h - b + 18.0);
    }
    for d in (y0 as i32)..=(y1 as i32) {
        let y = py(10f64.powi(d));
        let _ = writeln!(s, "<line x1=\"{l}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">1e{d}</text>", w - r, l - 8.0, y + 4.0);
    }
    let _ = writeln!(
        s,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>",
        w - l - r,
        h - t - b
    );
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">max position error against the reference [m, rad]</text>",
        (l + w - r) / 2.0,
        h - 20.0
    );
    let _ = writeln!(
        s,
        "<text transform=\"translate(24 {}) rotate(-90)\" text-anchor=\"middle\">wall time, median of 3 [s]</text>",
        (t + h - b) / 2.0
    );
    let colors = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
    let mut names: Vec<&str> = vec![];
    for p in points {
        if !names.contains(&p.solver) {
            names.push(p.solver);
        }
    }
    for (i, name) in names.iter().enumerate() {
        let c = colors[i % colors.len()];
        let pts: Vec<String> =
            ok.iter().filter(|p| p.solver == *name).map(|p| format!("{:.1},{:.1}", px(p.error), py(p.wall))).collect();
        if !pts.is_empty() {
            let _ =
                writeln!(s, "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"2\" points=\"{}\"/>", pts.join(" "));
            for q in &pts {
                let (a, bb) = q.split_once(',').unwrap_or(("0", "0"));
                let _ = writeln!(s, "<circle cx=\"{a}\" cy=\"{bb}\" r=\"3.5\" fill=\"{c}\"/>");
            }
        }
        let ly = t + 20.0 + 22.0 * i as f64;
        let _ = writeln!(s, "<line x1=\"{}\" y1=\"{ly}\" x2=\"{}\" y2=\"{ly}\" stroke=\"{c}\" stroke-width=\"3\"/><text x=\"{}\" y=\"{}\">{name}</text>", w - r + 15.0, w - r + 40.0, w - r + 48.0, ly + 4.0);
    }
    s.push_str("</svg>\n");
    s
}
