//! Memory: one simulated hour of the full car (RK4 at 1 ms) with output decimated to
//! 100 Hz, streamed to a CSV file row by row — no whole-trace buffer, so memory stays
//! flat. Prints the peak resident set size (VmHWM) before and after the run.
//!
//! Run: `cargo run --release --example long_run [-- seconds [file]]`

use std::io::{BufWriter, Write};

use jounce::solvers::{simulate, Rk4};
use jounce::vehicles::{build, reference_case, Layout};

fn peak_rss_kb() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seconds: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(3600.0);
    let path = std::env::args()
        .nth(2)
        .unwrap_or_else(|| std::env::temp_dir().join("jounce_long_run.csv").display().to_string());
    let model = build(&reference_case(), Layout::Full)?;
    // A long fixed-step run: the caller compiles the right-hand side (solvers never do).
    jounce_jit::compile_for(&model, (4.0 * seconds / 1e-3) as u64);
    let before = peak_rss_kb();
    let start = std::time::Instant::now();
    let mut w = BufWriter::new(std::fs::File::create(&path)?);
    let names: Vec<&str> = model.channels().iter().map(|c| c.name.as_str()).collect();
    writeln!(w, "{}", names.join(","))?;
    let mut rows = 0u64;
    let stats = simulate(&model, &mut Rk4::new(1e-3).with_every(10), seconds, |row| {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                w.write_all(b",")?;
            }
            write!(w, "{v:e}")?;
        }
        w.write_all(b"\n")?;
        rows += 1;
        Ok(())
    })?;
    w.flush()?;
    let size = std::fs::metadata(&path)?.len();
    println!(
        "{seconds} s simulated in {:.1} s ({} steps), {rows} rows, {:.1} MB written to {path}",
        start.elapsed().as_secs_f64(),
        stats.steps,
        size as f64 / 1e6
    );
    println!("peak RSS: {before} kB before the run, {} kB after", peak_rss_kb());
    Ok(())
}
