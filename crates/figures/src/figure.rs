//! What each figure shows, as data: columns taken from the recorded channels (or
//! derived from them, saying how) and panels of series over those columns.

use std::f64::consts::PI;
use std::fmt::Write as _;

use jounce_mbd::{BodyId, ElementChannel, ElementId, Model, Quantity};
use jounce_solvers::balance::Balance;
use jounce_solvers::Trace;
use jounce_vehicles::{CarModel, CornerHandles};
use thiserror::Error;

/// The figure numbers, the seed paper's Figs. 3–11.
pub const NUMBERS: [u8; 9] = [3, 4, 5, 6, 7, 8, 9, 10, 11];

const DEG: f64 = 180.0 / PI;

/// Why a figure cannot be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FigureError {
    /// Not one of [`NUMBERS`].
    #[error("figure {number}: no such figure; the figures are 3–11, numbered as in the seed paper")]
    Unknown {
        /// The number asked for.
        number: i64,
    },
    /// The model lacks what the figure shows (e.g. pitch on a quarter car).
    #[error("figure {number} ({title}) does not apply to this model: {reason}")]
    NotApplicable {
        /// The figure.
        number: u8,
        /// Its title.
        title: &'static str,
        /// What is missing.
        reason: String,
    },
    /// The trace lacks a channel the model declares (a trace of another model).
    #[error("figure {number}: the trace has no channel `{channel}` (was it recorded from this model?)")]
    MissingChannel {
        /// The figure.
        number: u8,
        /// The channel.
        channel: String,
    },
    /// The trace has no rows.
    #[error("figure {number}: the trace is empty")]
    Empty {
        /// The figure.
        number: u8,
    },
    /// plotters failed to draw a log–log plot.
    #[error("drawing the plot failed: {message}")]
    Plot {
        /// plotters' message.
        message: String,
    },
    /// plotters failed to draw.
    #[error("drawing figure {number} failed: {message}")]
    Render {
        /// The figure.
        number: u8,
        /// plotters' message.
        message: String,
    },
}

/// Where a column's values come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// A recorded channel times `scale` (unit conversion only).
    Channel {
        /// Channel name.
        name: String,
        /// Factor on the channel's SI value.
        scale: f64,
    },
    /// Computed from several channels; the text says how.
    Derived(String),
}

/// One column of a figure's data, one value per trace row.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name without unit, e.g. `body.z`.
    pub name: String,
    /// Unit of the values, e.g. `mm`.
    pub unit: &'static str,
    /// The values.
    pub values: Vec<f64>,
    /// Where they come from.
    pub source: Source,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A line through the points in time order.
    Line,
    /// A wide pale line, for a series another one is expected to cover exactly
    /// (m·z̈ under ΣF − m·g): both stay visible.
    Under,
    /// Dots (the damping law's simulated points).
    Points,
}

/// A series: columns `x` and `y` (indices into [`Figure::columns`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// x column.
    pub x: usize,
    /// y column.
    pub y: usize,
    /// Line or dots.
    pub style: Style,
}

/// A curve that is not recorded data (the configured damping law, sampled).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// (x, y) samples in panel units.
    pub points: Vec<(f64, f64)>,
}

/// One plot of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Recorded series.
    pub series: Vec<Series>,
    /// Curves drawn under the series.
    pub curves: Vec<Curve>,
}

/// A figure: its data and its panels, laid out row-major on a grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// The seed paper's figure number.
    pub number: u8,
    /// Short name for file names, e.g. `displacements`.
    pub slug: &'static str,
    /// Title.
    pub title: String,
    /// Data; `columns[0]` is time \[s\].
    pub columns: Vec<Column>,
    /// Panels, row-major on `grid`.
    pub panels: Vec<Panel>,
    /// (rows, columns) of panels.
    pub grid: (usize, usize),
    /// The line under the title that says what was run: the case, the road, the solver
    /// ([`Figure::with_caption`]; empty until a caller that knows the case sets it).
    pub caption: String,
}

/// Height of the title strip (title and caption) \[px\].
pub(crate) const TITLE_H: u32 = 64;
/// Height of one panel \[px\] when there are several rows, and of a lone row.
pub(crate) const PANEL_H: u32 = 340;
const LONE_ROW_H: u32 = 480;

impl Figure {
    /// The image size \[px\]: 1100 wide for one panel column, 1500 for two; 340 per
    /// panel row (480 for a lone row) plus the title strip.
    pub fn size(&self) -> (u32, u32) {
        let w = if self.grid.1 == 1 { 1100 } else { 1500 };
        let rows = self.grid.0 as u32;
        (w, TITLE_H + if rows == 1 { LONE_ROW_H } else { PANEL_H * rows })
    }

