//! Test problems with known Pareto fronts: what an optimiser is checked against.
//!
//! - ZDT1 and ZDT2 (Zitzler, Deb and Thiele 2000): `n` variables in `[0, 1]`,
//!   `f1 = x1`, `g = 1 + 9·Σ_{i≥2} x_i/(n − 1)`, and `f2 = g·(1 − √(f1/g))` (convex
//!   front) or `f2 = g·(1 − (f1/g)²)` (concave front). The front is `g = 1`
//!   (`x2 = … = xn = 0`): `f2 = 1 − √f1` and `f2 = 1 − f1²`, whose hypervolumes for the
//!   reference point (1, 1) are `∫₀¹ (1 − f2) df1 = ∫√f1 = 2/3` and `∫f1² = 1/3`.
//! - CONSTR (Deb 2001): `x1 ∈ [0.1, 1]`, `x2 ∈ [0, 5]`, `f1 = x1`, `f2 = (1 + x2)/x1`,
//!   subject to `x2 + 9·x1 ≥ 6` and `−x2 + 9·x1 ≥ 1`. The first constraint shapes the
//!   front: `f2 = (7 − 9·f1)/f1` for `f1 ∈ [7/18, 2/3]` (on `x2 = 6 − 9·x1`) and
//!   `f2 = 1/f1` for `f1 ∈ [2/3, 1]` (on `x2 = 0`). Its hypervolume for the reference
//!   (1, 10) is `∫(10 − f2) df1 = 95/18 − 7·ln(12/7) + 10/3 − ln(3/2)`.

use crate::Outcome;

/// A test problem: its box, its evaluation, and its front's hypervolume for a reference.
#[derive(Clone, Debug)]
pub struct Problem {
    /// Its name.
    pub name: &'static str,
    /// Each variable's bounds.
    pub bounds: Vec<(f64, f64)>,
    /// The evaluation.
    pub evaluate: fn(&[f64]) -> Outcome,
    /// The reference point of [`Problem::hypervolume`].
    pub reference: Vec<f64>,
    /// The exact hypervolume of the problem's Pareto front for [`Problem::reference`].
    pub hypervolume: f64,
    /// The front's second objective as a function of the first, where the front has one.
    pub front: fn(f64) -> f64,
}

fn zdt_g(x: &[f64]) -> f64 {
    1.0 + 9.0 * x[1..].iter().sum::<f64>() / (x.len() - 1) as f64
}

fn zdt1_eval(x: &[f64]) -> Outcome {
    let (f1, g) = (x[0], zdt_g(x));
    Outcome::feasible(vec![f1, g * (1.0 - (f1 / g).sqrt())])
}

fn zdt2_eval(x: &[f64]) -> Outcome {
    let (f1, g) = (x[0], zdt_g(x));
    Outcome::feasible(vec![f1, g * (1.0 - (f1 / g) * (f1 / g))])
}

fn constr_eval(x: &[f64]) -> Outcome {
    let (x1, x2) = (x[0], x[1]);
    let g1 = x2 + 9.0 * x1 - 6.0;
    let g2 = -x2 + 9.0 * x1 - 1.0;
    Outcome::Evaluated { objectives: vec![x1, (1.0 + x2) / x1], violation: (-g1).max(0.0) + (-g2).max(0.0) }
}

/// ZDT1 with `n` variables (30 in the literature).
pub fn zdt1(n: usize) -> Problem {
    Problem {
        name: "ZDT1",
        bounds: vec![(0.0, 1.0); n],
        evaluate: zdt1_eval,
        reference: vec![1.0, 1.0],
        hypervolume: 2.0 / 3.0,
        front: |f1| 1.0 - f1.sqrt(),
    }
}

/// ZDT2 with `n` variables (30 in the literature).
pub fn zdt2(n: usize) -> Problem {
    Problem {
        name: "ZDT2",
        bounds: vec![(0.0, 1.0); n],
        evaluate: zdt2_eval,
        reference: vec![1.0, 1.0],
        hypervolume: 1.0 / 3.0,
        front: |f1| 1.0 - f1 * f1,
    }
}

/// Deb's CONSTR: two variables, two constraints.
pub fn constr() -> Problem {
    Problem {
        name: "CONSTR",
        bounds: vec![(0.1, 1.0), (0.0, 5.0)],
        evaluate: constr_eval,
        reference: vec![1.0, 10.0],
        hypervolume: 95.0 / 18.0 - 7.0 * (12.0f64 / 7.0).ln() + 10.0 / 3.0 - 1.5f64.ln(),
        front: |f1| if f1 < 2.0 / 3.0 { (7.0 - 9.0 * f1) / f1 } else { 1.0 / f1 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hypervolume::hypervolume;

    /// Each problem's stated hypervolume is its front's: the front sampled densely
    /// (100 000 points) is within 1e-4 below it, and the points lie on the front.
    #[test]
    fn the_stated_hypervolumes_are_the_fronts() {
        for (p, lo) in [(zdt1(30), 0.0), (zdt2(30), 0.0), (constr(), 7.0 / 18.0)] {
            let n = 100_000;
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    let f1 = lo + (1.0 - lo) * i as f64 / (n - 1) as f64;
                    // The design that lies on the front at f1.
                    let mut x = vec![0.0; p.bounds.len()];
                    x[0] = f1;
                    if p.name == "CONSTR" {
                        x[1] = (6.0 - 9.0 * f1).max(0.0);
                    }
                    let o = (p.evaluate)(&x);
                    assert!(o.is_feasible(), "{} at {f1}: {o:?}", p.name);
                    let f = o.objectives().unwrap().to_vec();
                    assert!((f[1] - (p.front)(f[0])).abs() < 1e-12, "{} at {f1}", p.name);
                    f
                })
                .collect();
            let refs: Vec<&[f64]> = pts.iter().map(|p| &p[..]).collect();
            let hv = hypervolume(&refs, &p.reference).unwrap();
            let gap = p.hypervolume - hv;
            assert!((0.0..1e-4).contains(&gap), "{}: {hv} vs {}", p.name, p.hypervolume);
        }
    }
}
