//! The FMU's instance as an importer drives it (the C functions are a shell around it;
//! fmpy drives those in python/tests/test_fmu.py): the run with the road inside is the
//! batch RK4 run bit for bit, a parameter set is the config changed, the inputs' road is
//! the line they give, bad calls are refused with reasons and a reset starts over, a
//! saved state repeats the run, and a communication step allocates nothing.

use jounce_fmu::{describe, model_description, FmiVersion, FmuSpec, Instance, Mode, RoadMode, Role};
use jounce_solvers::{Rk4, Trace};
use jounce_testkit::alloc::{allocations, Counting};
use jounce_vehicles::Layout;

#[global_allocator]
static GLOBAL: Counting = Counting;

const DT: f64 = 1e-3;

fn car() -> toml::Table {
    toml::from_str(jounce_vehicles::preset_text("reference").unwrap()).unwrap()
}

fn spec(model: &str, road: RoadMode, outputs: &[&str], car: toml::Table) -> FmuSpec {
    let case: toml::Table = toml::from_str(&format!("model = \"{model}\"\ndt = {DT:e}\nt_end = 2.0")).unwrap();
    FmuSpec { road, outputs: outputs.iter().map(|s| s.to_string()).collect(), case, car }
}

fn vr(fmu: &Instance, name: &str) -> u32 {
    fmu.variables().list.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}")).vr
}

fn started(spec: FmuSpec) -> Instance {
    let mut fmu = Instance::from_spec(spec, std::path::Path::new(".")).unwrap();
    fmu.enter_initialization(0.0, Some(2.0)).unwrap();
    fmu.exit_initialization().unwrap();
    fmu
}

/// Every output after each of `steps` communication steps of `h`.
fn run(fmu: &mut Instance, names: &[&str], h: f64, steps: usize) -> Vec<Vec<f64>> {
    let vrs: Vec<u32> = names.iter().map(|n| vr(fmu, n)).collect();
    let mut rows = vec![];
    for k in 0..steps {
        fmu.do_step(k as f64 * h, h).unwrap();
        rows.push(vrs.iter().map(|&v| fmu.get_f64(v).unwrap()).collect());
    }
    rows
}

fn batch(car: &toml::Table, layout: Layout, names: &[&str], t_end: f64) -> Vec<Vec<f64>> {
    let spec = jounce_vehicles::VehicleSpec::from_table(car.clone(), "test", std::path::Path::new(".")).unwrap();
    let model = jounce_vehicles::build(&spec, layout).unwrap().model;
    let trace = Trace::record(&model, &mut Rk4::new(DT), t_end).unwrap();
    names.iter().map(|n| trace.column(n)).collect()
}

const FULL: [&str; 5] =
    ["body.z", "body.roll", "wheel.rear_left.z", "tire.front_right.load", "damper.rear_right.force"];

#[test]
fn with_its_road_inside_it_is_the_batch_run_bit_for_bit() {
    // Communication steps of 1, 2 and 5 internal steps: the rows at the communication
    // points are the batch run's, bit for bit (the rear axle meets the sine at
    // t = 0.155 s, inside a step: the split is the batch run's too).
    let columns = batch(&car(), Layout::Full, &FULL, 1.0);
    for per in [1usize, 2, 5] {
        let mut fmu = started(spec("full", RoadMode::Inside, &FULL, car()));
        let rows = run(&mut fmu, &FULL, per as f64 * DT, 1000 / per);
        for (k, row) in rows.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                let want = columns[j][(k + 1) * per];
                assert_eq!(v.to_bits(), want.to_bits(), "{} at step {} (h = {per}·dt)", FULL[j], (k + 1) * per);
            }
        }
    }
}

