//! The ride metrics of a run: what a ride study compares dampers by.
//!
//! - **Comfort**, at each seat `(x, y)` on the body: the vertical acceleration there —
//!   `z̈_p = J·q̈ + q̇ᵀ·H·q̇` from the body's own point kinematics (`Body::point`,
//!   `Body::point_hessian`), so pitch and roll count — weighted with Wk: r.m.s., VDV,
//!   MTVV (1 s) and crest factor; the body's pitch and roll accelerations weighted with
//!   We (r.m.s.).
//! - **Road holding**, per tire: the r.m.s. of the dynamic tire load over the static
//!   load, and the time the tire is off the road (load 0).
//! - **Working space**, per strut: the r.m.s. and peak suspension deflection (from
//!   static) and the time a bump stop is in contact.
//!
//! All are taken over the samples from `skip` on, so that the start from rest does not
//! count.

use jounce_mbd::{Body, BodyId, ElementChannel, ElementId, Model};
use jounce_solvers::Trace;
use jounce_vehicles::CarModel;
use thiserror::Error;

/// MTVV's integration time \[s\]: ISO 2631-1 6.3.3 recommends τ = 1 s.
pub const MTVV_WINDOW: f64 = 1.0;

use crate::metrics::{crest_factor, mtvv, rms, vdv, Running};
use crate::weighting::{Weighs, Weighting};

/// A point on the body where comfort is judged.
#[derive(Clone, Debug, PartialEq)]
pub struct Seat {
    /// Name.
    pub name: String,
    /// Forward of the body's datum \[m\] (a car body's empty CG, which a payload or a
    /// load case does not move: [`jounce_mbd::Model::datum`]).
    pub x: f64,
    /// Left of the body's datum \[m\].
    pub y: f64,
    /// Whether the seat is a part of the car on its cushion (a `[[seat]]` of the config,
    /// [`jounce_vehicles::seat`]): comfort is then the acceleration of its seat mass
    /// (body `seat.NAME`), and the body's point `(x, y)` under it is its floor, against
    /// which its SEAT value is told. Otherwise the seat is the body's point itself.
    pub cushion: bool,
}

impl Seat {
    /// A point of the body where comfort is judged (`--seat NAME=X,Y`, a study's `seats`).
    pub fn floor(name: &str, x: f64, y: f64) -> Self {
        Seat { name: name.into(), x, y, cushion: false }
    }

    /// The seats of a car config, each on its cushion.
    pub fn of_config(spec: &jounce_vehicles::VehicleSpec) -> Vec<Seat> {
        spec.seat.iter().map(|s| Seat { name: s.name.clone(), x: s.x, y: s.y, cushion: true }).collect()
    }

    /// Where the seat's floor is on `body` (id `id`) of `model`, in the body's
    /// centre-of-mass frame \[m\]: [`Seat::point`], except that a seat on its cushion
    /// sits on a point body's one point and on a body without roll on its centreline,
    /// as the car's assembly put it there.
    pub fn floor_point(&self, model: &Model, id: jounce_mbd::BodyId, body: &Body) -> (f64, f64) {
        let (x, y) = self.point(model, id);
        match (self.cushion, body) {
            (true, Body::PointMass { .. }) => (0.0, 0.0),
            (true, Body::Planar { .. }) => (x, 0.0),
            _ => (x, y),
        }
    }

    /// Where the seat is on body `id` of `model`, in the body's centre-of-mass frame
    /// (what its point kinematics take) \[m\]: the seat's position from the datum, moved
    /// by the datum's.
    pub fn point(&self, model: &Model, id: jounce_mbd::BodyId) -> (f64, f64) {
        let [dx, dy] = model.datum(id);
        (self.x + dx, self.y + dy)
    }
}

