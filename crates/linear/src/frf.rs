//! Frequency responses of any linear output to a chosen road input: magnitude and
//! phase (a Bode diagram's data), for a model linearised about its static state or
//! with an equivalent linearisation's gains.
//!
//! The input is a unit road height at the front station of one track or of both, in
//! phase or in anti-phase ([`RoadInput`]); each contact sees it delayed by its distance
//! behind the front over the speed (a phase `e^{−iωτ}`). An output is a channel of the
//! model wherever the channel is linear in the state and the road — a body coordinate
//! and its rates (`body.z`, `body.roll_ddot`), an element's deflection, rate, force
//! change or load change (`spring.front.deflection`, `tire.front_left.load`), the road
//! under a contact — or the vertical motion of a point of a body (a seat: `J_p·X_q`,
//! times `(iω)^order`). What is not linear in them (time, a controller's command) is
//! refused by name.

use std::f64::consts::PI;

use faer::c64;
use jounce_mbd::{BodyId, Model, Quantity};

use crate::equivalent::{ElementOutput, Inputs};
use crate::Linearised;

/// The road input of a frequency response: a unit height at the front station (m).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadInput {
    /// The left track only (the one track of the bicycle and the quarter car).
    Left,
    /// The right track only (a full car on two tracks).
    Right,
    /// Both tracks, the same height: bounce and pitch; the symmetric car does not roll.
    InPhase,
    /// Left up, right down by the same height: the roll input (twice the height between
    /// the tracks).
    AntiPhase,
}

impl RoadInput {
    /// Every input, in the order the CLI lists them.
    pub const ALL: [RoadInput; 4] = [RoadInput::Left, RoadInput::Right, RoadInput::InPhase, RoadInput::AntiPhase];

    /// `left`, `right`, `in-phase`, `anti-phase`.
    pub fn name(self) -> &'static str {
        match self {
            RoadInput::Left => "left",
            RoadInput::Right => "right",
            RoadInput::InPhase => "in-phase",
            RoadInput::AntiPhase => "anti-phase",
        }
    }

    /// The input named `name` ([`RoadInput::name`]).
    pub fn parse(name: &str) -> Option<RoadInput> {
        RoadInput::ALL.into_iter().find(|r| r.name() == name)
    }

    /// The heights of the (left, right) tracks.
    fn tracks(self) -> [f64; 2] {
        match self {
            RoadInput::Left => [1.0, 0.0],
            RoadInput::Right => [0.0, 1.0],
            RoadInput::InPhase => [1.0, 1.0],
            RoadInput::AntiPhase => [1.0, -1.0],
        }
    }
}

/// A linear output of the model: a channel, or a point of a body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Output {
    /// Output column `i` of the model (its `Channel::quantity` says what it is).
    Channel(usize),
    /// The vertical motion of the point `(x, y)` of `body` (in its centre-of-mass frame
    /// \[m\]), derivative `order` (0 height, 1 velocity, 2 acceleration).
    Point {
        /// The body.
        body: BodyId,
        /// Forward \[m\].
        x: f64,
        /// Left \[m\].
        y: f64,
        /// Derivative order.
        order: u8,
    },
}

/// Why a response cannot be given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FrfError(pub String);

/// A model linearised for frequency responses: the state matrix and the road's input
/// matrices, every element as a linear output, the contacts' tracks and delays.
pub struct Frf<'m> {
    model: &'m Model,
    lin: Linearised,
    elements: Vec<ElementOutput>,
    inputs: Inputs,
}

impl<'m> Frf<'m> {
    /// `model` linearised about its static state (every law's tangent there).
    pub fn new(model: &'m Model) -> Self {
        Frf { model, lin: Linearised::new(model), elements: ElementOutput::all(model), inputs: Inputs::new(model) }
    }

    /// `model` linearised with `gains` in place of the tangents at static (an
    /// equivalent linearisation's: `(element, ∂f/∂e, ∂f/∂v)`).
    pub fn with_tangents(model: &'m Model, gains: &[(jounce_mbd::ElementId, f64, f64)]) -> Self {
        let mut elements = ElementOutput::all(model);
        for e in &mut elements {
            if let Some(&(_, k, c)) = gains.iter().find(|g| g.0 == e.id) {
                (e.k, e.c) = (k, c);
            }
        }
        Frf { model, lin: Linearised::with_tangents(model, gains), elements, inputs: Inputs::new(model) }
    }

    /// The responses with each contact driven as side `sides[c]` (0 left, 1 right) of
    /// the input, instead of by the road track it reads: a full car whose two sides read
    /// one profile still has a left and a right to drive in anti-phase.
    pub fn with_sides(mut self, sides: Vec<usize>) -> Self {
        self.inputs = Inputs::with_tracks(self.model, sides);
        self
    }

    /// The number of road sides the input drives (1 or 2).
    pub fn tracks(&self) -> usize {
        self.inputs.n_tracks
    }

