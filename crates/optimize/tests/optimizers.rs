//! NSGA-II tested as optimisers are tested: on problems with known fronts, within a
//! stated number of evaluations, against ablated variants that must do measurably
//! worse, and for determinism and resumability.
//!
//! Budget: 100 designs × 251 generations = 25 100 evaluations, the literature's usual
//! for ZDT. Bounds from `examples/calibrate.rs` (seeds 1–5): ZDT1 reaches 0.6593–0.6598
//! of its 2/3 (a front of 100 points cannot hold all of it: the dense-front test of
//! `hypervolume` bounds the gap by 1/n), ZDT2 0.3265–0.3268 of 1/3, CONSTR 4.4007–4.4053
//! of 4.4327. Without mutation ZDT1 stalls at 0.31–0.55 and ZDT2 collapses to its corner
//! (0–0.05); without crowding ZDT1 ends 0.0075–0.030 lower.

use jounce_optimize::problems::{constr, zdt1, zdt2, Problem};
use jounce_optimize::{Individual, Nsga2, Nsga2Settings, Outcome, Survival};

fn settings(seed: u64) -> Nsga2Settings {
    Nsga2Settings { population: 100, generations: 250, seed, ..Default::default() }
}

/// Runs to the end; `told` sees each generation's outcomes as they are told.
fn run(p: &Problem, s: Nsga2Settings, mut told: impl FnMut(&[Outcome])) -> Nsga2 {
    let mut o = Nsga2::new(p.bounds.clone(), s).unwrap();
    while !o.done() {
        let out: Vec<Outcome> = o.ask().iter().map(|x| (p.evaluate)(x)).collect();
        told(&out);
        o.tell(out).unwrap();
    }
    o
}

fn hv(p: &Problem, s: Nsga2Settings) -> f64 {
    run(p, s, |_| {}).hypervolume(&p.reference).unwrap()
}

#[test]
fn zdt1_and_zdt2_reach_their_fronts_and_the_ablations_do_not() {
    for seed in [1, 2] {
        let p = zdt1(30);
        let full = hv(&p, settings(seed));
        assert!(full > 0.655 && full < p.hypervolume, "ZDT1 seed {seed}: {full}");
        let frozen = hv(&p, Nsga2Settings { mutation_probability: Some(0.0), ..settings(seed) });
        assert!(frozen < 0.6, "ZDT1 without mutation, seed {seed}: {frozen}");
        let crowded = hv(&p, Nsga2Settings { survival: Survival::InOrder, ..settings(seed) });
        assert!(crowded < full - 0.005, "ZDT1 without crowding, seed {seed}: {crowded} vs {full}");

        let p = zdt2(30);
        let full = hv(&p, settings(seed));
        assert!(full > 0.323 && full < p.hypervolume, "ZDT2 seed {seed}: {full}");
        let frozen = hv(&p, Nsga2Settings { mutation_probability: Some(0.0), ..settings(seed) });
        assert!(frozen < 0.1, "ZDT2 without mutation, seed {seed}: {frozen}");
    }
}

/// The front's designs lie on ZDT1's front: every variable but the first near 0, so
/// g − 1 is small, and f2 within that of 1 − √f1.
#[test]
fn zdt1s_front_is_on_the_true_front() {
    let p = zdt1(30);
    let o = run(&p, settings(3), |_| {});
    let front: Vec<&Individual> = o.front().collect();
    assert!(front.len() >= 90, "{} designs on the front", front.len());
    for i in front {
        let f = i.outcome.objectives().unwrap();
        assert!((f[1] - (p.front)(f[0])).abs() < 0.02, "{f:?}");
    }
}

