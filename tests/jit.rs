//! The compiled right-hand side (`Model::rhs` once `jounce_jit::compile` installed the
//! model's lists as machine code) against the core's one evaluation it was translated
//! from (`Model::rhs_interpreted`), and the evaluation's recording mode
//! (`Model::evaluate`, which the outputs, energy and Jacobian read) against its
//! right-hand side: the same arithmetic in the same order, so equal bitwise (compared
//! by their bits, so that even the sign of a zero counts). Every layout, both
//! kinematics, every law kind, every road profile, a law of one's own, random states
//! and times, inside and outside a solver interval.

use crate::common;

use jounce::mbd::{Body, ElementOptions, ForceLaw, LawEval, Measure, Model};
use jounce::vehicles::spec::{DamperSpec, KinematicsSpec, ProfileSpec};
use jounce::vehicles::{assemble, build, preset, reference_case, Axle, Layout, VehicleSpec};
use proptest::prelude::*;

const LAYOUTS: [Layout; 4] = [Layout::Quarter(Axle::Front), Layout::Quarter(Axle::Rear), Layout::Bicycle, Layout::Full];

/// Every law kind (`common::every_law_spec`) on a bump (a profile the compiled code leaves to
/// `Profile::eval`).
fn every_law_spec(kin: KinematicsSpec) -> VehicleSpec {
    let mut s = common::every_law_spec(kin);
    s.road.left = ProfileSpec::Bump { height: 0.05, length: 2.0, start: 5.0 };
    s
}

/// The stroke-dependent dampers (the generated code calls back into their law):
/// stepped in front, a smooth table behind.
fn stroke_damper_spec() -> VehicleSpec {
    use jounce::vehicles::spec::{DamperShape, DamperSpec};
    let mut s = reference_case();
    s.front.damper = DamperSpec::PositionStepped {
        law: DamperShape::Quadratic,
        holes: vec![-0.008, 0.002, 0.009],
        c: vec![4500.0, 3000.0, 2200.0, 1800.0],
        rebound: None,
        hole_width: 0.0,
    };
    s.rear.damper = DamperSpec::PositionTable {
        law: DamperShape::Linear,
        stroke: vec![-0.02, 0.0, 0.02],
        c: vec![2500.0, 1500.0, 1200.0],
        rebound: Some(vec![3000.0, 1800.0, 1500.0]),
    };
    s
}

/// Only the full car has two tracks: a ramp on its right.
fn two_track_spec() -> VehicleSpec {
    let mut s = every_law_spec(KinematicsSpec::Exact);
    s.road.right = Some(ProfileSpec::SmoothStep { height: 0.04, length: 3.0, start: 8.0 });
    s
}

/// A sine that started 2000 km back: its argument (~2·10⁶ rad) is beyond
/// `trig::LIMIT`, where the evaluation's sine is the C library's and the compiled code
/// leaves its in-line sine for the helper.
fn far_sine_spec() -> VehicleSpec {
    let mut s = reference_case();
    s.road.left = ProfileSpec::Sine { amplitude: 0.03, frequency: None, wavelength: Some(6.0), start: -2.0e6 };
    s
}

fn flat_linear_spec() -> VehicleSpec {
    let mut s = reference_case();
    s.road.left = ProfileSpec::Flat {};
    s.front.damper = DamperSpec::Linear { c: 1500.0 };
    s
}

#[derive(Debug)]
struct Cushion;

impl ForceLaw for Cushion {
    fn eval(&self, e: f64, v: f64) -> LawEval {
        LawEval { force: -4e4 * e * (1.0 + e * e / 9e-4) - 300.0 * v, d_extension: 0.0, d_rate: -300.0 }
    }
    fn potential(&self, e: f64) -> f64 {
        2e4 * e * e
    }
    fn dissipation(&self, _e: f64, v: f64) -> f64 {
        300.0 * v * v
    }
}

/// The reference full car with a seat on a law of one's own, ahead and to the left.
fn custom_law_model() -> Model {
    let mut asm = assemble(&reference_case(), Layout::Full).unwrap();
    let b = &mut asm.builder;
    let seat = b.body("seat", Body::PointMass { mass: 80.0 }).unwrap();
    let seat_point = b.center(seat).unwrap();
    let mount = b.point(asm.body, 0.3, 0.4).unwrap();
    b.element("cushion.seat", Measure::between(seat_point, mount), Box::new(Cushion), ElementOptions::default())
        .unwrap();
    asm.builder.build().unwrap()
}

