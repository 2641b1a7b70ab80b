//! Hypervolume reached per problem, variant and seed (calibrates the tests' bounds).
use jounce_optimize::{problems, Nsga2, Nsga2Settings, Survival};

fn run(p: &problems::Problem, s: Nsga2Settings) -> f64 {
    let mut o = Nsga2::new(p.bounds.clone(), s).unwrap();
    while !o.done() {
        let out = o.ask().iter().map(|x| (p.evaluate)(x)).collect();
        o.tell(out).unwrap();
    }
    o.hypervolume(&p.reference).unwrap()
}

fn main() {
    let gens: usize = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(100);
    for p in [problems::zdt1(30), problems::zdt2(30), problems::constr()] {
        for (name, f) in [
            ("nsga2", (|s| s) as fn(Nsga2Settings) -> Nsga2Settings),
            ("no mutation", |s| Nsga2Settings { mutation_probability: Some(0.0), ..s }),
            ("no crowding", |s| Nsga2Settings { survival: Survival::InOrder, ..s }),
        ] {
            let hv: Vec<f64> = (1..=5)
                .map(|seed| {
                    run(&p, f(Nsga2Settings { population: 100, generations: gens, seed, ..Default::default() }))
                })
                .collect();
            println!(
                "{} {name}: {:?} (true {:.4})",
                p.name,
                hv.iter().map(|h| format!("{h:.4}")).collect::<Vec<_>>(),
                p.hypervolume
            );
        }
    }
}
