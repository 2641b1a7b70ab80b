//! Main effects: how an output's mean moves with one factor, the others averaged over.

/// The main effect of a factor with values `x` on an output with values `y` (the designs
/// that ran): with at most `bins` distinct factor values (a grid), the mean of `y` at
/// each value; otherwise `bins` equal-count bins of the sorted `x`, each as (mean x,
/// mean y). In a full grid or a Latin hypercube every bin averages over the same
/// spread of the other factors, which is what makes the curve that factor's own effect.
pub fn main_effect(x: &[f64], y: &[f64], bins: usize) -> Vec<(f64, f64)> {
    let mut pairs: Vec<(f64, f64)> = x.iter().copied().zip(y.iter().copied()).collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mean = |s: &[(f64, f64)]| {
        let n = s.len() as f64;
        (s.iter().map(|p| p.0).sum::<f64>() / n, s.iter().map(|p| p.1).sum::<f64>() / n)
    };
    let distinct = pairs.windows(2).filter(|w| w[0].0 != w[1].0).count() + usize::from(!pairs.is_empty());
    if distinct <= bins {
        pairs.chunk_by(|a, b| a.0 == b.0).map(mean).collect()
    } else {
        let n = pairs.len();
        (0..bins).map(|k| mean(&pairs[k * n / bins..(k + 1) * n / bins])).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a full 3×4 grid of y = 2a + b², the main effect of `a` is 2a plus the mean of
    /// b² over b's levels, and of `b` is b² plus the mean of 2a: each factor's own curve.
    #[test]
    fn main_effects_of_a_separable_function() {
        let (la, lb) = ([0.0, 1.0, 2.0], [0.0, 1.0, 2.0, 3.0]);
        let pts: Vec<(f64, f64)> = la.iter().flat_map(|&a| lb.iter().map(move |&b| (a, b))).collect();
        let y: Vec<f64> = pts.iter().map(|&(a, b)| 2.0 * a + b * b).collect();
        let a: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let b: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let mean_b2 = lb.iter().map(|b| b * b).sum::<f64>() / 4.0;
        assert_eq!(main_effect(&a, &y, 8), la.iter().map(|&a| (a, 2.0 * a + mean_b2)).collect::<Vec<_>>());
        assert_eq!(main_effect(&b, &y, 8), lb.iter().map(|&b| (b, b * b + 2.0)).collect::<Vec<_>>());
        // Binned: 100 distinct values of y = x in 4 bins of 25, each bin's means.
        let x: Vec<f64> = (0..100).map(f64::from).collect();
        let e = main_effect(&x, &x, 4);
        assert_eq!(e, vec![(12.0, 12.0), (37.0, 37.0), (62.0, 62.0), (87.0, 87.0)]);
    }
}
