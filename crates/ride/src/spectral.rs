//! The frequency-domain path: the ride metrics of the model linearised about its static
//! state, driven by a road of known PSD, without a time run.
//!
//! A road of displacement PSD `Gd(n)` \[m³\] driven at speed `v` is, in time, a height
//! signal of PSD `Gd(f/v)/v` \[m²/Hz\]. The contacts of one track read the same signal,
//! the rear ones delayed by their distance behind the front over `v` (a phase), so every
//! linear output `y` has a response `H_y(f)` to each track's height at the front station
//! (`validation::linear::Linearised`, built once), and its mean square is
//! `∫ |W(f)|²·S_y(f) df` with `W` a weighting (1 for none) and `S_y = |H_y|²·Gd(f/v)/v`
//! for one track, `(|H_L|² + |H_R|² + 2γ·Re(H_L·H̄_R))·Gd(f/v)/v` for two tracks of
//! coherence `γ`. The outputs are read from the model the way the
//! time-domain metrics read the run: a seat's height `J_p·q` from the body's point
//! kinematics (acceleration `−ω²·H`); a tire's dynamic load `f_e·e + f_v·ė` from its
//! law's tangents at static and its extension `∂e/∂q·q + Σ c·z_road` from the model's
//! element directions and road terms; a strut's deflection the same way.

use faer::c64;
use jounce_mbd::{Anchor, Model};
use jounce_validation::linear::Linearised;

use crate::run::{RideError, Seat};
use crate::weighting::Weighting;

/// Predicted metrics: the r.m.s. values of the time-domain path's metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct Predicted {
    /// Per seat: the Wk-weighted r.m.s. vertical acceleration \[m/s²\].
    pub seats: Vec<(String, f64)>,
    /// Per tire: the r.m.s. dynamic load over the static load \[-\].
    pub tires: Vec<(String, f64)>,
    /// Per strut (spring element): the r.m.s. deflection \[m\].
    pub struts: Vec<(String, f64)>,
}

/// `(speed, body offset, body coordinates, rows)` of [`seat_rows`].
type SeatRows = (f64, usize, usize, Vec<[f64; 3]>);

/// The speed \[m/s\] (positive, or an error), the body's first coordinate and number of
/// coordinates, and each seat's Jacobian row on the body at static equilibrium.
fn seat_rows(model: &Model, seats: &[Seat]) -> Result<SeatRows, RideError> {
    let v = model.speed();
    if v <= 0.0 {
        return Err(RideError::Samples("the frequency-domain path needs a moving car (speed > 0)".into()));
    }
    let id = model.body_by_name("body").ok_or_else(|| RideError::NoBody("body".into()))?;
    let (_, _, body) = model.bodies().nth(id.index()).expect("the id is the body's position");
    let (o, nb, n) = (model.body_offset(id), body.ndof(), model.ndof());
    let x0 = model.static_state();
    let rows = seats
        .iter()
        .map(|s| {
            let (x, y) = s.point(model, id);
            body.point(x, y, &x0[o..o + nb], &x0[n + o..n + o + nb]).jac
        })
        .collect();
    Ok((v, o, nb, rows))
}

/// Why the linearisation about static is no prediction for `model`, if it is not: a
/// damper with no damping at rest (a quadratic law's tangent is zero there, so the
/// linear car is undamped and its "response" a resonance peak), or a controlled damper
/// or actuator (its rule is not in the linearisation: the prediction would be the
/// passive car at the command it holds at rest). A caller prints no number then, and
/// says this instead.
pub fn no_prediction(model: &Model) -> Option<String> {
    let undamped: Vec<&str> = model
        .element_names()
        .filter(|(id, name)| {
            name.starts_with("damper.") && model.law_eval(*id, model.static_extension(*id), 0.0).d_rate == 0.0
        })
        .map(|(_, name)| name)
        .collect();
    if !undamped.is_empty() {
        return Some(format!(
            "{} {} no damping at rest, so the car linearised about static is undamped",
            undamped.join(", "),
            if undamped.len() == 1 { "has" } else { "have" }
        ));
    }
    if !model.controllers().is_empty() {
        let names: Vec<&str> = model.controllers().iter().map(|c| c.name.as_str()).collect();
        return Some(format!(
            "{} {} controlled: the linearisation about static holds each command where it rests, which is not \
             the controlled car",
            names.join(", "),
            if names.len() == 1 { "is" } else { "are" }
        ));
    }
    None
}

