//! The frequency-domain path: the ride metrics of the model linearised about its static
//! state, driven by a road of known PSD, without a time run.
//!
//! A road of displacement PSD `Gd(n)` \[m³\] driven at speed `v` is, in time, a height
//! signal of PSD `Gd(f/v)/v` \[m²/Hz\]. Every contact reads the same track (one road for
//! both tracks; the rear contacts delayed by their distance behind the front over `v`, a
//! phase), so every linear output `y` has the response `H_y(f)` to the front station's
//! height (`validation::linear::frf`), and its mean square is `∫ |W(f)|²·|H_y(f)|²·Gd(f/v)/v df`
//! with `W` a weighting (1 for none). The outputs are read from the model the way the
//! time-domain metrics read the run: a seat's height `J_p·q` from the body's point
//! kinematics (acceleration `−ω²·H`); a tire's dynamic load `f_e·e + f_v·ė` from its
//! law's tangents at static and its extension `∂e/∂q·q + Σ c·z_road` from the model's
//! element directions and road terms; a strut's deflection the same way.

use jounce_mbd::{Anchor, Model};
use jounce_validation::linear::frf;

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

/// `|H|²` of a seat's vertical acceleration per unit road height at angular frequency
/// `w`: `ω⁴·|J·X_q|²`, `X` the states' response, `row` the seat's Jacobian row on the
/// body whose first coordinate is `o` (`nb` coordinates).
fn seat_gain(row: &[f64; 3], o: usize, nb: usize, x: &[faer::c64], w: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..nb {
        re += row[j] * x[o + j].re;
        im += row[j] * x[o + j].im;
    }
    w.powi(4) * (re * re + im * im)
}

/// The one-sided PSD \[(m/s²)²/Hz\] of `seat`'s unweighted vertical acceleration at each
/// of `freqs` \[Hz\], on a road of displacement PSD `gd(n)` \[m³\] (one road under every
/// contact): `ω⁴·|J·X(f)|²·Gd(f/v)/v`.
pub fn seat_psd(model: &Model, gd: impl Fn(f64) -> f64, seat: &Seat, freqs: &[f64]) -> Result<Vec<f64>, RideError> {
    let v = model.speed();
    if v <= 0.0 {
        return Err(RideError::Samples("the frequency-domain path needs a moving car (speed > 0)".into()));
    }
    let id = model.body_by_name("body").ok_or_else(|| RideError::NoBody("body".into()))?;
    let (_, _, body) = model.bodies().nth(id.index()).expect("the id is the body's position");
    let (o, nb, n) = (model.body_offset(id), body.ndof(), model.ndof());
    let x0 = model.static_state();
    let row = body.point(seat.x, seat.y, &x0[o..o + nb], &x0[n + o..n + o + nb]).jac;
    Ok(freqs
        .iter()
        .map(|&f| {
            let x = frf(model, f);
            seat_gain(&row, o, nb, &x, 2.0 * std::f64::consts::PI * f) * gd(f / v) / v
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
}

/// The metrics of `model` (one road under all contacts, see the module docs) on a road
/// of displacement PSD `gd(n)` \[m³\] over the spatial band `[n_min, n_max]`
/// \[cycles/m\], by the trapezoid rule on `points` frequencies evenly spaced in time
/// frequency between `n_min·v` and `n_max·v` \[Hz\].
pub fn predict(
    model: &Model,
    gd: impl Fn(f64) -> f64,
    band: (f64, f64),
    seats: &[Seat],
    points: usize,
) -> Result<Predicted, RideError> {
    let v = model.speed();
    if v <= 0.0 {
        return Err(RideError::Samples("the frequency-domain path needs a moving car (speed > 0)".into()));
    }
    let id = model.body_by_name("body").ok_or_else(|| RideError::NoBody("body".into()))?;
    let (_, _, body) = model.bodies().nth(id.index()).expect("the id is the body's position");
    let (o, nb, n) = (model.body_offset(id), body.ndof(), model.ndof());
    let x0 = model.static_state();
    let seat_rows: Vec<[f64; 3]> =
        seats.iter().map(|s| body.point(s.x, s.y, &x0[o..o + nb], &x0[n + o..n + o + nb]).jac).collect();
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
            Linear { id, name: name.to_string(), dir, roads }
        })
        .collect();
    let delays = model.contact_delays();
    let (f0, f1) = (band.0 * v, band.1 * v);
    let df = (f1 - f0) / (points - 1) as f64;
    let mut seat_ms = vec![0.0; seats.len()];
    let mut el_ms = vec![0.0; elements.len()];
    for k in 0..points {
        let f = f0 + k as f64 * df;
        let weight = if k == 0 || k == points - 1 { 0.5 } else { 1.0 } * df * gd(f / v) / v;
        let w = 2.0 * std::f64::consts::PI * f;
        let x = frf(model, f);
        for (ms, row) in seat_ms.iter_mut().zip(&seat_rows) {
            let wk = Weighting::WK.factor(f);
            *ms += weight * wk * wk * seat_gain(row, o, nb, &x, w);
        }
        for (ms, Linear { id, name, dir, roads }) in el_ms.iter_mut().zip(&elements) {
            let (mut re, mut im) = (0.0, 0.0);
            for i in 0..n {
                re += dir[i] * x[i].re;
                im += dir[i] * x[i].im;
            }
            for &(c, coeff) in roads {
                // The road under contact c: the front station's height delayed by τ_c.
                re += coeff * (w * delays[c]).cos();
                im -= coeff * (w * delays[c]).sin();
            }
            let h2 = if name.starts_with("tire.") {
                let l = model.law_eval(*id, model.static_extension(*id), 0.0);
                // f_e·e + f_v·iω·e.
                let (fr, fi) = (l.d_extension, l.d_rate * w);
                let (a, b) = (fr * re - fi * im, fr * im + fi * re);
                a * a + b * b
            } else {
                re * re + im * im
            };
            *ms += weight * h2;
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
