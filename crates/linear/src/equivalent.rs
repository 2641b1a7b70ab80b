//! Statistical (Gaussian) equivalent linearisation on a random road.
//!
//! The tangents at static are no linearisation of a law whose slope there says nothing
//! of its motion — a quadratic damper `F = c·v|v|` has none at rest, so the car
//! "linearised" that way is undamped. Every element's law is therefore replaced by its
//! statistical equivalent (Roberts and Spanos, *Random Vibration and Statistical
//! Linearization*, 1990): the gains that minimise the mean-square error of
//! `F(e, v) ≈ F₀ + k·(e − e₀) + c·v` when the extension is Gaussian about its static
//! value with the σ_e the linear model predicts, and its rate independent of it (a
//! stationary process and its derivative are uncorrelated) with σ_v —
//! `k = E[(e − e₀)·F]/σ_e²`, `c = E[v·F]/σ_v²`, which for a smooth law are `E[∂F/∂e]` and
//! `E[∂F/∂v]` (for `F = c·v|v|`, `c·√(8/π)·σ_v`; for a tire, its rate times its chance of
//! contact). The σ's come from the linear model those gains make, so the gains are
//! iterated until they settle. It is an approximation: the response of a nonlinear car
//! is not Gaussian, and a law's mean force shift (an asymmetric damper's jacking) is
//! left out. A linear law's gains are its own, exactly.

use faer::c64;
use jounce_mbd::{Anchor, ElementId, Model};

use crate::Linearised;

/// A random road under the car: a displacement PSD `gd(n)` \[m³\] over the spatial band
/// `band` \[cycles/m\] under every track, the tracks (where there are two) of coherence
/// `coherence(n)` (real, as an isotropic surface's is).
pub struct RandomRoad<'a> {
    /// Displacement PSD \[m³\] at spatial frequency n \[cycles/m\].
    pub gd: &'a dyn Fn(f64) -> f64,
    /// The two tracks' coherence at n \[-\].
    pub coherence: &'a dyn Fn(f64) -> f64,
    /// The spatial band \[cycles/m\].
    pub band: (f64, f64),
}

impl RandomRoad<'_> {
    /// The band's frequencies at speed `v` \[m/s\] as a trapezoid of `points`, each with
    /// its weight `df·Gd(f/v)/v` \[m²/Hz\] (the road's height PSD in time times df).
    pub fn grid(&self, v: f64, points: usize) -> Vec<(f64, f64)> {
        let (f0, f1) = (self.band.0 * v, self.band.1 * v);
        let df = (f1 - f0) / (points - 1) as f64;
        (0..points)
            .map(|k| {
                let f = f0 + k as f64 * df;
                let end = if k == 0 || k == points - 1 { 0.5 } else { 1.0 };
                (f, end * df * (self.gd)(f / v) / v)
            })
            .collect()
    }
}

/// Mean square of an output from its responses `h` to each track (one or two), for the
/// tracks' coherence `gamma`: `Σ|H|² + 2γ·Re(H_L·H̄_R)`.
pub fn power(h: &[c64], gamma: f64) -> f64 {
    let mut p: f64 = h.iter().map(|z| z.norm_sqr()).sum();
    if h.len() == 2 {
        p += 2.0 * gamma * (h[0] * h[1].conj()).re;
    }
    p
}

/// The road inputs of a model's contacts: which track each reads, and its delay behind
/// the front station.
pub struct Inputs {
    tracks: Vec<usize>,
    delays: Vec<f64>,
    /// Number of tracks.
    pub n_tracks: usize,
}

impl Inputs {
    /// The contacts of `model`.
    pub fn new(model: &Model) -> Self {
        let tracks: Vec<usize> = model.contacts().iter().map(|c| c.track).collect();
        let n_tracks = tracks.iter().max().map_or(0, |m| m + 1);
        Inputs { tracks, delays: model.contact_delays(), n_tracks }
    }

    /// The contacts of `model`, contact `c` taken as on track `tracks[c]`.
    pub fn with_tracks(model: &Model, tracks: Vec<usize>) -> Self {
        let n_tracks = tracks.iter().max().map_or(0, |m| m + 1);
        Inputs { tracks, delays: model.contact_delays(), n_tracks }
    }

    /// A unit height of track `track` at the front station at `w` \[rad/s\], as each
    /// contact sees it (`e^{−iωτ_c}` on that track, 0 on the other).
    pub fn of_track(&self, track: usize, w: f64) -> Vec<c64> {
        (0..self.tracks.len())
            .map(|c| {
                if self.tracks[c] == track {
                    c64::new((w * self.delays[c]).cos(), -(w * self.delays[c]).sin())
                } else {
                    c64::new(0.0, 0.0)
                }
            })
            .collect()
    }

    /// The contacts' delays \[s\].
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }
}

