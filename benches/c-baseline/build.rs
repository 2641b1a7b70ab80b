//! Compiles c/reference.c as a C programmer tuning for this machine would:
//! `-O3 -march=native` (and C's default floating-point contraction, so fused
//! multiply-adds where the compiler sees them). The flags are the peer's, not ours: a
//! ratio against this program is a ratio against the best a C compiler does with it.
//!
//! The same file is built a second time with `-ffp-contract=off` (every product rounded
//! before it is added, as Rust and jounce compute), its function renamed by the
//! preprocessor: the ratio between the two is what fused multiply-adds alone give C,
//! which jounce cannot take without changing its results' last bits.
fn main() {
    println!("cargo:rerun-if-changed=c/reference.c");
    let build = |contract: bool| {
        let mut b = cc::Build::new();
        b.file("c/reference.c").opt_level(3).flag_if_supported("-march=native").flag_if_supported("-fno-math-errno");
        if !contract {
            b.flag("-ffp-contract=off").define("jounce_c_reference_run", "jounce_c_reference_run_unfused");
        }
        b.warnings(true);
        b
    };
    build(true).compile("jounce_c_reference");
    build(false).compile("jounce_c_reference_unfused");
}