/// Every test model, compiled where it can be (`built_in_models_run_compiled`): `rhs`
/// is then the machine code, `rhs_interpreted` the evaluation. Each model twice: with
/// code of its own (parameters as immediates) and with its structure's (`… shared`:
/// parameters loaded from its array; the "reference" and "stiff" cars of one layout
/// share one function).
fn models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for shared in [false, true] {
        let mut these = vec![
            ("custom-law".to_string(), custom_law_model()),
            ("two-track".to_string(), build(&two_track_spec(), Layout::Full).unwrap().model),
        ];
        for (name, spec) in [
            ("reference", reference_case()),
            ("stiff", preset("stiff").unwrap()),
            ("flat-linear", flat_linear_spec()),
            ("far-sine", far_sine_spec()),
            ("every-law-exact", every_law_spec(KinematicsSpec::Exact)),
            ("every-law-small", every_law_spec(KinematicsSpec::SmallAngle)),
            ("stroke-dampers", stroke_damper_spec()),
        ] {
            for layout in LAYOUTS {
                these.push((format!("{name} {layout:?}"), build(&spec, layout).unwrap().model));
            }
        }
        for (name, m) in these {
            if shared {
                jounce_jit::compile_shared(&m);
                out.push((format!("{name} shared"), m));
            } else {
                jounce_jit::compile(&m);
                out.push((name, m));
            }
        }
    }
    out
}