/// The one-sided PSD \[(m/s²)²/Hz\] of `seat`'s unweighted vertical acceleration at each
/// of `freqs` \[Hz\], on a road of displacement PSD `gd(n)` \[m³\] (one road under every
/// contact): `ω⁴·|J·X(f)|²·Gd(f/v)/v`.
pub fn seat_psd(model: &Model, gd: impl Fn(f64) -> f64, seat: &Seat, freqs: &[f64]) -> Result<Vec<f64>, RideError> {
    let (v, o, nb, rows) = seat_rows(model, std::slice::from_ref(seat))?;
    let (row, linear, delays) = (rows[0], Linearised::new(model), model.contact_delays());
    Ok(freqs
        .iter()
        .map(|&f| {
            let x = linear.delayed(f, &delays);
            acceleration(&row, o, nb, &x, 2.0 * std::f64::consts::PI * f).norm_sqr() * gd(f / v) / v
        })
        .collect())
}

/// An element's extension as a linear output: `∂e/∂q·q + Σ c·z_road(contact)`.
struct Linear {
    id: jounce_mbd::ElementId,
    name: String,
    /// ∂e/∂q.
    dir: Vec<f64>,
    /// `(contact, c)` of its road terms.
    roads: Vec<(usize, f64)>,
    /// The law's tangents at static.
    tangents: jounce_mbd::LawEval,
}

impl Linear {
    /// The output per unit road input: a tire's dynamic load `(f_e + iω·f_v)·e`, a
    /// strut's deflection `e`, with `e = ∂e/∂q·X_q + Σ c·u(contact)`.
    fn response(&self, x: &[c64], input: &dyn Fn(usize) -> c64, w: f64) -> c64 {
        let mut e = c64::new(0.0, 0.0);
        for (i, d) in self.dir.iter().enumerate() {
            e += x[i] * *d;
        }
        for &(c, coeff) in &self.roads {
            e += input(c) * coeff;
        }
        if self.name.starts_with("tire.") {
            e * c64::new(self.tangents.d_extension, w * self.tangents.d_rate)
        } else {
            e
        }
    }
}

