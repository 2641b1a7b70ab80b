//! Constrained domination and the non-dominated sort.

use crate::Outcome;

/// Whether `a` dominates `b` under constrained domination (Deb 2000):
/// a feasible design dominates an infeasible one; of two infeasible designs, the one
/// with the smaller violation dominates (a failed design's is `+∞`, so it dominates
/// nothing and two failed designs are equal); of two feasible designs, `a` dominates
/// when it is no worse in every objective and better in one (all minimised).
pub fn constrained_dominates(a: &Outcome, b: &Outcome) -> bool {
    let (va, vb) = (a.violation(), b.violation());
    match (va == 0.0, vb == 0.0) {
        (true, false) => true,
        (false, true) => false,
        (false, false) => va < vb,
        (true, true) => {
            let (fa, fb) = (a.objectives().unwrap_or(&[]), b.objectives().unwrap_or(&[]));
            let mut better = false;
            for (x, y) in fa.iter().zip(fb) {
                if x > y {
                    return false;
                }
                better |= x < y;
            }
            better
        }
    }
}

/// The fronts of the fast non-dominated sort (Deb et al. 2002): front 0 holds the
/// designs no other dominates, front 1 those dominated only by front 0, and so on; each
/// front's indices in increasing order, so the result depends on the outcomes alone.
pub fn non_dominated_fronts(outcomes: &[Outcome]) -> Vec<Vec<usize>> {
    let n = outcomes.len();
    let mut dominated_by = vec![0usize; n];
    let mut dominates: Vec<Vec<usize>> = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            if constrained_dominates(&outcomes[i], &outcomes[j]) {
                dominates[i].push(j);
                dominated_by[j] += 1;
            } else if constrained_dominates(&outcomes[j], &outcomes[i]) {
                dominates[j].push(i);
                dominated_by[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| dominated_by[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominates[i] {
                dominated_by[j] -= 1;
                if dominated_by[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(std::mem::replace(&mut current, next));
    }
    fronts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(o: &[f64]) -> Outcome {
        Outcome::feasible(o.to_vec())
    }

    fn infeasible(v: f64) -> Outcome {
        Outcome::Evaluated { objectives: vec![0.0, 0.0], violation: v }
    }

    #[test]
    fn domination_is_constrained_domination() {
        assert!(constrained_dominates(&f(&[1.0, 2.0]), &f(&[1.0, 3.0])));
        assert!(!constrained_dominates(&f(&[1.0, 2.0]), &f(&[1.0, 2.0])), "equal designs");
        assert!(!constrained_dominates(&f(&[1.0, 3.0]), &f(&[2.0, 2.0])), "a trade-off");
        // A feasible design beats a better-looking infeasible one.
        assert!(constrained_dominates(&f(&[9.0, 9.0]), &infeasible(1e-9)));
        assert!(!constrained_dominates(&infeasible(1e-9), &f(&[9.0, 9.0])));
        assert!(constrained_dominates(&infeasible(1.0), &infeasible(2.0)));
        // A failed design loses to every evaluated one, and ties with another failure.
        assert!(constrained_dominates(&infeasible(1e300), &Outcome::Failed));
        assert!(!constrained_dominates(&Outcome::Failed, &Outcome::Failed));
    }

    #[test]
    fn fronts_of_a_hand_made_set() {
        let o = [
            f(&[1.0, 4.0]),  // 0: front 0
            f(&[2.0, 2.0]),  // 1: front 0
            f(&[4.0, 1.0]),  // 2: front 0
            f(&[3.0, 3.0]),  // 3: dominated by 1
            f(&[4.0, 4.0]),  // 4: dominated by 3
            infeasible(0.5), // 5: after every feasible one
            Outcome::Failed, // 6: last
        ];
        assert_eq!(non_dominated_fronts(&o), vec![vec![0, 1, 2], vec![3], vec![4], vec![5], vec![6]]);
    }
}
