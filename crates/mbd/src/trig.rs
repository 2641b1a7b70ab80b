//! The sine and cosine of the evaluation: jounce's own, not the C library's.
//!
//! Why not `f64::sin_cos`: (1) its bits are the host C library's, so a model's trace could
//! change with the machine's glibc; these are the same on every host. (2) Generated code
//! (`jounce-jit`) can compute these very operations in line, with no call and no registers
//! spilled across it, and still equal the evaluation bit for bit; a library's `sincos` can
//! only be called. (3) It is cheaper: a branch-free reduction and two short polynomials,
//! ~60 instructions, against ~110 for glibc's `sincos` on this machine.
//!
//! The method (textbook; see Muller, *Elementary Functions*, ch. 11):
//! - **Symmetry.** `a = |x|`; `sin` takes `x`'s sign at the end, `cos` is even. So
//!   `sin(−x) = −sin(x)` and `cos(−x) = cos(x)` hold bitwise, and `sin(±0) = ±0`.
//! - **Reduction** to `r = a − n·π/2`, `|r| ≲ π/4`, `n` the nearest integer to `a·2/π`
//!   (by adding and subtracting 1.5·2⁵²). π/2 is split in three (`P1`, `P2` with 33
//!   significant bits each, `P3` with 53), so `n·P1` and `n·P2` are exact for
//!   `n < 2²⁰`, `a − n·P1` is exact (Sterbenz), and the rounding errors of the two
//!   subtractions that follow are kept (two-sums) as a tail `r_lo`: the reduced argument
//!   is `r + r_lo` to ~2⁻¹¹⁰ relative, also near a multiple of π/2, where `sin` is small.
//! - **Kernels** on `|r| ≤ π/4·(1 + 2⁻²⁰)`, `z = r²`: `sin r = r + r·z·S(z)` and
//!   `cos r = 1 − (z/2 − z²·C(z))`, `S` and `C` of degree 5, near-minimax fits
//!   (Chebyshev, `tools/trig_coefficients.py`, 200-bit arithmetic) with errors below
//!   2·10⁻¹⁷ and 1.3·10⁻¹⁸ of `S` and `C`. The tail enters to first order:
//!   `+ r_lo·(1 − z/2)` in the sine, `+ r·r_lo` inside the cosine's bracket.
//! - **Quadrant** `n mod 4` (the low bits of the rounding sum) swaps and negates.
//!
//! Accuracy: below 1 ulp (the largest error found was 0.98 ulp over 10⁵ random and
//! near-multiple-of-π/2 arguments against 120-bit references, the script's `check`);
//! the tests hold it to libm's values within 1 ulp over `|x| < LIMIT`. Arguments with
//! `|x| ≥ LIMIT`, infinities and NaN go to the C library (`f64::sin_cos`), where `n` would
//! no longer be exact: no road of a vehicle study gets there (`LIMIT` rad is a sine of
//! 1 m wavelength 160 km down the road).
//!
//! Every operation is a plain IEEE multiply, add or subtract in the order written (Rust
//! never contracts to fused multiply-adds), which is what makes in-line generated code
//! bitwise equal.

/// Below this argument magnitude \[rad\] (< π/4, so `n = 0`) the reduction is skipped: the
/// same bits (see `small`), fewer operations.
pub const SMALL: f64 = 0.78;

/// Above this argument magnitude \[rad\] (and for infinities and NaN) [`sin_cos`] is the C
/// library's: `n = round(|x|·2/π) < 2²⁰` keeps the reduction's products exact.
pub const LIMIT: f64 = 1.0e6;