/// An element's extension as a linear output, `∂e/∂q·q + Σ c·z_road(contact)`, with its
/// gains.
#[derive(Clone, Debug)]
pub struct ElementOutput {
    /// The element.
    pub id: ElementId,
    /// Its name.
    pub name: String,
    /// ∂e/∂q at static.
    pub dir: Vec<f64>,
    /// `(contact, coefficient)` of its road terms.
    pub roads: Vec<(usize, f64)>,
    /// Its stiffness gain \[N/m\]: the tangent at static, or the equivalent one.
    pub k: f64,
    /// Its damping gain \[N·s/m\].
    pub c: f64,
}

impl ElementOutput {
    /// Every element of `model`, with its tangents at static as gains.
    pub fn all(model: &Model) -> Vec<ElementOutput> {
        let n = model.ndof();
        let x0 = model.static_state();
        let mut ws = model.workspace();
        model.evaluate(&mut ws, 0.0, &x0);
        model
            .element_names()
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
                let t = model.law_eval(id, model.static_extension(id), 0.0);
                ElementOutput { id, name: name.to_string(), dir, roads, k: t.d_extension, c: t.d_rate }
            })
            .collect()
    }

    /// The extension per unit road input `u` (per contact), `x` the states' response:
    /// `∂e/∂q·X_q + Σ c·u_c`.
    pub fn extension(&self, x: &[c64], u: &[c64]) -> c64 {
        let mut e = c64::new(0.0, 0.0);
        for (i, d) in self.dir.iter().enumerate() {
            e += x[i] * *d;
        }
        for &(c, coeff) in &self.roads {
            e += u[c] * coeff;
        }
        e
    }

    /// The force's dynamic part per unit road input: `(k + iω·c)·e`.
    pub fn force(&self, x: &[c64], u: &[c64], w: f64) -> c64 {
        self.extension(x, u) * c64::new(self.k, w * self.c)
    }
}

/// A car's equivalent linearisation on a road: each element's gains and the motion
/// they were found for.
#[derive(Clone, Debug, PartialEq)]
pub struct Equivalent {
    /// Per element, in the model's element order.
    pub elements: Vec<EquivalentGains>,
    /// Fixed-point iterations until the gains settled (0: every law is linear).
    pub iterations: usize,
}

impl Equivalent {
    /// The gains as [`Linearised::with_tangents`] takes them.
    pub fn gains(&self) -> Vec<(ElementId, f64, f64)> {
        self.elements.iter().map(|e| (e.id, e.k, e.c)).collect()
    }

    /// `outputs` (the model's elements, in its order) with these gains.
    pub fn apply(&self, outputs: &mut [ElementOutput]) {
        for (o, g) in outputs.iter_mut().zip(&self.elements) {
            (o.k, o.c) = (g.k, g.c);
        }
    }
}

/// One element's equivalent gains.
#[derive(Clone, Debug, PartialEq)]
pub struct EquivalentGains {
    /// Element name.
    pub name: String,
    /// Element id.
    pub id: ElementId,
    /// Equivalent stiffness ∂F/∂e \[N/m\], its scale included.
    pub k: f64,
    /// Equivalent damping ∂F/∂v \[N·s/m\], its scale included.
    pub c: f64,
    /// r.m.s. extension about static \[m\].
    pub sigma_e: f64,
    /// r.m.s. rate \[m/s\].
    pub sigma_v: f64,
}

/// Why an equivalent linearisation could not be found.
#[derive(Clone, Debug, PartialEq)]
pub struct EquivalentError(pub String);

impl std::fmt::Display for EquivalentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for EquivalentError {}

/// Most fixed-point iterations.
pub const MAX_ITERATIONS: usize = 500;
/// The relative change of every σ at which the gains count as settled.
pub const SETTLED: f64 = 1e-7;
/// Frequencies of the iteration's quadrature.
const ITERATION_POINTS: usize = 4_000;

/// Gaussian quadrature nodes (in standard deviations) and weights on ±6σ, a trapezoid
/// of 81 points: exponentially accurate for smooth laws, O(h²) at a law's kink (a bump
/// stop's contact), and normalised so that a linear law's gain comes out exactly.
fn nodes() -> Vec<(f64, f64)> {
    let m = 40;
    let h = 6.0 / m as f64;
    let raw: Vec<(f64, f64)> = (-m..=m).map(|i| (i as f64 * h, (-0.5 * (i as f64 * h).powi(2)).exp())).collect();
    let total: f64 = raw.iter().map(|p| p.1).sum();
    raw.into_iter().map(|(x, w)| (x, w / total)).collect()
}

/// The equivalent gains of element `id` for a Gaussian extension about static of r.m.s.
/// `se` and an independent Gaussian rate of r.m.s. `sv`: `E[(e−e₀)·F]/E[(e−e₀)²]` and
/// `E[v·F]/E[v²]` under the quadrature (the tangent at static along an axis of zero σ).
fn gains(model: &Model, id: ElementId, se: f64, sv: f64, q: &[(f64, f64)]) -> (f64, f64) {
    let e0 = model.static_extension(id);
    let at = model.law_eval(id, e0, 0.0);
    let (mut ke, mut kd, mut cv, mut cd) = (0.0, 0.0, 0.0, 0.0);
    for &(xe, we) in q {
        for &(xv, wv) in q {
            let (de, v) = (xe * se, xv * sv);
            let f = model.law_eval(id, e0 + de, v).force;
            let w = we * wv;
            ke += w * de * f;
            kd += w * de * de;
            cv += w * v * f;
            cd += w * v * v;
        }
    }
    let k = if se > 0.0 { ke / kd } else { at.d_extension };
    let c = if sv > 0.0 { cv / cd } else { at.d_rate };
    (k, c)
}

