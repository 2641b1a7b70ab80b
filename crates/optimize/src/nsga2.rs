//! NSGA-II, asked and told a generation at a time.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::pareto::non_dominated_fronts;
use crate::{OptimizeError, Outcome};

/// Pairs of children drawn per design of the population before duplicates are let in.
const REDRAWS: usize = 20;

/// How the last front that does not fit whole is cut.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Survival {
    /// By crowding distance, the least crowded first (NSGA-II).
    #[default]
    Crowding,
    /// In the order the designs came (parents, then offspring), with no crowding
    /// distance anywhere, tournaments included: the ablation that shows what crowding
    /// buys (a negative control of the tests; not for use).
    InOrder,
}

/// NSGA-II's settings. The defaults are Deb's: crossover probability 0.9 with
/// distribution index 15, mutation probability 1/d with index 20.
#[derive(Clone, Debug, PartialEq)]
pub struct Nsga2Settings {
    /// Designs per generation; even, at least 4.
    pub population: usize,
    /// Generations after the initial one: `population × (generations + 1)` evaluations.
    pub generations: usize,
    /// The seed of every generation's stream.
    pub seed: u64,
    /// Probability that a pair of parents is crossed, in [0, 1].
    pub crossover_probability: f64,
    /// Simulated binary crossover's distribution index, > 0: the larger, the closer
    /// children stay to their parents.
    pub crossover_eta: f64,
    /// Probability that a variable is mutated, in [0, 1]; `None` is 1/d.
    pub mutation_probability: Option<f64>,
    /// Polynomial mutation's distribution index, > 0.
    pub mutation_eta: f64,
    /// How the last front is cut.
    pub survival: Survival,
}

impl Default for Nsga2Settings {
    fn default() -> Self {
        Nsga2Settings {
            population: 100,
            generations: 100,
            seed: 1,
            crossover_probability: 0.9,
            crossover_eta: 15.0,
            mutation_probability: None,
            mutation_eta: 20.0,
            survival: Survival::Crowding,
        }
    }
}

/// A design of the population, with how it fared and where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct Individual {
    /// The design's variables.
    pub x: Vec<f64>,
    /// How it fared.
    pub outcome: Outcome,
    /// Its front: 0 is non-dominated.
    pub rank: usize,
    /// Its crowding distance in its front (`+∞` at a front's ends).
    pub crowding: f64,
}

/// NSGA-II over a box. Every generation's proposals come from a stream of its own
/// (the seed's, at the generation's number), so they depend on the seed, the
/// generation and the population alone.
#[derive(Clone, Debug)]
pub struct Nsga2 {
    settings: Nsga2Settings,
    bounds: Vec<(f64, f64)>,
    generation: usize,
    population: Vec<Individual>,
    asked: Option<Vec<Vec<f64>>>,
    n_objectives: Option<usize>,
}

fn setting(key: &'static str, value: impl ToString, reason: &str) -> OptimizeError {
    OptimizeError::Setting { key, value: value.to_string(), reason: reason.to_string() }
}

/// A uniform number in `[0, 1)` from the top 53 bits of the stream.
fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// An index uniform in `0..n` (multiply and reject: no modulo bias).
fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    let n = n as u64;
    loop {
        let m = (rng.next_u64() as u128) * (n as u128);
        if (m as u64) >= (n.wrapping_neg() % n) {
            return (m >> 64) as usize;
        }
    }
}

