//! Extending jounce without touching its crates: a force law of your own (a
//! progressive, cubic-hardening seat cushion) and a layout of your own (a driver's
//! seat mass on that cushion, on the bicycle's body). See `docs/extending.md`.
//!
//! Run: `cargo run --release --example seat_and_custom_law`

use jounce::mbd::{Body, Damper, DamperShape, ElementOptions, ForceLaw, LawEval, Measure};
use jounce::solvers::{Rk4, Trace};
use jounce::vehicles::{assemble, reference_case, Layout};

/// A cushion that stiffens as it compresses: `f = −k·e·(1 + (e/e0)²)`.
#[derive(Debug, Clone, Copy)]
pub struct ProgressiveSpring {
    /// Initial stiffness [N/m].
    pub k: f64,
    /// Extension at which the stiffness has doubled \[m\].
    pub e0: f64,
}

impl ForceLaw for ProgressiveSpring {
    fn eval(&self, e: f64, _v: f64) -> LawEval {
        let r = e / self.e0;
        LawEval { force: -self.k * e * (1.0 + r * r), d_extension: -self.k * (1.0 + 3.0 * r * r), d_rate: 0.0 }
    }
    fn potential(&self, e: f64) -> f64 {
        // V = ∫ k·e·(1 + e²/e0²) de
        self.k * (0.5 * e * e + 0.25 * e.powi(4) / (self.e0 * self.e0))
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// Driver-plus-seat mass \[kg\] and where the seat stands, ahead of the CG \[m\].
pub const SEAT_MASS: f64 = 80.0;
/// Longitudinal position of the seat from the CG \[m\].
pub const SEAT_X: f64 = 0.3;

/// The reference bicycle with a seat on a progressive cushion and a linear damper.
pub fn seat_model() -> jounce::vehicles::CarModel {
    let mut asm = assemble(&reference_case(), Layout::Bicycle).expect("reference case assembles");
    let b = &mut asm.builder;
    let seat = b.body("seat", Body::PointMass { mass: SEAT_MASS }).unwrap();
    let seat_point = b.center(seat).unwrap();
    let mount = b.point(asm.body, SEAT_X, 0.0).unwrap();
    let cushion = Measure::between(seat_point, mount);
    b.element(
        "cushion.seat",
        cushion.clone(),
        Box::new(ProgressiveSpring { k: 40_000.0, e0: 0.03 }),
        ElementOptions::default(),
    )
    .unwrap();
    b.element(
        "damper.seat",
        cushion,
        Box::new(Damper::new(DamperShape::Linear, 600.0).unwrap()),
        ElementOptions::default(),
    )
    .unwrap();
    asm.build().expect("static equilibrium with the driver aboard")
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn main() {
    let model = seat_model();
    let trace = Trace::record(&model, &mut Rk4::new(1e-3), 5.0).expect("run");
    let body = trace.column("body.z_ddot");
    let seat = trace.column("seat.z_ddot");
    println!(
        "{} DOF; cushion preload {:.1} N",
        model.ndof(),
        model.static_force(model.element_by_name("cushion.seat").unwrap())
    );
    println!("RMS vertical acceleration: body CG {:.3} m/s², seat {:.3} m/s²", rms(&body), rms(&seat));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_custom_law_is_consistent() {
        // Derivative and energy identity, as every built-in law is tested (central
        // differences, step 1e-7: error ~1e-14·f''' ≪ tolerance).
        let law = ProgressiveSpring { k: 40_000.0, e0: 0.03 };
        for e in [-0.05, -0.01, 0.0, 0.02] {
            let h = 1e-7;
            let fd = (law.eval(e + h, 0.0).force - law.eval(e - h, 0.0).force) / (2.0 * h);
            assert!((fd - law.eval(e, 0.0).d_extension).abs() < 1e-4 * law.k);
            let dv = (law.potential(e + h) - law.potential(e - h)) / (2.0 * h);
            assert!((dv + law.eval(e, 0.0).force).abs() < 1e-6 * law.k);
        }
    }

    #[test]
    fn the_driver_weighs_on_the_tires() {
        // The static tire loads carry every mass: (M + 2·m' + 2·m'' + seat)·g.
        let m = seat_model();
        let total: f64 =
            ["tire.front", "tire.rear"].iter().map(|n| m.static_force(m.element_by_name(n).unwrap())).sum();
        let expected = (1276.0 + 63.0 + 60.0 + SEAT_MASS) * 9.81;
        assert!((total - expected).abs() < 1e-9 * expected, "{total} vs {expected}");
        // The cushion carries the seat: preload = m_seat·g.
        let pre = m.static_force(m.element_by_name("cushion.seat").unwrap());
        assert!((pre - SEAT_MASS * 9.81).abs() < 1e-9 * pre);
    }
}
