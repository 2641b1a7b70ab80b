//! The hot paths do not allocate: a counting global allocator watches `rhs`,
//! `outputs`, one RK4 step and whole RK4 runs (whose allocations must not grow
//! with the number of steps).
mod common;

use jounce::solvers::{ModelSystem, Rk4, Rk4Stepper, Solver, TrapezoidStepper};
use jounce::vehicles::{reference_case, Axle, Layout};
use jounce_testkit::alloc::{allocations, Counting};

#[global_allocator]
static GLOBAL: Counting = Counting;

const LAYOUTS: [Layout; 4] = [Layout::Quarter(Axle::Front), Layout::Quarter(Axle::Rear), Layout::Bicycle, Layout::Full];

#[test]
fn the_counter_counts() {
    // Negative control: an allocation is seen.
    let (n, v) = allocations(|| vec![1.0f64; 16]);
    assert_eq!(n, 1);
    assert_eq!(v.len(), 16);
}

/// The reference car, the car with stroke-stepped dampers (a law that searches its
/// hole edges on every evaluation), and the car with skyhook valves and an actuator.
fn cars() -> [jounce::vehicles::VehicleSpec; 3] {
    use jounce::vehicles::spec::{ActuatorSpec, DamperShape, DamperSpec};
    let mut stepped = reference_case();
    stepped.front.damper = DamperSpec::PositionStepped {
        law: DamperShape::Quadratic,
        holes: vec![-0.008, 0.002, 0.009],
        c: vec![4500.0, 3000.0, 2200.0, 1800.0],
        rebound: None,
        hole_width: 0.0,
    };
    // Skyhook valves sampled every step, and an external actuator at the rear.
    let mut controlled = common::skyhook_car(1000.0);
    controlled.rear.actuator = Some(ActuatorSpec::External { f_max: 800.0, bandwidth_hz: 30.0 });
    [reference_case(), stepped, controlled]
}

#[test]
fn rhs_and_outputs_do_not_allocate() {
    for (layout, spec) in LAYOUTS.into_iter().flat_map(|l| cars().map(|s| (l, s))) {
        let model = common::model(&spec, layout);
        let mut ws = model.workspace();
        let mut x = model.static_state();
        x[model.ndof()] = 0.3; // moving, so every law runs off its rest branch
        let mut dx = vec![0.0; x.len()];
        let mut out = vec![0.0; model.channels().len()];
        let (n, ()) = allocations(|| {
            for i in 0..1000 {
                let t = i as f64 * 1e-3;
                model.set_segment(&mut ws, t, t + 1e-3);
                model.sample(&mut ws, t, &x);
                model.rhs(&mut ws, t, &x, &mut dx);
                model.outputs(&mut ws, t, &x, &mut out);
            }
        });
        assert_eq!(n, 0, "{layout:?}");
        assert!(dx.iter().all(|v| v.is_finite()));
    }
}

/// Compiled code (its own, and its structure's shared code with the road memo), the
/// outputs of chosen channels and the ride metrics taken as a run goes: no allocation
/// per evaluation or row once the accumulator's room is reserved.
#[test]
fn compiled_code_chosen_outputs_and_running_metrics_do_not_allocate() {
    for (layout, shared) in LAYOUTS.into_iter().flat_map(|l| [(l, false), (l, true)]) {
        let model = common::model(&reference_case(), layout);
        assert!(if shared { jounce_jit::compile_shared(&model) } else { jounce_jit::compile(&model) });
        let seat = jounce::ride::Seat::floor("s", 0.0, 0.0);
        let mut acc = jounce::ride::RideAccumulator::new(&model, &[seat], 0.5, &[1]).unwrap();
        acc.reserve(2000);
        let cols = acc.columns().to_vec();
        let mut ws = model.workspace();
        let mut x = model.static_state();
        x[model.ndof()] = 0.3;
        let (mut dx, mut row) = (vec![0.0; x.len()], vec![0.0; cols.len()]);
        let (n, ()) = allocations(|| {
            for i in 0..2000 {
                // Each time twice, as RK4's middle stages: the memo is read back.
                let t = (i / 2) as f64 * 1e-3;
                model.set_segment(&mut ws, t, t + 1e-3);
                model.rhs(&mut ws, t, &x, &mut dx);
                model.outputs_of(&mut ws, t, &x, &cols, &mut row);
                row[0] = i as f64 * 1e-3; // rows one a millisecond, for the grid
                acc.push(&row, &x);
            }
        });
        assert_eq!(n, 0, "{layout:?}, shared {shared}");
        assert!(acc.finish().unwrap().0.tires.iter().all(|t| t.tire_dynamic.is_finite()));
        // Negative control: without the room reserved, the kept signals grow.
        let seat = jounce::ride::Seat::floor("s", 0.0, 0.0);
        let mut unreserved = jounce::ride::RideAccumulator::new(&model, &[seat], 0.5, &[1]).unwrap();
        let (n, ()) = allocations(|| (0..2000).for_each(|_| unreserved.push(&row, &x)));
        assert!(n > 0, "{layout:?}");
    }
}