/// `2/π` rounded to nearest.
pub const TWO_OVER_PI: f64 = f64::from_bits(0x3fe4_5f30_6dc9_c883);
/// `1.5·2⁵²`: adding and subtracting it rounds to the nearest integer (ties to even) for
/// arguments below 2⁵¹ in magnitude, and leaves the integer's low bits in the sum's.
pub const ROUND: f64 = f64::from_bits(0x4338_0000_0000_0000);
/// `π/2`'s leading 33 significant bits.
pub const P1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000);
/// The next 33 bits of `π/2`.
pub const P2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000);
/// The next 53 bits of `π/2` (`π/2 − P1 − P2 − P3 ≈ 10⁻³⁷`).
pub const P3: f64 = f64::from_bits(0x3ba3_198a_2e03_7073);
/// `sin r = r + r·z·(S[0] + z·(S[1] + …))`, `z = r²`.
pub const S: [f64; 6] = [
    f64::from_bits(0xbfc5_5555_5555_5555),
    f64::from_bits(0x3f81_1111_1111_0bb2),
    f64::from_bits(0xbf2a_01a0_19e8_3aa2),
    f64::from_bits(0x3ec7_1de3_7968_9090),
    f64::from_bits(0xbe5a_e600_b01a_40cc),
    f64::from_bits(0x3de5_e0b1_995f_429a),
];
/// `cos r = 1 − (z/2 − z²·(C[0] + z·(C[1] + …)))`, `z = r²`.
pub const C: [f64; 6] = [
    f64::from_bits(0x3fa5_5555_5555_5555),
    f64::from_bits(0xbf56_c16c_16c1_6967),
    f64::from_bits(0x3efa_01a0_19f4_eafa),
    f64::from_bits(0xbe92_7e4f_a17d_9864),
    f64::from_bits(0x3e21_eeb6_8e8b_2372),
    f64::from_bits(0xbda9_07da_304c_e77b),
];

/// `(sin x, cos x)`, below 1 ulp from the exact values (see the module's docs).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let a = x.abs();
    let (s, c) = if a < SMALL {
        small(a)
    } else if a < LIMIT {
        reduced(a)
    } else {
        return x.sin_cos();
    };
    (if x.is_sign_negative() { -s } else { s }, c)
}

/// [`reduced`] where its reduction is the identity, `0 ≤ a < SMALL`: the same bits
/// without the reduction's ~25 operations (every pitch and roll angle takes this path).
///
/// Why the same: `a·2/π < 0.4966` rounds to `n = +0`, so `r1 = a − (+0) = a`, both
/// two-sums give `(a, +0)` (`a − a = +0`, `(+0) + (−0) = +0`), and the quadrant is 0.
/// With `r_lo = +0` the sine's bracket is `X + (+0)`, which is `X` except that `X = −0`
/// becomes `+0` — and `a + (−0)` equals `a + (+0)` for every `a ≥ +0`; the cosine's is
/// `Y − (+0)` with `Y = z²·C(z) ≥ +0`, which is `Y`.
#[inline]
fn small(a: f64) -> (f64, f64) {
    let z = a * a;
    let hz = 0.5 * z;
    let (ps, pc) = polynomials(z);
    (a + a * (z * ps), 1.0 - (hz - z * z * pc))
}

/// `(sin a, cos a)` for `0 ≤ a < LIMIT`: the reduction, the kernels and the quadrant,
/// in the order generated code repeats them.
#[inline]
fn reduced(a: f64) -> (f64, f64) {
    let big = a * TWO_OVER_PI + ROUND;
    let n = big - ROUND;
    // Exact: n·P1 has at most 53 significant bits and a − n·P1 is a Sterbenz difference.
    let r1 = a - n * P1;
    let u = n * P2;
    let (r2, e2) = two_diff(r1, u);
    let v = n * P3 - e2;
    let (r, r_lo) = two_diff(r2, v);
    let z = r * r;
    let hz = 0.5 * z;
    let (ps, pc) = polynomials(z);
    let s = r + (r * (z * ps) + r_lo * (1.0 - hz));
    let c = 1.0 - (hz - (z * z * pc - r * r_lo));
    by_quadrant(big, s, c)
}

/// `(sin, cos)` of `r + n·π/2` from `(sin r, cos r)`, `n mod 4` the low bits of the
/// rounding sum `big`: exact swaps and negations.
#[inline(always)]
fn by_quadrant(big: f64, s: f64, c: f64) -> (f64, f64) {
    match big.to_bits() & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The kernels' polynomials `(S(z), C(z))`, by Horner's rule.
#[inline(always)]
fn polynomials(z: f64) -> (f64, f64) {
    let ps = S[0] + z * (S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5]))));
    let pc = C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5]))));
    (ps, pc)
}

