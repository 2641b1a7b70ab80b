//! # jounce-linear — a model linearised about its static state
//!
//! The analysis a ride engineer runs on a linear(ised) car, apart from the checks that
//! judge it (those are `jounce-validation`'s): the state matrix `∂ẋ/∂x` and the road's
//! input matrices from the model's analytic Jacobian, at the static equilibrium; modes
//! (faer's eigen-decomposition of the non-symmetric state matrix); frequency responses
//! to road inputs with the contacts' delays as phases ([`Linearised`]), of any linear
//! output to a chosen road input ([`frf`]: a Bode diagram's data); and the
//! statistical equivalent linearisation of every law on a random road
//! ([`equivalent()`]), whose gains replace the tangents at static where these say nothing
//! of the motion (a quadratic damper has none at rest).
//!
//! It depends on the core alone: the ride metrics (`jounce-ride`), the figures, the CLI,
//! the Python package and the checks use it.

pub mod equivalent;
pub mod frf;

use std::f64::consts::PI;

use faer::c64;
use faer::linalg::solvers::Solve;
use jounce_mbd::Model;

pub use equivalent::{equivalent, Equivalent, EquivalentGains, RandomRoad};
pub use frf::{Frf, FrfError, Output, RoadInput};

/// One mode of the linearised model.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    /// Undamped natural frequency |λ|/2π \[Hz\].
    pub frequency_hz: f64,
    /// Damped natural frequency Im λ/2π \[Hz\] (0 for an overdamped, real mode).
    pub damped_frequency_hz: f64,
    /// Damping ratio −Re λ / |λ|.
    pub damping_ratio: f64,
    /// Position part of the eigenvector, largest component 1: (coordinate name, value).
    pub shape: Vec<(String, c64)>,
}

/// The state matrix ∂ẋ/∂x at the static equilibrium (the design position, unless the
/// model was built with the attitude from gravity), column-major.
pub fn state_matrix(model: &Model) -> Vec<f64> {
    let ns = model.nstates();
    let mut a = vec![0.0; ns * ns];
    model.jacobian(&mut model.workspace(), 0.0, &model.static_state(), &mut a);
    a
}

/// Eigenvalues `(re, im)` [1/s] of the state matrix at static equilibrium.
pub fn eigenvalues(model: &Model) -> Vec<(f64, f64)> {
    let ns = model.nstates();
    let a = state_matrix(model);
    let m = faer::Mat::<f64>::from_fn(ns, ns, |i, j| a[i + j * ns]);
    match m.eigenvalues() {
        Ok(v) => v.iter().map(|l| (l.re, l.im)).collect(),
        Err(_) => vec![],
    }
}

/// Modes of `model` about static equilibrium, by ascending frequency (one per
/// conjugate pair; real eigenvalues appear as overdamped modes).
pub fn modes(model: &Model) -> Vec<Mode> {
    let ns = model.nstates();
    let n = model.ndof();
    let a = state_matrix(model);
    let m = faer::Mat::<f64>::from_fn(ns, ns, |i, j| a[i + j * ns]);
    let evd = m.eigen().expect("the eigen-decomposition of a small real matrix succeeds");
    let s = evd.S();
    let u = evd.U();
    let names: Vec<String> =
        model.bodies().flat_map(|(_, name, b)| b.dof_names().iter().map(move |d| format!("{name}.{d}"))).collect();
    let mut out = vec![];
    for k in 0..ns {
        let l = s.column_vector()[k];
        if l.im < 0.0 {
            continue;
        }
        let mag = (l.re * l.re + l.im * l.im).sqrt();
        let mut shape: Vec<(String, c64)> = (0..n).map(|i| (names[i].clone(), u[(i, k)])).collect();
        let big = shape.iter().map(|(_, v)| v.norm()).fold(0.0, f64::max).max(1e-300);
        let pivot =
            shape.iter().map(|(_, v)| *v).max_by(|a, b| a.norm().total_cmp(&b.norm())).unwrap_or(c64::new(1.0, 0.0));
        let unit = pivot / pivot.norm();
        for (_, v) in shape.iter_mut() {
            *v /= unit * big;
        }
        out.push(Mode {
            frequency_hz: mag / (2.0 * PI),
            damped_frequency_hz: l.im / (2.0 * PI),
            damping_ratio: if mag > 0.0 { -l.re / mag } else { 0.0 },
            shape,
        });
    }
    out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    out
}

/// The frequency response of every state to a unit road height at the front station
/// at `f` \[Hz\]: `X = (iω·I − A)⁻¹·Σ_c e^{−iωτ_c}·(b_h,c + iω·b_r,c)`, the rear contacts
/// delayed by τ_c = wheelbase / v (a phase).
pub fn state_response(model: &Model, f: f64) -> Vec<c64> {
    state_response_with_delays(model, f, &model.contact_delays())
}

/// [`state_response`] with the contacts' delays given \[s\] (a negative control passes zeros).
pub fn state_response_with_delays(model: &Model, f: f64, delays: &[f64]) -> Vec<c64> {
    Linearised::new(model).delayed(f, delays)
}

/// The response of every state at `f` \[Hz\] to road heights of complex amplitude
/// `inputs[c]` under each contact `c` ([`Linearised::response`]). [`state_response`] is the case
/// `u_c = e^{−iωτ_c}`; a road of two tracks drives each side's contacts with its own
/// amplitude.
pub fn state_response_to(model: &Model, f: f64, inputs: &[c64]) -> Vec<c64> {
    Linearised::new(model).response(f, inputs)
}

