//! Builds and compiles the bicycle `n` times (default 20) — for instruction-count profiling
//! of the compile itself: `cargo build --profile profiling --examples`, then
//! `valgrind --tool=callgrind target/profiling/examples/compile_loop [in_line|called|build] [n]`
//! and divide by `n`. `in_line`: `jounce_jit::compile` (the RK4 step with its right-hand
//! sides in line); `called`: `compile_for` below `STEP_IN_LINE_BREAK_EVEN` (the step calls
//! the right-hand side); `build`: the build alone, to subtract.
use jounce::vehicles::{build, reference_case, Layout};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(20);
    let mode = args.iter().find(|a| a.parse::<usize>().is_err()).map(String::as_str).unwrap_or("in_line");
    let spec = reference_case();
    for _ in 0..n {
        let model = build(&spec, Layout::Bicycle).unwrap();
        let compiled = match mode {
            "in_line" => jounce_jit::compile(&model),
            "called" => jounce_jit::compile_for(&model, jounce_jit::COMPILE_BREAK_EVEN),
            "build" => false,
            other => panic!("unknown mode {other}: in_line, called or build"),
        };
        assert_eq!(compiled, mode != "build");
        std::hint::black_box(&model);
    }
}