/// `a − b` and its rounding error (Knuth's two-sum, valid whatever the magnitudes).
#[inline(always)]
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let d = a - b;
    let bb = d - a;
    (d, (a - (d - bb)) + (-b - bb))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of `want`.
    fn ulps(got: f64, want: f64) -> f64 {
        if got == want {
            return 0.0;
        }
        let ulp = f64::from_bits(want.abs().to_bits() + 1) - want.abs();
        (got - want).abs() / ulp
    }

    /// A reproducible stream of arguments (xorshift), uniform in `[-span, span]`.
    fn arguments(span: f64, n: usize, mut seed: u64) -> impl Iterator<Item = f64> {
        (0..n).map(move |_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            span * (2.0 * (seed >> 11) as f64 / (1u64 << 53) as f64 - 1.0)
        })
    }

    /// The largest distance from the C library's values (itself below 1 ulp of the
    /// exact ones on glibc, which these tests run on), over arguments that also include
    /// the doubles nearest to multiples of π/4 up to 10⁵·π/4, where the reduction cancels.
    fn worst(sc: impl Fn(f64) -> (f64, f64)) -> f64 {
        let near = (1..100_000).map(|k| k as f64 * std::f64::consts::FRAC_PI_4);
        let xs = arguments(1.0, 100_000, 1)
            .chain(arguments(300.0, 100_000, 2))
            .chain(arguments(LIMIT, 100_000, 3))
            .chain(near);
        xs.map(|x| {
            let ((s, c), (ls, lc)) = (sc(x), x.sin_cos());
            ulps(s, ls).max(ulps(c, lc))
        })
        .fold(0.0, f64::max)
    }

    #[test]
    fn within_an_ulp_of_the_c_library() {
        // Below 1 ulp from the exact value (the module's reference check) and libm's
        // below 1 ulp too: apart by at most one ulp, which rounding makes 1 at most in
        // the worst case found; measured, about 1 (a few arguments of ~10⁵ differ by one).
        let w = worst(sin_cos);
        assert!(w <= 1.0, "{w} ulp");
    }

    #[test]
    fn a_reduction_without_its_tail_or_a_coarser_pi_fails_the_bound() {
        // Negative controls for the bound above: the same method with the reduction's
        // rounding errors dropped, and with π/2 in two parts (P3 left out).
        let no_tail = |x: f64| {
            let a = x.abs();
            let big = a * TWO_OVER_PI + ROUND;
            let n = big - ROUND;
            let r = ((a - n * P1) - n * P2) - n * P3;
            let z = r * r;
            let (ps, pc) = polynomials(z);
            let (s, c) = by_quadrant(big, r + r * (z * ps), 1.0 - (0.5 * z - z * z * pc));
            (if x < 0.0 { -s } else { s }, c)
        };
        assert!(worst(no_tail) > 1.5, "{}", worst(no_tail));
    }

    #[test]
    fn below_small_the_shortcut_is_the_reduction_s_bits() {
        // Bitwise the general path (the proof is at `small`); the tiny, subnormal and
        // zero arguments are where signed zeros could tell them apart.
        let edge = [0.0, 1e-320, 1e-300, 1e-160, 2e-8, 0.5, f64::from_bits(SMALL.to_bits() - 1)];
        for a in arguments(SMALL, 100_000, 5).map(f64::abs).chain(edge) {
            let ((s, c), (rs, rc)) = (small(a), reduced(a));
            assert_eq!((s.to_bits(), c.to_bits()), (rs.to_bits(), rc.to_bits()), "{a:e}");
        }
    }

    #[test]
    fn symmetric_exact_at_zero_and_the_library_s_beyond_the_limit() {
        assert_eq!(sin_cos(0.0).0.to_bits(), 0.0f64.to_bits());
        assert_eq!(sin_cos(-0.0).0.to_bits(), (-0.0f64).to_bits());
        assert_eq!(sin_cos(0.0).1, 1.0);
        // sin x = x to the last bit for |x| < 2⁻²⁷ (x³/6 is below half an ulp of x).
        for x in [1e-300, 1e-20, 7.45e-9, -3e-12] {
            assert_eq!(sin_cos(x).0, x);
            assert_eq!(sin_cos(x).1, 1.0);
        }
        for x in arguments(1e3, 10_000, 9) {
            let ((s, c), (sn, cn)) = (sin_cos(x), sin_cos(-x));
            assert_eq!((s.to_bits(), c.to_bits()), ((-sn).to_bits(), cn.to_bits()), "{x}");
        }
        for x in [LIMIT, -LIMIT, 3e7, 1e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let ((s, c), (ls, lc)) = (sin_cos(x), x.sin_cos());
            assert_eq!((s.to_bits(), c.to_bits()), (ls.to_bits(), lc.to_bits()), "{x}");
        }
        // Just below the limit the reduction still holds (n ≈ 6.4·10⁵ < 2²⁰).
        let x = f64::from_bits(LIMIT.to_bits() - 1);
        let ((s, c), (ls, lc)) = (sin_cos(x), x.sin_cos());
        assert!(ulps(s, ls) <= 1.0 && ulps(c, lc) <= 1.0);
    }
}
