//! Cost and accuracy of every solver on the reference case (5 s): wall time
//! (median of 5 runs), RHS evaluations, and the largest error of the body and
//! wheel positions against a tight solution (RK4 at 1/64 ms on the breakpoints).
//!
//! Run: `cargo run --release --example solver_table [-- bicycle|full|stiff]`

use std::time::{Duration, Instant};

use jounce::mbd::Model;
use jounce::solvers::{Adaptive, Atol, Method, Rk4, Solver, SolverStats, Trace, Trapezoid};
use jounce::vehicles::{build, preset, Layout};

fn timed<S: Solver + Clone>(model: &Model, solver: &S, t_end: f64) -> Result<(Trace, Duration), String> {
    let mut times = vec![];
    let mut last = None;
    for _ in 0..5 {
        let mut s = solver.clone();
        let start = Instant::now();
        let tr = Trace::record(model, &mut s, t_end).map_err(|e| e.to_string())?;
        times.push(start.elapsed());
        last = Some(tr);
    }
    times.sort();
    Ok((last.unwrap(), times[2]))
}

fn position_error(a: &Trace, b: &Trace) -> f64 {
    let cols: Vec<usize> = (0..a.names.len())
        .filter(|&i| {
            let n = &a.names[i];
            (n.starts_with("body.") || n.starts_with("wheel.")) && !n.contains("_dot") && !n.contains("_ddot")
        })
        .collect();
    a.rows.iter().zip(&b.rows).flat_map(|(x, y)| cols.iter().map(move |&c| (x[c] - y[c]).abs())).fold(0.0, f64::max)
}

fn main() {
    let which = std::env::args().nth(1).unwrap_or_else(|| "bicycle".into());
    let (spec, layout) = match which.as_str() {
        "full" => (preset("reference").unwrap(), Layout::Full),
        "stiff" => (preset("stiff").unwrap(), Layout::Bicycle),
        _ => (preset("reference").unwrap(), Layout::Bicycle),
    };
    let model = build(&spec, layout).expect("model");
    let t_end = 5.0;
    let tight = Trace::record(&model, &mut Rk4::new(1e-3 / 64.0).with_every(64), t_end).unwrap();
    println!("case: {which}, 5 s, output every 1 ms; error: max |Δ| of body and wheel positions [m, rad]\n");
    println!("| solver | setting | wall time [ms] | RHS evals | steps | error |");
    println!("|---|---|---:|---:|---:|---:|");
    let line = |name: &str, setting: &str, r: Result<(Trace, Duration), String>| match r {
        Ok((tr, t)) => {
            let st: SolverStats = tr.stats;
            println!(
                "| {name} | {setting} | {:.2} | {} | {} | {:.2e} |",
                t.as_secs_f64() * 1e3,
                st.rhs_evals,
                st.steps,
                position_error(&tr, &tight)
            );
        }
        Err(e) => println!("| {name} | {setting} | fails: {} | | | |", e.chars().take(60).collect::<String>()),
    };
    line("rk4", "dt 1 ms", timed(&model, &Rk4::new(1e-3), t_end));
    line("trapezoid", "dt 1 ms", timed(&model, &Trapezoid::new(1e-3), t_end));
    for method in [Method::Tsit45, Method::Bdf, Method::Esdirk34, Method::TrBdf2] {
        for rtol in [1e-6, 1e-9] {
            let mut s = Adaptive::new(method);
            s.rtol = rtol;
            s.atol = Atol::Scalar(1e-2 * rtol);
            line(method.name(), &format!("rtol {rtol:e}"), timed(&model, &s, t_end));
        }
    }
}
