//! The frequency-domain path: the ride metrics of the model linearised about its static
//! state, driven by a road of known PSD, without a time run.
//!
//! A road of displacement PSD `Gd(n)` \[m³\] driven at speed `v` is, in time, a height
//! signal of PSD `Gd(f/v)/v` \[m²/Hz\]. The contacts of one track read the same signal,
//! the rear ones delayed by their distance behind the front over `v` (a phase), so every
//! linear output `y` has a response `H_y(f)` to each track's height at the front station
//! (`jounce_linear::Linearised`, built once), and its mean square is
//! `∫ |W(f)|²·S_y(f) df` with `W` a weighting (1 for none) and `S_y = |H_y|²·Gd(f/v)/v`
//! for one track, `(|H_L|² + |H_R|² + 2γ·Re(H_L·H̄_R))·Gd(f/v)/v` for two tracks of
//! coherence `γ`. The outputs are read from the model the way the
//! time-domain metrics read the run: a seat's height `J_p·q` from the body's point
//! kinematics (acceleration `−ω²·H`); a tire's dynamic load `f_e·e + f_v·ė` from its
//! law's tangents at static and its extension `∂e/∂q·q + Σ c·z_road` from the model's
//! element directions and road terms; a strut's deflection the same way. A seat on its
//! cushion is its seat mass's coordinate.
//!
//! **Equivalent linearisation.** The car is linearised on the road it is driven by, not
//! about static alone: every law's statistical (Gaussian) equivalent gains, iterated with
//! the motion they predict (`jounce_linear::equivalent`) — a quadratic damper has no
//! tangent at rest, and its equivalent damping is `c·√(8/π)·σ_v`. An approximation of a
//! nonlinear car (its response is not Gaussian: the reference car's seat kurtosis is
//! ≈ 3.7); exact for a linear one.

use faer::c64;
use jounce_linear::equivalent::{power, ElementOutput, Inputs};
use jounce_linear::{Equivalent, Linearised, RandomRoad};
use jounce_mbd::Model;
use jounce_vehicles::CarModel;

use crate::run::{RideError, Seat};
use crate::weighting::Weighting;

/// Predicted metrics: the r.m.s. values of the time-domain path's metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Predicted {
    /// Per seat: the Wk-weighted r.m.s. vertical acceleration \[m/s²\].
    pub seats: Vec<(String, f64)>,
    /// Per seat on its cushion: its SEAT value, the Wk r.m.s. on the seat over the
    /// floor's \[-\].
    pub seat_values: Vec<(String, f64)>,
    /// Per tire (by corner): the r.m.s. dynamic load over the static load \[-\]
    /// (`tire_dynamic`).
    pub tires: Vec<(String, f64)>,
    /// Per strut (by corner): the r.m.s. deflection \[m\] (`strut_rms`).
    pub struts: Vec<(String, f64)>,
    /// Per seat: its vertical acceleration's PSD \[(m/s²)²/Hz\], unweighted, at each of
    /// the frequencies asked for (the plots' line beside the run's Welch estimate).
    pub seat_psd: Vec<Vec<f64>>,
    /// The equivalent linearisation the prediction is made with.
    pub linearisation: Equivalent,
}

/// What the predictions read of the model: the speed, each seat's and its floor's rows
/// over the coordinates, every element as a linear output, the contacts' inputs.
struct Setup {
    v: f64,
    seat_rows: Vec<Vec<f64>>,
    floor_rows: Vec<Vec<f64>>,
    elements: Vec<ElementOutput>,
    inputs: Inputs,
}

