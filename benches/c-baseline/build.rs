//! Compiles c/reference.c as a C programmer tuning for this machine would:
//! `-O3 -march=native` (and C's default floating-point contraction, so fused
//! multiply-adds where the compiler sees them). The flags are the peer's, not ours: a
//! ratio against this program is a ratio against the best a C compiler does with it.
fn main() {
    println!("cargo:rerun-if-changed=c/reference.c");
    cc::Build::new()
        .file("c/reference.c")
        .opt_level(3)
        .flag_if_supported("-march=native")
        .flag_if_supported("-fno-math-errno")
        .warnings(true)
        .compile("jounce_c_reference");
}