/// Comfort at one seat.
#[derive(Clone, Debug, PartialEq)]
pub struct SeatMetrics {
    /// The seat.
    pub seat: Seat,
    /// Wk-weighted r.m.s. vertical acceleration \[m/s²\].
    pub wk_rms: f64,
    /// Unweighted r.m.s. vertical acceleration \[m/s²\].
    pub unweighted_rms: f64,
    /// Vibration dose value of the Wk-weighted acceleration \[m/s^1.75\].
    pub vdv: f64,
    /// Maximum transient vibration value (1 s) of the Wk-weighted acceleration \[m/s²\].
    pub mtvv: f64,
    /// Crest factor of the Wk-weighted acceleration \[-\].
    pub crest: f64,
    /// Estimated VDV, `1.4·a_w·T^¼` (ISO 2631-1:1997, 6.3, the estimated vibration dose
    /// value), T the window \[m/s^1.75\]:
    /// for a stationary Gaussian signal the true VDV is `3^¼·a_w·T^¼`, 6 % below it.
    pub evdv: f64,
    /// Vibration total value for comfort at the seat (ISO 2631-1:1997, 6.5, the root sum
    /// of squares of the axes' weighted r.m.s. times their multiplying factors, with the
    /// seat-surface factors for comfort of 8.2: 1 for z, 0.63 m/rad for roll, 0.40 m/rad
    /// for pitch): `√(a_wz² + (0.63·a_w,roll)² + (0.40·a_w,pitch)²)`, the body's We-weighted
    /// angular accelerations as the seat's (a rigid body), of the angles the model has
    /// \[m/s²\]. The seat's fore-aft and lateral accelerations are not modelled (a seat
    /// is a point of the body, at no height), so their terms are absent.
    pub vtv: f64,
    /// For a seat on its cushion, its SEAT value (seat effective amplitude
    /// transmissibility, Griffin): the Wk r.m.s. on the seat over the Wk r.m.s. of the
    /// floor under it \[-\] (× 100 for the percentage usually quoted); below 1 the seat
    /// isolates.
    pub seat_value: Option<f64>,
}

/// ISO 2631-1's multiplying factor for comfort on the seat surface of a rotational
/// axis \[m/rad\] (ISO 2631-1:1997, 8.2): roll (rx) 0.63, pitch (ry) 0.40.
pub fn rotation_factor(dof: &str) -> Option<f64> {
    match dof {
        "roll" => Some(0.63),
        "pitch" => Some(0.40),
        _ => None,
    }
}

/// We-weighted angular acceleration of the body about one axis.
#[derive(Clone, Debug, PartialEq)]
pub struct RotationMetrics {
    /// The body's angle (`pitch`, `roll`).
    pub name: String,
    /// We-weighted r.m.s. angular acceleration \[rad/s²\].
    pub we_rms: f64,
}

/// Road holding of one tire.
#[derive(Clone, Debug, PartialEq)]
pub struct TireMetrics {
    /// The corner (`front`, `rear_left`, …).
    pub name: String,
    /// Static load \[N\].
    pub static_load: f64,
    /// r.m.s. dynamic load over static load \[-\].
    pub tire_dynamic: f64,
    /// Time off the road \[s\].
    pub lift_off: f64,
}

/// Working space of one strut.
#[derive(Clone, Debug, PartialEq)]
pub struct StrutMetrics {
    /// The corner (`front`, `rear_left`, …).
    pub name: String,
    /// r.m.s. deflection from static \[m\].
    pub strut_rms: f64,
    /// Largest |deflection| from static \[m\].
    pub strut_peak: f64,
    /// Largest compression from static (bump, jounce) \[m\], ≥ 0.
    pub strut_compression: f64,
    /// Largest extension from static (rebound) \[m\], ≥ 0.
    pub strut_rebound: f64,
    /// Time a bump stop (jounce or rebound) is in contact \[s\].
    pub stop_contact: f64,
}

/// The metrics of a run; each value is named, with its unit and meaning, in
/// [`crate::catalog::METRICS`].
#[derive(Clone, Debug, PartialEq)]
pub struct RideMetrics {
    /// Time from which the samples count \[s\].
    pub from: f64,
    /// The trace's row at `from`: the window is `rows[first..]` (what a metric of one's
    /// own over the same window reads).
    pub first: usize,
    /// Duration counted \[s\]: from the first sample to the last.
    pub duration: f64,
    /// The sample interval \[s\]: each sample stands for `dt`, so the integrals over the
    /// window (VDV's) run over `duration + dt`.
    pub dt: f64,
    /// Comfort per seat.
    pub seats: Vec<SeatMetrics>,
    /// The body's rotations (`pitch`, `roll`) it has.
    pub rotations: Vec<RotationMetrics>,
    /// Road holding per tire.
    pub tires: Vec<TireMetrics>,
    /// Working space per strut.
    pub struts: Vec<StrutMetrics>,
}