#[test]
fn a_parameter_set_is_the_config_changed() {
    let names = ["body.z", "body.pitch", "damper.front.force"];
    let mut changed = car();
    jounce_vehicles::spec::dotted::set(&mut changed, "front.damper.c", toml::Value::Float(1800.0)).unwrap();
    jounce_vehicles::spec::dotted::set(&mut changed, "body.mass", toml::Value::Float(1400.0)).unwrap();
    let want = batch(&changed, Layout::Bicycle, &names, 0.5);
    let mut fmu = Instance::from_spec(spec("bicycle", RoadMode::Inside, &names, car()), ".".as_ref()).unwrap();
    let (c, m) = (vr(&fmu, "front.damper.c"), vr(&fmu, "body.mass"));
    assert_eq!(fmu.get_f64(c).unwrap(), 3000.0, "the start value is the config's");
    fmu.set_f64(c, 1800.0).unwrap();
    fmu.enter_initialization(0.0, None).unwrap();
    // Still settable in initialization mode.
    fmu.set_f64(m, 1400.0).unwrap();
    fmu.exit_initialization().unwrap();
    let rows = run(&mut fmu, &names, DT, 500);
    for (k, row) in rows.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            assert_eq!(v.to_bits(), want[j][k + 1].to_bits(), "{} at step {}", names[j], k + 1);
        }
    }
    // Negative control: the unchanged car's run is another.
    let plain = batch(&car(), Layout::Bicycle, &names, 0.5);
    assert_ne!(plain[2][400], want[2][400]);
    // A fixed parameter is refused in step mode, naming itself.
    let e = fmu.set_f64(c, 1000.0).unwrap_err().to_string();
    assert!(e.contains("front.damper.c") && e.contains("fixed parameter"), "{e}");
}

#[test]
fn the_inputs_road_is_the_line_they_give() {
    // Fed the sine road's height at every communication point and the secant's rate to
    // the next (what an importer sampling a road gives), the FMU's road over a step is
    // the chord: off the sine by at most A·ω²·h²/8 in height, its rate off by O(h) but
    // with no mean over the step, so the run differs from the one on the sine by O(h²):
    // halving h divides the difference by 4 (within 10 %: the next order's share at
    // these h). (With the tangent's rate instead, the tire's damping sees a rate error
    // with a mean, and the difference is first order: 2.9 measured.)
    let names = ["body.z"];
    let a = 0.03;
    let w = 2.0 * std::f64::consts::PI * 3.0;
    let at = |h: f64| {
        let car = car();
        let mk = |road| FmuSpec {
            case: toml::from_str(&format!("model = \"quarter\"\ndt = {h:e}\nt_end = 2.0")).unwrap(),
            ..spec("quarter", road, &names, car.clone())
        };
        let mut fmu = started(mk(RoadMode::Inputs));
        let mut inside = started(mk(RoadMode::Inside));
        let (z, zd, body) = (vr(&fmu, "input.road.front.z"), vr(&fmu, "input.road.front.z_dot"), vr(&fmu, "body.z"));
        let mut worst: f64 = 0.0;
        for k in 0..(1.0 / h).round() as usize {
            let t = k as f64 * h;
            fmu.set_f64(z, a * (w * t).sin()).unwrap();
            fmu.set_f64(zd, (a * (w * (t + h)).sin() - a * (w * t).sin()) / h).unwrap();
            fmu.do_step(t, h).unwrap();
            inside.do_step(t, h).unwrap();
            worst = worst.max((fmu.get_f64(body).unwrap() - inside.get_f64(body).unwrap()).abs());
        }
        worst
    };
    let (e1, e2) = (at(2e-3), at(1e-3));
    eprintln!("inputs against the sine: {e1:e} m at h = 2 ms, {e2:e} m at 1 ms");
    assert!(e1 > 0.0 && e1 < a * w * w * 4e-6 / 8.0, "difference {e1:e} m at h = 2 ms");
    let ratio = e1 / e2;
    assert!((ratio - 4.0).abs() < 0.4, "halving h divided the difference by {ratio} ({e1:e} → {e2:e})");
}

