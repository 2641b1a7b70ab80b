//! A controller of your own, outside the core: skyhook as a damper ECU can run it. A car
//! has no sensor of the body's absolute velocity; it has accelerometers on the body and
//! stroke sensors. This controller integrates the body's acceleration above each axle
//! into a velocity estimate (a leaky integrator, kept in the controller's memory between
//! samples, so that the accelerometer's offset and drift do not wind it up) and applies
//! the continuous skyhook rule to the estimate.
//!
//! It adds a valve and its controller to each axle of the reference bicycle (whose own
//! dampers are set to zero) and compares comfort and road holding on a class-C road with
//! the passive reference damper and with the built-in skyhook, which reads the true
//! velocity.
//!
//! Run: `cargo run --release --example estimated_skyhook`.
use jounce::mbd::{Actuation, Command, Controller, DamperShape, ElementOptions, Measure};
use jounce::ride::{ride_metrics, Seat};
use jounce::solvers::{Rk4, Trace};
use jounce::vehicles::{assemble, build, CarModel, Layout, VehicleSpec, PRESETS};

const C_MIN: f64 = 300.0; // [N s/m]
const C_MAX: f64 = 3500.0; // [N s/m]
const C_SKY: f64 = 2500.0; // [N s/m]
const SAMPLE_HZ: f64 = 500.0;
const BANDWIDTH_HZ: f64 = 40.0;

/// Continuous skyhook on an estimated body velocity.
#[derive(Debug)]
struct EstimatedSkyhook {
    /// The integrator's decay per sample, `e^{−T/τ}` (τ = 1 s: a 0.16 Hz high-pass,
    /// well below the body's 1.4 Hz bounce).
    decay: f64,
    /// Sample period \[s\].
    period: f64,
}

impl Controller for EstimatedSkyhook {
    /// One slot: the velocity estimate [m/s].
    fn memory(&self) -> usize {
        1
    }
    /// Inputs: the body's vertical acceleration above the axle [m/s²] (an
    /// accelerometer) and the damper's extension rate [m/s] (a stroke sensor).
    fn update(&self, _t: f64, inputs: &[f64], memory: &mut [f64], commands: &mut [f64]) {
        let (accel, v_rel) = (inputs[0], inputs[1]);
        memory[0] = self.decay * memory[0] + self.period * accel;
        let v_body = memory[0];
        commands[0] = if v_body * v_rel > 0.0 { C_SKY * v_body / v_rel } else { C_MIN };
    }
}

/// The reference car at 80 km/h on a class-C road, with `damper` (a TOML inline table).
fn car(damper: &str) -> VehicleSpec {
    let text = PRESETS[0].1.replace("damper = { type = \"quadratic\", c = 3000.0 }", &format!("damper = {damper}"));
    let mut text = text.replace("speed_kmh = 60.0", "speed_kmh = 80.0");
    text.truncate(text.find("\n[road]").expect("the preset has a road"));
    text.push_str("\n[road]\nleft = { type = \"iso8608\", class = \"C\", length = 500.0, seed = 1 }\n");
    VehicleSpec::from_toml(&text, "example car").expect("a valid car")
}

/// The car with no passive damper and an estimating skyhook valve at each axle.
fn estimated() -> CarModel {
    let spec = car("{ type = \"linear\", c = 0.0 }");
    let (a, b) = spec.body.geometry().expect("the preset's geometry adds up");
    let mut asm = assemble(&spec, Layout::Bicycle).expect("the car assembles");
    for corner in asm.corners.clone() {
        let x = if corner.name == "front" { a } else { -b };
        let name = format!("valve.{}", corner.name);
        let command = Command::new(Actuation::Valve(DamperShape::Linear), C_MIN, C_MAX, C_MIN, BANDWIDTH_HZ)
            .expect("a valid valve");
        // The bicycle's valve stands for the axle's two, like its dampers.
        let options = ElementOptions { scale: 2.0, ..ElementOptions::default() };
        let measure = Measure::between(corner.body_point, corner.wheel_point);
        let (_, cmd) = asm.builder.commanded(&name, measure, command, options).expect("a new element");
        // The acceleration of the body above the axle, for small pitch angles.
        let accel = vec![("body.z_ddot".to_string(), 1.0), ("body.pitch_ddot".to_string(), x)];
        let inputs = vec![accel, vec![(format!("{name}.rate"), 1.0)]];
        let period = 1.0 / SAMPLE_HZ;
        let rule = EstimatedSkyhook { decay: (-period / 1.0f64).exp(), period };
        asm.builder.controller(&name, Box::new(rule), period, inputs, &[cmd]).expect("channels that exist");
    }
    asm.build().expect("the car builds")
}

/// Comfort (Wk r.m.s. at the driver's seat) and road holding (worse axle).
fn judge(model: &CarModel) -> (f64, f64) {
    let trace = Trace::record(model, &mut Rk4::new(1e-3), 20.0).expect("the run");
    let seats = [Seat::floor("driver", 0.5, 0.0)];
    let r = ride_metrics(model, &trace, &seats, 1.0).expect("metrics");
    (r.seats[0].wk_rms, r.tires.iter().map(|t| t.tire_dynamic).fold(0.0, f64::max))
}

fn main() {
    let ideal = format!(
        "{{ type = \"skyhook\", law = \"linear\", rule = \"continuous\", c_min = {C_MIN}, c_max = {C_MAX}, \
         c_sky = {C_SKY}, sample_hz = {SAMPLE_HZ}, bandwidth_hz = {BANDWIDTH_HZ} }}"
    );
    let rows = [
        (
            "passive quadratic (reference)",
            judge(&build(&car("{ type = \"quadratic\", c = 3000.0 }"), Layout::Bicycle).expect("car")),
        ),
        ("skyhook, true body velocity", judge(&build(&car(&ideal), Layout::Bicycle).expect("car"))),
        ("skyhook, estimated from accelerometers", judge(&estimated())),
    ];
    println!("class-C road at 80 km/h, 20 s, the first left out");
    println!("{:<40} {:>22} {:>26}", "damper", "comfort Wk r.m.s. [m/s²]", "road holding (worse axle)");
    for (name, (comfort, holding)) in rows {
        println!("{name:<40} {comfort:>22.3} {holding:>26.3}");
    }
}