impl Setup {
    fn new(car: &CarModel, seats: &[Seat]) -> Result<Self, RideError> {
        let model = &car.model;
        let v = model.speed();
        if v <= 0.0 {
            return Err(RideError::Invalid(
                jounce_mbd::ParamError::new("speed", v, "the frequency-domain path needs a moving car (speed > 0)")
                    .with_unit("m/s"),
            ));
        }
        crate::run::check_seats(car, seats)?;
        let id = car.handles.body;
        let body = model.body(id);
        let (o, nb, n) = (model.body_offset(id), body.ndof(), model.ndof());
        let x0 = model.static_state();
        let mut floor_rows = vec![];
        let mut seat_rows = vec![];
        for s in seats {
            let (x, y) = s.floor_point(model, id, body);
            let jac = body.point(x, y, &x0[o..o + nb], &x0[n + o..n + o + nb]).jac;
            let mut row = vec![0.0; n];
            row[o..o + nb].copy_from_slice(&jac[..nb]);
            floor_rows.push(row.clone());
            if let Some(b) = crate::run::seat_mass(car, s)? {
                row = vec![0.0; n];
                row[model.body_offset(b)] = 1.0;
            }
            seat_rows.push(row);
        }
        Ok(Setup { v, seat_rows, floor_rows, elements: ElementOutput::all(model), inputs: Inputs::new(model) })
    }

    /// The car equivalently linearised on `road`, its gains put in the outputs.
    fn linearise(&mut self, model: &Model, road: &RandomRoad) -> Result<(Equivalent, Linearised), RideError> {
        let eq = jounce_linear::equivalent(model, road)
            .map_err(|e| RideError::Invalid(jounce_mbd::ParamError::new("", "", e.to_string())))?;
        eq.apply(&mut self.elements);
        let linear = Linearised::with_tangents(model, &eq.gains());
        Ok((eq, linear))
    }
}

/// Why the car cannot be predicted, if it cannot: a controlled damper or actuator (its
/// rule is not in the linearisation: the prediction would be the passive car at the
/// command it holds at rest). A caller prints no number then, and says this instead.
/// A damper without damping at rest (a quadratic law) is predicted through its
/// equivalent linearisation.
pub fn no_prediction(model: &Model) -> Option<String> {
    if !model.controllers().is_empty() {
        let names: Vec<&str> = model.controllers().iter().map(|c| c.name.as_str()).collect();
        return Some(format!(
            "{} {} controlled: the linearisation holds each command where it rests, which is not the controlled car",
            names.join(", "),
            if names.len() == 1 { "is" } else { "are" }
        ));
    }
    None
}

/// Why the car's linearisation about static is not its response, if it is not: a
/// controlled car ([`no_prediction`]), or dampers without damping at rest — a quadratic
/// law's tangent is zero there, so the linearisation leaves the damper out and the body
/// resonates undamped (the reference car's bounce FRF peaks near 200 at 1.38 Hz). The
/// dampers are found by the car's handles and named; the equivalent linearisation on a
/// random road gives them their gains ([`jounce_linear::equivalent()`]).
pub fn undamped_at_rest(car: &CarModel) -> Option<String> {
    if let Some(reason) = no_prediction(car) {
        return Some(reason);
    }
    let none: Vec<&str> = car
        .handles
        .corners
        .iter()
        .filter(|c| car.law_eval(c.damper, car.static_extension(c.damper), 0.0).d_rate == 0.0)
        .map(|c| car.element_name(c.damper))
        .collect();
    (!none.is_empty()).then(|| {
        format!(
            "{} {} no damping at rest (a quadratic law's tangent is zero there): linearised about static, the car \
             is undamped and its response has no meaning at resonance; linearise it on its random road instead \
             (the equivalent linearisation), or give linear dampers",
            none.join(", "),
            if none.len() == 1 { "has" } else { "have" }
        )
    })
}