/// Why the metrics of a run cannot be taken.
#[derive(Debug, Error, PartialEq)]
pub enum RideError {
    /// The car has no part of that name (a seat mass a seat needs).
    #[error("the car has no {0}")]
    NoPart(String),
    /// A seat the body cannot carry.
    #[error("seat `{seat}` at ({x}, {y}) m: {reason}")]
    Seat {
        /// Seat name.
        seat: String,
        /// Its x \[m\].
        x: f64,
        /// Its y \[m\].
        y: f64,
        /// Why.
        reason: String,
    },
    /// A window, a grid or a car the metrics cannot be taken over (fewer samples than
    /// they need, an uneven grid, a car at rest for the frequency domain): the one
    /// parameter-error shape, keyed by the setting at fault (`skip`, `every`, `speed`).
    #[error(transparent)]
    Invalid(jounce_mbd::ParamError),
}

impl RideError {
    /// The error in the one parameter-error shape: a seat's, keyed `seats.NAME`.
    pub fn fields(&self) -> jounce_mbd::ParamError {
        match self {
            RideError::Invalid(e) => e.clone(),
            RideError::Seat { seat, x, y, reason } => {
                jounce_mbd::ParamError::new(format!("seats.{seat}"), format!("({x}, {y})"), reason.clone())
                    .with_unit("m")
            }
            RideError::NoPart(what) => jounce_mbd::ParamError::new("", "", format!("the car has no {what}")),
        }
    }
}

/// The vertical acceleration \[m/s²\] of the point `at` of body `b` (first coordinate
/// `o`, `n` coordinates in the model) in state `x`, with the body's accelerations `qdd`
/// (its coordinates'): `J·q̈ + q̇ᵀ·H·q̇` from the body's point kinematics.
fn seat_acceleration(b: &Body, o: usize, n: usize, x: &[f64], qdd: &[f64], at: (f64, f64)) -> f64 {
    let nb = b.ndof();
    let (px, py) = at;
    let (q, qd) = (&x[o..o + nb], &x[n + o..n + o + nb]);
    let jac = b.point(px, py, q, qd).jac;
    let h = b.point_hessian(px, py, q);
    let mut acc = 0.0;
    for i in 0..nb {
        acc += jac[i] * qdd[i];
        for j in 0..nb {
            acc += qd[i] * h[i][j] * qd[j];
        }
    }
    acc
}

/// What a seat's comfort is taken from, sample by sample over the whole run (the
/// weightings run over all of it: see [`RideAccumulator::weighted`]).
#[derive(Debug)]
struct SeatSignals {
    seat: Seat,
    /// The seat mass's acceleration (its column in a row), for a seat on its cushion.
    mass: Option<usize>,
    /// Where the floor under it is on the body.
    floor_at: (f64, f64),
    /// The seat's vertical acceleration \[m/s²\] (of its seat mass on a cushion).
    whole: Vec<f64>,
    /// The floor's under a seat on its cushion (for its SEAT value).
    floor: Vec<f64>,
}

/// One tire's road holding as the run goes (`load`: its column in a row).
#[derive(Debug)]
struct TireSums {
    load: usize,
    static_load: f64,
    dynamic: Running,
    lifted: usize,
}

/// One strut's working space as the run goes (`deflection`, `stops`: columns in a row).
#[derive(Debug)]
struct StrutSums {
    deflection: usize,
    stops: Vec<usize>,
    travel: Running,
    /// Most compressed and most extended deflection so far (from 0).
    lo: f64,
    hi: f64,
    touching: usize,
}