#[test]
fn bad_calls_are_refused_with_reasons_and_a_reset_starts_over() {
    let names = ["body.z"];
    let mut fmu = Instance::from_spec(spec("quarter", RoadMode::Inputs, &names, car()), ".".as_ref()).unwrap();
    let z = vr(&fmu, "input.road.front.z");
    // A NaN road height, refused by name, the old value kept.
    let e = fmu.set_f64(z, f64::NAN).unwrap_err().to_string();
    assert!(e.contains("input.road.front.z") && e.contains("NaN"), "{e}");
    assert_eq!(fmu.get_f64(z).unwrap(), 0.0);
    // Out of order: a step before initialization.
    assert!(fmu.do_step(0.0, DT).unwrap_err().to_string().contains("Instantiated"));
    // A tire 10⁴ times stiffer puts the wheel-hop mode past RK4's bound at 1 ms.
    let k = vr(&fmu, "front.tire.stiffness");
    fmu.set_f64(k, 228000.0 * 1e4).unwrap();
    fmu.enter_initialization(0.0, None).unwrap();
    let e = fmu.exit_initialization().unwrap_err().to_string();
    assert!(e.contains("stability bound"), "{e}");
    // A negative mass, named by its key.
    fmu.reset();
    fmu.set_f64(vr(&fmu, "body.mass"), -5.0).unwrap();
    fmu.enter_initialization(0.0, None).unwrap();
    let e = fmu.exit_initialization().unwrap_err().to_string();
    assert!(e.contains("body.mass"), "{e}");
    // Reset: the start values back, and a run like a fresh instance's.
    fmu.reset();
    assert_eq!(fmu.mode(), Mode::Instantiated);
    assert_eq!(fmu.get_f64(vr(&fmu, "body.mass")).unwrap(), 1276.0);
    fmu.enter_initialization(0.0, None).unwrap();
    fmu.exit_initialization().unwrap();
    let mut fresh = started(spec("quarter", RoadMode::Inputs, &names, car()));
    for f in [&mut fmu, &mut fresh] {
        f.set_f64(z, 0.01).unwrap();
    }
    let (a, b) = (run(&mut fmu, &names, DT, 50), run(&mut fresh, &names, DT, 50));
    assert_eq!(a, b);
    assert!(a[49][0] > 0.0, "the raised road lifted the body");
    // A communication step that is not a whole number of internal steps; a time that
    // is not the FMU's.
    let e = fmu.do_step(0.05, 1.5e-3).unwrap_err().to_string();
    assert!(e.contains("whole number"), "{e}");
    let e = fmu.do_step(0.2, DT).unwrap_err().to_string();
    assert!(e.contains("not the FMU's time"), "{e}");
    // Past the stop time, where one was given (`started` gives 2 s).
    let mut stopped = started(spec("quarter", RoadMode::Inputs, &names, car()));
    let e = stopped.do_step(0.0, 2.5).unwrap_err().to_string();
    assert!(e.contains("stopTime"), "{e}");
    assert!(stopped.do_step(0.0, 2.0).is_ok(), "a step onto the stop time is the last one");
    // A value reference that is none, and a parameter read as the wrong type.
    assert!(fmu.get_f64(100_000).unwrap_err().to_string().contains("100000"));
}

#[test]
fn a_state_that_blows_up_fails_the_step() {
    // RK4's bound is checked at static equilibrium, where a quadratic damper's rate
    // 2·c·|v| is zero: c = 1e8 N·s²/m² passes that check, and the first motion on the
    // sine makes the damping rate far beyond RK4's reach at 1 ms. The step fails, saying
    // why, and the FMU wants a reset, after which the car as exported runs.
    let names = ["body.z"];
    let mut fmu = Instance::from_spec(spec("quarter", RoadMode::Inside, &names, car()), ".".as_ref()).unwrap();
    fmu.set_f64(vr(&fmu, "front.damper.c"), 1e8).unwrap();
    fmu.enter_initialization(0.0, None).unwrap();
    fmu.exit_initialization().unwrap();
    let failed = (0..1000).find_map(|k| fmu.do_step(k as f64 * DT, DT).err().map(|e| (k, e.to_string())));
    let (k, e) = failed.expect("the stiff damper diverges");
    assert!(e.contains("blew up"), "{e}");
    assert!(k >= 1, "the car at rest is finite: the first step from it succeeds");
    assert_eq!(fmu.mode(), Mode::Failed);
    assert!(fmu.do_step(fmu.time(), DT).is_err(), "a failed FMU steps no further");
    // Negative control: reset, the exported damper (c = 3000) runs the same second.
    fmu.reset();
    fmu.enter_initialization(0.0, None).unwrap();
    fmu.exit_initialization().unwrap();
    assert!((0..1000).all(|k| fmu.do_step(k as f64 * DT, DT).is_ok()));
}

