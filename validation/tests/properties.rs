//! Property tests over random physical parameters: the energy balance closes and the
//! equilibrium residual vanishes for every car (the full car = bicycle property is in
//! the root package's tests/equivalence.rs).

use jounce_validation::checks;
use jounce_vehicles::{build, Axle, Layout};
use proptest::prelude::*;

proptest! {
    #![proptest_config(jounce_testkit::config(12))]

    #[test]
    fn energy_balance_and_equilibrium_hold(spec in jounce_testkit::random_car()) {
        for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
            let m = build(&spec, layout).unwrap();
            // Same bounds as the checks (see docs/validation.md).
            prop_assert!(m.equilibrium_residual() / m.weight() < 1e-12, "{:?}", layout);
            let r = checks::energy_balance_residual(&m, 1.0, 1.0).unwrap();
            prop_assert!(r < 1e-6, "{:?}: {:e}", layout, r);
        }
    }
}