    /// Checks that `road` applies to this model: a model on one track takes `left` and
    /// `in-phase` (the same input there), not `right` or `anti-phase`.
    pub fn check_input(&self, road: RoadInput) -> Result<(), FrfError> {
        if self.inputs.n_tracks < 2 && matches!(road, RoadInput::Right | RoadInput::AntiPhase) {
            return Err(FrfError(format!(
                "input `{}` needs two road tracks: this model's contacts read one (the bicycle and the quarter \
                 car see one road; a full car on two tracks has both)",
                road.name()
            )));
        }
        Ok(())
    }

    /// Checks that `output` is a linear output of this model.
    pub fn check_output(&self, output: Output) -> Result<(), FrfError> {
        match output {
            Output::Channel(i) => {
                let Some(c) = self.model.channels().get(i) else {
                    return Err(FrfError(format!("no output column {i}")));
                };
                match c.quantity {
                    Quantity::Time | Quantity::Command(_) | Quantity::Actual(_) => Err(FrfError(format!(
                        "`{}` is not a linear output of the car (time, or a controller's command)",
                        c.name
                    ))),
                    _ => Ok(()),
                }
            }
            Output::Point { body, order, .. } => {
                if body.index() >= self.model.bodies().count() || order > 2 {
                    return Err(FrfError("a point of a body the model has, derivative 0, 1 or 2".into()));
                }
                Ok(())
            }
        }
    }

    /// The contacts' amplitudes of `road` at `w` \[rad/s\].
    fn amplitudes(&self, road: RoadInput, w: f64) -> Vec<c64> {
        let h = road.tracks();
        let mut u = vec![c64::new(0.0, 0.0); self.model.ncontacts()];
        for (track, &height) in h.iter().enumerate().take(self.inputs.n_tracks.max(1)) {
            if height == 0.0 {
                continue;
            }
            for (ui, ti) in u.iter_mut().zip(self.inputs.of_track(track, w)) {
                *ui += ti * height;
            }
        }
        u
    }

    /// The responses of `outputs` at each of `freqs` \[Hz\] to `road`: `[frequency][output]`,
    /// complex, per metre of road height. Checked by [`Frf::check_input`] and
    /// [`Frf::check_output`].
    pub fn responses(&self, road: RoadInput, outputs: &[Output], freqs: &[f64]) -> Result<Vec<Vec<c64>>, FrfError> {
        self.check_input(road)?;
        for &o in outputs {
            self.check_output(o)?;
        }
        Ok(freqs
            .iter()
            .map(|&f| {
                let w = 2.0 * PI * f;
                let u = self.amplitudes(road, w);
                let x = self.lin.response(f, &u);
                outputs.iter().map(|&o| self.output(o, &x, &u, w)).collect()
            })
            .collect())
    }

    /// Output `o` of the state response `x` to the contacts' inputs `u` at `w`.
    fn output(&self, o: Output, x: &[c64], u: &[c64], w: f64) -> c64 {
        let iw = c64::new(0.0, w);
        let pow = |order: u8| (0..order).fold(c64::new(1.0, 0.0), |p, _| p * iw);
        match o {
            Output::Point { body, x: px, y: py, order } => {
                let m = self.model;
                let b = m.body(body);
                let (o, nb, n) = (m.body_offset(body), b.ndof(), m.ndof());
                let x0 = m.static_state();
                let jac = b.point(px, py, &x0[o..o + nb], &x0[n + o..n + o + nb]).jac;
                let z = (0..nb).fold(c64::new(0.0, 0.0), |s, k| s + x[o + k] * jac[k]);
                z * pow(order)
            }
            Output::Channel(i) => match self.model.channels()[i].quantity {
                Quantity::Body { coord, order } => x[coord] * pow(order),
                Quantity::Road { contact, order } => u[contact] * pow(order),
                Quantity::Deflection(e) => self.elements[e].extension(x, u),
                Quantity::Rate(e) => self.elements[e].extension(x, u) * iw,
                Quantity::Force(e) | Quantity::Load(e) => self.elements[e].force(x, u, w),
                Quantity::Time | Quantity::Command(_) | Quantity::Actual(_) => {
                    unreachable!("refused by check_output")
                }
            },
        }
    }
}

/// The unit of output `o`'s response per metre of road (`m/m`, `rad/m`, `N/m`, `(m/s^2)/m`).
pub fn unit(model: &Model, o: Output) -> String {
    let of = match o {
        Output::Channel(i) => model.channels()[i].unit,
        Output::Point { order, .. } => ["m", "m/s", "m/s^2"][order as usize],
    };
    if of.contains('/') {
        format!("({of})/m")
    } else {
        format!("{of}/m")
    }
}

/// `n ≥ 2` frequencies from `f_min` to `f_max` \[Hz\], evenly spaced on a log scale (the
/// grid of `jounce frf` and Python's `frf`).
pub fn log_spaced(f_min: f64, f_max: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| f_min * (f_max / f_min).powf(i as f64 / (n - 1) as f64)).collect()
}

/// The phase of `h` \[deg\], in (−180, 180].
pub fn phase_deg(h: c64) -> f64 {
    h.im.atan2(h.re).to_degrees()
}
