//! Property tests over random physical parameters: the energy balance closes and the
//! equilibrium residual vanishes for every car (the full car = bicycle property is in
//! the root package's tests/equivalence.rs).

use jounce_validation::checks;
use jounce_vehicles::spec::{DamperSpec, SpringSpec};
use jounce_vehicles::{build, reference_case, Axle, Layout, VehicleSpec};
use proptest::prelude::*;

fn random_spec() -> impl Strategy<Value = VehicleSpec> {
    (
        (800.0..2500.0f64, 800.0..3000.0f64, 0.8..1.6f64, 0.8..1.8f64),
        (20.0..60.0f64, 15000.0..60000.0f64, 500.0..6000.0f64, 150000.0..350000.0f64),
    )
        .prop_map(|((m, iyy, a, b), (mu, k, c, kt))| {
            let mut s = reference_case();
            s.body.mass = m;
            s.body.i_yy = iyy;
            s.body.a = a;
            s.body.b = Some(b);
            s.body.wheelbase = None;
            for corner in [&mut s.front, &mut s.rear] {
                corner.unsprung_mass = mu;
                corner.spring = SpringSpec::Linear { stiffness: k };
                corner.damper = DamperSpec::Quadratic { c };
                corner.tire.stiffness = kt;
            }
            s
        })
}

/// A fixed seed, so that CI is reproducible; set `PROPTEST_RNG_SEED` to explore others.
fn seed() -> proptest::test_runner::RngSeed {
    let fixed = std::env::var("PROPTEST_RNG_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x6a6f_756e_6365);
    proptest::test_runner::RngSeed::Fixed(fixed)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, rng_seed: seed(), ..ProptestConfig::default() })]

    #[test]
    fn energy_balance_and_equilibrium_hold(spec in random_spec()) {
        for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
            let m = build(&spec, layout).unwrap();
            // Same bounds as the checks (see docs/validation.md).
            prop_assert!(m.equilibrium_residual() / m.weight() < 1e-12, "{:?}", layout);
            let r = checks::energy_balance_residual(&m, 1.0, 1.0).unwrap();
            prop_assert!(r < 1e-6, "{:?}: {:e}", layout, r);
        }
    }
}
