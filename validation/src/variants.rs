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

/// The smooth variant with the config's stroke-stepped dampers kept where they are (their
/// holes, zones and hole widths; their rate law made linear, the quadratic law being
/// only C¹ at rest), so that the holes are the run's only lack of smoothness; `None`
/// without a stepped damper. The flag says whether some hole edge is an ideal step.
pub fn smooth_but_holes(spec: &VehicleSpec) -> Option<(VehicleSpec, bool)> {
    let linear = |d: &DamperSpec| match d {
        DamperSpec::PositionStepped { holes, c, hole_width, .. } => Some((
            DamperSpec::PositionStepped {
                law: jounce_vehicles::spec::DamperShape::Linear,
                holes: holes.clone(),
                // Coefficients of a linear damper of the car's size [N·s/m]: the zones'
                // ratios as configured in compression, the middle one at the smooth
                // variant's 1500, and the same in rebound — a rebound coefficient of its
                // own would put a kink in the force at every reversal of the rate, which
                // costs RK4 its order as a hole does.
                c: c.iter().map(|x| x * 1500.0 / c[c.len() / 2].max(f64::MIN_POSITIVE)).collect(),
                rebound: None,
                hole_width: *hole_width,
            },
            *hole_width == 0.0,
        )),
        _ => None,
    };
    let mut s = smooth(spec);
    // Each damper of the variant beside the config's own: the axles', then the
    // overrides' that have one.
    let mut pairs = vec![(&mut s.front.damper, &spec.front.damper), (&mut s.rear.damper, &spec.rear.damper)];
    let originals = [&spec.front_left, &spec.front_right, &spec.rear_left, &spec.rear_right];
    for (o, orig) in
        [&mut s.front_left, &mut s.front_right, &mut s.rear_left, &mut s.rear_right].into_iter().zip(originals)
    {
        if let (Some(Some(target)), Some(Some(d))) =
            (o.as_mut().map(|o| o.damper.as_mut()), orig.as_ref().map(|x| x.damper.as_ref()))
        {
            pairs.push((target, d));
        }
    }
    let mut found = None;
    for (target, orig) in pairs {
        if let Some((d, ideal)) = linear(orig) {
            *target = d;
            found = Some(found.unwrap_or(false) | ideal);
        }
    }
    found.map(|ideal| (s, ideal))
}