/// The ride metrics of a run taken as it goes, one output row at a time
/// ([`RideAccumulator::push`]): what is not weighted (tire loads, strut travel, contact
/// times, the peak and r.m.s. of channels asked for) is kept as running sums over the
/// window, and only the signals a weighting needs (each seat's acceleration, the body's
/// angular accelerations) are kept, one value a row. A row holds only the channels the
/// metrics read ([`RideAccumulator::columns`]: a solver's rows of those alone,
/// `jounce_solvers::simulate_states_of`); [`RideAccumulator::push_channels`] takes a
/// whole row. [`ride_metrics`] of a stored trace is this, fed its rows: one
/// implementation, so a study that never stores a trace gets the metrics bitwise.
#[derive(Debug)]
pub struct RideAccumulator<'a> {
    car: &'a CarModel,
    body: &'a Body,
    /// The body's first coordinate, and the model's coordinates.
    offset: usize,
    ndof: usize,
    skip: f64,
    /// The channels a row holds, `t` first.
    columns: Vec<usize>,
    /// A whole row's columns, gathered ([`RideAccumulator::push_channels`]).
    gathered: Vec<f64>,
    /// The body's accelerations' columns, per coordinate.
    qdd_columns: Vec<usize>,
    /// The body's accelerations of the row being taken.
    qdd_row: Vec<f64>,
    /// Rows taken, and the first counted (its time `≥ skip`).
    rows: usize,
    first: Option<usize>,
    /// Times of the first counted row and of the last row taken \[s\].
    t_from: f64,
    t_last: f64,
    /// The smallest and largest step between rows \[s\] (uniform grid check).
    gap: (f64, f64),
    seats: Vec<SeatSignals>,
    /// The body's angular accelerations (its coordinates 1.., pitch and roll) per row.
    rotations: Vec<Vec<f64>>,
    tires: Vec<TireSums>,
    struts: Vec<StrutSums>,
    /// The columns of the channels whose peak and r.m.s. over the window were asked for.
    channels: Vec<(usize, Running)>,
}

/// The peak and r.m.s. of one channel over the metrics' window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelStats {
    /// max |value|.
    pub peak: f64,
    /// r.m.s. value.
    pub rms: f64,
}

impl<'a> RideAccumulator<'a> {
    /// Metrics of a run of `car` at `seats` from `skip` \[s\] on, with the peak and
    /// r.m.s. of output `channels` (indices of the car's channels) over the same window;
    /// checks the seats as [`check_seats`].
    pub fn new(car: &'a CarModel, seats: &[Seat], skip: f64, channels: &[usize]) -> Result<Self, RideError> {
        check_seats(car, seats)?;
        let id = car.handles.body;
        let body = car.body(id);
        // Each channel read gets a column of the rows (once), `t` the first.
        let mut columns: Vec<usize> = vec![0];
        let mut col = |c: usize| match columns.iter().position(|&k| k == c) {
            Some(p) => p,
            None => {
                columns.push(c);
                columns.len() - 1
            }
        };
        let mut signals = Vec::with_capacity(seats.len());
        for s in seats {
            let mass = seat_mass(car, s)?.map(|b| col(body_channel(car, b, 0, 2)));
            signals.push(SeatSignals {
                seat: s.clone(),
                mass,
                floor_at: s.floor_point(car, id, body),
                whole: vec![],
                floor: vec![],
            });
        }
        let tires = car
            .handles
            .corners
            .iter()
            .map(|c| TireSums {
                load: col(element_channel(car, c.tire, ElementChannel::Load)),
                static_load: car.static_force(c.tire),
                dynamic: Running::default(),
                lifted: 0,
            })
            .collect();
        let struts = car
            .handles
            .corners
            .iter()
            .map(|c| StrutSums {
                deflection: col(element_channel(car, c.spring, ElementChannel::Deflection)),
                stops: c.stops().map(|id| col(element_channel(car, id, ElementChannel::Force))).collect(),
                travel: Running::default(),
                lo: 0.0,
                hi: 0.0,
                touching: 0,
            })
            .collect();
        let qdd_columns = (0..body.ndof()).map(|k| col(body_channel(car, id, k, 2))).collect();
        let channels = channels.iter().map(|&c| (col(c), Running::default())).collect();
        Ok(RideAccumulator {
            car,
            body,
            offset: car.body_offset(id),
            ndof: car.ndof(),
            skip,
            gathered: vec![0.0; columns.len()],
            columns,
            qdd_columns,
            qdd_row: vec![0.0; body.ndof()],
            rows: 0,
            first: None,
            t_from: f64::NAN,
            t_last: f64::NAN,
            gap: (f64::INFINITY, f64::NEG_INFINITY),
            seats: signals,
            rotations: vec![vec![]; body.ndof().saturating_sub(1)],
            tires,
            struts,
            channels,
        })
    }

    /// The channels (indices into the car's [`jounce_mbd::Model::channels`]) a row given
    /// to [`RideAccumulator::push`] holds, in order; `t` first.
    pub fn columns(&self) -> &[usize] {
        &self.columns
    }