/// The state `static + perturbation`, the perturbation cycled from `d`.
fn state(m: &Model, d: &[f64]) -> Vec<f64> {
    let mut x = m.static_state();
    for (i, xi) in x.iter_mut().enumerate() {
        *xi += d[i % d.len()];
    }
    x
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn compare(m: &Model, t: f64, x: &[f64], segment: Option<(f64, f64)>) -> Result<(), String> {
    let (mut wc, mut wi, mut wr) = (m.workspace(), m.workspace(), m.workspace());
    if let Some((a, b)) = segment {
        for w in [&mut wc, &mut wi, &mut wr] {
            m.set_segment(w, a, b);
        }
    }
    let (mut dc, mut di) = (vec![f64::NAN; x.len()], vec![f64::NAN; x.len()]);
    m.rhs(&mut wc, t, x, &mut dc);
    m.rhs_interpreted(&mut wi, t, x, &mut di);
    m.evaluate(&mut wr, t, x);
    let n = m.ndof();
    // Both leave the same generalized forces behind (`Model::generalized_forces`), and
    // the recording evaluation's accelerations are the right-hand side's.
    let gen = |w| bits(m.generalized_forces(w));
    if !(bits(&dc) == bits(&di)
        && gen(&wc) == gen(&wi)
        && gen(&wr) == gen(&wi)
        && bits(m.accelerations(&wr)) == bits(&di[n..]))
    {
        return Err(format!(
            "t = {t}, x = {x:?}:\n compiled    {dc:?}\n interpreted {di:?}\n recorded    {:?}",
            m.accelerations(&wr)
        ));
    }
    // Every channel of the compiled outputs (which store the records as they go) is the
    // evaluation's.
    let (mut oc, mut oi) = (vec![f64::NAN; m.channels().len()], vec![f64::NAN; m.channels().len()]);
    m.outputs(&mut wc, t, x, &mut oc);
    m.outputs_interpreted(&mut wi, t, x, &mut oi);
    if bits(&oc) != bits(&oi) {
        let differ: Vec<&str> = m
            .channels()
            .iter()
            .zip(oc.iter().zip(&oi))
            .filter(|(_, (a, b))| a.to_bits() != b.to_bits())
            .map(|(c, _)| c.name.as_str())
            .collect();
        return Err(format!("t = {t}, x = {x:?}: outputs differ in {differ:?}"));
    }
    // A few channels alone, in another order, are those of the whole row.
    let cols: Vec<usize> = (0..m.channels().len()).rev().step_by(3).collect();
    let mut some = vec![f64::NAN; cols.len()];
    m.outputs_of(&mut wc, t, x, &cols, &mut some);
    if bits(&some) != bits(&cols.iter().map(|&c| oi[c]).collect::<Vec<_>>()) {
        return Err(format!("t = {t}, x = {x:?}: outputs_of differs"));
    }
    Ok(())
}

/// 64 random states, times and solver intervals, each against every model: the models
/// are built and compiled once (`proptest!` would build the 30 of them for every case),
/// the runner keeps `proptest!`'s regression file beside this one.
#[test]
fn compiled_code_equals_the_evaluation() {
    use proptest::test_runner::{FileFailurePersistence, TestRunner};
    let models = models();
    let config = ProptestConfig {
        cases: 64,
        source_file: Some(file!()),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel("proptest-regressions"))),
        ..ProptestConfig::default()
    };
    let strategy = (proptest::collection::vec(-0.08..0.08f64, 1..17), 0.0..1.5f64, 1e-4..2e-3f64, any::<bool>());
    TestRunner::new(config)
        .run(&strategy, |(d, t, h, in_step)| {
            for (name, m) in &models {
                let x = state(m, &d);
                let segment = in_step.then_some((t, t + h));
                compare(m, t, &x, segment).map_err(|e| TestCaseError::fail(format!("{name}: {e}")))?;
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

/// Large angles, where the in-line sine and cosine take their reduction (at or beyond
/// `trig::SMALL`), in every quadrant and of both signs: the random states above perturb
/// pitch and roll by less than 0.08 rad, which stays on the short path. The physics of
/// such states is beside the point; the two codes must agree on them bit for bit.
#[test]
fn compiled_code_equals_the_evaluation_at_large_angles() {
    for (name, m) in models() {
        for a in [-4.0, -2.5, -1.0, -0.78, 0.78, 0.9, 2.0, 3.3, 5.5] {
            let x = state(&m, &[a]);
            compare(&m, 0.4, &x, None).unwrap_or_else(|e| panic!("{name}, angles + {a}: {e}"));
        }
    }
}

/// On the road's kinks (station 0 of the sine, the ends of the bump and ramp) the
/// interval picks the piece; the compiled code must pick the same one.
#[test]
fn compiled_code_picks_the_same_road_piece_at_breakpoints() {
    for (name, m) in models() {
        let x = state(&m, &[0.01, -0.02, 0.03]);
        for &tb in m.breakpoint_times() {
            for seg in [None, Some((tb, tb + 1e-3)), Some((tb - 1e-3, tb))] {
                compare(&m, tb, &x, seg).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
    }
}

/// Negative control: the comparison sees a difference of one law constant (code
/// compiled from a car whose rear damper is 1 % harder).
#[test]
fn a_one_percent_change_is_seen() {
    let spec = every_law_spec(KinematicsSpec::Exact);
    let mut other = spec.clone();
    other.rear.damper = DamperSpec::AsymmetricQuadratic { compression: 1515.0, rebound: 4040.0 };
    let (m, m2) = (build(&spec, Layout::Full).unwrap(), build(&other, Layout::Full).unwrap());
    let mut x = m.static_state();
    let n = m.ndof();
    x[n..].iter_mut().for_each(|v| *v = 0.3);
    let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    assert!(jounce_jit::compile(&m2));
    m2.rhs(&mut m2.workspace(), 0.1, &x, &mut a);
    m.rhs_interpreted(&mut m.workspace(), 0.1, &x, &mut b);
    assert_ne!(a, b);
    // And in the outputs: the rear dampers' forces among them.
    let (mut oa, mut ob) = (vec![0.0; m.channels().len()], vec![0.0; m.channels().len()]);
    m2.outputs(&mut m2.workspace(), 0.1, &x, &mut oa);
    m.outputs_interpreted(&mut m.workspace(), 0.1, &x, &mut ob);
    let differ: Vec<&str> = m
        .channels()
        .iter()
        .zip(oa.iter().zip(&ob))
        .filter(|(_, (a, b))| a != b)
        .map(|(c, _)| c.name.as_str())
        .collect();
    assert!(!differ.is_empty() && differ.iter().any(|c| c.starts_with("damper.rear")), "{differ:?}");
}

/// The comparisons above are of compiled code wherever it can be compiled: every
/// built-in model on this host (x86-64 or AArch64, not Windows), not a model with a law
/// of one's own.
#[test]
#[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(windows)))]
fn built_in_models_run_compiled() {
    for (name, m) in models() {
        let custom = name.starts_with("custom-law");
        assert_eq!(m.rhs_is_compiled(), !custom, "{name}");
        assert_eq!(jounce_jit::compile(&m), !custom, "{name}: a second call answers the same");
    }
    // Not compiled until asked: a model's build stays cheap for short runs.
    assert!(!build(&reference_case(), Layout::Bicycle).unwrap().rhs_is_compiled());
}

/// The caller decides when to compile: `jit::compile_for` compiles for a run of at
/// least `COMPILE_BREAK_EVEN` evaluations and not below; a solver run never compiles
/// on its own (solvers know nothing of code generation).
#[test]
#[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(windows)))]
fn the_caller_compiles_for_long_runs_and_solvers_never_do() {
    use jounce::solvers::{ModelSystem, Rk4, Solver};
    use jounce_jit::COMPILE_BREAK_EVEN;
    let m = build(&reference_case(), Layout::Quarter(Axle::Front)).unwrap();
    let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
    let dt = 1e-3;
    let long = (COMPILE_BREAK_EVEN / 4 + 100) as f64 * dt;
    let mut x = m.static_state();
    Rk4::new(dt).solve(&mut ModelSystem::new(&m), 0.0, long, &mut x, &mut obs).unwrap();
    assert!(!m.rhs_is_compiled(), "a solver compiled the model");
    assert!(!jounce_jit::compile_for(&m, COMPILE_BREAK_EVEN - 1));
    assert!(!m.rhs_is_compiled());
    assert!(jounce_jit::compile_for(&m, COMPILE_BREAK_EVEN));
    assert!(m.rhs_is_compiled());
}

/// A workspace (or state) of another model is refused before any indexing, by the
/// evaluation and by the compiled code (which indexes nothing it has not checked).
/// The bicycle's right-hand side (compiled or not) run with a quarter car's workspace.
fn bicycle_rhs_with_a_quarter_workspace(compiled: bool) {
    let (bicycle, quarter) = (
        build(&reference_case(), Layout::Bicycle).unwrap(),
        build(&reference_case(), Layout::Quarter(Axle::Front)).unwrap(),
    );
    if compiled {
        assert!(jounce_jit::compile(&bicycle));
    }
    let x = bicycle.static_state();
    let mut dx = vec![0.0; x.len()];
    bicycle.rhs(&mut quarter.workspace(), 0.0, &x, &mut dx);
}

#[test]
#[should_panic(expected = "workspace of another model")]
fn a_workspace_of_another_model_is_refused() {
    bicycle_rhs_with_a_quarter_workspace(false);
}

#[test]
#[should_panic(expected = "workspace of another model")]
fn a_short_derivative_is_refused() {
    let m = build(&reference_case(), Layout::Bicycle).unwrap();
    let x = m.static_state();
    let mut dx = vec![0.0; x.len() - 1];
    m.rhs(&mut m.workspace(), 0.0, &x, &mut dx);
}

#[test]
#[should_panic(expected = "workspace of another model")]
fn compiled_code_refuses_a_workspace_of_another_model() {
    bicycle_rhs_with_a_quarter_workspace(true);
}

/// Code compiled for one model refuses to run on another of the same sizes (its
/// constants are the first model's): `CompiledRhs` checks the model's id.
#[test]
#[should_panic(expected = "another model")]
fn compiled_code_refuses_another_model_of_the_same_sizes() {
    let (a, b) =
        (build(&reference_case(), Layout::Bicycle).unwrap(), build(&reference_case(), Layout::Bicycle).unwrap());
    assert!(jounce_jit::compile(&a));
    let code = a.compiled_rhs().expect("installed");
    let x = b.static_state();
    let (mut dx, mut gen) = (vec![0.0; x.len()], vec![0.0; b.ndof()]);
    let mut memo = vec![0.0; jounce::mbd::road_memo_len(&b)];
    code.rhs(&b, 0.0, 0.0, &x, &mut dx, &mut gen, &mut memo);
}

/// A workspace is its model's: compiled code keeps the roads of the last times in it,
/// so another model's (of the same sizes) is refused.
#[test]
#[should_panic(expected = "a workspace of another model")]
fn compiled_code_refuses_a_workspace_of_another_model_of_the_same_sizes() {
    let (a, b) =
        (build(&reference_case(), Layout::Bicycle).unwrap(), build(&reference_case(), Layout::Bicycle).unwrap());
    assert!(jounce_jit::compile(&a));
    let x = a.static_state();
    a.rhs(&mut b.workspace(), 0.0, &x, &mut vec![0.0; x.len()]);
}

/// The roads of the last times are kept in the workspace and read back at the same
/// times (RK4's stages 2 and 3, and 4 and the next step's 1): one workspace through a
/// sequence of evaluations that repeat, move and return in time and in solver interval,
/// every one bitwise the evaluation's — the outputs' too, which share the memo. A memo that ignored the branch time would fail at the sine's
/// start and on the sampled roads' pieces (`every-law` models: a bump).
#[test]
fn kept_roads_are_the_roads_of_those_times() {
    for (name, m) in models() {
        let mut w = m.workspace();
        let x = state(&m, &[0.01, -0.02, 0.03]);
        // Each time four times running: in the interval after it, before it, none, after
        // it again (the branch time moves while the time stays).
        let times: Vec<f64> = [0.31, 0.3105, 0.0, 1.2, 0.31].into_iter().chain(m.breakpoint_times().to_vec()).collect();
        let segment = |t: f64, k: usize| match k % 4 {
            0 | 3 => Some((t, t + 1e-3)),
            1 => Some((t - 1e-3, t)),
            _ => None,
        };
        for (k, (t, seg)) in times.iter().flat_map(|&t| (0..4).map(move |k| (t, segment(t, k)))).enumerate() {
            match seg {
                Some((a, b)) => m.set_segment(&mut w, a, b),
                None => m.clear_segment(&mut w),
            }
            let mut fresh = m.workspace();
            if let Some((a, b)) = seg {
                m.set_segment(&mut fresh, a, b);
            }
            let (mut a, mut b) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            m.rhs(&mut w, t, &x, &mut a);
            m.rhs_interpreted(&mut fresh, t, &x, &mut b);
            assert_eq!(bits(&a), bits(&b), "{name}: evaluation {k} at t = {t}");
            let (mut oa, mut ob) = (vec![0.0; m.channels().len()], vec![0.0; m.channels().len()]);
            m.outputs(&mut w, t, &x, &mut oa);
            m.outputs_interpreted(&mut fresh, t, &x, &mut ob);
            assert_eq!(bits(&oa), bits(&ob), "{name}: outputs {k} at t = {t}");
        }
    }
}

/// A study's designs differ in parameter values only: each runs the code compiled for
/// the first, reading its own values, bitwise its own evaluation; a change of structure
/// (a linear damper where a quadratic was) gets code of its own.
#[test]
fn designs_of_one_structure_share_one_compiled_function() {
    use jounce::vehicles::spec::SpringSpec;
    let code_of = |m: &Model| {
        assert!(jounce_jit::compile_shared(m));
        m.compiled_rhs().expect("compiled").code_id()
    };
    let design = |i: f64| {
        let mut s = reference_case();
        s.body.mass = 1276.0 + 40.0 * i;
        s.body.i_xx = 536.6 + 10.0 * i;
        s.body.a = 1.016 + 0.01 * i;
        s.front.spring = SpringSpec::Linear { stiffness: 30570.0 * (1.0 + 0.1 * i) };
        s.front.damper = DamperSpec::Quadratic { c: 3000.0 + 250.0 * i };
        s.rear.tire.stiffness = 228000.0 - 1000.0 * i;
        s.speed_kmh = 60.0 + i;
        s
    };
    for layout in LAYOUTS {
        let first = build(&design(0.0), layout).unwrap().model;
        let shared = code_of(&first);
        for i in 1..4 {
            let m = build(&design(i as f64), layout).unwrap().model;
            assert_eq!(code_of(&m), shared, "{layout:?}, design {i}: compiled again");
            let x = state(&m, &[0.01, -0.02, 0.003, 0.1, -0.2]);
            compare(&m, 0.37, &x, Some((0.3, 0.4))).unwrap_or_else(|e| panic!("{layout:?}, design {i}: {e}"));
            // Negative control: its values are read, not the first design's.
            let (mut w1, mut w2) = (first.workspace(), m.workspace());
            let (mut d1, mut d2) = (vec![0.0; x.len()], vec![0.0; x.len()]);
            first.rhs(&mut w1, 0.37, &x, &mut d1);
            m.rhs(&mut w2, 0.37, &x, &mut d2);
            assert_ne!(bits(&d1), bits(&d2), "{layout:?}, design {i}");
        }
        let mut linear = design(0.0);
        linear.front.damper = DamperSpec::Linear { c: 1500.0 };
        linear.rear.damper = DamperSpec::Linear { c: 1500.0 };
        let other = build(&linear, layout).unwrap().model;
        assert_ne!(code_of(&other), shared, "{layout:?}: another structure, other code");
        compare(&other, 0.37, &state(&other, &[0.01, -0.02]), None).unwrap();
        // Code of its own is its own, even for a structure compiled before.
        let own = build(&design(2.0), layout).unwrap().model;
        assert!(jounce_jit::compile(&own));
        assert_ne!(own.compiled_rhs().unwrap().code_id(), shared, "{layout:?}: code of its own");
    }
}

/// A structure's code is compiled for the designs it serves (`compile_shared_for`): a
/// design's run below `COMPILE_BREAK_EVEN` is not compiled; a few designs share code
/// whose step calls the right-hand side, many share code with it in line (their total
/// evaluations from `STEP_IN_LINE_BREAK_EVEN`); the two are kept apart, and a design
/// runs bitwise alike under either.
#[test]
#[cfg(all(any(target_arch = "x86_64", target_arch = "aarch64"), not(windows)))]
fn a_structure_s_step_is_in_line_for_many_designs_and_calls_for_few() {
    use jounce::solvers::{ModelSystem, Rk4, Solver};
    use jounce_jit::{compile_shared_for, COMPILE_BREAK_EVEN, STEP_IN_LINE_BREAK_EVEN};
    let design = |c: f64| {
        let mut s = reference_case();
        s.front.damper = DamperSpec::Quadratic { c };
        build(&s, Layout::Bicycle).unwrap().model
    };
    let per_run = COMPILE_BREAK_EVEN;
    // Designs whose runs together stay below the step's break-even, and as many as reach it.
    let few = STEP_IN_LINE_BREAK_EVEN / per_run - 1;
    let many = STEP_IN_LINE_BREAK_EVEN.div_ceil(per_run);
    let short = design(1000.0);
    assert!(!compile_shared_for(&short, per_run - 1, many * per_run));
    let id = |m: &Model| m.compiled_rhs().expect("compiled").code_id();
    let (a, b, c) = (design(1100.0), design(1100.0), design(1200.0));
    assert!(compile_shared_for(&a, per_run, few) && compile_shared_for(&b, per_run, many));
    assert!(compile_shared_for(&c, per_run, few));
    assert_eq!(id(&a), id(&c), "a few designs share one code");
    assert_ne!(id(&a), id(&b), "the calling step's code and the in-line step's are kept apart");
    let run = |m: &Model| {
        let mut x = state(m, &[0.01, -0.02, 0.03]);
        let mut obs = |_t: f64, _x: &[f64]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> { Ok(()) };
        Rk4::new(1e-3).solve(&mut ModelSystem::new(m), 0.0, 1.0, &mut x, &mut obs).unwrap();
        bits(&x)
    };
    assert_eq!(run(&a), run(&b), "the same design under either step");
    assert_ne!(run(&a), run(&c), "another design's values are read");
}

/// An output row at a step's end reads the roads the step's last stage kept (the solver
/// hands its observer the system's memo, `Observer::memo`; `Model::adopt_memo`): the
/// row is bit for bit the row computed afresh, for every model, both kinds of code, and a
/// full car on a short sampled road at the times its wheels cross the road's ends, where
/// the stage's branch station (the step's midpoint) and the row's (its own time) lie on
/// either side of an end. Controls, each of which must bite: the row there differs from
/// the row with the stage's branch time (a memo read by the time alone would be wrong);
/// a memo with its values poisoned is read where the key says it may be and not where
/// it may not; another design's memo (same structure, other roads) is refused.
#[test]
fn a_row_reads_the_roads_its_step_kept_only_where_they_are_its_own() {
    use jounce::mbd::ROAD_MEMO_HEAD;
    let short_road = |seed: u64, layout: Layout| {
        let mut s = reference_case();
        s.road.left = ProfileSpec::iso8608_class("C", 100.0, seed);
        if layout == Layout::Full {
            s.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
        }
        s
    };
    let mut cars = models();
    for shared in [false, true] {
        for layout in [Layout::Bicycle, Layout::Full] {
            let m = build(&short_road(5, layout), layout).unwrap().model;
            assert!(if shared { jounce_jit::compile_shared(&m) } else { jounce_jit::compile(&m) });
            cars.push((format!("short ISO road {layout:?}, shared {shared}"), m));
        }
    }
    let row = |m: &Model, w: &mut jounce::mbd::Workspace, t: f64, x: &[f64]| {
        let mut out = vec![f64::NAN; m.channels().len()];
        m.outputs(w, t, x, &mut out);
        bits(&out)
    };
    let (mut crossings, mut poisoned_read, mut poisoned_refused) = (0, 0, 0);
    for (name, m) in &cars {
        let x = state(m, &[0.01, -0.02, 0.03]);
        // Where each contact's station meets each end of its sampled road; and times in
        // the middle of everything.
        let mut ends: Vec<f64> = vec![0.31, 1.2];
        for c in m.contacts() {
            if let Some((first, last)) = m.tracks()[c.track].profile().extent() {
                ends.extend([first, last].map(|s| (s - c.x0) / m.speed()));
            }
        }
        for &te in &ends {
            // A step ending just past the end, whose midpoint is before it.
            let (a, b) = (te - 1e-3, te + 1e-4);
            let mut sys = m.workspace();
            m.set_segment(&mut sys, a, b);
            let mut dx = vec![0.0; x.len()];
            m.rhs(&mut sys, b, &x, &mut dx);
            let fresh = row(m, &mut m.workspace(), b, &x);
            let mut obs = m.workspace();
            m.adopt_memo(&mut obs, m.road_memo(&sys));
            assert_eq!(row(m, &mut obs, b, &x), fresh, "{name}: row at {b} after the stage's memo");
            let mut staged = m.workspace();
            m.set_segment(&mut staged, a, b);
            if m.compiled_rhs().is_some() && row(m, &mut staged, b, &x) != fresh {
                crossings += 1;
            }
            // Poisoned values: read when they are keyed for this row, else computed.
            let mut poison = m.road_memo(&sys).to_vec();
            if poison.len() > ROAD_MEMO_HEAD && m.compiled_rhs().is_some() {
                poison[ROAD_MEMO_HEAD..].iter_mut().for_each(|v| *v += 0.125);
                let mut obs = m.workspace();
                m.adopt_memo(&mut obs, &poison);
                if row(m, &mut obs, b, &x) == fresh {
                    poisoned_refused += 1;
                } else {
                    poisoned_read += 1;
                }
            }
        }
    }
    assert!(crossings > 0, "no row whose branch class differs from its stage's: the check cannot bite");
    assert!(poisoned_read > 0, "a memo keyed for the row is never read: nothing is saved");
    assert!(poisoned_refused > 0, "a memo of another branch class is always read");
    // Another design's memo: same structure (shared code), another road at the same times.
    let (one, two) = (
        build(&short_road(5, Layout::Full), Layout::Full).unwrap().model,
        build(&short_road(6, Layout::Full), Layout::Full).unwrap().model,
    );
    assert!(jounce_jit::compile_shared(&one) && jounce_jit::compile_shared(&two));
    assert_eq!(one.compiled_rhs().unwrap().code_id(), two.compiled_rhs().unwrap().code_id());
    let x = state(&one, &[0.01, -0.02]);
    let mut w1 = one.workspace();
    let mut dx = vec![0.0; x.len()];
    one.rhs(&mut w1, 0.5, &x, &mut dx);
    let mut w2 = two.workspace();
    two.adopt_memo(&mut w2, one.road_memo(&w1));
    assert_eq!(row(&two, &mut w2, 0.5, &x), row(&two, &mut two.workspace(), 0.5, &x), "another design's memo was read");
    // Negative control: it would have mattered (the roads differ there).
    assert_ne!(row(&one, &mut one.workspace(), 0.5, &x), row(&two, &mut two.workspace(), 0.5, &x));
}

/// The system of a model stepped stage by stage: every call goes to the model's own
/// system but `rk4_step`, which keeps the trait's default (no step of its own), so
/// `Rk4Stepper` runs the four stages over the compiled right-hand side.
struct Staged<'m>(jounce::solvers::ModelSystem<'m>);

impl jounce::solvers::OdeSystem for Staged<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.rhs(t, x, dx)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) {
        self.0.jacobian(t, x, jac)
    }
    fn set_segment(&mut self, segment: Option<(f64, f64)>) {
        self.0.set_segment(segment)
    }
    fn breakpoints(&self) -> &[f64] {
        self.0.breakpoints()
    }
    fn sample_periods(&self) -> &[f64] {
        self.0.sample_periods()
    }
    fn sample(&mut self, t: f64, x: &[f64]) -> bool {
        self.0.sample(t, x)
    }
    fn held(&self) -> &[f64] {
        self.0.held()
    }
    fn memo(&self) -> &[f64] {
        self.0.memo()
    }
}

/// Rows of states, and — when `derivative` — the right-hand side at each row from a
/// workspace of its own, offered to the driver as the next step's first stage (as an
/// output row does), so that the step runs from a given `k1`.
struct States<'m> {
    model: &'m Model,
    ws: jounce::mbd::Workspace,
    derivative: bool,
    t: f64,
    dx: Vec<f64>,
    rows: Vec<u64>,
}

impl jounce::solvers::Observer for States<'_> {
    fn observe(&mut self, t: f64, x: &[f64]) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        self.rows.push(t.to_bits());
        self.rows.extend(bits(x));
        if self.derivative {
            self.model.rhs(&mut self.ws, t, x, &mut self.dx);
            self.t = t;
        }
        Ok(())
    }
    fn derivative(&self) -> Option<(f64, &[f64])> {
        self.derivative.then_some((self.t, &self.dx[..]))
    }
}

