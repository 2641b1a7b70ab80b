//! In-place dense LU with partial pivoting for the fixed-step implicit method:
//! its buffers are made once, so a step never allocates (nalgebra's `lu()` does).

// Index loops are the textbook LU; iterators would obscure the row/column roles.
#![allow(clippy::needless_range_loop)]

/// Factorizes the column-major `n × n` matrix `a` in place (`a[i + j·n]`), recording
/// row swaps in `piv`. Returns `false` if a pivot is zero (singular matrix).
pub(crate) fn lu_factor(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k + k * n].abs();
        for i in k + 1..n {
            let v = a[i + k * n].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[k] = p;
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let d = a[k + k * n];
        for i in k + 1..n {
            a[i + k * n] /= d;
        }
        for j in k + 1..n {
            let akj = a[k + j * n];
            if akj != 0.0 {
                for i in k + 1..n {
                    a[i + j * n] -= a[i + k * n] * akj;
                }
            }
        }
    }
    true
}

/// Solves `A·x = b` in place with the factors of [`lu_factor`].
pub(crate) fn lu_solve(a: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for j in 0..n {
        let bj = b[j];
        for i in j + 1..n {
            b[i] -= a[i + j * n] * bj;
        }
    }
    for j in (0..n).rev() {
        b[j] /= a[j + j * n];
        let bj = b[j];
        for i in 0..j {
            b[i] -= a[i + j * n] * bj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        // A needs a row swap (zero leading entry); x = [1, 2, 3] by construction.
        let n = 3;
        let cols = [[0.0, 2.0, 1.0], [1.0, 1.0, 3.0], [4.0, -1.0, 2.0]];
        let mut a: Vec<f64> = cols.iter().flatten().copied().collect();
        let x = [1.0, 2.0, 3.0];
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| cols[j][i] * x[j]).sum()).collect();
        let mut piv = [0; 3];
        assert!(lu_factor(&mut a, n, &mut piv));
        lu_solve(&a, n, &piv, &mut b);
        for i in 0..n {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        assert!(!lu_factor(&mut singular, 2, &mut [0; 2]));
    }
}
