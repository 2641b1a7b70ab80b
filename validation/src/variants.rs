//! Variants of a vehicle that the checks derive from it: conservative (no damping, no
//! road), smooth (linear dampers, no stops, a road without kinks in the run). They
//! depend on nothing else in this crate, so every check module can use them.

use jounce_vehicles::spec::{DamperSpec, ProfileSpec};
use jounce_vehicles::VehicleSpec;

/// The spec without damping, road or bump stops: a conservative system.
pub fn conservative(spec: &VehicleSpec) -> VehicleSpec {
    let mut s = spec.clone();
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 0.0 };
        c.tire.damping = 0.0;
        c.bumper_jounce = None;
        c.bumper_rebound = None;
        if let Some(m) = &mut c.top_mount {
            m.damping = 0.0;
        }
    }
    for o in [&mut s.front_left, &mut s.front_right, &mut s.rear_left, &mut s.rear_right].into_iter().flatten() {
        if o.damper.is_some() {
            o.damper = Some(DamperSpec::Linear { c: 0.0 });
        }
        if let Some(t) = &mut o.tire {
            t.damping = 0.0;
        }
        o.bumper_jounce = None;
        o.bumper_rebound = None;
        if let Some(m) = &mut o.top_mount {
            m.damping = 0.0;
        }
    }
    s.road.left = ProfileSpec::Flat {};
    s.road.right = None;
    s
}

/// The case made smooth for convergence orders: linear dampers (the quadratic law is
/// only C¹ at rest), no bump stops, and a 1 cm sine road that began long before t = 0.
pub fn smooth(spec: &VehicleSpec) -> VehicleSpec {
    let mut s = spec.clone();
    for c in [&mut s.front, &mut s.rear] {
        c.damper = DamperSpec::Linear { c: 1500.0 };
        c.bumper_jounce = None;
        c.bumper_rebound = None;
    }
    for o in [&mut s.front_left, &mut s.front_right, &mut s.rear_left, &mut s.rear_right].into_iter().flatten() {
        if o.damper.is_some() {
            o.damper = Some(DamperSpec::Linear { c: 1500.0 });
        }
        o.bumper_jounce = None;
        o.bumper_rebound = None;
    }
    s.road.left = ProfileSpec::Sine { amplitude: 0.01, frequency: None, wavelength: Some(5.0), start: -1000.0 };
    s.road.right = None;
    s
}
