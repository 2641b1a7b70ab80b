//! The reference run hand-written in C (`c/reference.c`, built by `build.rs` with
//! `-O3 -march=native`): the peer of the throughput benches (issue "throughput"). One
//! safe function over it; the root's `tests/handwritten.rs` checks the C program follows
//! the generic model to round-off, so a ratio against it compares the same work.
#![allow(unsafe_code)]

extern "C" {
    fn jounce_c_reference_run(x: *mut f64, dt: f64, t_end: f64, states: *mut f64) -> usize;
    /// The same source built with `-ffp-contract=off` (build.rs).
    fn jounce_c_reference_run_unfused(x: *mut f64, dt: f64, t_end: f64, states: *mut f64) -> usize;
}

/// Steps of [`run`] over `[0, t_end]` at `dt` (the last one shortened to land on `t_end`).
pub fn steps(dt: f64, t_end: f64) -> usize {
    (t_end / dt - 1e-9).ceil() as usize
}

/// Runs the C program's RK4 from `x` (the bicycle's state `[z, α, z_f, z_r, ż, α̇, ż_f,
/// ż_r]`, overwritten with the final state) over `[0, t_end]` at `dt` \[s\]; with `states`,
/// the state after every step, 8 values a step.
///
/// # Panics
/// If `states` is given with fewer than `8 · steps(dt, t_end)` values, or `dt`, `t_end`
/// are not positive and finite (a bench's own mistake).
pub fn run(x: &mut [f64; 8], dt: f64, t_end: f64, states: Option<&mut [f64]>) -> usize {
    run_with(jounce_c_reference_run, x, dt, t_end, states)
}

/// [`run`] by the same C source compiled with `-ffp-contract=off`: every product rounded
/// before it is added, no fused multiply-add (as jounce and Rust compute). What C is
/// worth on this machine doing the arithmetic jounce does.
///
/// # Panics
/// As [`run`].
pub fn run_unfused(x: &mut [f64; 8], dt: f64, t_end: f64, states: Option<&mut [f64]>) -> usize {
    run_with(jounce_c_reference_run_unfused, x, dt, t_end, states)
}

type RunFn = unsafe extern "C" fn(*mut f64, f64, f64, *mut f64) -> usize;

fn run_with(f: RunFn, x: &mut [f64; 8], dt: f64, t_end: f64, states: Option<&mut [f64]>) -> usize {
    assert!(dt > 0.0 && dt.is_finite() && t_end > 0.0 && t_end.is_finite(), "dt {dt}, t_end {t_end}");
    let n = steps(dt, t_end);
    let out = match states {
        Some(s) => {
            assert!(s.len() >= 8 * n, "room for {n} states");
            s.as_mut_ptr()
        }
        None => std::ptr::null_mut(),
    };
    // SAFETY: `x` holds the 8 doubles the C function reads and writes; `out` is null or
    // has room for the `n` states it writes (checked above), and it keeps no pointer.
    unsafe { f(x.as_mut_ptr(), dt, t_end, out) }
}