/// The real-time loop: setting the road heights and stepping, outputs included, never
/// allocates (the full car with stroke-stepped dampers too).
#[test]
fn a_real_time_step_does_not_allocate() {
    for (layout, spec) in LAYOUTS.into_iter().flat_map(|l| cars().map(|s| (l, s))) {
        let model = common::model(&spec, layout);
        let mut rt = jounce::solvers::RealTime::new(&model, 1e-3, &["body.z", "t"]).unwrap();
        // The commands no controller sets are inputs too.
        let free: Vec<_> = model
            .commands()
            .iter()
            .filter(|c| c.controller.is_none())
            .map(|c| model.command_by_name(&c.name).unwrap())
            .collect();
        let (n, ()) = allocations(|| {
            for k in 0..1000 {
                let h = 0.03 * (k as f64 * 0.0188).sin();
                rt.road_heights_mut().iter_mut().for_each(|r| *r = h);
                for &c in &free {
                    rt.set_command(c, 300.0 * (k as f64 * 0.01).cos());
                }
                rt.step();
            }
        });
        assert_eq!(n, 0, "{layout:?}");
        assert!(rt.outputs()[0].is_finite() && (rt.outputs()[1] - 1.0).abs() < 1e-12);
        // On its own tracks, across the rear wheel's breakpoint (a split step) too.
        let mut rt = jounce::solvers::RealTime::on_tracks(&model, 1e-3, &["body.z", "t"]).unwrap();
        let (n, ()) = allocations(|| {
            for _ in 0..1000 {
                rt.step();
            }
        });
        assert_eq!(n, 0, "{layout:?} on its tracks");
        assert!(rt.outputs()[0].is_finite());
    }
}

#[test]
fn an_rk4_step_does_not_allocate_and_a_run_allocates_only_at_start() {
    for (layout, spec) in LAYOUTS.into_iter().flat_map(|l| [(l, reference_case()), (l, cars()[2].clone())]) {
        let model = common::model(&spec, layout);
        let mut sys = ModelSystem::new(&model);
        let mut x = model.static_state();
        let mut stepper = Rk4Stepper::new(x.len());
        let (n, ()) = allocations(|| {
            for i in 0..1000 {
                stepper.step(&mut sys, i as f64 * 1e-3, 1e-3, &mut x);
            }
        });
        assert_eq!(n, 0, "{layout:?}");
        // A whole run: the same number of allocations for 100 and for 2000 steps
        // (the buffers are made once), including the breakpoint at A/v.
        let run = |t_end: f64| {
            let mut x = model.static_state();
            let mut sys = ModelSystem::new(&model);
            let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
            allocations(|| Rk4::new(1e-3).solve(&mut sys, 0.0, t_end, &mut x, &mut obs).unwrap()).0
        };
        assert_eq!(run(0.1), run(2.0), "{layout:?}");
        // The fixed-step implicit method: Jacobian, LU and Newton in preallocated buffers.
        let mut trap = TrapezoidStepper::new(x.len());
        let mut x = model.static_state();
        let (n, ()) = allocations(|| {
            for i in 0..1000 {
                trap.step(&mut sys, i as f64 * 1e-3, 1e-3, &mut x).unwrap();
            }
        });
        assert_eq!(n, 0, "{layout:?} trapezoid");
        // The Jacobian alone.
        let mut ws = model.workspace();
        let mut jac = vec![0.0; x.len() * x.len()];
        let (n, ()) = allocations(|| model.jacobian(&mut ws, 0.2, &x, &mut jac));
        assert_eq!(n, 0, "{layout:?} jacobian");
    }
}
