//! The non-dominated (Pareto) set of a study's results over chosen outputs, all to be
//! minimised (comfort as Wk r.m.s., road holding as dynamic tire load, travel).

/// `a` dominates `b`: no worse in every objective and better in one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x <= y) && a.iter().zip(b).any(|(x, y)| x < y)
}

/// The indices of the points that no other point dominates, in increasing order. Points
/// with a non-finite objective (failed designs) are left out; equal points are all kept.
///
/// Sorted lexicographically, a point can only be dominated by one before it, and if by
/// any, then by one already in the front (domination is transitive and the front holds
/// every undominated point seen so far): so each point is compared with the front only,
/// `O(n·f·d)` for a front of `f`, against the brute force's `O(n²·d)`.
pub fn pareto_front(points: &[Vec<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).filter(|&i| points[i].iter().all(|v| v.is_finite())).collect();
    order.sort_by(|&a, &b| {
        points[a].iter().zip(&points[b]).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(a.cmp(&b))
    });
    let mut front: Vec<usize> = vec![];
    for i in order {
        if !front.iter().any(|&j| dominates(&points[j], &points[i])) {
            front.push(i);
        }
    }
    front.sort_unstable();
    front
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    /// Against the definition, point by point, on random clouds: continuous ones, ones
    /// on a coarse lattice (ties and duplicates), 1–4 objectives, with failed (NaN) rows.
    #[test]
    fn the_front_is_what_brute_force_finds() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for trial in 0..200 {
            let d = 1 + trial % 4;
            let n = 1 + (rng.next_u64() % 120) as usize;
            let lattice = trial % 2 == 0;
            let pts: Vec<Vec<f64>> = (0..n)
                .map(|_| {
                    (0..d)
                        .map(|_| {
                            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                            if rng.next_u64() % 50 == 0 {
                                f64::NAN
                            } else if lattice {
                                (u * 5.0).floor()
                            } else {
                                u
                            }
                        })
                        .collect()
                })
                .collect();
            let brute: Vec<usize> = (0..n)
                .filter(|&i| pts[i].iter().all(|v| v.is_finite()))
                .filter(|&i| !(0..n).any(|j| pts[j].iter().all(|v| v.is_finite()) && dominates(&pts[j], &pts[i])))
                .collect();
            assert_eq!(pareto_front(&pts), brute, "trial {trial}");
        }
    }

    /// Known fronts: a line of trade-offs is all front; a point better in both is alone.
    #[test]
    fn known_fronts() {
        let line: Vec<Vec<f64>> = (0..5).map(|i| vec![i as f64, 4.0 - i as f64]).collect();
        assert_eq!(pareto_front(&line), vec![0, 1, 2, 3, 4]);
        let mut with_best = line.clone();
        with_best.push(vec![-1.0, -1.0]);
        assert_eq!(pareto_front(&with_best), vec![5]);
        // Negative control of `dominates`: equal points do not dominate each other.
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert_eq!(pareto_front(&[vec![1.0, 2.0], vec![1.0, 2.0]]), vec![0, 1]);
    }
}
