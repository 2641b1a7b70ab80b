//! Unit-cube designs: a Latin hypercube and an Owen-scrambled Sobol sequence, each a
//! list of points in `[0, 1)^d`, the same on every platform for a given seed.

use rand_chacha::rand_core::{Rng, SeedableRng};

/// A uniform number in `[0, 1)` from the top 53 bits of the stream.
fn unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// An index uniform in `0..n` (Lemire's multiply-and-reject: no modulo bias).
fn below(rng: &mut rand_chacha::ChaCha8Rng, n: usize) -> usize {
    let n = n as u64;
    loop {
        let m = (rng.next_u64() as u128) * (n as u128);
        if (m as u64) >= (n.wrapping_neg() % n) {
            return (m >> 64) as usize;
        }
    }
}

/// `n` points of a Latin hypercube in `d` dimensions: in each dimension the `n` strata
/// `[k/n, (k+1)/n)` hold one point each, at a uniform place within its stratum; the
/// strata are matched across dimensions by independent Fisher–Yates permutations.
pub fn latin_hypercube(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut pts = vec![vec![0.0; d]; n];
    for j in 0..d {
        let mut perm: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let k = below(&mut rng, i + 1);
            perm.swap(i, k);
        }
        for (i, p) in pts.iter_mut().enumerate() {
            p[j] = (perm[i] as f64 + unit(&mut rng)) / n as f64;
        }
    }
    pts
}

/// The first `n` points of the Owen-scrambled Sobol sequence in `d ≤ 256` dimensions
/// (`sobol_burley`: Joe–Kuo direction numbers, hash-based scrambling keyed by `seed`).
pub fn sobol(n: usize, d: usize, seed: u32) -> Vec<Vec<f64>> {
    (0..n as u32).map(|i| (0..d as u32).map(|j| f64::from(sobol_burley::sample(i, j, seed))).collect()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stratum of every dimension holds exactly one point, for several sizes.
    #[test]
    fn a_latin_hypercube_fills_each_stratum_once() {
        for (n, d) in [(1, 3), (7, 4), (64, 2), (100, 5)] {
            let p = latin_hypercube(n, d, 42);
            for j in 0..d {
                let mut seen = vec![false; n];
                for q in &p {
                    assert!((0.0..1.0).contains(&q[j]));
                    let k = (q[j] * n as f64) as usize;
                    assert!(!seen[k], "stratum {k} of dimension {j} twice (n = {n})");
                    seen[k] = true;
                }
            }
        }
        // Negative control: independent uniform points (no strata) leave strata empty.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut seen = [false; 64];
        (0..64).for_each(|_| seen[(unit(&mut rng) * 64.0) as usize] = true);
        assert!(seen.iter().any(|s| !s));
        // Seeded: the same seed the same points, another seed others.
        assert_eq!(latin_hypercube(10, 3, 5), latin_hypercube(10, 3, 5));
        assert_ne!(latin_hypercube(10, 3, 5), latin_hypercube(10, 3, 6));
    }

    /// A Sobol sequence's first 2^m points put exactly 2^(m-k) points in each of the 2^k
    /// dyadic intervals of any one dimension (a (0, m, 1)-net), scrambled or not; and in
    /// two dimensions its 2-D elementary boxes of volume 1/16 hold one point each of 16.
    #[test]
    fn sobol_points_are_a_net() {
        let p = sobol(256, 4, 9);
        for j in 0..4 {
            for k in [1usize, 4, 8] {
                let mut count = vec![0; 1 << k];
                p.iter().for_each(|q| count[(q[j] * (1 << k) as f64) as usize] += 1);
                assert!(count.iter().all(|&c| c == 256 >> k), "dimension {j}, 2^{k} intervals: {count:?}");
            }
        }
        let p16 = sobol(16, 2, 9);
        let mut boxes = [0; 16];
        p16.iter().for_each(|q| boxes[(q[0] * 4.0) as usize * 4 + (q[1] * 4.0) as usize] += 1);
        assert!(boxes.iter().all(|&c| c == 1), "{boxes:?}");
        assert_ne!(sobol(8, 2, 1), sobol(8, 2, 2));
    }
}
