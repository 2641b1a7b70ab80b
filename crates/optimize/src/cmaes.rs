//! CMA-ES (Hansen's (μ/μ_w, λ) evolution strategy with covariance matrix adaptation),
//! asked and told a generation at a time, for one objective with constraints.
//!
//! Candidates are ranked as constrained domination ranks them: feasible designs by their
//! objective, before every infeasible one; infeasible ones by their violation; failed
//! ones last. Candidates are drawn from `N(m, σ²C)` and clamped into the box (the
//! clamped point is evaluated and used in the update: a repair). The parameters are the
//! tutorial's defaults (Hansen 2016, "The CMA Evolution Strategy: A Tutorial", table 1),
//! with the population `λ = 4 + ⌊3 ln n⌋` unless given.

use nalgebra::{DMatrix, DVector};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{OptimizeError, Outcome};

/// CMA-ES's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct CmaesSettings {
    /// Candidates per generation, at least 4; `None`: `4 + ⌊3 ln n⌋`.
    pub population: Option<usize>,
    /// Generations after the first: `population × (generations + 1)` evaluations.
    pub generations: usize,
    /// The seed of every generation's stream.
    pub seed: u64,
    /// The initial step, as a fraction of each variable's range, in (0, 1].
    pub sigma0: f64,
    /// Adapt the step size (cumulative step-size adaptation); `false` only as the
    /// ablation that shows what it buys (a negative control of the tests).
    pub adapt_step: bool,
}

impl Default for CmaesSettings {
    fn default() -> Self {
        CmaesSettings { population: None, generations: 100, seed: 1, sigma0: 0.3, adapt_step: true }
    }
}