/// A model linearised about its static state: the state matrix and the road's input
/// matrices, computed once for the responses at many frequencies.
pub struct Linearised {
    ns: usize,
    nc: usize,
    a: Vec<f64>,
    bh: Vec<f64>,
    br: Vec<f64>,
}

impl Linearised {
    /// Linearises `model` about its static state.
    pub fn new(model: &Model) -> Self {
        let (ns, nc) = (model.nstates(), model.ncontacts());
        let (mut bh, mut br) = (vec![0.0; ns * nc], vec![0.0; ns * nc]);
        model.road_input_matrices(&mut model.workspace(), 0.0, &model.static_state(), &mut bh, &mut br);
        Linearised { ns, nc, a: state_matrix(model), bh, br }
    }

    /// Linearises `model` about its static state with the tangents of some elements
    /// replaced: each `(element, ∂f/∂e [N/m], ∂f/∂v [N·s/m])`, its scale included, in
    /// place of its law's at static (an equivalent linearisation's gains). The element's
    /// force acts along its direction `∂e/∂q` (the generalized force `f·∂e/∂q`), so a
    /// change `Δk, Δc` of its tangents adds `M⁻¹·∂e/∂qᵀ·(Δk·δe + Δc·δė)` to the
    /// accelerations, with `δe = ∂e/∂q·δq + Σ c·u` over its road terms: to the state
    /// matrix's acceleration rows and to the road's input matrices. The preload's
    /// geometric stiffness (`f·∂²e/∂q²`) stays the static one.
    pub fn with_tangents(model: &Model, tangents: &[(jounce_mbd::ElementId, f64, f64)]) -> Self {
        let mut lin = Linearised::new(model);
        let (n, ns) = (model.ndof(), model.nstates());
        let x0 = model.static_state();
        let mut ws = model.workspace();
        model.evaluate(&mut ws, 0.0, &x0);
        let mut dir = vec![0.0; n];
        let mut minv_dir = vec![0.0; n];
        for &(id, k, c) in tangents {
            let at = model.law_eval(id, model.static_extension(id), 0.0);
            let (dk, dc) = (k - at.d_extension, c - at.d_rate);
            if dk == 0.0 && dc == 0.0 {
                continue;
            }
            model.element_direction(&ws, id, &mut dir);
            // M⁻¹·∂e/∂q per body: its accelerations under that force alone, at rest and
            // without gravity (the velocity terms vanish at q̇ = 0).
            let zeros = [0.0; 3];
            for (b, _, body) in model.bodies() {
                let (o, nb) = (model.body_offset(b), body.ndof());
                body.accelerations(0.0, &x0[o..o + nb], &zeros[..nb], &dir[o..o + nb], &mut minv_dir[o..o + nb]);
            }
            let group = &model.groups()[model.elements()[id.index()].group];
            let roads: Vec<(usize, f64)> = model
                .group_terms(group)
                .iter()
                .filter_map(|t| match t.at {
                    jounce_mbd::Anchor::Road(c) => Some((c.index(), t.coeff)),
                    _ => None,
                })
                .collect();
            for (i, &mi) in minv_dir.iter().enumerate() {
                let row = n + i;
                for (j, &dj) in dir.iter().enumerate() {
                    lin.a[row + j * ns] += mi * dk * dj;
                    lin.a[row + (n + j) * ns] += mi * dc * dj;
                }
                for &(cid, coeff) in &roads {
                    lin.bh[row + cid * ns] += mi * dk * coeff;
                    lin.br[row + cid * ns] += mi * dc * coeff;
                }
            }
        }
        lin
    }

    /// The response of every state at `f` \[Hz\] to a unit road height at the front
    /// station, contact `c` seeing it `delays[c]` \[s\] later (a phase `e^{−iωτ_c}`).
    pub fn delayed(&self, f: f64, delays: &[f64]) -> Vec<c64> {
        let w = 2.0 * PI * f;
        let inputs: Vec<c64> = delays.iter().map(|d| c64::new((w * d).cos(), -(w * d).sin())).collect();
        self.response(f, &inputs)
    }

    /// The response of every state at `f` \[Hz\] to road heights of complex amplitude
    /// `inputs[c]` under each contact `c`: `X = (iω·I − A)⁻¹·Σ_c u_c·(b_h,c + iω·b_r,c)`.
    pub fn response(&self, f: f64, inputs: &[c64]) -> Vec<c64> {
        let (ns, nc, a, bh, br) = (self.ns, self.nc, &self.a, &self.bh, &self.br);
        let w = 2.0 * PI * f;
        let lhs = faer::Mat::<c64>::from_fn(ns, ns, |i, j| {
            let d = if i == j { c64::new(0.0, w) } else { c64::new(0.0, 0.0) };
            d - c64::new(a[i + j * ns], 0.0)
        });
        let rhs = faer::Mat::<c64>::from_fn(ns, 1, |i, _| {
            (0..nc)
                .map(|c| inputs[c] * c64::new(bh[i + c * ns], w * br[i + c * ns]))
                .fold(c64::new(0.0, 0.0), |s, v| s + v)
        });
        let x = lhs.partial_piv_lu().solve(&rhs);
        (0..ns).map(|i| x[(i, 0)]).collect()
    }
}

/// Transmissibility: |X_i / z_road| of every coordinate at each frequency \[Hz\].
pub fn transmissibility(model: &Model, freqs: &[f64]) -> Vec<(f64, Vec<f64>)> {
    freqs.iter().map(|&f| (f, state_response(model, f)[..model.ndof()].iter().map(|v| v.norm()).collect())).collect()
}