/// The metrics of `model` on a road of displacement PSD `gd(n)` \[m³\] under every
/// track, over the spatial band `[n_min, n_max]` \[cycles/m\], by the trapezoid rule on
/// `points` frequencies evenly spaced in time frequency between `n_min·v` and `n_max·v`
/// \[Hz\]. With two tracks (the full car on a two-track road) `coherence(n)` is theirs
/// (real, as an isotropic surface's is): an output `y` with responses `H_L`, `H_R` to
/// the two tracks then has the PSD `G·(|H_L|² + |H_R|² + 2γ·Re(H_L·H̄_R))`.
pub fn predict(
    model: &Model,
    gd: impl Fn(f64) -> f64,
    coherence: impl Fn(f64) -> f64,
    band: (f64, f64),
    seats: &[Seat],
    points: usize,
) -> Result<Predicted, RideError> {
    let (v, o, nb, seat_rows) = seat_rows(model, seats)?;
    let (n, x0) = (model.ndof(), model.static_state());
    // Per element: its generalized direction ∂e/∂q and its road terms (contact, coefficient).
    let mut ws = model.workspace();
    model.evaluate(&mut ws, 0.0, &x0);
    let elements: Vec<Linear> = model
        .element_names()
        .filter(|(_, name)| name.starts_with("tire.") || name.starts_with("spring."))
        .map(|(id, name)| {
            let mut dir = vec![0.0; n];
            model.element_direction(&ws, id, &mut dir);
            let group = &model.groups()[model.elements()[id.index()].group];
            let roads = model
                .group_terms(group)
                .iter()
                .filter_map(|t| match t.at {
                    Anchor::Road(c) => Some((c.index(), t.coeff)),
                    _ => None,
                })
                .collect();
            let tangents = model.law_eval(id, model.static_extension(id), 0.0);
            Linear { id, name: name.to_string(), dir, roads, tangents }
        })
        .collect();
    let delays = model.contact_delays();
    let linear = Linearised::new(model);
    let tracks: Vec<usize> = model.contacts().iter().map(|c| c.track).collect();
    let n_tracks = tracks.iter().max().map_or(0, |m| m + 1);
    let (f0, f1) = (band.0 * v, band.1 * v);
    let df = (f1 - f0) / (points - 1) as f64;
    let mut seat_ms = vec![0.0; seats.len()];
    let mut el_ms = vec![0.0; elements.len()];
    for k in 0..points {
        let f = f0 + k as f64 * df;
        let weight = if k == 0 || k == points - 1 { 0.5 } else { 1.0 } * df * gd(f / v) / v;
        let w = 2.0 * std::f64::consts::PI * f;
        // The response of every output to each track's height at the front station.
        let mut per_track: Vec<Responses> = vec![];
        for track in 0..n_tracks {
            let input = |c: usize| {
                if tracks[c] == track {
                    c64::new((w * delays[c]).cos(), -(w * delays[c]).sin())
                } else {
                    c64::new(0.0, 0.0)
                }
            };
            let inputs: Vec<c64> = (0..tracks.len()).map(input).collect();
            let x = linear.response(f, &inputs);
            let seat_h: Vec<c64> = seat_rows.iter().map(|row| acceleration(row, o, nb, &x, w)).collect();
            let el_h: Vec<c64> = elements.iter().map(|e| e.response(&x, &input, w)).collect();
            per_track.push(Responses { seats: seat_h, elements: el_h });
        }
        let gamma = if n_tracks == 2 { coherence(f / v) } else { 0.0 };
        let power = |pick: &dyn Fn(&Responses) -> c64| -> f64 {
            let h: Vec<c64> = per_track.iter().map(pick).collect();
            let mut p: f64 = h.iter().map(|z| z.norm_sqr()).sum();
            if h.len() == 2 {
                p += 2.0 * gamma * (h[0] * h[1].conj()).re;
            }
            p
        };
        for (i, ms) in seat_ms.iter_mut().enumerate() {
            let wk = Weighting::WK.factor(f);
            *ms += weight * wk * wk * power(&|t| t.seats[i]);
        }
        for (i, ms) in el_ms.iter_mut().enumerate() {
            *ms += weight * power(&|t| t.elements[i]);
        }
    }
    let mut out = Predicted { seats: vec![], tires: vec![], struts: vec![] };
    for (s, ms) in seats.iter().zip(&seat_ms) {
        out.seats.push((s.name.clone(), ms.sqrt()));
    }
    for (Linear { id, name, .. }, ms) in elements.iter().zip(&el_ms) {
        if name.starts_with("tire.") {
            out.tires.push((name.clone(), ms.sqrt() / model.static_force(*id)));
        } else {
            out.struts.push((name.clone(), ms.sqrt()));
        }
    }
    Ok(out)
}

/// The outputs' responses to one track's height at the front station.
struct Responses {
    seats: Vec<c64>,
    elements: Vec<c64>,
}

/// A seat's vertical acceleration per unit road input, `−ω²·J·X_q`, `row` its Jacobian
/// row on the body whose first coordinate is `o` (`nb` coordinates).
fn acceleration(row: &[f64; 3], o: usize, nb: usize, x: &[c64], w: f64) -> c64 {
    let mut z = c64::new(0.0, 0.0);
    for j in 0..nb {
        z += x[o + j] * row[j];
    }
    z * (-w * w)
}