/// CMA-ES over a box, in the box's unit coordinates.
#[derive(Clone, Debug)]
pub struct Cmaes {
    settings: CmaesSettings,
    bounds: Vec<(f64, f64)>,
    generation: usize,
    lambda: usize,
    weights: Vec<f64>,
    mu_eff: f64,
    mean: DVector<f64>,
    sigma: f64,
    cov: DMatrix<f64>,
    p_sigma: DVector<f64>,
    p_c: DVector<f64>,
    asked: Option<Vec<Vec<f64>>>,
    best: Option<(Vec<f64>, Outcome)>,
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal number (Box–Muller on two uniforms; the first in (0, 1]).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u = 1.0 - unit(rng);
    let v = unit(rng);
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// Whether `a` ranks before `b` (constrained domination on one objective).
fn better(a: &Outcome, b: &Outcome) -> std::cmp::Ordering {
    let (va, vb) = (a.violation(), b.violation());
    match (va == 0.0, vb == 0.0) {
        (true, true) => {
            let f = |o: &Outcome| o.objectives().map_or(f64::INFINITY, |f| f[0]);
            f(a).total_cmp(&f(b))
        }
        _ => va.total_cmp(&vb),
    }
}

impl Cmaes {
    /// An optimiser over the box `bounds`, starting from its centre.
    pub fn new(bounds: Vec<(f64, f64)>, settings: CmaesSettings) -> Result<Cmaes, OptimizeError> {
        let setting = |key: &'static str, value: String, reason: &str| OptimizeError::Setting {
            key,
            value,
            reason: reason.to_string(),
        };
        if bounds.is_empty() {
            return Err(setting("variables", "0".into(), "an optimisation needs at least one variable"));
        }
        for (index, &(lo, hi)) in bounds.iter().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(OptimizeError::Bounds { index, lo, hi });
            }
        }
        let n = bounds.len();
        let lambda = settings.population.unwrap_or(4 + (3.0 * (n as f64).ln()).floor() as usize);
        if lambda < 4 {
            return Err(setting("population", lambda.to_string(), "must be at least 4"));
        }
        if !(settings.sigma0 > 0.0 && settings.sigma0 <= 1.0) {
            return Err(setting("sigma0", settings.sigma0.to_string(), "must be in (0, 1]"));
        }
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu).map(|i| ((mu as f64) + 0.5).ln() - (i as f64).ln()).collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mu_eff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        Ok(Cmaes {
            sigma: settings.sigma0,
            settings,
            bounds,
            generation: 0,
            lambda,
            weights,
            mu_eff,
            mean: DVector::from_element(n, 0.5),
            cov: DMatrix::identity(n, n),
            p_sigma: DVector::zeros(n),
            p_c: DVector::zeros(n),
            asked: None,
            best: None,
        })
    }

    /// The generation the next [`Cmaes::ask`] proposes.
    pub fn generation(&self) -> usize {
        self.generation
    }

    /// Whether every generation has been told.
    pub fn done(&self) -> bool {
        self.generation > self.settings.generations
    }

    /// The best design told so far (in the box's units) and how it fared.
    pub fn best(&self) -> Option<(&[f64], &Outcome)> {
        self.best.as_ref().map(|(x, o)| (x.as_slice(), o))
    }

    /// The current step size, in unit coordinates.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    /// The current generation's candidates (in the box's units), to be told in order.
    pub fn ask(&mut self) -> &[Vec<f64>] {
        if self.asked.is_none() {
            let n = self.bounds.len();
            let mut rng = ChaCha8Rng::seed_from_u64(self.settings.seed);
            rng.set_stream(self.generation as u64);
            let eig = self.cov.clone().symmetric_eigen();
            let d = eig.eigenvalues.map(|v| v.max(0.0).sqrt());
            let bd = &eig.eigenvectors * DMatrix::from_diagonal(&d);
            let designs = (0..self.lambda)
                .map(|_| {
                    let z = DVector::from_fn(n, |_, _| normal(&mut rng));
                    let u = &self.mean + self.sigma * (&bd * z);
                    u.iter().zip(&self.bounds).map(|(&u, &(lo, hi))| lo + (hi - lo) * u.clamp(0.0, 1.0)).collect()
                })
                .collect();
            self.asked = Some(designs);
        }
        self.asked.as_deref().unwrap_or(&[])
    }

    /// How each candidate of the last [`Cmaes::ask`] fared, in its order: one objective.
    pub fn tell(&mut self, outcomes: Vec<Outcome>) -> Result<(), OptimizeError> {
        let told = |reason: String| OptimizeError::Told { got: format!("{} outcomes", outcomes.len()), reason };
        let Some(asked) = &self.asked else { return Err(told("nothing was asked".into())) };
        if outcomes.len() != asked.len() {
            return Err(told(format!("{} designs were asked", asked.len())));
        }
        for (k, o) in outcomes.iter().enumerate() {
            if let Outcome::Evaluated { objectives, violation } = o {
                if objectives.len() != 1 || !objectives[0].is_finite() {
                    return Err(told(format!("design {k} has objectives {objectives:?}: one finite objective")));
                }
                if !(*violation >= 0.0 && violation.is_finite()) {
                    return Err(told(format!("design {k} has violation {violation}: it must be finite and ≥ 0")));
                }
            }
        }
        let asked = self.asked.take().unwrap_or_default();
        let n = self.bounds.len();
        let to_unit = |x: &[f64]| {
            DVector::from_iterator(n, x.iter().zip(&self.bounds).map(|(&v, &(lo, hi))| (v - lo) / (hi - lo)))
        };
        let mut order: Vec<usize> = (0..asked.len()).collect();
        order.sort_by(|&a, &b| better(&outcomes[a], &outcomes[b]));
        let first = order[0];
        if self.best.as_ref().is_none_or(|(_, o)| better(&outcomes[first], o).is_lt()) {
            self.best = Some((asked[first].clone(), outcomes[first].clone()));
        }
        // The update (Hansen's tutorial, with its default constants).
        let (mu_eff, nf) = (self.mu_eff, n as f64);
        let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
        let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
        let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
        let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
        let c_mu = (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let ys: Vec<DVector<f64>> =
            order.iter().take(self.weights.len()).map(|&k| (to_unit(&asked[k]) - &self.mean) / self.sigma).collect();
        let y_w = ys.iter().zip(&self.weights).fold(DVector::zeros(n), |acc, (y, w)| acc + y * *w);
        self.mean += self.sigma * &y_w;
        let eig = self.cov.clone().symmetric_eigen();
        let inv_sqrt = &eig.eigenvectors
            * DMatrix::from_diagonal(&eig.eigenvalues.map(|v| 1.0 / v.max(1e-300).sqrt()))
            * eig.eigenvectors.transpose();
        self.p_sigma =
            (1.0 - c_sigma) * &self.p_sigma + (c_sigma * (2.0 - c_sigma) * mu_eff).sqrt() * (inv_sqrt * &y_w);
        let g = (self.generation + 1) as f64;
        let norm = self.p_sigma.norm();
        let h_sigma = if norm / (1.0 - (1.0 - c_sigma).powf(2.0 * g)).sqrt() < (1.4 + 2.0 / (nf + 1.0)) * chi_n {
            1.0
        } else {
            0.0
        };
        self.p_c = (1.0 - c_c) * &self.p_c + h_sigma * (c_c * (2.0 - c_c) * mu_eff).sqrt() * &y_w;
        let rank_mu =
            ys.iter().zip(&self.weights).fold(DMatrix::zeros(n, n), |acc, (y, w)| acc + *w * y * y.transpose());
        self.cov = (1.0 - c_1 - c_mu) * &self.cov
            + c_1 * (&self.p_c * self.p_c.transpose() + (1.0 - h_sigma) * c_c * (2.0 - c_c) * &self.cov)
            + c_mu * rank_mu;
        // Symmetric by construction; kept so against round-off.
        self.cov = 0.5 * (&self.cov + self.cov.transpose());
        if self.settings.adapt_step {
            self.sigma *= ((c_sigma / d_sigma) * (norm / chi_n - 1.0)).exp();
        }
        self.generation += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(f: impl Fn(&[f64]) -> Outcome, bounds: Vec<(f64, f64)>, s: CmaesSettings) -> Cmaes {
        let mut o = Cmaes::new(bounds, s).unwrap();
        while !o.done() {
            let out = o.ask().iter().map(|x| f(x)).collect();
            o.tell(out).unwrap();
        }
        o
    }

    fn sphere(x: &[f64]) -> Outcome {
        Outcome::feasible(vec![x.iter().map(|v| (v - 0.3) * (v - 0.3)).sum()])
    }

    /// On a shifted sphere in 10 dimensions CMA-ES converges linearly: below 1e-12 within
    /// 300 generations of 10 candidates; the ablation without step-size adaptation stays
    /// near its initial step's scale.
    #[test]
    fn the_sphere_converges_and_the_fixed_step_does_not() {
        let b = vec![(-5.0, 5.0); 10];
        let s = CmaesSettings { generations: 300, ..Default::default() };
        let o = run(sphere, b.clone(), s.clone());
        let best = o.best().unwrap().1.objectives().unwrap()[0];
        assert!(best < 1e-12, "{best}");
        let fixed = run(sphere, b, CmaesSettings { adapt_step: false, ..s });
        let f = fixed.best().unwrap().1.objectives().unwrap()[0];
        assert!(f > 1e-6, "a fixed step cannot converge this far: {f}");
    }

    /// Rosenbrock in 5 dimensions (a curved valley, minimum 0 at (1, …, 1)): the
    /// covariance learns the valley.
    #[test]
    fn rosenbrock_is_solved() {
        let f = |x: &[f64]| {
            Outcome::feasible(vec![x
                .windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum()])
        };
        let o = run(f, vec![(-2.0, 2.0); 5], CmaesSettings { generations: 800, seed: 3, ..Default::default() });
        let (x, out) = o.best().unwrap();
        assert!(out.objectives().unwrap()[0] < 1e-10, "{out:?}");
        assert!(x.iter().all(|v| (v - 1.0).abs() < 1e-4), "{x:?}");
    }

    /// A constrained problem with a known optimum: min (x − 2)² + (y − 1)² subject to
    /// x + y ≤ 2 — the projection of (2, 1) on the line, (1.5, 0.5), f = 0.5. The
    /// negative control, blind to the constraint, finds the infeasible (2, 1).
    #[test]
    fn a_constrained_optimum_is_found_on_its_boundary() {
        let f = |x: &[f64], blind: bool| Outcome::Evaluated {
            objectives: vec![(x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2)],
            violation: if blind { 0.0 } else { (x[0] + x[1] - 2.0).max(0.0) },
        };
        let s = CmaesSettings { generations: 300, seed: 2, ..Default::default() };
        let o = run(|x| f(x, false), vec![(-3.0, 3.0); 2], s.clone());
        let (x, out) = o.best().unwrap();
        assert!(out.is_feasible());
        let v = out.objectives().unwrap()[0];
        assert!((v - 0.5).abs() < 1e-6 && (x[0] - 1.5).abs() < 1e-3 && (x[1] - 0.5).abs() < 1e-3, "{x:?} {v}");
        let blind = run(|x| f(x, true), vec![(-3.0, 3.0); 2], s);
        let x = blind.best().unwrap().0;
        assert!(x[0] + x[1] > 2.9, "the blind run ends outside: {x:?}");
    }

    /// The same seed gives the same run bit for bit, and a run resumed by telling a fresh
    /// optimiser the outcomes already had ends the same.
    #[test]
    fn runs_are_deterministic_and_resume() {
        let b = vec![(-5.0, 5.0); 4];
        let s = CmaesSettings { generations: 40, ..Default::default() };
        let mut log = vec![];
        let mut a = Cmaes::new(b.clone(), s.clone()).unwrap();
        while !a.done() {
            let out: Vec<Outcome> = a.ask().iter().map(|x| sphere(x)).collect();
            log.push(out.clone());
            a.tell(out).unwrap();
        }
        let mut r = Cmaes::new(b, s).unwrap();
        for told in &log[..17] {
            r.ask();
            r.tell(told.clone()).unwrap();
        }
        while !r.done() {
            let out = r.ask().iter().map(|x| sphere(x)).collect();
            r.tell(out).unwrap();
        }
        assert_eq!(a.best(), r.best());
        assert_eq!(a.sigma().to_bits(), r.sigma().to_bits());
        assert!(Cmaes::new(vec![(1.0, 1.0)], CmaesSettings::default()).is_err());
        assert!(Cmaes::new(vec![(0.0, 1.0)], CmaesSettings { sigma0: 0.0, ..Default::default() }).is_err());
    }
}