/// CONSTR: the front is feasible and on the analytic front, its hypervolume within
/// 1 % of the exact one; the negative control, the same run told every design is
/// feasible, puts designs on its "front" that break the constraints.
#[test]
fn constr_keeps_to_its_constraints_and_finds_its_front() {
    let p = constr();
    let o = run(&p, settings(1), |_| {});
    let h = o.hypervolume(&p.reference).unwrap();
    assert!(h > 0.99 * p.hypervolume && h < p.hypervolume, "{h} vs {}", p.hypervolume);
    // How far each design's f2 lies above the analytic front at its f1, relative.
    let (mut worst, mut sum, mut n): (f64, f64, usize) = (0.0, 0.0, 0);
    for i in o.front() {
        assert!((p.evaluate)(&i.x).is_feasible());
        let f = i.outcome.objectives().unwrap();
        let d = (f[1] - (p.front)(f[0])) / f[1];
        assert!(d > -1e-12, "a feasible design below the front: {f:?}");
        worst = worst.max(d);
        sum += d;
        n += 1;
    }
    // Measured (seed 1): mean 0.0059, worst 0.080 (a design near the kink at f1 = 2/3,
    // whose x2 has not reached its constraint).
    assert!(n >= 90 && sum / (n as f64) < 0.01 && worst < 0.15, "{n} designs, mean {}, worst {worst}", sum / n as f64);

    let mut blind = Nsga2::new(p.bounds.clone(), settings(1)).unwrap();
    while !blind.done() {
        let out =
            blind.ask().iter().map(|x| Outcome::feasible((p.evaluate)(x).objectives().unwrap().to_vec())).collect();
        blind.tell(out).unwrap();
    }
    let broken = blind.front().filter(|i| !(p.evaluate)(&i.x).is_feasible()).count();
    assert!(broken > 50, "only {broken} of the blind front break a constraint");
}

/// The same seed gives the same run bit for bit; another seed another run; and a run
/// stopped after any generation and resumed by telling a fresh optimiser the outcomes
/// already had (as a study resumes from its table) asks and ends the same.
#[test]
fn runs_are_deterministic_and_resume_to_the_same_bits() {
    let p = zdt1(30);
    let s = Nsga2Settings { generations: 30, ..settings(9) };
    let mut log: Vec<Vec<Outcome>> = Vec::new();
    let a = run(&p, s.clone(), |o| log.push(o.to_vec()));
    let b = run(&p, s.clone(), |_| {});
    assert_eq!(a.population(), b.population());
    let c = run(&p, Nsga2Settings { seed: 10, ..s.clone() }, |_| {});
    assert_ne!(a.population(), c.population());
    for stop in [1, 7, 30] {
        let mut r = Nsga2::new(p.bounds.clone(), s.clone()).unwrap();
        for told in &log[..stop] {
            r.ask();
            r.tell(told.clone()).unwrap();
        }
        while !r.done() {
            let out = r.ask().iter().map(|x| (p.evaluate)(x)).collect();
            r.tell(out).unwrap();
        }
        assert_eq!(r.population(), a.population(), "resumed after generation {stop}");
    }
}

/// A generation where some designs fail: they never reach the front, and the run goes
/// on to the same quality.
#[test]
fn failed_designs_lose_and_the_run_goes_on() {
    let p = zdt1(30);
    let mut o = Nsga2::new(p.bounds.clone(), settings(4)).unwrap();
    let mut failed = 0;
    while !o.done() {
        let out = o
            .ask()
            .iter()
            .map(|x| {
                // Every design with f1 in (0.4, 0.5) "fails to run".
                if 0.4 < x[0] && x[0] < 0.5 {
                    failed += 1;
                    Outcome::Failed
                } else {
                    (p.evaluate)(x)
                }
            })
            .collect();
        o.tell(out).unwrap();
    }
    // Children keep landing in the band (307 in this run) while the front's ends move.
    assert!(failed > 200, "{failed}");
    assert!(o.front().all(|i| !(0.4 < i.x[0] && i.x[0] < 0.5)));
    // The band's share of the front is gone, the rest reached as without failures: over
    // the band the design at f1 = 0.4 dominates down to 1 − √0.4 only, which loses
    // ∫_{0.4}^{0.5} (√f1 − √0.4) df1 = 0.00380 of the 2/3, so at most 0.66287.
    let h = o.hypervolume(&p.reference).unwrap();
    assert!(h > 0.652 && h < 2.0 / 3.0 - 0.0038, "{h}");
}