/// The statistical equivalent linearisation of `model` (moving: speed > 0) on `road`:
/// every element's gains, iterated from those of a 0.1-m/s, 10-mm motion (a start at
/// the tangents would leave a quadratic damper undamped, its resonance unbounded) until
/// every σ changes by less than [`SETTLED`]. Each update moves the σ's halfway
/// (geometrically) to what the linear model predicts, which keeps the iteration from
/// oscillating between a stiff and a soft guess.
pub fn equivalent(model: &Model, road: &RandomRoad) -> Result<Equivalent, EquivalentError> {
    let v = model.speed();
    if v <= 0.0 {
        return Err(EquivalentError("a random road needs a moving car (speed > 0)".into()));
    }
    let q = nodes();
    let mut outputs = ElementOutput::all(model);
    let inputs = Inputs::new(model);
    let grid = road.grid(v, ITERATION_POINTS);
    // An element is linear when its gains are the same for any motion.
    let linear: Vec<bool> = outputs
        .iter()
        .map(|e| {
            let a = gains(model, e.id, 0.01, 0.1, &q);
            let b = gains(model, e.id, 0.001, 0.5, &q);
            let same = |x: f64, y: f64| (x - y).abs() <= 1e-12 * x.abs().max(y.abs()).max(1e-300);
            same(a.0, b.0) && same(a.1, b.1) && same(a.0, e.k) && same(a.1, e.c)
        })
        .collect();
    let mut sigma: Vec<(f64, f64)> = vec![(0.01, 0.1); outputs.len()];
    let mut iterations = 0;
    if linear.iter().any(|l| !l) {
        loop {
            for (i, e) in outputs.iter_mut().enumerate() {
                if !linear[i] {
                    (e.k, e.c) = gains(model, e.id, sigma[i].0, sigma[i].1, &q);
                }
            }
            let predicted = sigmas(model, &outputs, &inputs, &grid, v, road.coherence);
            iterations += 1;
            let mut change = 0.0f64;
            for (i, (se, sv)) in predicted.into_iter().enumerate() {
                let (oe, ov) = sigma[i];
                let (ne, nv) = ((oe * se).sqrt(), (ov * sv).sqrt());
                if oe > 0.0 && ov > 0.0 && !linear[i] {
                    change = change.max(((ne - oe) / oe).abs()).max(((nv - ov) / ov).abs());
                }
                sigma[i] = (ne, nv);
            }
            if !change.is_finite() {
                return Err(EquivalentError(
                    "the equivalent linearisation diverged (an element's predicted motion is not finite)".into(),
                ));
            }
            if change < SETTLED {
                break;
            }
            if iterations == MAX_ITERATIONS {
                return Err(EquivalentError(format!(
                    "the equivalent linearisation did not settle in {MAX_ITERATIONS} iterations (last change {change:e})"
                )));
            }
        }
    }
    let elements = outputs
        .iter()
        .zip(&sigma)
        .map(|(e, &(sigma_e, sigma_v))| EquivalentGains {
            name: e.name.clone(),
            id: e.id,
            k: e.k,
            c: e.c,
            sigma_e,
            sigma_v,
        })
        .collect();
    Ok(Equivalent { elements, iterations })
}

/// The r.m.s. extension and rate of every element of the linear model the `outputs`'
/// gains make, over the band's frequencies `grid`.
fn sigmas(
    model: &Model,
    outputs: &[ElementOutput],
    inputs: &Inputs,
    grid: &[(f64, f64)],
    v: f64,
    coherence: &dyn Fn(f64) -> f64,
) -> Vec<(f64, f64)> {
    let gains: Vec<(ElementId, f64, f64)> = outputs.iter().map(|e| (e.id, e.k, e.c)).collect();
    let linear = Linearised::with_tangents(model, &gains);
    let mut ms = vec![(0.0, 0.0); outputs.len()];
    for &(f, weight) in grid {
        let w = 2.0 * std::f64::consts::PI * f;
        let per_track: Vec<Vec<c64>> = (0..inputs.n_tracks)
            .map(|t| {
                let u = inputs.of_track(t, w);
                let x = linear.response(f, &u);
                outputs.iter().map(|e| e.extension(&x, &u)).collect()
            })
            .collect();
        let gamma = if inputs.n_tracks == 2 { coherence(f / v) } else { 0.0 };
        for (i, m) in ms.iter_mut().enumerate() {
            let h: Vec<c64> = per_track.iter().map(|p| p[i]).collect();
            let p = weight * power(&h, gamma);
            m.0 += p;
            m.1 += w * w * p;
        }
    }
    ms.into_iter().map(|(e, v)| (e.sqrt(), v.sqrt())).collect()
}