    /// Takes one whole output row (every channel of the car) and its state.
    pub fn push_channels(&mut self, row: &[f64], x: &[f64]) {
        let mut g = std::mem::take(&mut self.gathered);
        for (v, &c) in g.iter_mut().zip(&self.columns) {
            *v = row[c];
        }
        self.push(&g, x);
        self.gathered = g;
    }

    /// Room for `rows` output rows in the signals kept (the run's rows, where known).
    pub fn reserve(&mut self, rows: usize) {
        for s in &mut self.seats {
            s.whole.reserve(rows);
            if s.mass.is_some() {
                s.floor.reserve(rows);
            }
        }
        self.rotations.iter_mut().for_each(|r| r.reserve(rows));
    }

    /// Takes one output row — the channels of [`RideAccumulator::columns`], in that
    /// order, times increasing — and the state it was evaluated at.
    pub fn push(&mut self, row: &[f64], x: &[f64]) {
        let t = row[0];
        if self.rows > 0 {
            let g = t - self.t_last;
            self.gap = (self.gap.0.min(g), self.gap.1.max(g));
        }
        self.t_last = t;
        if self.first.is_none() && t >= self.skip {
            self.first = Some(self.rows);
            self.t_from = t;
        }
        self.rows += 1;
        for (q, &c) in self.qdd_row.iter_mut().zip(&self.qdd_columns) {
            *q = row[c];
        }
        for (r, q) in self.rotations.iter_mut().zip(&self.qdd_row[1..]) {
            r.push(*q);
        }
        for s in &mut self.seats {
            let floor = seat_acceleration(self.body, self.offset, self.ndof, x, &self.qdd_row, s.floor_at);
            match s.mass {
                Some(c) => {
                    s.whole.push(row[c]);
                    s.floor.push(floor);
                }
                None => s.whole.push(floor),
            }
        }
        if self.first.is_none() {
            return;
        }
        for tire in &mut self.tires {
            let load = row[tire.load];
            tire.dynamic = tire.dynamic.push(load - tire.static_load);
            tire.lifted += usize::from(load <= 0.0);
        }
        for strut in &mut self.struts {
            let d = row[strut.deflection];
            strut.travel = strut.travel.push(d);
            // The deflection is positive extended: compression is its negative side.
            (strut.lo, strut.hi) = (strut.lo.min(d), strut.hi.max(d));
            strut.touching += usize::from(strut.stops.iter().any(|&f| row[f] != 0.0));
        }
        for (c, r) in &mut self.channels {
            *r = r.push(row[*c]);
        }
    }

    /// The counted samples' first row and their (uniform) interval \[s\], or why the
    /// rows taken cannot be measured.
    fn window(&self) -> Result<(usize, f64), RideError> {
        let skip = self.skip;
        let first = self.first.unwrap_or(self.rows);
        let count = self.rows - first;
        if count < 3 {
            return Err(RideError::Invalid(
                jounce_mbd::ParamError::new(
                    "skip",
                    skip,
                    format!(
                        "{count} output samples from t = {skip} s on: the run must be longer than the skipped start"
                    ),
                )
                .with_unit("s"),
            ));
        }
        let dt = (self.t_last - self.t_from) / (count - 1) as f64;
        // The whole run is weighted, so the whole run must be on the grid. `|g/dt − 1|`
        // falls and then rises with the step g (every operation rounds monotonically),
        // so its largest value over the steps is at the smallest or the largest step.
        let off = |g: f64| (g / dt - 1.0).abs() > 1e-6;
        if off(self.gap.0) || off(self.gap.1) {
            return Err(RideError::Invalid(jounce_mbd::ParamError::new(
                "every",
                "",
                "the output times are not evenly spaced (weightings need a uniform grid)",
            )));
        }
        // The window's samples cover count·dt seconds; MTVV's running r.m.s. needs one
        // whole integration time of them (a shorter window made MTVV the window's
        // r.m.s. without a word, and a 2-ms window gave "metrics" of two samples).
        if (count as f64 * dt) < MTVV_WINDOW * (1.0 - 1e-9) {
            return Err(RideError::Invalid(
                jounce_mbd::ParamError::new(
                    "skip",
                    skip,
                    format!(
                        "the metrics window from t = {skip} s to {} s holds {:.4} s of samples: MTVV is the largest \
                         {MTVV_WINDOW}-s running r.m.s. (ISO 2631-1 6.3.3), so the window needs at least \
                         {MTVV_WINDOW} s; run longer or skip less",
                        self.t_last,
                        count as f64 * dt
                    ),
                )
                .with_unit("s"),
            ));
        }
        Ok((first, dt))
    }