    /// The figure with its caption: what was run (`bicycle, reference preset, road: sine
    /// 30 mm at 3 Hz, 60 km/h, RK4 at 1 ms`).
    pub fn with_caption(mut self, caption: impl Into<String>) -> Self {
        self.caption = caption.into();
        self
    }

    /// File stem, e.g. `fig03_displacements`.
    pub fn stem(&self) -> String {
        format!("fig{:02}_{}", self.number, self.slug)
    }

    /// The data behind the figure as CSV: one column per [`Column`], headed
    /// `name [unit]`, one row per trace row, values at full precision.
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let head: Vec<String> = self.columns.iter().map(|c| format!("{} [{}]", c.name, c.unit)).collect();
        s.push_str(&head.join(","));
        s.push('\n');
        for r in 0..self.columns[0].values.len() {
            for (i, c) in self.columns.iter().enumerate() {
                if i > 0 {
                    s.push(',');
                }
                let _ = write!(s, "{:e}", c.values[r]);
            }
            s.push('\n');
        }
        s
    }
}

/// A corner of the car, by its handles: `front`, `rear`, or `front_left` … `rear_right`.
#[derive(Clone, Debug)]
struct Corner<'a> {
    name: String,
    axle: String,
    side: String,
    handles: &'a CornerHandles,
}

fn corners(car: &CarModel) -> Vec<Corner<'_>> {
    car.handles
        .corners
        .iter()
        .map(|h| {
            let c = h.name.as_str();
            let (axle, side) = c.split_once('_').unwrap_or((c, ""));
            Corner { name: c.to_string(), axle: axle.to_string(), side: side.to_string(), handles: h }
        })
        .collect()
}

/// The name of element `id`'s `what` channel (every element records its deflection,
/// rate and force).
fn element_channel(model: &Model, id: ElementId, what: ElementChannel) -> String {
    let i = model.element_channel(id, what).expect("every element records its deflection, rate and force");
    model.channels()[i].name.clone()
}

/// The name of body `id`'s coordinate `dof`, derivative `order`, if the body has it.
fn body_channel(model: &Model, id: BodyId, dof: usize, order: u8) -> Option<String> {
    model.body_channel(id, dof, order).map(|i| model.channels()[i].name.clone())
}

/// The name of the road height channel under corner `c`.
fn road_channel(model: &Model, c: &CornerHandles) -> String {
    let i = model
        .channel_of(Quantity::Road { contact: c.contact.index(), order: 0 })
        .expect("every contact records its road");
    model.channels()[i].name.clone()
}

fn distinct(v: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = vec![];
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn side_title(side: &str) -> String {
    if side.is_empty() {
        String::new()
    } else {
        format!(" — {side} side")
    }
}

/// Collects columns (each channel once) while the panels are assembled.
struct Builder<'a> {
    number: u8,
    trace: &'a Trace,
    columns: Vec<Column>,
}

impl<'a> Builder<'a> {
    fn new(number: u8, trace: &'a Trace) -> Self {
        let t = trace.rows.iter().map(|r| r[0]).collect();
        let time =
            Column { name: "t".into(), unit: "s", values: t, source: Source::Channel { name: "t".into(), scale: 1.0 } };
        Builder { number, trace, columns: vec![time] }
    }

    fn has(&self, channel: &str) -> bool {
        self.trace.names.iter().any(|n| n == channel)
    }

    /// The column of `channel` × `scale`, added on first use.
    fn channel(&mut self, channel: &str, scale: f64, unit: &'static str) -> Result<usize, FigureError> {
        if let Some(i) = self.columns.iter().position(|c| c.name == channel && c.unit == unit) {
            return Ok(i);
        }
        let j = self
            .trace
            .names
            .iter()
            .position(|n| n == channel)
            .ok_or_else(|| FigureError::MissingChannel { number: self.number, channel: channel.to_string() })?;
        let values = self.trace.rows.iter().map(|r| r[j] * scale).collect();
        self.columns.push(Column {
            name: channel.to_string(),
            unit,
            values,
            source: Source::Channel { name: channel.to_string(), scale },
        });
        Ok(self.columns.len() - 1)
    }

    fn derived(&mut self, name: String, unit: &'static str, values: Vec<f64>, how: String) -> usize {
        self.columns.push(Column { name, unit, values, source: Source::Derived(how) });
        self.columns.len() - 1
    }