/// A compiled model's RK4 step of its own (`Model::rk4_step`: the generated step
/// function, the compiled right-hand side four times in line, or four calls of it, and
/// the stage sums straight-line) is bit for bit `Rk4Stepper`'s stages over the same
/// right-hand side: every compiled model of `models()` (both kinds of code, every law,
/// both kinematics, the reference case's kink, which splits a step), the reference case
/// with the step that calls, and full cars on sampled ISO roads,
/// with `k1` computed and given (a row's derivative), rows every step and every third,
/// over 1 s. The step is taken (`rk4_step` says so), and the comparison bites: a step
/// one ulp longer moves the states.
#[test]
fn a_compiled_step_is_the_stepper_s_stages() {
    use jounce::solvers::{ModelSystem, Rk4, Solver};
    let mut cars = models();
    for shared in [false, true] {
        let mut s = reference_case();
        s.road.left = ProfileSpec::iso8608_class("C", 200.0, 3);
        s.road.right = Some(ProfileSpec::Iso8608Parallel { track_width: None });
        let m = build(&s, Layout::Full).unwrap().model;
        assert!(if shared { jounce_jit::compile_shared(&m) } else { jounce_jit::compile(&m) });
        cars.push((format!("ISO road full car, shared {shared}"), m));
    }
    // The step that calls the right-hand side, what `compile_for` compiles for a run
    // below `STEP_IN_LINE_BREAK_EVEN` (every other model here has them in line).
    for layout in LAYOUTS {
        let m = build(&reference_case(), layout).unwrap().model;
        assert!(jounce_jit::compile_for(&m, jounce_jit::COMPILE_BREAK_EVEN));
        cars.push((format!("reference {layout:?}, its step calling the right-hand side"), m));
    }
    let run = |m: &Model, staged: bool, derivative: bool, every: usize, dt: f64| {
        let mut x = state(m, &[0.01, -0.02, 0.03]);
        let mut obs =
            States { model: m, ws: m.workspace(), derivative, t: f64::NAN, dx: vec![0.0; x.len()], rows: vec![] };
        let mut rk4 = Rk4::new(dt).with_every(every);
        let stats = if staged {
            rk4.solve(&mut Staged(ModelSystem::new(m)), 0.0, 1.0, &mut x, &mut obs)
        } else {
            rk4.solve(&mut ModelSystem::new(m), 0.0, 1.0, &mut x, &mut obs)
        };
        stats.map(|_| obs.rows).map_err(|e| format!("{e:?}"))
    };
    // A step every model is stable at (the stiff preset's quarter car is not at 1 ms),
    // the reference case's kink inside one.
    const DT: f64 = 2.5e-4;
    let (mut compared, mut completed) = (0, 0);
    for (name, m) in &cars {
        if m.compiled_rhs().is_none() {
            continue;
        }
        // The compiled step is there, and steps.
        let mut x = state(m, &[0.01, -0.02, 0.03]);
        let mut k = vec![0.0; 5 * x.len()];
        let (t, h) = (0.1, 1e-3);
        let c = [0.5 * h, h, h / 6.0, t, t + 0.5 * h, t + h];
        assert!(m.rk4_step(&mut m.workspace(), &c, &mut x, false, &mut k), "{name}: no compiled step");
        for derivative in [false, true] {
            for every in [1, 3] {
                let fused = run(m, false, derivative, every, DT);
                assert_eq!(fused, run(m, true, derivative, every, DT), "{name}, k1 given {derivative}, every {every}");
                compared += 1;
            }
        }
        // A run that blows up blows up alike (its error says where, with the state): the
        // stiff preset's, which explicit RK4 cannot take at this step (it is the stiff
        // solvers' case). Every other run goes the whole way and moves with its step.
        match run(m, false, false, 1, DT) {
            Ok(rows) => {
                let longer = run(m, false, false, 1, f64::from_bits(DT.to_bits() + 1));
                assert_ne!(Ok(rows), longer, "{name}: a step one ulp longer");
                completed += 1;
            }
            Err(e) => assert!(name.starts_with("stiff"), "{name}: {e}"),
        }
    }
    // Every compiled model of the list was compared (the custom law's is not compiled).
    assert!(compared >= 4 * (cars.len() - 2), "{compared} comparisons of {} models", cars.len());
    assert!(completed >= cars.len() / 2, "{completed} of {} runs went the whole way", cars.len());
}