/// The outputs of a frequency response ([`jounce_linear::frf`]), named: the channels
/// `channels` (by name, as `jounce channels` lists them) or, when none is given, the body's
/// coordinates, each wheel's height, each strut's travel and each tire's load (by the
/// car's handles); then each of `seats`' vertical acceleration (`seat NAME acceleration`).
pub fn frf_outputs(
    car: &CarModel,
    channels: &[String],
    seats: &[Seat],
) -> Result<Vec<(String, jounce_linear::Output)>, RideError> {
    use jounce_linear::Output;
    use jounce_mbd::ElementChannel;
    let named = |i: usize| (car.channels()[i].name.clone(), Output::Channel(i));
    let mut out = vec![];
    for name in channels {
        let i = car.channel_index(name).ok_or_else(|| {
            RideError::Invalid(jounce_mbd::ParamError::new(
                "output",
                name,
                "no such channel (`jounce channels` lists them)",
            ))
        })?;
        out.push(named(i));
    }
    if channels.is_empty() {
        let body = car.handles.body;
        out.extend((0..car.body(body).ndof()).filter_map(|dof| car.body_channel(body, dof, 0)).map(named));
        out.extend(car.handles.corners.iter().filter_map(|c| car.body_channel(c.wheel, 0, 0)).map(named));
        for c in &car.handles.corners {
            for (id, what) in [(c.spring, ElementChannel::Deflection), (c.tire, ElementChannel::Load)] {
                out.extend(car.element_channel(id, what).map(named));
            }
        }
    }
    crate::run::check_seats(car, seats)?;
    let body = car.handles.body;
    for s in seats {
        let (x, y) = s.floor_point(car, body, car.body(body));
        out.push((format!("seat {} acceleration", s.name), Output::Point { body, x, y, order: 2 }));
    }
    Ok(out)
}

/// The transmissibility of `seat` (on its cushion) at each of `freqs` \[Hz\]: its seat
/// mass's vertical motion over its floor's, complex, for the car linearised about static
/// (a seat's elements are linear) and driven by one road under every contact. The
/// seat's dynamics see only its floor's motion, so the ratio is the seat's own
/// base-excitation transmissibility whatever drives the floor.
pub fn seat_transmissibility(car: &CarModel, seat: &Seat, freqs: &[f64]) -> Result<Vec<c64>, RideError> {
    if !seat.cushion {
        return Err(RideError::Seat {
            seat: seat.name.clone(),
            x: seat.x,
            y: seat.y,
            reason: "a point of the body has no transmissibility: it is the floor".into(),
        });
    }
    let setup = Setup::new(car, std::slice::from_ref(seat))?;
    let linear = Linearised::new(car);
    Ok(freqs
        .iter()
        .map(|&f| {
            let x = linear.delayed(f, setup.inputs.delays());
            let w = 2.0 * std::f64::consts::PI * f;
            acceleration(&setup.seat_rows[0], &x, w) / acceleration(&setup.floor_rows[0], &x, w)
        })
        .collect())
}