    /// A time-series panel of `(label, channel)` pairs.
    fn time_panel(
        &mut self,
        title: String,
        y_label: &str,
        unit: &'static str,
        scale: f64,
        items: &[(String, String)],
    ) -> Result<Panel, FigureError> {
        let mut series = vec![];
        for (label, ch) in items {
            let y = self.channel(ch, scale, unit)?;
            series.push(Series { label: label.clone(), x: 0, y, style: Style::Line });
        }
        Ok(Panel {
            title,
            x_label: "time t [s]".into(),
            y_label: format!("{y_label} [{unit}]"),
            series,
            curves: vec![],
        })
    }

    fn finish(self, slug: &'static str, title: String, panels: Vec<Panel>, cols: usize) -> Figure {
        let cols = cols.clamp(1, panels.len().max(1));
        let rows = panels.len().div_ceil(cols);
        Figure {
            number: self.number,
            slug,
            title,
            columns: self.columns,
            panels,
            grid: (rows, cols),
            caption: String::new(),
        }
    }
}

/// Titles of the figures, as in the seed paper.
fn title_of(number: u8) -> &'static str {
    match number {
        3 => "vertical displacements",
        4 => "vertical accelerations",
        5 => "pitch angle",
        6 => "pitch rate",
        7 => "front vertical forces and force balance",
        8 => "rear vertical forces and force balance",
        9 => "suspension and tire deflections",
        10 => "damper rates",
        _ => "damping law",
    }
}

/// Whether figure `number` can be drawn for `model` — decided from the model alone, so
/// a command can refuse before it simulates. Returns the number as a [`NUMBERS`] entry.
pub fn applies(car: &CarModel, number: i64) -> Result<u8, FigureError> {
    let n = u8::try_from(number).ok().filter(|n| NUMBERS.contains(n)).ok_or(FigureError::Unknown { number })?;
    let na = |reason: &str| Err(FigureError::NotApplicable { number: n, title: title_of(n), reason: reason.into() });
    let cs = corners(car);
    if cs.is_empty() {
        return na("it has no corners, so no wheels to show");
    }
    match n {
        5 | 6 if car.body(car.handles.body).ndof() < 2 => na("the body has no pitch coordinate (a quarter car)"),
        7 if !cs.iter().any(|c| c.axle == "front") => na("the model has no front wheel"),
        8 if !cs.iter().any(|c| c.axle == "rear") => na("the model has no rear wheel"),
        _ => Ok(n),
    }
}