    /// `signal` (one value per sample of the whole run) through `weighting`, the samples
    /// counted. The filter runs from the run's start — the car at rest, where its state
    /// is zero as the filter's is — so its start-up transient is spent before the window;
    /// weighting the window alone started the filter from rest on a signal already
    /// moving (3 m/s² at 1 s on the reference car), and its 2-s transient biased MTVV by
    /// +4.5 % and the crest factor by −3.1 % on a 44-s window.
    fn weighted(weighting: &Weighting, signal: &[f64], first: usize, dt: f64) -> Vec<f64> {
        weighting.apply(signal, dt).split_off(first)
    }

    /// The metrics of the rows taken, and the peak and r.m.s. of the channels asked for
    /// (in their order).
    pub fn finish(self) -> Result<(RideMetrics, Vec<ChannelStats>), RideError> {
        self.finish_weighing(Weighs::ALL)
    }

    /// [`RideAccumulator::finish`], weighting only the signals `weighs` names: the
    /// metrics computed from the others are NaN (a SEAT value without its floor's
    /// signal: `Some(NaN)`), every other metric bitwise `finish`'s. What a study asks
    /// of a design: the weighted signals its outputs read (each metric's
    /// [`crate::Metric::weighs`]), a full-window FFT each saved for the rest.
    pub fn finish_weighing(self, weighs: Weighs) -> Result<(RideMetrics, Vec<ChannelStats>), RideError> {
        let (first, dt) = self.window()?;
        let rotations: Vec<RotationMetrics> = self
            .body
            .dof_names()
            .iter()
            .skip(1)
            .zip(&self.rotations)
            .map(|(d, qdd)| RotationMetrics {
                name: d.to_string(),
                we_rms: if weighs.rotations { rms(&Self::weighted(&Weighting::WE, qdd, first, dt)) } else { f64::NAN },
            })
            .collect();
        let mut seat_metrics = vec![];
        for s in &self.seats {
            let a = &s.whole[first..];
            if !weighs.seats {
                // Not weighted: what the Wk-weighted signal gives is NaN.
                let nan = f64::NAN;
                seat_metrics.push(SeatMetrics {
                    seat: s.seat.clone(),
                    wk_rms: nan,
                    unweighted_rms: rms(a),
                    vdv: nan,
                    mtvv: nan,
                    crest: nan,
                    evdv: nan,
                    vtv: nan,
                    seat_value: s.mass.map(|_| nan),
                });
                continue;
            }
            let w = Self::weighted(&Weighting::WK, &s.whole, first, dt);
            // The SEAT value: the seat's Wk r.m.s. over its floor's, both weighted over the run.
            let seat_value = s.mass.map(|_| match weighs.floors {
                true => rms(&w) / rms(&Self::weighted(&Weighting::WK, &s.floor, first, dt)),
                false => f64::NAN,
            });
            seat_metrics.push(SeatMetrics {
                seat: s.seat.clone(),
                wk_rms: rms(&w),
                unweighted_rms: rms(a),
                vdv: vdv(&w, dt),
                mtvv: mtvv(&w, dt, MTVV_WINDOW),
                crest: crest_factor(&w),
                evdv: 1.4 * rms(&w) * (w.len() as f64 * dt).powf(0.25),
                vtv: (rms(&w).powi(2)
                    + rotations
                        .iter()
                        .filter_map(|r| rotation_factor(&r.name).map(|k| (k * r.we_rms).powi(2)))
                        .sum::<f64>())
                .sqrt(),
                seat_value,
            });
        }
        let corners = &self.car.handles.corners;
        let tires = corners
            .iter()
            .zip(&self.tires)
            .map(|(c, t)| TireMetrics {
                name: c.name.clone(),
                static_load: t.static_load,
                tire_dynamic: t.dynamic.rms() / t.static_load,
                lift_off: t.lifted as f64 * dt,
            })
            .collect();
        let struts = corners
            .iter()
            .zip(&self.struts)
            .map(|(c, s)| StrutMetrics {
                name: c.name.clone(),
                strut_rms: s.travel.rms(),
                strut_peak: s.travel.peak(),
                strut_compression: 0.0 - s.lo, // not −0 when it never compresses
                strut_rebound: s.hi,
                stop_contact: s.touching as f64 * dt,
            })
            .collect();
        let count = self.rows - first;
        let channels = self.channels.iter().map(|(_, r)| ChannelStats { peak: r.peak(), rms: r.rms() }).collect();
        let metrics = RideMetrics {
            from: self.t_from,
            first,
            duration: (count - 1) as f64 * dt,
            dt,
            seats: seat_metrics,
            rotations,
            tires,
            struts,
        };
        Ok((metrics, channels))
    }