/// The metrics of `model` on a road of displacement PSD `gd(n)` \[m³\] under every
/// track, over the spatial band `[n_min, n_max]` \[cycles/m\], by the trapezoid rule on
/// `points` frequencies evenly spaced in time frequency between `n_min·v` and `n_max·v`
/// \[Hz\], the car equivalently linearised on that road (`jounce_linear::equivalent`). With two
/// tracks (the full car on a two-track road) `coherence(n)` is theirs (real, as an
/// isotropic surface's is): an output `y` with responses `H_L`, `H_R` to the two tracks
/// then has the PSD `G·(|H_L|² + |H_R|² + 2γ·Re(H_L·H̄_R))`. Each seat's acceleration
/// PSD is also given at `psd_freqs` \[Hz\] (none if empty), from the same linearisation.
pub fn predict(
    car: &CarModel,
    gd: impl Fn(f64) -> f64,
    coherence: impl Fn(f64) -> f64,
    band: (f64, f64),
    seats: &[Seat],
    points: usize,
    psd_freqs: &[f64],
) -> Result<Predicted, RideError> {
    let mut setup = Setup::new(car, seats)?;
    let road = RandomRoad { gd: &gd, coherence: &coherence, band };
    let (linearisation, linear) = setup.linearise(car, &road)?;
    // Each corner's tire (its dynamic load) and spring (the strut's deflection), by
    // handle: `(index into the linear outputs, is a tire, corner)`.
    let index_of = |id| setup.elements.iter().position(|e| e.id == id).expect("every element is a linear output");
    let outputs: Vec<(usize, bool, &str)> = car
        .handles
        .corners
        .iter()
        .flat_map(|c| [(index_of(c.tire), true, c.name.as_str()), (index_of(c.spring), false, c.name.as_str())])
        .collect();
    let mut seat_ms = vec![0.0; seats.len()];
    let mut floor_ms = vec![0.0; seats.len()];
    let mut el_ms = vec![0.0; outputs.len()];
    for (f, weight) in road.grid(setup.v, points) {
        let w = 2.0 * std::f64::consts::PI * f;
        // The response of every output to each track's height at the front station:
        // a tire's dynamic load, a strut's deflection.
        let mut per_track: Vec<Responses> = vec![];
        for track in 0..setup.inputs.n_tracks {
            let u = setup.inputs.of_track(track, w);
            let x = linear.response(f, &u);
            let seat_h = setup.seat_rows.iter().map(|row| acceleration(row, &x, w)).collect();
            let floor_h = setup.floor_rows.iter().map(|row| acceleration(row, &x, w)).collect();
            let el_h = outputs
                .iter()
                .map(|&(i, tire, _)| {
                    let e = &setup.elements[i];
                    if tire {
                        e.force(&x, &u, w)
                    } else {
                        e.extension(&x, &u)
                    }
                })
                .collect();
            per_track.push(Responses { seats: seat_h, floors: floor_h, elements: el_h });
        }
        let gamma = if setup.inputs.n_tracks == 2 { coherence(f / setup.v) } else { 0.0 };
        let pick = |get: &dyn Fn(&Responses) -> c64| -> f64 {
            let h: Vec<c64> = per_track.iter().map(get).collect();
            power(&h, gamma)
        };
        let wk = Weighting::WK.factor(f);
        for i in 0..seats.len() {
            seat_ms[i] += weight * wk * wk * pick(&|t| t.seats[i]);
            floor_ms[i] += weight * wk * wk * pick(&|t| t.floors[i]);
        }
        for (i, ms) in el_ms.iter_mut().enumerate() {
            *ms += weight * pick(&|t| t.elements[i]);
        }
    }
    // The seats' PSDs, each track's response combined with the tracks' coherence as the
    // mean squares are (one equivalent linearisation for the metrics and the plot).
    let mut seat_psd = vec![Vec::with_capacity(psd_freqs.len()); seats.len()];
    for &f in psd_freqs {
        let w = 2.0 * std::f64::consts::PI * f;
        let per_track: Vec<Vec<c64>> = (0..setup.inputs.n_tracks)
            .map(|track| {
                let x = linear.response(f, &setup.inputs.of_track(track, w));
                setup.seat_rows.iter().map(|row| acceleration(row, &x, w)).collect()
            })
            .collect();
        let gamma = if setup.inputs.n_tracks == 2 { coherence(f / setup.v) } else { 0.0 };
        for (i, psd) in seat_psd.iter_mut().enumerate() {
            let h: Vec<c64> = per_track.iter().map(|t| t[i]).collect();
            psd.push(power(&h, gamma) * gd(f / setup.v) / setup.v);
        }
    }
    let mut out =
        Predicted { seats: vec![], seat_values: vec![], tires: vec![], struts: vec![], seat_psd, linearisation };
    for (i, s) in seats.iter().enumerate() {
        out.seats.push((s.name.clone(), seat_ms[i].sqrt()));
        if s.cushion {
            out.seat_values.push((s.name.clone(), (seat_ms[i] / floor_ms[i]).sqrt()));
        }
    }
    for (&(i, tire, corner), ms) in outputs.iter().zip(&el_ms) {
        if tire {
            out.tires.push((corner.to_string(), ms.sqrt() / car.static_force(setup.elements[i].id)));
        } else {
            out.struts.push((corner.to_string(), ms.sqrt()));
        }
    }
    Ok(out)
}

/// The outputs' responses to one track's height at the front station.
struct Responses {
    seats: Vec<c64>,
    floors: Vec<c64>,
    elements: Vec<c64>,
}

/// A vertical acceleration per unit road input, `−ω²·row·X_q`, `row` its height's row
/// over the coordinates.
fn acceleration(row: &[f64], x: &[c64], w: f64) -> c64 {
    let mut z = c64::new(0.0, 0.0);
    for (j, r) in row.iter().enumerate() {
        if *r != 0.0 {
            z += x[j] * *r;
        }
    }
    z * (-w * w)
}