impl Nsga2 {
    /// An optimiser over the box `bounds` (each `(lo, hi)`, finite, `lo < hi`).
    pub fn new(bounds: Vec<(f64, f64)>, settings: Nsga2Settings) -> Result<Nsga2, OptimizeError> {
        if bounds.is_empty() {
            return Err(setting("variables", 0, "an optimisation needs at least one variable"));
        }
        for (index, &(lo, hi)) in bounds.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(OptimizeError::Bounds { index, lo, hi });
            }
        }
        let s = &settings;
        if s.population < 4 || !s.population.is_multiple_of(2) {
            return Err(setting("population", s.population, "must be an even number, at least 4"));
        }
        if !(0.0..=1.0).contains(&s.crossover_probability) {
            return Err(setting("crossover_probability", s.crossover_probability, "must be in [0, 1]"));
        }
        if let Some(p) = s.mutation_probability {
            if !(0.0..=1.0).contains(&p) {
                return Err(setting("mutation_probability", p, "must be in [0, 1]"));
            }
        }
        for (key, eta) in [("crossover_eta", s.crossover_eta), ("mutation_eta", s.mutation_eta)] {
            if !(eta.is_finite() && eta > 0.0) {
                return Err(setting(key, eta, "must be a positive number"));
            }
        }
        Ok(Nsga2 { settings, bounds, generation: 0, population: Vec::new(), asked: None, n_objectives: None })
    }

    /// The settings.
    pub fn settings(&self) -> &Nsga2Settings {
        &self.settings
    }

    /// The generation the next [`Nsga2::ask`] proposes: 0 is the initial population.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Whether every generation has been told.
    pub fn done(&self) -> bool {
        self.generation > self.settings.generations
    }

    /// The population: the survivors of the last generation told.
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// The population's feasible non-dominated designs.
    pub fn front(&self) -> impl Iterator<Item = &Individual> {
        self.population.iter().filter(|i| i.rank == 0 && i.outcome.is_feasible())
    }

    /// The hypervolume of [`Nsga2::front`] for `reference` (two or three objectives).
    pub fn hypervolume(&self, reference: &[f64]) -> Option<f64> {
        let pts: Vec<&[f64]> = self.front().filter_map(|i| i.outcome.objectives()).collect();
        crate::hypervolume::hypervolume(&pts, reference)
    }

    /// The designs of the current generation, to be evaluated and told in this order.
    /// Asking again before telling gives the same designs.
    pub fn ask(&mut self) -> &[Vec<f64>] {
        if self.asked.is_none() {
            let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
            rng.set_stream(self.generation as u64);
            let designs = if self.generation == 0 { self.initial(&mut rng) } else { self.offspring(&mut rng) };
            self.asked = Some(designs);
        }
        self.asked.as_deref().unwrap_or(&[])
    }

    /// How each design of the last [`Nsga2::ask`] fared, in its order. Refused (and
    /// nothing changed) if nothing was asked, if the count differs, or if an outcome
    /// has a non-finite objective, a violation that is negative or not a number, or
    /// another number of objectives than the designs told before.
    pub fn tell(&mut self, outcomes: Vec<Outcome>) -> Result<(), OptimizeError> {
        let told = |reason: String| OptimizeError::Told { got: format!("{} outcomes", outcomes.len()), reason };
        let Some(asked) = &self.asked else {
            return Err(told("nothing was asked".into()));
        };
        if outcomes.len() != asked.len() {
            return Err(told(format!("{} designs were asked", asked.len())));
        }
        let mut n_obj = self.n_objectives;
        for (k, o) in outcomes.iter().enumerate() {
            if let Outcome::Evaluated { objectives, violation } = o {
                if objectives.is_empty() || objectives.iter().any(|f| !f.is_finite()) {
                    return Err(told(format!(
                        "design {k} has objectives {objectives:?}: each must be a finite number"
                    )));
                }
                if !(*violation >= 0.0 && violation.is_finite()) {
                    return Err(told(format!("design {k} has violation {violation}: it must be finite and ≥ 0")));
                }
                match n_obj {
                    None => n_obj = Some(objectives.len()),
                    Some(m) if m != objectives.len() => {
                        return Err(told(format!("design {k} has {} objectives, others {m}", objectives.len())));
                    }
                    Some(_) => {}
                }
            }
        }
        self.n_objectives = n_obj;
        let asked = self.asked.take().unwrap_or_default();
        let new = asked.into_iter().zip(outcomes).map(|(x, outcome)| Individual { x, outcome, rank: 0, crowding: 0.0 });
        // Parents first, then offspring: the order every tie is broken in.
        let mut pool: Vec<Individual> = std::mem::take(&mut self.population);
        pool.extend(new);
        self.population = self.survive(pool);
        self.generation += 1;
        Ok(())
    }

    /// Uniform designs in the box.
    fn initial(&self, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
        (0..self.settings.population)
            .map(|_| self.bounds.iter().map(|&(lo, hi)| lo + (hi - lo) * unit(rng)).collect())
            .collect()
    }

    /// Ranks and crowds `pool`, and keeps the population's size of it: whole fronts
    /// while they fit, then the last front cut by [`Survival`].
    fn survive(&self, mut pool: Vec<Individual>) -> Vec<Individual> {
        let outcomes: Vec<Outcome> = pool.iter().map(|i| i.outcome.clone()).collect();
        let fronts = non_dominated_fronts(&outcomes);
        let n = self.settings.population;
        let mut keep = Vec::with_capacity(n);
        for (rank, front) in fronts.iter().enumerate() {
            let crowd = match self.settings.survival {
                Survival::Crowding => crowding(&outcomes, front),
                Survival::InOrder => vec![0.0; front.len()],
            };
            for (&i, &c) in front.iter().zip(&crowd) {
                pool[i].rank = rank;
                pool[i].crowding = c;
            }
            if keep.len() + front.len() <= n {
                keep.extend_from_slice(front);
            } else {
                let mut order: Vec<usize> = (0..front.len()).collect();
                // Stable: equal distances keep the designs' order.
                order.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]));
                keep.extend(order.iter().take(n - keep.len()).map(|&k| front[k]));
            }
            if keep.len() == n {
                break;
            }
        }
        keep.sort_unstable();
        let mut slots: Vec<Option<Individual>> = pool.into_iter().map(Some).collect();
        keep.iter().filter_map(|&i| slots[i].take()).collect()
    }

    /// The better of two random designs: the lower front, then the larger crowding
    /// distance, then the first drawn.
    fn tournament(&self, rng: &mut ChaCha8Rng) -> usize {
        let n = self.population.len();
        let (a, b) = (below(rng, n), below(rng, n));
        let (pa, pb) = (&self.population[a], &self.population[b]);
        if pb.rank < pa.rank || (pb.rank == pa.rank && pb.crowding > pa.crowding) {
            b
        } else {
            a
        }
    }

    /// A generation of children: parents by tournament, crossed and mutated. A child
    /// equal (bit for bit) to a member of the population or to an earlier child is
    /// drawn again — an evaluation of a design already known is wasted, and with few
    /// variables an uncrossed, unmutated copy of a parent is common — up to
    /// [`REDRAWS`] times the population, after which copies are taken as they come.
    fn offspring(&self, rng: &mut ChaCha8Rng) -> Vec<Vec<f64>> {
        let s = &self.settings;
        let pm = s.mutation_probability.unwrap_or(1.0 / self.bounds.len() as f64);
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
        let mut seen: std::collections::HashSet<Vec<u64>> = self.population.iter().map(|i| bits(&i.x)).collect();
        let mut children = Vec::with_capacity(s.population);
        let mut draws = 0;
        while children.len() < s.population {
            let (a, b) = (self.tournament(rng), self.tournament(rng));
            let (mut c1, mut c2) = (self.population[a].x.clone(), self.population[b].x.clone());
            if unit(rng) < s.crossover_probability {
                self.sbx(rng, &mut c1, &mut c2);
            }
            for c in [&mut c1, &mut c2] {
                self.mutate(rng, c, pm);
            }
            draws += 1;
            let lax = draws > REDRAWS * s.population;
            for c in [c1, c2] {
                if children.len() < s.population && (seen.insert(bits(&c)) || lax) {
                    children.push(c);
                }
            }
        }
        children
    }

    /// Simulated binary crossover, Deb and Agrawal's bounded form: each variable with
    /// probability 1/2, children spread about their parents' mean by a factor drawn so
    /// that neither leaves the box.
    fn sbx(&self, rng: &mut ChaCha8Rng, c1: &mut [f64], c2: &mut [f64]) {
        let eta = self.settings.crossover_eta;
        for (j, &(lo, hi)) in self.bounds.iter().enumerate() {
            if unit(rng) > 0.5 {
                continue;
            }
            let (y1, y2) = if c1[j] < c2[j] { (c1[j], c2[j]) } else { (c2[j], c1[j]) };
            if y2 - y1 <= 1e-14 * (hi - lo) {
                continue;
            }
            let u = unit(rng);
            let spread = |beta: f64| {
                let alpha = 2.0 - beta.powf(-(eta + 1.0));
                if u <= 1.0 / alpha {
                    (u * alpha).powf(1.0 / (eta + 1.0))
                } else {
                    (1.0 / (2.0 - u * alpha)).powf(1.0 / (eta + 1.0))
                }
            };
            let bq1 = spread(1.0 + 2.0 * (y1 - lo) / (y2 - y1));
            let bq2 = spread(1.0 + 2.0 * (hi - y2) / (y2 - y1));
            let a = (0.5 * ((y1 + y2) - bq1 * (y2 - y1))).clamp(lo, hi);
            let b = (0.5 * ((y1 + y2) + bq2 * (y2 - y1))).clamp(lo, hi);
            if unit(rng) <= 0.5 {
                (c1[j], c2[j]) = (b, a);
            } else {
                (c1[j], c2[j]) = (a, b);
            }
        }
    }

    /// Polynomial mutation, Deb's bounded form: each variable with probability `pm`,
    /// moved by a perturbation whose reach shrinks near the bound it moves towards.
    fn mutate(&self, rng: &mut ChaCha8Rng, c: &mut [f64], pm: f64) {
        let eta = self.settings.mutation_eta;
        let pow = 1.0 / (eta + 1.0);
        for (j, &(lo, hi)) in self.bounds.iter().enumerate() {
            if unit(rng) >= pm {
                continue;
            }
            let y = c[j];
            let (d1, d2) = ((y - lo) / (hi - lo), (hi - y) / (hi - lo));
            let u = unit(rng);
            let dq = if u < 0.5 {
                let v = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1).powf(eta + 1.0);
                v.powf(pow) - 1.0
            } else {
                let v = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2).powf(eta + 1.0);
                1.0 - v.powf(pow)
            };
            c[j] = (y + dq * (hi - lo)).clamp(lo, hi);
        }
    }
}