/// Builds figure `number` (3–11) of `trace`, recorded from `model`.
///
/// - 3 body CG, wheel and road heights \[mm\]; 4 body and wheel accelerations [mm/s²];
/// - 5 pitch angle [°] and 6 pitch rate [°/s] (with roll panels where the body rolls);
/// - 7 / 8 the vertical forces on each front / rear wheel \[kN\] (every element acting
///   on it that is not zero over the run, as changes from static), the wheel's force
///   balance `m·z̈` against `ΣF − m·g` \[kN\], and their difference \[N\];
/// - 9 suspension (spring) and tire deflections \[mm\], extension positive, per corner;
/// - 10 damper extension rates [mm/s];
/// - 11 each damper's simulated (rate, force) points on its configured law.
///
/// One panel per side (full car: left, right) or per corner where the paper's figure
/// shows one; the quarter car has no pitch (Figs. 5–6) and one axle (7 or 8).
pub fn figure(car: &CarModel, trace: &Trace, number: i64) -> Result<Figure, FigureError> {
    let n = applies(car, number)?;
    let model = &car.model;
    let body = car.handles.body;
    if trace.rows.is_empty() {
        return Err(FigureError::Empty { number: n });
    }
    let title = title_of(n);
    let cs = corners(car);
    let sides = distinct(cs.iter().map(|c| c.side.clone()));
    let axles = distinct(cs.iter().map(|c| c.axle.clone()));
    let at = |axle: &str, side: &str| cs.iter().find(|c| c.axle == axle && c.side == side);
    let mut b = Builder::new(n, trace);
    let fig_title = format!("Fig. {n} — {title}");
    match n {
        3 | 4 => {
            let (order, what, unit, label) = if n == 3 {
                (0, "height", "m", "vertical displacement")
            } else {
                (2, "acceleration", "m/s²", "vertical acceleration")
            };
            let z = |id| body_channel(model, id, 0, order).expect("every body has its z");
            // The body in a panel of its own above the wheels: on a rough road the wheels
            // move ten times as much and would hide it on a common axis. Every trace is
            // named by its channel, as `jounce channels` lists it.
            let named = |ch: String| (ch.clone(), ch);
            let mut panels = vec![];
            for _ in &sides {
                let t = format!("body CG {what}{}", if sides.len() > 1 { " (the same above each side)" } else { "" });
                panels.push(b.time_panel(t, label, unit, 1.0, &[named(z(body))])?);
            }
            for s in &sides {
                let mut items = vec![];
                for a in &axles {
                    if let Some(c) = at(a, s) {
                        items.push(named(z(c.handles.wheel)));
                    }
                }
                if n == 3 {
                    for a in &axles {
                        if let Some(c) = at(a, s) {
                            items.push(named(road_channel(model, c.handles)));
                        }
                    }
                }
                let t = format!("wheels{}{}", if n == 3 { " and road" } else { "" }, side_title(s));
                panels.push(b.time_panel(t, label, unit, 1.0, &items)?);
            }
            Ok(b.finish(if n == 3 { "displacements" } else { "accelerations" }, fig_title, panels, sides.len()))
        }
        5 | 6 => {
            let (order, unit, label) = if n == 5 { (0, "°", "angle") } else { (1, "°/s", "rate") };
            let mut panels = vec![];
            for (dof, coord, sense) in [(1, "pitch", "nose up +"), (2, "roll", "left side up +")] {
                let Some(ch) = body_channel(model, body, dof, order) else { continue };
                if b.has(&ch) {
                    let t = format!("body {coord} {label} ({sense})");
                    panels.push(b.time_panel(
                        t,
                        &format!("{coord} {label}"),
                        unit,
                        DEG,
                        &[(format!("{coord} {label}"), ch)],
                    )?);
                }
            }
            let cols = panels.len();
            Ok(b.finish(if n == 5 { "pitch_angle" } else { "pitch_rate" }, fig_title, panels, cols))
        }
        7 | 8 => {
            let axle = if n == 7 { "front" } else { "rear" };
            let on_axle: Vec<&Corner> = cs.iter().filter(|c| c.axle == axle).collect();
            let balance = Balance::of(model, trace);
            let (mut forces, mut sums, mut diffs) = (vec![], vec![], vec![]);
            for c in &on_axle {
                let wheel = model.body_name(c.handles.wheel).to_string();
                let o = model.body_offset(c.handles.wheel);
                // Every element acting on the wheel's vertical coordinate at static equilibrium.
                let mut ws = model.workspace();
                model.evaluate(&mut ws, 0.0, &model.static_state());
                let mut dir = vec![0.0; model.ndof()];
                let mut items = vec![];
                for (id, name) in model.element_names() {
                    model.element_direction(&ws, id, &mut dir);
                    let ch = element_channel(model, id, ElementChannel::Force);
                    let j = b.trace.names.iter().position(|x| *x == ch);
                    let acts = j.is_some_and(|j| trace.rows.iter().any(|r| r[j] != 0.0));
                    if dir[o] != 0.0 && acts {
                        items.push((name.to_string(), ch));
                    }
                }
                let t = format!("forces on wheel {} (change from static; + pushes apart)", c.name);
                forces.push(b.time_panel(t, "force", "N", 1.0, &items)?);
                let m_zdd: Vec<f64> = balance.inertial.iter().map(|r| r[o]).collect();
                let sum: Vec<f64> = balance.applied.iter().map(|r| r[o] - balance.weight[o]).collect();
                let diff: Vec<f64> = balance
                    .inertial
                    .iter()
                    .zip(&balance.applied)
                    .map(|(i, a)| i[o] + balance.weight[o] - a[o])
                    .collect();
                let how = "from the recorded channels: the wheel's mass times its recorded acceleration";
                let xi = b.derived(format!("{wheel}.m_zddot"), "N", m_zdd, how.into());
                let how = "sum of the recorded total element forces along the wheel's vertical, minus its weight";
                let yi = b.derived(format!("{wheel}.sum_forces"), "N", sum, how.into());
                let how = "m·z̈ − (ΣF − m·g), the force-balance residual";
                let di = b.derived(format!("{wheel}.balance_difference"), "N", diff, how.into());
                sums.push(Panel {
                    title: format!("force balance of wheel {}", c.name),
                    x_label: "time t [s]".into(),
                    y_label: "force [N]".into(),
                    series: vec![
                        Series { label: "m·z̈".into(), x: 0, y: xi, style: Style::Under },
                        Series { label: "ΣF − m·g".into(), x: 0, y: yi, style: Style::Line },
                    ],
                    curves: vec![],
                });
                diffs.push(Panel {
                    title: format!("force-balance difference of wheel {}", c.name),
                    x_label: "time t [s]".into(),
                    y_label: "m·z̈ − (ΣF − m·g) [N]".into(),
                    series: vec![Series { label: "difference".into(), x: 0, y: di, style: Style::Line }],
                    curves: vec![],
                });
            }
            let cols = on_axle.len();
            let panels = forces.into_iter().chain(sums).chain(diffs).collect();
            Ok(b.finish(if n == 7 { "front_forces" } else { "rear_forces" }, fig_title, panels, cols))
        }
        9 => {
            let mut panels = vec![];
            for c in &cs {
                let items = [
                    (
                        "suspension (spring)".to_string(),
                        element_channel(model, c.handles.spring, ElementChannel::Deflection),
                    ),
                    ("tire".to_string(), element_channel(model, c.handles.tire, ElementChannel::Deflection)),
                ];
                let t = format!("corner {}: deflection from static (+ extended, − jounce)", c.name);
                panels.push(b.time_panel(t, "deflection", "m", 1.0, &items)?);
            }
            Ok(b.finish("deflections", fig_title, panels, sides.len()))
        }
        10 => {
            let mut panels = vec![];
            for s in &sides {
                let items: Vec<(String, String)> = axles
                    .iter()
                    .filter_map(|a| at(a, s))
                    .map(|c| {
                        (format!("damper {}", c.name), element_channel(model, c.handles.damper, ElementChannel::Rate))
                    })
                    .collect();
                let t = format!("damper extension rates (+ rebound, − compression){}", side_title(s));
                panels.push(b.time_panel(t, "rate", "m/s", 1.0, &items)?);
            }
            Ok(b.finish("damper_rates", fig_title, panels, sides.len()))
        }
        _ => {
            let mut panels = vec![];
            for c in &cs {
                let id = c.handles.damper;
                let name = model.element_name(id).to_string();
                let vi = b.channel(&element_channel(model, id, ElementChannel::Rate), 1.0, "m/s")?;
                let fi = b.channel(&element_channel(model, id, ElementChannel::Force), 1.0, "N")?;
                let di = b.channel(&element_channel(model, id, ElementChannel::Deflection), 1.0, "m")?;
                let (e0, f0) = (model.static_extension(id), model.static_force(id));
                let at_points: Vec<f64> = b.columns[vi]
                    .values
                    .iter()
                    .zip(&b.columns[di].values)
                    .map(|(v, d)| model.law_eval(id, e0 + d, *v).force - f0)
                    .collect();
                let how =
                    format!("the configured law of {name} at each recorded (extension, rate), change from static");
                b.derived(format!("{name}.law_force"), "N", at_points, how);
                // The damper-dyno view: one damper (the bicycle's element is an axle's two:
                // its scale), force positive in rebound, resisting extension — the opposite
                // sign of the channel's (+ pushes the anchors apart).
                let per = model.elements()[id.index()].options.scale;
                let dyno: Vec<f64> = b.columns[fi].values.iter().map(|f| -f / per).collect();
                let how = format!(
                    "−{name}.force / {per} (its scale): one damper's force, + in rebound (the damper-dyno convention)"
                );
                let yi = b.derived(format!("{name}.dyno_force"), "N", dyno, how);
                let (lo, hi) = b.columns[vi].values.iter().fold((0.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
                let pad = 0.1 * (hi - lo).max(1e-3);
                let (lo, hi) = (lo - pad, hi + pad);
                let curve = (0..=200)
                    .map(|k| lo + (hi - lo) * k as f64 / 200.0)
                    .map(|v| (v, -(model.law_eval(id, e0, v).force - f0) / per))
                    .collect();
                let one = if per == 1.0 { String::new() } else { format!(", one of the axle's {per}") };
                panels.push(Panel {
                    title: format!("{name}{one}: force against rate (damper-dyno convention)"),
                    x_label: "extension rate [m/s] (+ rebound, − compression)".into(),
                    y_label: "damper force [N] (+ in rebound)".into(),
                    series: vec![Series { label: "simulated points".into(), x: vi, y: yi, style: Style::Points }],
                    curves: vec![Curve { label: "configured law (at static extension)".into(), points: curve }],
                });
            }
            Ok(b.finish("damping_law", fig_title, panels, sides.len()))
        }
    }
}