    /// Feeds every row of `trace` (a run of the car).
    fn take(mut self, trace: &Trace) -> Self {
        self.reserve(trace.rows.len());
        for (r, x) in trace.rows.iter().zip(&trace.states) {
            self.push_channels(r, x);
        }
        self
    }
}

/// The column of body `id`'s coordinate `dof`, derivative `order`: every body records
/// its coordinates, so a handle of the car always has one.
fn body_channel(car: &CarModel, id: BodyId, dof: usize, order: u8) -> usize {
    car.body_channel(id, dof, order).expect("every body records its coordinates")
}

/// The column of element `id`'s `what` (deflection and force: every element records them;
/// a tire its load).
fn element_channel(car: &CarModel, id: ElementId, what: ElementChannel) -> usize {
    car.element_channel(id, what).expect("every element records its deflection and force, a tire its load")
}

/// The seat mass of `seat`, for a seat on its cushion: the car's handle of that name,
/// an error if the car has none.
pub(crate) fn seat_mass(car: &CarModel, seat: &Seat) -> Result<Option<BodyId>, RideError> {
    if !seat.cushion {
        return Ok(None);
    }
    car.handles
        .seat(&seat.name)
        .map(|h| Some(h.seat))
        .ok_or_else(|| RideError::NoPart(format!("seat mass for seat `{}` (a `[[seat]]` of the config)", seat.name)))
}

/// Checks that the car's body can carry every seat (a point mass only at its origin, a
/// body that does not roll only on its centreline) and that a seat on its cushion has
/// its seat mass: what a command checks before it runs.
pub fn check_seats(car: &CarModel, seats: &[Seat]) -> Result<(), RideError> {
    let id = car.handles.body;
    let b = car.body(id);
    for s in seats {
        let (x, y) = s.floor_point(car, id, b);
        let bad = |reason: &str| RideError::Seat { seat: s.name.clone(), x: s.x, y: s.y, reason: reason.into() };
        if !(s.x.is_finite() && s.y.is_finite()) {
            return Err(bad("the position must be finite"));
        }
        if seat_mass(car, s).is_err() {
            return Err(bad(&format!("the car has no seat mass `{}` (a `[[seat]]` of the config)", s.name)));
        }
        match b {
            Body::PointMass { .. } if x != 0.0 || y != 0.0 => {
                return Err(bad("the quarter car's body is a point: a seat can only be at (0, 0)"))
            }
            Body::Planar { .. } if y != 0.0 => {
                return Err(bad("the bicycle does not roll: a seat off the centreline needs the full car"))
            }
            _ => {}
        }
    }
    Ok(())
}

/// The vertical acceleration \[m/s²\] of `seat` on the car's body at every output
/// sample from `skip` \[s\] on (evenly spaced), and the sample interval \[s\].
pub fn seat_signal(car: &CarModel, trace: &Trace, seat: &Seat, skip: f64) -> Result<(Vec<f64>, f64), RideError> {
    let acc = RideAccumulator::new(car, std::slice::from_ref(seat), skip, &[])?.take(trace);
    let (first, dt) = acc.window()?;
    let mut s = acc.seats.into_iter().next().expect("one seat");
    Ok((s.whole.split_off(first), dt))
}

/// The metrics of `trace` (a run of `car` on a uniform output grid) at `seats`, over the
/// samples from `skip` \[s\] on: a [`RideAccumulator`] fed the trace's rows.
pub fn ride_metrics(car: &CarModel, trace: &Trace, seats: &[Seat], skip: f64) -> Result<RideMetrics, RideError> {
    Ok(RideAccumulator::new(car, seats, skip, &[])?.take(trace).finish()?.0)
}