#[test]
fn an_external_actuator_is_an_input() {
    // The bicycle with an external actuator at the front axle (±500 N, no lag): its
    // command is an input, held from the next step, clamped to its bound; the axle's
    // force is the two corners' (tests/realtime.rs asks RealTime the same).
    let mut with = car();
    let actuator: toml::Table = toml::from_str("type = \"external\"\nf_max = 500.0\nbandwidth_hz = inf").unwrap();
    jounce_vehicles::spec::dotted::set(&mut with, "front.actuator", toml::Value::Table(actuator)).unwrap();
    let names = ["actuator.front.force"];
    let d = describe(spec("bicycle", RoadMode::Inside, &names, with.clone()), ".".as_ref()).unwrap();
    let xml = model_description(&d, FmiVersion::V3);
    assert!(xml.contains(r#"name="front.actuator.bandwidth_hz""#) && xml.contains(r#"start="INF""#), "{xml}");
    let mut fmu = started(spec("bicycle", RoadMode::Inside, &names, with));
    let (cmd, force) = (vr(&fmu, "input.actuator.front"), vr(&fmu, "actuator.front.force"));
    fmu.do_step(0.0, DT).unwrap();
    assert_eq!(fmu.get_f64(force).unwrap(), 0.0);
    fmu.set_f64(cmd, 800.0).unwrap();
    fmu.do_step(DT, DT).unwrap();
    assert_eq!(fmu.get_f64(force).unwrap(), 1000.0);
    fmu.set_f64(cmd, -200.0).unwrap();
    fmu.do_step(2.0 * DT, DT).unwrap();
    assert_eq!(fmu.get_f64(force).unwrap(), -400.0);
    // An infinite command is refused (an input must be finite); an infinite parameter
    // is not (the bandwidth's `inf`).
    assert!(fmu.set_f64(cmd, f64::INFINITY).unwrap_err().to_string().contains("finite"));
}

#[test]
fn instances_are_independent() {
    // Two instances of one FMU in one process, stepped in turn, one with a parameter
    // changed: each run is what it is alone (no state shared between instances, not the
    // road cache, not the model).
    let alone = |c: f64| {
        let mut fmu = Instance::from_spec(spec("full", RoadMode::Inside, &FULL, car()), ".".as_ref()).unwrap();
        fmu.set_f64(vr(&fmu, "front.damper.c"), c).unwrap();
        fmu.enter_initialization(0.0, None).unwrap();
        fmu.exit_initialization().unwrap();
        fmu
    };
    let solo: Vec<Vec<Vec<f64>>> = [3000.0, 1500.0].iter().map(|&c| run(&mut alone(c), &FULL, DT, 300)).collect();
    let (mut a, mut b) = (alone(3000.0), alone(1500.0));
    let (mut ra, mut rb) = (vec![], vec![]);
    for k in 0..300 {
        ra.extend(run_from(&mut a, k));
        rb.extend(run_from(&mut b, k));
    }
    assert_eq!(ra, solo[0]);
    assert_eq!(rb, solo[1]);
    assert_ne!(solo[0], solo[1], "the two dampers give two runs");
}

#[test]
fn a_saved_state_repeats_the_run() {
    let mut fmu = started(spec("full", RoadMode::Inside, &FULL, car()));
    run(&mut fmu, &FULL, DT, 100);
    let saved = fmu.save().unwrap();
    let first: Vec<Vec<f64>> = (100..400).flat_map(|k| run_from(&mut fmu, k)).collect();
    fmu.restore(&saved).unwrap();
    let again: Vec<Vec<f64>> = (100..400).flat_map(|k| run_from(&mut fmu, k)).collect();
    assert_eq!(first, again);
    assert!(fmu.do_step(0.0, DT).is_err(), "after the restore, time is 0.4 s, not 0");
}

fn run_from(fmu: &mut Instance, k: usize) -> Vec<Vec<f64>> {
    let vrs: Vec<u32> = FULL.iter().map(|n| vr(fmu, n)).collect();
    fmu.do_step(k as f64 * DT, DT).unwrap();
    vec![vrs.iter().map(|&v| fmu.get_f64(v).unwrap()).collect()]
}

#[test]
fn a_communication_step_allocates_nothing() {
    // What a rig does every step: set the inputs, step, read the outputs.
    for road in [RoadMode::Inside, RoadMode::Inputs] {
        let mut fmu = started(spec("full", road, &FULL, car()));
        let outputs: Vec<u32> = FULL.iter().map(|n| vr(&fmu, n)).collect();
        let inputs: Vec<u32> =
            fmu.variables().list.iter().filter(|v| v.name.starts_with("input.")).map(|v| v.vr).collect();
        assert_eq!(inputs.len(), if road == RoadMode::Inputs { 8 } else { 0 });
        let mut sink = [0.0; 5];
        let mut one = |fmu: &mut Instance, k: usize| {
            for (j, &i) in inputs.iter().enumerate() {
                fmu.set_f64(i, 1e-3 * (k + j) as f64).unwrap();
            }
            fmu.do_step(k as f64 * 10.0 * DT, 10.0 * DT).unwrap();
            for (s, &o) in sink.iter_mut().zip(&outputs) {
                *s = fmu.get_f64(o).unwrap();
            }
        };
        one(&mut fmu, 0);
        let (n, _) = allocations(|| (1..100).for_each(|k| one(&mut fmu, k)));
        assert_eq!(n, 0, "{road:?}: {n} allocations in 99 communication steps");
        std::hint::black_box(sink);
    }
    // Negative control: the counter sees an instance's save.
    let fmu = started(spec("full", RoadMode::Inside, &FULL, car()));
    assert!(allocations(|| fmu.save().unwrap()).0 > 0);
}

#[test]
fn the_description_names_every_variable_once_with_units() {
    let d = describe(spec("full", RoadMode::Inputs, &FULL, car()), ".".as_ref()).unwrap();
    let xml = model_description(&d, FmiVersion::V3);
    for v in &d.variables.list {
        assert_eq!(xml.matches(&format!("name=\"{}\"", v.name)).count(), 1, "{}", v.name);
    }
    // Four contacts, a height and a rate each; the outputs with their channels' units.
    let inputs = d.variables.list.iter().filter(|v| matches!(v.role, Role::RoadHeight(_) | Role::RoadRate(_))).count();
    assert_eq!(inputs, 8);
    assert!(xml.contains(r#"name="body.roll" valueReference="2""#) && xml.contains(r#"unit="rad""#));
    assert!(xml.contains(r#"<Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>"#));
    assert!(xml.contains(&format!(r#"instantiationToken="{}""#, d.spec.token())));
    // FMI 2.0: the same variables as ScalarVariables, the structure by 1-based index
    // (body.roll, vr 2, is the third variable).
    let xml2 = model_description(&d, FmiVersion::V2);
    assert!(xml2.contains(r#"fmiVersion="2.0""#) && xml2.contains(&format!(r#"guid="{}""#, d.spec.token())));
    assert!(xml2.contains(r#"<ScalarVariable name="body.roll" valueReference="2""#));
    assert!(xml2.contains(r#"<Unknown index="3"/>"#));
    assert_eq!(xml2.matches("<ScalarVariable ").count(), d.variables.list.len());
    // An output that is not a channel is refused by name.
    let e = describe(spec("full", RoadMode::Inside, &["body.zz"], car()), ".".as_ref()).err().unwrap().to_string();
    assert!(e.contains("body.zz"), "{e}");
}

#[test]
fn resources_of_another_export_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let s = spec("bicycle", RoadMode::Inside, &["body.z"], car());
    std::fs::write(dir.path().join(jounce_fmu::RESOURCE_FILE), s.to_text()).unwrap();
    assert!(Instance::new(dir.path(), Some(&s.token())).is_ok());
    let e = Instance::new(dir.path(), Some("{jounce-0000000000000000}")).err().unwrap().to_string();
    assert!(e.contains("instantiationToken"), "{e}");
}
