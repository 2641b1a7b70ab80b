//! # jounce-testkit — what the test suites share (dev-only)
//!
//! One fixed proptest seed, so CI runs the same cases every time (set
//! `PROPTEST_RNG_SEED` to explore others), and the random-car strategies that the
//! property tests of the root package and of `jounce-validation` draw from; and the
//! counting allocator of the allocation tests and the real-time examples ([`alloc`]);
//! the stable text of a trace for snapshot tests ([`snapshot`]); config edits that cannot
//! silently miss ([`edit`]).

pub mod alloc;
pub mod edit;
pub mod snapshot;

use jounce_vehicles::spec::{DamperSpec, ProfileSpec, SpringSpec};
use jounce_vehicles::{reference_case, VehicleSpec};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The seed: fixed unless `PROPTEST_RNG_SEED` gives another.
pub fn seed() -> RngSeed {
    let fixed = std::env::var("PROPTEST_RNG_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(0x6a6f_756e_6365);
    RngSeed::Fixed(fixed)
}

/// A proptest configuration of `cases` cases on the fixed seed.
pub fn config(cases: u32) -> Config {
    Config { cases, rng_seed: seed(), ..Config::default() }
}

/// The reference case with body mass `m` \[kg\], pitch inertia `iyy` \[kg·m²\] and CG to
/// front and rear axle `a`, `b` \[m\].
fn with_body(m: f64, iyy: f64, a: f64, b: f64) -> VehicleSpec {
    let mut s = reference_case();
    s.body.mass = m;
    s.body.i_yy = iyy;
    s.body.a = a;
    s.body.b = Some(b);
    s.body.wheelbase = None;
    s
}

/// A car with random physical parameters (body mass, pitch inertia, lever arms; one
/// unsprung mass, spring, quadratic damper and tire for both axles), on the
/// reference road.
pub fn random_car() -> impl Strategy<Value = VehicleSpec> {
    (
        (800.0..2500.0f64, 800.0..3000.0f64, 0.8..1.6f64, 0.8..1.8f64),
        (20.0..60.0f64, 15000.0..60000.0f64, 500.0..6000.0f64, 150000.0..350000.0f64),
    )
        .prop_map(|((m, iyy, a, b), (mu, k, c, kt))| {
            let mut s = with_body(m, iyy, a, b);
            for corner in [&mut s.front, &mut s.rear] {
                corner.unsprung_mass = mu;
                corner.spring = SpringSpec::Linear { stiffness: k };
                corner.damper = DamperSpec::Quadratic { c };
                corner.tire.stiffness = kt;
            }
            s
        })
}

/// A case with random physical parameters per axle (the rear damper asymmetric), a
/// random speed and a random sine road.
pub fn random_case() -> impl Strategy<Value = VehicleSpec> {
    (
        (800.0..2500.0f64, 800.0..3000.0f64, 0.8..1.6f64, 0.8..1.8f64),
        (20.0..60.0f64, 15000.0..60000.0f64, 500.0..6000.0f64, 150000.0..350000.0f64),
        (20.0..60.0f64, 15000.0..60000.0f64, 500.0..6000.0f64),
        (20.0..120.0f64, 0.005..0.04f64, 0.5..8.0f64),
    )
        .prop_map(|((m, iyy, a, b), (mf, kf, cf, ktf), (mr, kr, cr), (v, amp, freq))| {
            let mut s = with_body(m, iyy, a, b);
            s.front.unsprung_mass = mf;
            s.front.spring = SpringSpec::Linear { stiffness: kf };
            s.front.damper = DamperSpec::Quadratic { c: cf };
            s.front.tire.stiffness = ktf;
            s.rear.unsprung_mass = mr;
            s.rear.spring = SpringSpec::Linear { stiffness: kr };
            s.rear.damper = DamperSpec::AsymmetricQuadratic { compression: 0.5 * cr, rebound: cr };
            s.speed_kmh = v;
            s.road.left = ProfileSpec::Sine { amplitude: amp, frequency: Some(freq), wavelength: None, start: 0.0 };
            s
        })
}