/// Crowding distances of `front` (indices into `outcomes`): per objective, the
/// normalised gap between a design's neighbours, summed; a front's ends get `+∞`.
/// Designs without objectives (failed) get 0.
fn crowding(outcomes: &[Outcome], front: &[usize]) -> Vec<f64> {
    let mut d = vec![0.0; front.len()];
    let objs: Vec<Option<&[f64]>> = front.iter().map(|&i| outcomes[i].objectives()).collect();
    if objs.iter().any(|o| o.is_none()) || front.len() < 3 {
        if objs.iter().all(|o| o.is_some()) {
            d.iter_mut().for_each(|v| *v = f64::INFINITY);
        }
        return d;
    }
    let objs: Vec<&[f64]> = objs.into_iter().flatten().collect();
    // One column per objective.
    let columns: Vec<Vec<f64>> = (0..objs[0].len()).map(|m| objs.iter().map(|o| o[m]).collect()).collect();
    let mut order: Vec<usize> = (0..front.len()).collect();
    for col in &columns {
        let f = |k: usize| col[k];
        // Stable, from the front's order each time: equal values keep the designs' order.
        order.sort_by_key(|&k| k);
        order.sort_by(|&a, &b| f(a).total_cmp(&f(b)));
        let (first, last) = (order[0], order[order.len() - 1]);
        let span = f(last) - f(first);
        d[first] = f64::INFINITY;
        d[last] = f64::INFINITY;
        if span > 0.0 {
            for w in order.windows(3) {
                d[w[1]] += (f(w[2]) - f(w[0])) / span;
            }
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_settings_are_refused_by_name() {
        let b = vec![(0.0, 1.0)];
        let bad = |s: Nsga2Settings| Nsga2::new(b.clone(), s).unwrap_err().to_string();
        let d = Nsga2Settings::default;
        assert!(bad(Nsga2Settings { population: 5, ..d() }).contains("optimizer.population = 5"));
        assert!(bad(Nsga2Settings { population: 2, ..d() }).contains("population = 2"));
        assert!(bad(Nsga2Settings { crossover_probability: 1.5, ..d() }).contains("crossover_probability = 1.5"));
        assert!(
            bad(Nsga2Settings { mutation_probability: Some(f64::NAN), ..d() }).contains("mutation_probability = NaN")
        );
        assert!(bad(Nsga2Settings { crossover_eta: 0.0, ..d() }).contains("crossover_eta = 0"));
        assert!(bad(Nsga2Settings { mutation_eta: -1.0, ..d() }).contains("mutation_eta = -1"));
        let e = Nsga2::new(vec![(0.0, 1.0), (2.0, 2.0)], d()).unwrap_err().to_string();
        assert!(e.contains("variable 1 has bounds [2, 2]"), "{e}");
        assert!(Nsga2::new(vec![], d()).is_err());
        assert!(Nsga2::new(vec![(f64::NEG_INFINITY, 0.0)], d()).is_err());
    }

    #[test]
    fn bad_answers_are_refused_and_change_nothing() {
        let mut o = Nsga2::new(vec![(0.0, 1.0)], Nsga2Settings { population: 4, ..Default::default() }).unwrap();
        assert!(o.tell(vec![]).unwrap_err().to_string().contains("nothing was asked"));
        let asked = o.ask().to_vec();
        let f = |v: f64| Outcome::feasible(vec![v, 1.0 - v]);
        assert!(o.tell(vec![f(0.0); 3]).unwrap_err().to_string().contains("4 designs were asked"));
        let e = o.tell(vec![f(0.0), f(f64::NAN), f(0.1), f(0.2)]).unwrap_err().to_string();
        assert!(e.contains("design 1") && e.contains("finite"), "{e}");
        let neg = Outcome::Evaluated { objectives: vec![0.0, 0.0], violation: -1.0 };
        assert!(o.tell(vec![f(0.0), neg, f(0.1), f(0.2)]).unwrap_err().to_string().contains("violation -1"));
        let three = Outcome::feasible(vec![0.0, 0.0, 0.0]);
        assert!(o.tell(vec![f(0.0), three, f(0.1), f(0.2)]).unwrap_err().to_string().contains("3 objectives"));
        // Nothing changed: the same designs are asked, and a good answer is taken.
        assert_eq!(o.generation(), 0);
        assert_eq!(o.ask(), &asked[..]);
        o.tell(vec![f(0.0), Outcome::Failed, f(0.1), f(0.2)]).unwrap();
        assert_eq!(o.generation(), 1);
        assert!(o.front().all(|i| i.outcome != Outcome::Failed));
    }

    /// Children stay in the box, whatever the parents: at the bounds, equal, far apart.
    #[test]
    fn children_stay_in_the_box() {
        let bounds = vec![(-1.0, 2.0), (0.0, 1e-3), (5.0, 6.0)];
        let o = Nsga2::new(bounds.clone(), Nsga2Settings { mutation_probability: Some(1.0), ..Default::default() })
            .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for k in 0..2000 {
            let mut a = vec![-1.0, 0.0, 6.0];
            let mut b = if k % 2 == 0 { vec![2.0, 1e-3, 5.0] } else { a.clone() };
            o.sbx(&mut rng, &mut a, &mut b);
            o.mutate(&mut rng, &mut a, 1.0);
            o.mutate(&mut rng, &mut b, 1.0);
            for c in [&a, &b] {
                assert!(c.iter().zip(&bounds).all(|(v, (lo, hi))| lo <= v && v <= hi), "{c:?}");
            }
        }
    }

    /// A generation proposes no design twice and none the population holds, even with
    /// two variables and crossover off (where most children would be copies); the
    /// negative control, mutation off as well, can only copy, and lets copies in after
    /// its redraws.
    #[test]
    fn children_are_new_designs() {
        for (pm, fresh) in [(None, true), (Some(0.0), false)] {
            let s = Nsga2Settings {
                population: 20,
                crossover_probability: 0.0,
                mutation_probability: pm,
                ..Default::default()
            };
            let mut o = Nsga2::new(vec![(0.0, 1.0), (0.0, 1.0)], s).unwrap();
            for _ in 0..5 {
                let out: Vec<Outcome> = o.ask().iter().map(|x| Outcome::feasible(vec![x[0], 1.0 - x[1]])).collect();
                o.tell(out).unwrap();
                let bits = |x: &[f64]| (x[0].to_bits(), x[1].to_bits());
                let mut all: Vec<(u64, u64)> = o.population().iter().map(|i| bits(&i.x)).collect();
                all.extend(o.ask().iter().map(|x| bits(x)));
                let n = all.len();
                all.sort_unstable();
                all.dedup();
                assert_eq!(all.len() == n, fresh, "mutation {pm:?}");
            }
        }
    }

    #[test]
    fn crowding_of_a_hand_made_front() {
        let o: Vec<Outcome> =
            [[0.0, 4.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]].iter().map(|f| Outcome::feasible(f.to_vec())).collect();
        let d = crowding(&o, &[0, 1, 2, 3]);
        assert_eq!(d[0], f64::INFINITY);
        assert_eq!(d[3], f64::INFINITY);
        // Design 1: neighbours 0 and 2, (3 − 0)/4 + (4 − 1)/4; design 2: (4 − 1)/4 + (2 − 0)/4.
        assert_eq!(d[1], 0.75 + 0.75);
        assert_eq!(d[2], 0.75 + 0.5);
    }
}
