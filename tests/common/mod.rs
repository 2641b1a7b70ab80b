//! Helpers shared by the integration tests.
#![allow(dead_code)]

use jounce::mbd::Model;
use jounce::solvers::{Rk4, Trace};
use jounce::vehicles::spec::{DamperSpec, KinematicsSpec, ProfileSpec, SpringSpec};
use jounce::vehicles::{build, reference_case, Layout, VehicleSpec};

/// Largest absolute value of a column.
pub fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Largest absolute difference of two columns.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Runs RK4 at `dt` to `t_end` and keeps every row.
pub fn run(model: &Model, dt: f64, t_end: f64) -> Trace {
    Trace::record(model, &mut Rk4::new(dt), t_end).expect("run succeeds")
}

/// The reference vehicle made smooth: linear dampers (the quadratic law is only C¹ at
/// rest), no bump stops, and a 1 cm sine road that began long before t = 0, so no
/// road kink lies in the run and the tire never leaves the road.
pub fn smooth_spec() -> VehicleSpec {
    let mut s = reference_case();
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 1500.0 };
        c.bumper_jounce = None;
        c.bumper_rebound = None;
    }
    s.road.left = ProfileSpec::Sine { amplitude: 0.01, frequency: Some(3.0), wavelength: None, start: -1000.0 };
    s
}

/// Builds a layout, panicking with the error message on failure.
pub fn model(spec: &VehicleSpec, layout: Layout) -> jounce::vehicles::CarModel {
    build(spec, layout).unwrap_or_else(|e| panic!("{e}"))
}

/// The reference car with every law kind: a table spring and a table damper in front,
/// an asymmetric quadratic damper behind, anti-roll bars on both axles.
pub fn every_law_spec(kin: KinematicsSpec) -> VehicleSpec {
    let mut s = reference_case();
    s.body.kinematics = kin;
    s.front.spring =
        SpringSpec::Table { extension: vec![-0.3, -0.15, 0.0, 0.1], force: vec![11000.0, 4400.0, 0.0, -3000.0] };
    s.front.damper =
        DamperSpec::Table { rate: vec![-1.0, -0.2, 0.0, 0.3, 1.0], force: vec![2500.0, 900.0, 0.0, -1100.0, -3000.0] };
    s.rear.damper = DamperSpec::AsymmetricQuadratic { compression: 1500.0, rebound: 4000.0 };
    s.front.antiroll = Some(15000.0);
    s.rear.antiroll = Some(8000.0);
    s
}

/// The reference car with the damper comparison's skyhook valves (docs/dampers.md) on
/// both axles, sampled at `hz`.
pub fn skyhook_car(hz: f64) -> VehicleSpec {
    let mut damper = jounce::study::dampers::Family::Skyhook.damper(1.0);
    if let DamperSpec::Skyhook { sample_hz, .. } = &mut damper {
        *sample_hz = hz;
    }
    let mut s = reference_case();
    s.front.damper = damper.clone();
    s.rear.damper = damper;
    s
}
