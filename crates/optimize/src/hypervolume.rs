//! The dominated hypervolume, exact for two and three objectives.
//!
//! The hypervolume of a set of points (objectives, minimised) for a reference point `r`
//! is the measure of the region `{y : y ≤ r, some point p ≤ y}`: the larger, the closer
//! and wider the front. Points that do not lie strictly below `r` in every objective add
//! nothing and are dropped.

/// The hypervolume of `points` (each of `reference.len()` objectives) dominated up to
/// `reference`; `None` for other than two or three objectives, or a point of another
/// length. NaN coordinates are dropped with the point.
pub fn hypervolume(points: &[&[f64]], reference: &[f64]) -> Option<f64> {
    let d = reference.len();
    if !(2..=3).contains(&d) || points.iter().any(|p| p.len() != d) {
        return None;
    }
    let mut inside: Vec<&[f64]> =
        points.iter().copied().filter(|p| p.iter().zip(reference).all(|(x, r)| x < r)).collect();
    Some(match d {
        2 => area(&mut inside, [reference[0], reference[1]]),
        _ => volume(&mut inside, reference),
    })
}

/// The area dominated by `points` (first two coordinates) up to `r`: sorted by the
/// first objective, each point adds the strip between its second objective and the
/// lowest seen before it.
fn area(points: &mut [&[f64]], r: [f64; 2]) -> f64 {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let (mut a, mut low) = (0.0, r[1]);
    for p in points.iter() {
        if p[1] < low {
            a += (r[0] - p[0]) * (low - p[1]);
            low = p[1];
        }
    }
    a
}

/// The volume: sorted by the third objective, the slab between consecutive levels is
/// the area of the points at or below the level times its thickness.
fn volume(points: &mut [&[f64]], r: &[f64]) -> f64 {
    points.sort_by(|a, b| a[2].total_cmp(&b[2]));
    let mut v = 0.0;
    for k in 0..points.len() {
        let top = if k + 1 < points.len() { points[k + 1][2] } else { r[2] };
        if top > points[k][2] {
            let mut below: Vec<&[f64]> = points[..=k].to_vec();
            v += area(&mut below, [r[0], r[1]]) * (top - points[k][2]);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_by_hand() {
        // One point: the box to the reference.
        assert_eq!(hypervolume(&[&[0.25, 0.5]], &[1.0, 1.0]), Some(0.75 * 0.5));
        // Two points: the union of their boxes, 0.75·0.5 + 0.5·0.25 - overlap counted once.
        let hv = hypervolume(&[&[0.25, 0.5], &[0.5, 0.25]], &[1.0, 1.0]).unwrap();
        assert!((hv - (0.75 * 0.5 + 0.5 * 0.75 - 0.5 * 0.5)).abs() < 1e-15, "{hv}");
        // A dominated point, a duplicate and a point beyond the reference add nothing.
        let more = hypervolume(&[&[0.25, 0.5], &[0.6, 0.6], &[0.5, 0.25], &[0.5, 0.25], &[2.0, 0.0]], &[1.0, 1.0]);
        assert_eq!(more, Some(hv));
        // Three objectives: two unit-cube corners, [0,1]^3 minus the corner boxes.
        let v = hypervolume(&[&[0.5, 0.0, 0.0], &[0.0, 0.5, 0.5]], &[1.0, 1.0, 1.0]).unwrap();
        // Box A = 0.5·1·1, box B = 1·0.5·0.5, overlap = 0.5·0.5·0.5.
        assert!((v - (0.5 + 0.25 - 0.125)).abs() < 1e-15, "{v}");
        assert_eq!(hypervolume(&[&[0.0; 4]], &[1.0; 4]), None);
    }

    /// The area under a sampled convex front converges to the integral: ZDT1's front
    /// `f2 = 1 − √f1` has hypervolume 2/3 for the reference (1, 1); n points evenly
    /// in f1 miss O(1/n) of it.
    #[test]
    fn a_dense_front_converges_to_its_integral() {
        let mut last_gap = f64::INFINITY;
        for n in [10, 100, 1000] {
            let pts: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    let f1 = i as f64 / (n - 1) as f64;
                    [f1, 1.0 - f1.sqrt()]
                })
                .collect();
            let refs: Vec<&[f64]> = pts.iter().map(|p| &p[..]).collect();
            let gap = 2.0 / 3.0 - hypervolume(&refs, &[1.0, 1.0]).unwrap();
            assert!(gap > 0.0 && gap < last_gap && gap < 1.0 / n as f64, "n = {n}: {gap}");
            last_gap = gap;
        }
    }

    /// Three objectives against an independent count: a point set's volume equals the
    /// fraction of a fine grid's cells it dominates (cell centres), to the grid's size.
    #[test]
    fn three_objectives_agree_with_counting_cells() {
        let pts = [[0.1, 0.7, 0.4], [0.5, 0.2, 0.6], [0.3, 0.3, 0.3], [0.8, 0.1, 0.1], [0.6, 0.6, 0.05]];
        let refs: Vec<&[f64]> = pts.iter().map(|p| &p[..]).collect();
        let v = hypervolume(&refs, &[1.0, 1.0, 1.0]).unwrap();
        let n = 100;
        let mut count = 0;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let c = [(i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64, (k as f64 + 0.5) / n as f64];
                    if pts.iter().any(|p| p.iter().zip(&c).all(|(a, b)| a <= b)) {
                        count += 1;
                    }
                }
            }
        }
        // Every coordinate is a multiple of 0.05, a multiple of the cells' 0.01: the
        // count is exact.
        assert!((v - count as f64 / (n * n * n) as f64).abs() < 1e-12, "{v} vs {count}");
    }
}
