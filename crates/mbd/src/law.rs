//! Force laws: small values that map an element's extension and rate to a force.
//!
//! Sign convention (`docs/conventions.md`): the *extension* `e` \[m\] of an element
//! grows when its anchors move apart, the *rate* `v = ė` [m/s] is positive when
//! extending, and the *force* `f` \[N\] is positive when the element pushes its
//! anchors apart (a loaded spring or tire, a damper resisting compression).
//! A linear spring is `f = −k·e`, the paper's quadratic damper is
//! `f = −c·v·|v|`, and a tire's normal load is `f ≥ 0`.
//!
//! Every law also gives its stored potential energy `V(e)` and its dissipated
//! power `D(e, v) ≥ 0`, so that for every element
//! `−f·v = dV/dt + D` (the work the bodies do on the element is stored or
//! dissipated). That identity is what the energy audit builds on.

use std::fmt;

use crate::error::{non_negative, positive, ParamError};
use crate::pchip::Pchip;

/// A law's force and its partial derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawEval {
    /// Push force \[N\].
    pub force: f64,
    /// ∂f/∂e [N/m].
    pub d_extension: f64,
    /// ∂f/∂v [N·s/m].
    pub d_rate: f64,
}

/// A force law. Implement it to add a law of your own (see `docs/extending.md`).
///
/// Implementations must not allocate and must return finite values for finite
/// input: they run inside the right-hand side.
pub trait ForceLaw: Send + Sync + fmt::Debug {
    /// Force and derivatives at extension `e` \[m\] and rate `v` [m/s].
    fn eval(&self, e: f64, v: f64) -> LawEval;
    /// The force alone \[N\]: `eval(e, v).force`, bit for bit (what the right-hand
    /// side needs; a law may give it without its derivatives).
    #[inline]
    fn force(&self, e: f64, v: f64) -> f64 {
        self.eval(e, v).force
    }
    /// Stored potential energy `V(e)` \[J\]; zero for a pure damper.
    fn potential(&self, e: f64) -> f64;
    /// Dissipated power `D(e, v)` \[W\], such that `−f·v = V'(e)·v + D`.
    fn dissipation(&self, e: f64, v: f64) -> f64;
    /// Number of switching functions: kinks of the law (a stop engaging, a tire
    /// touching or leaving the road) that solvers may locate as state events.
    fn n_switches(&self) -> usize {
        0
    }
    /// The switching functions at `(e, v)` into `out` (length `n_switches()`): each
    /// changes sign where the law switches branch.
    fn switches(&self, _e: f64, _v: f64, _out: &mut [f64]) {}
}

/// `f = −k·e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSpring {
    /// Stiffness [N/m].
    pub stiffness: f64,
}

impl LinearSpring {
    /// A linear spring of stiffness `k` [N/m] (`k ≥ 0`; zero is allowed, e.g. no anti-roll bar).
    pub fn new(k: f64) -> Result<Self, ParamError> {
        Ok(LinearSpring { stiffness: non_negative("stiffness", k, "N/m")? })
    }
}

impl ForceLaw for LinearSpring {
    #[inline]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        LawEval { force: self.force(e, v), d_extension: -self.stiffness, d_rate: 0.0 }
    }
    #[inline]
    fn force(&self, e: f64, _v: f64) -> f64 {
        -self.stiffness * e
    }
    fn potential(&self, e: f64) -> f64 {
        0.5 * self.stiffness * e * e
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// A nonlinear spring from a force–extension table (monotone cubic interpolation).
#[derive(Clone, Debug, PartialEq)]
pub struct TableSpring {
    table: Pchip,
}

impl TableSpring {
    /// `extension` \[m\] strictly increasing, `force` \[N\] push force, non-increasing
    /// (the spring pushes harder the more it is compressed).
    pub fn new(extension: Vec<f64>, force: Vec<f64>) -> Result<Self, ParamError> {
        let table = Pchip::new(extension, force, ("extension", "force"))?;
        if !table.is_non_increasing() {
            return Err(ParamError::new(
                "force",
                format!("{:?}", table.y()),
                "must not increase with extension (a spring with negative stiffness is unstable)",
            ));
        }
        Ok(TableSpring { table })
    }
}

impl ForceLaw for TableSpring {
    #[inline]
    fn eval(&self, e: f64, _v: f64) -> LawEval {
        let (f, df) = self.table.eval(e);
        LawEval { force: f, d_extension: df, d_rate: 0.0 }
    }
    fn potential(&self, e: f64) -> f64 {
        // V(e) = −∫₀ᵉ f de.
        -(self.table.integral(e) - self.table.integral(0.0))
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// Damper laws: force from rate only. In a config, `law = "linear" | "quadratic"` (a
/// stroke-dependent or semi-active damper's).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DamperShape {
    /// `f = −c·v`.
    Linear,
    /// `f = −c·v·|v|` (the paper's law).
    Quadratic,
}

impl DamperShape {
    /// The unit of its coefficient, as every unit of jounce is spelled (ASCII, the
    /// channels' `m/s^2`): `N*s/m` or `N*s^2/m^2`.
    pub fn unit(self) -> &'static str {
        match self {
            DamperShape::Linear => "N*s/m",
            DamperShape::Quadratic => "N*s^2/m^2",
        }
    }
}

/// A damper with separate compression (`v < 0`) and rebound (`v > 0`) coefficients;
/// symmetric when both are equal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damper {
    /// Linear [N·s/m] or quadratic [N·s²/m²] law.
    pub shape: DamperShape,
    /// Coefficient in compression.
    pub compression: f64,
    /// Coefficient in rebound.
    pub rebound: f64,
}

impl Damper {
    /// A symmetric damper.
    pub fn new(shape: DamperShape, c: f64) -> Result<Self, ParamError> {
        Self::asymmetric(shape, c, c)
    }

    /// An asymmetric damper.
    pub fn asymmetric(shape: DamperShape, compression: f64, rebound: f64) -> Result<Self, ParamError> {
        let unit = shape.unit();
        Ok(Damper {
            shape,
            compression: non_negative("compression", compression, unit)?,
            rebound: non_negative("rebound", rebound, unit)?,
        })
    }
}

impl Damper {
    /// The coefficient of the stroke's direction: compression for `v < 0`.
    #[inline]
    fn coefficient(&self, v: f64) -> f64 {
        if v < 0.0 {
            self.compression
        } else {
            self.rebound
        }
    }
}

impl ForceLaw for Damper {
    #[inline]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        let c = self.coefficient(v);
        let d_rate = match self.shape {
            DamperShape::Linear => -c,
            DamperShape::Quadratic => -2.0 * c * v.abs(),
        };
        LawEval { force: self.force(e, v), d_extension: 0.0, d_rate }
    }
    #[inline]
    fn force(&self, _e: f64, v: f64) -> f64 {
        let c = self.coefficient(v);
        match self.shape {
            DamperShape::Linear => -c * v,
            DamperShape::Quadratic => -c * v * v.abs(),
        }
    }
    fn potential(&self, _e: f64) -> f64 {
        0.0
    }
    fn dissipation(&self, e: f64, v: f64) -> f64 {
        -self.eval(e, v).force * v
    }
}

/// A damper from a force–rate table (monotone cubic interpolation).
#[derive(Clone, Debug, PartialEq)]
pub struct TableDamper {
    table: Pchip,
}

impl TableDamper {
    /// `rate` [m/s] strictly increasing and containing 0, `force` \[N\] push force,
    /// non-increasing and 0 at rate 0, so the damper only dissipates.
    pub fn new(rate: Vec<f64>, force: Vec<f64>) -> Result<Self, ParamError> {
        let table = Pchip::new(rate, force, ("rate", "force"))?;
        if !table.is_non_increasing() {
            return Err(ParamError::new(
                "force",
                format!("{:?}", table.y()),
                "must not increase with rate (push force: negative in rebound, positive in compression)",
            ));
        }
        match table.x().iter().position(|&v| v == 0.0) {
            Some(i) if table.y()[i] == 0.0 => {}
            _ => {
                return Err(ParamError::new(
                    "rate",
                    format!("{:?}", table.x()),
                    "must contain 0 with force 0 (a damper at rest exerts no force)",
                ))
            }
        }
        Ok(TableDamper { table })
    }
}

impl ForceLaw for TableDamper {
    #[inline]
    fn eval(&self, _e: f64, v: f64) -> LawEval {
        let (f, df) = self.table.eval(v);
        LawEval { force: f, d_extension: 0.0, d_rate: df }
    }
    fn potential(&self, _e: f64) -> f64 {
        0.0
    }
    fn dissipation(&self, e: f64, v: f64) -> f64 {
        -self.eval(e, v).force * v
    }
}

/// How a [`PositionDamper`]'s coefficient depends on the stroke.
#[derive(Clone, Debug, PartialEq)]
pub enum Schedule {
    /// Constant between hole edges, stepping at each (Niculescu's self-adjustable damper:
    /// the piston covering a hole changes the orifice area). `edges` \[m\] strictly
    /// increasing; zone `k` lies between `edges[k-1]` and `edges[k]`, zone 0 below the
    /// first edge, and a stroke exactly at an edge is in the zone above it.
    ///
    /// With a `width` > 0 each step is spread over `[edge − width/2, edge + width/2]`
    /// (the bypass area growing as the piston crosses a hole of that diameter) by the
    /// C∞ blend [`smooth_step`]: the force is then smooth in the stroke, so fixed-step
    /// RK4 keeps its fourth order, and there are no events. Widths no larger than the
    /// spacing of the edges (checked), so that at most one transition is under way at a
    /// stroke and the coefficient stays between two zones' values.
    Steps {
        /// Hole edges \[m\].
        edges: Vec<f64>,
        /// Width of each transition \[m\]: 0 for ideal steps.
        width: f64,
    },
    /// A smooth table `c(stroke)` (monotone cubic through the points), held at its end
    /// values beyond the first and last stroke.
    Table {
        /// The compression and rebound coefficients' interpolants over the strokes.
        tables: Box<(Pchip, Pchip)>,
    },
}

/// A damper whose coefficient depends on the stroke `e` (the extension from the
/// design position) as well as the sign of the rate: `f = −c(e)·v` or `−c(e)·v·|v|`,
/// `c ≥ 0` everywhere, so it only dissipates (`D = −f·v ≥ 0`, no potential).
///
/// Stepped, the force jumps where a hole edge is crossed: each edge is a switching
/// function (`e − edge`) for the event-locating solvers, never smoothed over.
#[derive(Clone, Debug, PartialEq)]
pub struct PositionDamper {
    /// Linear [N·s/m] or quadratic [N·s²/m²] in rate.
    pub shape: DamperShape,
    /// The stroke dependence.
    pub schedule: Schedule,
    /// Coefficient per zone (steps) or per stroke point (table), in compression.
    pub compression: Vec<f64>,
    /// The same, in rebound.
    pub rebound: Vec<f64>,
}

impl PositionDamper {
    fn check(what: &str, c: &[f64], n: usize, unit: &'static str, reason: &str) -> Result<(), ParamError> {
        if c.len() != n {
            return Err(ParamError::new(what, format!("{c:?}"), format!("needs {n} coefficients, {reason}")));
        }
        for &x in c {
            non_negative(what, x, unit)?;
        }
        Ok(())
    }

    /// Stepped at the hole `edges` \[m\] (strictly increasing, finite), with one
    /// coefficient per zone (`edges.len() + 1`, lowest stroke first) in compression and
    /// in rebound.
    pub fn stepped(
        shape: DamperShape,
        edges: Vec<f64>,
        compression: Vec<f64>,
        rebound: Vec<f64>,
    ) -> Result<Self, ParamError> {
        if edges.is_empty() {
            return Err(ParamError::new("holes", "[]", "a stepped damper needs at least one hole edge"));
        }
        if edges.iter().any(|e| !e.is_finite()) || edges.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ParamError::new("holes", format!("{edges:?}"), "must be finite and strictly increasing [m]"));
        }
        let (n, unit) = (edges.len() + 1, shape.unit());
        Self::check("c", &compression, n, unit, "one per zone between and beyond the holes")?;
        Self::check("rebound", &rebound, n, unit, "one per zone between and beyond the holes")?;
        Ok(PositionDamper { shape, schedule: Schedule::Steps { edges, width: 0.0 }, compression, rebound })
    }

    /// The same damper with each step spread over `width` \[m\] (≥ 0, at most the
    /// smallest spacing of its edges): see [`Schedule::Steps`]. A table keeps its shape.
    pub fn with_hole_width(mut self, width: f64) -> Result<Self, ParamError> {
        non_negative("hole_width", width, "m")?;
        if let Schedule::Steps { edges, width: w } = &mut self.schedule {
            if let Some(gap) = edges.windows(2).map(|p| p[1] - p[0]).min_by(f64::total_cmp) {
                // Within round-off of the spacing (0.009 − 0.002 = 0.006999…) the windows
                // overlap by ~1e-18 m, where the next blend is exp(−1e18): exactly 0.
                if width > gap * (1.0 + 1e-9) {
                    return Err(ParamError::new(
                        "hole_width",
                        width,
                        format!("wider than the closest two hole edges are apart ({gap} m): transitions would overlap"),
                    ));
                }
            }
            *w = width;
        }
        Ok(self)
    }

    /// A smooth table: coefficients at `stroke` points \[m\] (strictly increasing, at
    /// least two), in compression and in rebound.
    pub fn table(
        shape: DamperShape,
        stroke: Vec<f64>,
        compression: Vec<f64>,
        rebound: Vec<f64>,
    ) -> Result<Self, ParamError> {
        let (n, unit) = (stroke.len(), shape.unit());
        Self::check("c", &compression, n, unit, "one per stroke point")?;
        Self::check("rebound", &rebound, n, unit, "one per stroke point")?;
        let c = Pchip::new(stroke.clone(), compression.clone(), ("stroke", "c"))?;
        let r = Pchip::new(stroke, rebound.clone(), ("stroke", "rebound"))?;
        Ok(PositionDamper { shape, schedule: Schedule::Table { tables: Box::new((c, r)) }, compression, rebound })
    }

    /// The coefficient at stroke `e` for rate `v` (by its sign), and its slope dc/de.
    #[inline]
    pub fn coefficient(&self, e: f64, v: f64) -> (f64, f64) {
        let rebound = v >= 0.0;
        match &self.schedule {
            Schedule::Steps { edges, width } => {
                let c = if rebound { &self.rebound } else { &self.compression };
                if *width == 0.0 {
                    let k = edges.partition_point(|&x| x <= e);
                    return (c[k], 0.0);
                }
                // Zone k below the first transition that has not been passed, and the
                // share of the way through it (windows do not overlap: checked).
                let k = edges.partition_point(|&x| x + 0.5 * width <= e);
                match edges.get(k) {
                    Some(&edge) if e > edge - 0.5 * width => {
                        let (s, ds) = smooth_step((e - edge) / width + 0.5);
                        let dc = c[k + 1] - c[k];
                        (c[k] + dc * s, dc * ds / width)
                    }
                    _ => (c[k], 0.0),
                }
            }
            Schedule::Table { tables } => {
                let t = if rebound { &tables.1 } else { &tables.0 };
                let (x0, x1) = (t.x()[0], t.x()[t.x().len() - 1]);
                // Held at the end values outside the table (PCHIP does not overshoot
                // between its points, so c stays within their range, ≥ 0).
                if e <= x0 {
                    (t.y()[0], 0.0)
                } else if e >= x1 {
                    (t.y()[t.y().len() - 1], 0.0)
                } else {
                    t.eval(e)
                }
            }
        }
    }
}

impl ForceLaw for PositionDamper {
    #[inline]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        let (c, dc) = self.coefficient(e, v);
        // The same operations as `Damper::eval` at coefficient `c` (so one zone is that
        // damper, bit for bit).
        let (force, d_rate, g) = match self.shape {
            DamperShape::Linear => (-c * v, -c, v),
            DamperShape::Quadratic => (-c * v * v.abs(), -2.0 * c * v.abs(), v * v.abs()),
        };
        LawEval { force, d_extension: -dc * g, d_rate }
    }
    fn potential(&self, _e: f64) -> f64 {
        0.0
    }
    fn dissipation(&self, e: f64, v: f64) -> f64 {
        -self.eval(e, v).force * v
    }
    fn n_switches(&self) -> usize {
        match &self.schedule {
            Schedule::Steps { edges, width } => {
                if *width == 0.0 {
                    edges.len()
                } else {
                    0
                }
            }
            Schedule::Table { .. } => 2,
        }
    }
    /// The hole edges, or the table's two ends (kinks).
    fn switches(&self, e: f64, _v: f64, out: &mut [f64]) {
        match &self.schedule {
            Schedule::Steps { edges, .. } => edges.iter().zip(out.iter_mut()).for_each(|(x, o)| *o = e - x),
            Schedule::Table { tables } => {
                let p = tables.0.x();
                out[0] = e - p[0];
                out[1] = e - p[p.len() - 1];
            }
        }
    }
}

/// A C∞ step from 0 (at `x ≤ 0`) to 1 (at `x ≥ 1`) and its slope:
/// `s = f(x) / (f(x) + f(1 − x))` with `f(x) = exp(−1/x)` for `x > 0` — every derivative
/// continuous, 0 outside (0, 1), `s(½) = ½`, `s(x) + s(1 − x) = 1`.
pub fn smooth_step(x: f64) -> (f64, f64) {
    if x <= 0.0 {
        return (0.0, 0.0);
    }
    if x >= 1.0 {
        return (1.0, 0.0);
    }
    let (a, b) = ((-1.0 / x).exp(), (-1.0 / (1.0 - x)).exp());
    let sum = a + b;
    // d/dx f(x) = f(x)/x², d/dx f(1 − x) = −f(1 − x)/(1 − x)².
    let (da, db) = (a / (x * x), -b / ((1.0 - x) * (1.0 - x)));
    (a / sum, (da * sum - a * (da + db)) / (sum * sum))
}

/// Which way a bump stop acts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BumperSide {
    /// Engages in compression, past `e < −gap`; pushes apart.
    Jounce,
    /// Engages in extension, past `e > gap`; pulls together.
    Rebound,
}

/// A bump stop: a spring that acts only past a gap. Usually measured from static
/// equilibrium (the gap is "mm beyond static").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bumper {
    /// Side.
    pub side: BumperSide,
    /// Free travel before contact \[m\].
    pub gap: f64,
    /// Contact stiffness [N/m].
    pub stiffness: f64,
}

impl Bumper {
    /// A bump stop with `gap ≥ 0` \[m\] and `stiffness > 0` [N/m].
    pub fn new(side: BumperSide, gap: f64, stiffness: f64) -> Result<Self, ParamError> {
        Ok(Bumper { side, gap: non_negative("gap", gap, "m")?, stiffness: positive("stiffness", stiffness, "N/m")? })
    }

    /// Penetration past the gap (≥ 0) and the sign of the push.
    #[inline]
    fn penetration(&self, e: f64) -> (f64, f64) {
        match self.side {
            BumperSide::Jounce => ((-e - self.gap).max(0.0), 1.0),
            BumperSide::Rebound => ((e - self.gap).max(0.0), -1.0),
        }
    }
}

impl ForceLaw for Bumper {
    fn n_switches(&self) -> usize {
        1
    }
    fn switches(&self, e: f64, _v: f64, out: &mut [f64]) {
        out[0] = match self.side {
            BumperSide::Jounce => e + self.gap,
            BumperSide::Rebound => e - self.gap,
        };
    }
    #[inline]
    fn force(&self, e: f64, _v: f64) -> f64 {
        let (p, sign) = self.penetration(e);
        sign * self.stiffness * p
    }
    #[inline]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        let (p, _) = self.penetration(e);
        LawEval { force: self.force(e, v), d_extension: if p > 0.0 { -self.stiffness } else { 0.0 }, d_rate: 0.0 }
    }
    fn potential(&self, e: f64) -> f64 {
        let (p, _) = self.penetration(e);
        0.5 * self.stiffness * p * p
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// A progressive bump stop: a [`Bumper`] whose force grows with the cube of the
/// penetration past its gap too, `f = ±(k·p + k₃·p³)`, as an elastomer stop stiffens
/// when it is squeezed (its rate rises from `k` at contact).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProgressiveBumper {
    /// Side, gap and contact stiffness `k` [N/m].
    pub linear: Bumper,
    /// Cubic coefficient `k₃` [N/m³] (≥ 0).
    pub cubic: f64,
}

impl ProgressiveBumper {
    /// A progressive stop with `gap ≥ 0` \[m\], `stiffness > 0` [N/m] and `cubic ≥ 0` [N/m³].
    pub fn new(side: BumperSide, gap: f64, stiffness: f64, cubic: f64) -> Result<Self, ParamError> {
        Ok(ProgressiveBumper {
            linear: Bumper::new(side, gap, stiffness)?,
            cubic: non_negative("cubic", cubic, "N/m³")?,
        })
    }
}

impl ForceLaw for ProgressiveBumper {
    fn n_switches(&self) -> usize {
        1
    }
    fn switches(&self, e: f64, v: f64, out: &mut [f64]) {
        self.linear.switches(e, v, out)
    }
    #[inline]
    fn eval(&self, e: f64, _v: f64) -> LawEval {
        let (p, sign) = self.linear.penetration(e);
        let (k, k3) = (self.linear.stiffness, self.cubic);
        LawEval {
            force: sign * (k * p + k3 * p * p * p),
            d_extension: if p > 0.0 { -(k + 3.0 * k3 * p * p) } else { 0.0 },
            d_rate: 0.0,
        }
    }
    fn potential(&self, e: f64) -> f64 {
        let (p, _) = self.linear.penetration(e);
        0.5 * self.linear.stiffness * p * p + 0.25 * self.cubic * p * p * p * p
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// A constant push force `f = F` \[N\] whatever the extension and rate: conservative,
/// with potential `V = −F·e`. What a force actuator's command multiplies (`F = 1`,
/// [`crate::control::Actuation::Force`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantForce {
    /// \[N\], positive pushing the anchors apart.
    pub force: f64,
}

impl ConstantForce {
    /// A finite force \[N\].
    pub fn new(force: f64) -> Result<Self, ParamError> {
        Ok(ConstantForce { force: crate::error::finite("force", force)? })
    }
}

impl ForceLaw for ConstantForce {
    #[inline]
    fn eval(&self, _e: f64, _v: f64) -> LawEval {
        LawEval { force: self.force, d_extension: 0.0, d_rate: 0.0 }
    }
    fn potential(&self, e: f64) -> f64 {
        -self.force * e
    }
    fn dissipation(&self, _e: f64, _v: f64) -> f64 {
        0.0
    }
}

/// A tire's vertical law: spring and damper in parallel that push and never pull.
///
/// `e` is the tire's extension from undeflected. In contact (`e < 0`) the normal
/// force is `max(0, −k·e − c·v)`: spring and damping part together, clipped at zero,
/// as in `reference-case.md`. Out of contact (`e ≥ 0`) it is zero, so the damper
/// cannot pull a wheel down before it touches the road.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tire {
    /// Vertical stiffness [N/m].
    pub stiffness: f64,
    /// Vertical damping [N·s/m].
    pub damping: f64,
}

impl Tire {
    /// A tire with `stiffness > 0` [N/m] and `damping ≥ 0` [N·s/m].
    pub fn new(stiffness: f64, damping: f64) -> Result<Self, ParamError> {
        Ok(Tire {
            stiffness: positive("stiffness", stiffness, "N/m")?,
            damping: non_negative("damping", damping, DamperShape::Linear.unit())?,
        })
    }
}

impl ForceLaw for Tire {
    /// Contact (`e = 0`) and lift-off of a compressed tire (`−k·e − c·v = 0`).
    fn n_switches(&self) -> usize {
        2
    }
    fn switches(&self, e: f64, v: f64, out: &mut [f64]) {
        out[0] = e;
        // Only meaningful in contact; held positive in the air so that a wheel's
        // vertical speed changing sign there is not taken for a lift-off.
        let f = -self.stiffness * e - self.damping * v;
        out[1] = if e < 0.0 { f } else { f.abs().max(1.0) };
    }
    #[inline]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        // In contact and pushing exactly where the force is positive (it is the raw
        // force there, and +0 elsewhere).
        let f = self.force(e, v);
        if f > 0.0 {
            LawEval { force: f, d_extension: -self.stiffness, d_rate: -self.damping }
        } else {
            LawEval::default()
        }
    }
    #[inline]
    fn force(&self, e: f64, v: f64) -> f64 {
        let f = -self.stiffness * e - self.damping * v;
        if e < 0.0 && f > 0.0 {
            f
        } else {
            0.0
        }
    }
    fn potential(&self, e: f64) -> f64 {
        if e < 0.0 {
            0.5 * self.stiffness * e * e
        } else {
            0.0
        }
    }
    fn dissipation(&self, e: f64, v: f64) -> f64 {
        // −f·v − V'(e)·v: c·v² in contact; −k·e·v (> 0) while the wheel lifts off
        // with the tire still compressed.
        let dv = if e < 0.0 { self.stiffness * e } else { 0.0 };
        -self.eval(e, v).force * v - dv * v
    }
}

/// Defines [`Law`] with one variant per built-in law, its dispatch and each built-in
/// law's `From` conversion: the one list of the built-in laws.
macro_rules! each_law {
    ($($variant:ident($ty:ty)),* $(,)?) => {
        /// A force law as a model holds it: one of jounce's own, evaluated through a
        /// `match` the compiler inlines, or one of yours behind [`ForceLaw`]
        /// (`Law::Custom`). The one name for "a law" in the core: the builder takes it,
        /// the evaluation runs it, a code generator (`jounce-jit`) reads its constants.
        ///
        /// Adding a built-in law is this file only: its struct and [`ForceLaw`] impl and
        /// its name in the `each_law!` list (docs/extending.md).
        #[derive(Debug)]
        pub enum Law {
            $(#[doc = concat!("[`", stringify!($ty), "`].")] $variant($ty),)*
            /// A law of your own.
            Custom(Box<dyn ForceLaw>),
        }

        /// Runs `$body` with `$l` bound to the law inside any variant of [`Law`].
        macro_rules! dispatch {
            ($law:expr, $l:ident => $body:expr) => {
                match $law {
                    $(Law::$variant($l) => $body,)*
                    Law::Custom($l) => $body,
                }
            };
        }

        $(impl From<$ty> for Law {
            fn from(l: $ty) -> Law {
                Law::$variant(l)
            }
        })*
    };
}

each_law!(
    Linear(LinearSpring),
    TableSpring(TableSpring),
    Damper(Damper),
    TableDamper(TableDamper),
    PositionDamper(PositionDamper),
    Bumper(Bumper),
    ProgressiveBumper(ProgressiveBumper),
    ConstantForce(ConstantForce),
    Tire(Tire),
);

impl From<Box<dyn ForceLaw>> for Law {
    fn from(l: Box<dyn ForceLaw>) -> Law {
        Law::Custom(l)
    }
}

impl<L: ForceLaw + 'static> From<Box<L>> for Law {
    fn from(l: Box<L>) -> Law {
        Law::Custom(l)
    }
}

impl ForceLaw for Law {
    #[inline(always)]
    fn eval(&self, e: f64, v: f64) -> LawEval {
        dispatch!(self, l => l.eval(e, v))
    }
    #[inline(always)]
    fn force(&self, e: f64, v: f64) -> f64 {
        dispatch!(self, l => l.force(e, v))
    }
    fn potential(&self, e: f64) -> f64 {
        dispatch!(self, l => l.potential(e))
    }
    fn dissipation(&self, e: f64, v: f64) -> f64 {
        dispatch!(self, l => l.dissipation(e, v))
    }
    fn n_switches(&self) -> usize {
        dispatch!(self, l => l.n_switches())
    }
    fn switches(&self, e: f64, v: f64, out: &mut [f64]) {
        dispatch!(self, l => l.switches(e, v, out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_laws() -> Vec<Law> {
        vec![
            LinearSpring::new(30570.0).unwrap().into(),
            TableSpring::new(vec![-0.2, -0.1, 0.0, 0.1], vec![9000.0, 3000.0, 0.0, -2000.0]).unwrap().into(),
            Damper::new(DamperShape::Linear, 1500.0).unwrap().into(),
            Damper::new(DamperShape::Quadratic, 3000.0).unwrap().into(),
            Damper::asymmetric(DamperShape::Quadratic, 1000.0, 3000.0).unwrap().into(),
            Damper::asymmetric(DamperShape::Linear, 800.0, 2400.0).unwrap().into(),
            TableDamper::new(vec![-1.0, 0.0, 0.5, 1.0], vec![1500.0, 0.0, -1200.0, -2000.0]).unwrap().into(),
            PositionDamper::stepped(
                DamperShape::Quadratic,
                vec![-0.05, 0.0, 0.05],
                vec![4000.0, 3000.0, 2000.0, 1500.0],
                vec![5000.0, 3500.0, 2500.0, 2000.0],
            )
            .unwrap()
            .into(),
            PositionDamper::table(
                DamperShape::Linear,
                vec![-0.1, 0.0, 0.1],
                vec![2500.0, 1500.0, 1200.0],
                vec![3000.0, 1800.0, 1500.0],
            )
            .unwrap()
            .into(),
            Bumper::new(BumperSide::Jounce, 0.06, 3e5).unwrap().into(),
            Bumper::new(BumperSide::Rebound, 0.08, 3e5).unwrap().into(),
            ProgressiveBumper::new(BumperSide::Jounce, 0.06, 3e5, 2e9).unwrap().into(),
            ProgressiveBumper::new(BumperSide::Rebound, 0.08, 3e5, 2e9).unwrap().into(),
            ConstantForce::new(-350.0).unwrap().into(),
            Tire::new(228000.0, 100.0).unwrap().into(),
            Law::Custom(Box::new(Tire::new(228000.0, 100.0).unwrap())),
        ]
    }

    /// Points away from every kink of every law (kinks at e = 0, ±gap, knots; v = 0 and
    /// the tire's lift-off line), so central differences are valid.
    const POINTS: [(f64, f64); 6] =
        [(-0.15, -0.7), (-0.033, 0.21), (0.013, -0.4), (0.123, 0.77), (-0.071, -0.03), (-0.009, 0.45)];

    /// The right-hand side takes a law's force alone (`ForceLaw::force`); it is the
    /// force `eval` gives, bit for bit, at every point, kinks and exact zeros included.
    #[test]
    fn the_force_alone_is_evals_force() {
        let edges = [(0.0, 0.0), (-0.0, -0.0), (-0.06, 0.0), (0.08, 0.0), (-1e-300, 1e-300), (f64::NAN, 0.0)];
        for law in all_laws() {
            for &(e, v) in POINTS.iter().chain(&edges) {
                let (a, b) = (law.force(e, v), law.eval(e, v).force);
                assert_eq!(a.to_bits(), b.to_bits(), "{law:?} at {e},{v}: {a} vs {b}");
            }
        }
        // Negative control: the comparison sees one ulp of extension (a spring's force
        // one double nearer zero).
        let spring = &all_laws()[0];
        let e = POINTS[0].0;
        let up = f64::from_bits(e.to_bits() - 1); // e < 0: its bits minus one are nearer zero
        assert_ne!(spring.force(e, 0.0).to_bits(), spring.eval(up, 0.0).force.to_bits());
    }

    #[test]
    fn derivatives_match_central_differences() {
        // Step 1e-7: truncation error ~ h²·f''' ≲ 1e-14·|f'''|, round-off ~ 1e-16·|f|/h ≈ 1e-9·|f|;
        // relative tolerance 1e-6 of the largest term covers both with margin.
        let h = 1e-7;
        for law in all_laws() {
            for &(e, v) in &POINTS {
                let l = law.eval(e, v);
                let de = (law.eval(e + h, v).force - law.eval(e - h, v).force) / (2.0 * h);
                let dv = (law.eval(e, v + h).force - law.eval(e, v - h).force) / (2.0 * h);
                let scale = 1.0 + l.force.abs() + l.d_extension.abs() + l.d_rate.abs();
                assert!((de - l.d_extension).abs() < 1e-6 * scale, "{law:?} at {e},{v}: {de} vs {}", l.d_extension);
                assert!((dv - l.d_rate).abs() < 1e-6 * scale, "{law:?} at {e},{v}: {dv} vs {}", l.d_rate);
            }
        }
    }

    #[test]
    fn energy_identity_holds_and_dampers_only_dissipate() {
        // −f·v = V'(e)·v + D, with V' from a central difference (error ~1e-14·V''').
        let h = 1e-6;
        for law in all_laws() {
            for &(e, v) in &POINTS {
                let f = law.eval(e, v).force;
                let dvde = (law.potential(e + h) - law.potential(e - h)) / (2.0 * h);
                let d = law.dissipation(e, v);
                assert!(d >= -1e-9, "{law:?} produces energy at {e},{v}: {d}");
                let lhs = -f * v;
                let rhs = dvde * v + d;
                assert!((lhs - rhs).abs() < 1e-5 * (1.0 + lhs.abs()), "{law:?} at {e},{v}: {lhs} vs {rhs}");
            }
        }
    }

    #[test]
    fn the_energy_identity_catches_a_wrong_potential() {
        // Negative control: a spring whose potential is off by 10 % breaks the identity.
        #[derive(Debug)]
        struct Wrong;
        impl ForceLaw for Wrong {
            fn eval(&self, e: f64, _v: f64) -> LawEval {
                LawEval { force: -1000.0 * e, d_extension: -1000.0, d_rate: 0.0 }
            }
            fn potential(&self, e: f64) -> f64 {
                0.55 * 1000.0 * e * e
            }
            fn dissipation(&self, _e: f64, _v: f64) -> f64 {
                0.0
            }
        }
        let (e, v) = (0.1, 0.5);
        let h = 1e-6;
        let dvde = (Wrong.potential(e + h) - Wrong.potential(e - h)) / (2.0 * h);
        assert!((-Wrong.eval(e, v).force * v - dvde * v).abs() > 1.0);
    }

    #[test]
    fn paper_laws_have_the_documented_values() {
        // Quadratic damper at 0.5 m/s compression: |f| = c·v² = 3000·0.25 = 750 N, pushing apart.
        let d = Damper::new(DamperShape::Quadratic, 3000.0).unwrap();
        assert_eq!(d.eval(0.0, -0.5).force, 750.0);
        assert_eq!(d.eval(0.0, 0.5).force, -750.0);
        // Tire: 1 cm compression, at rest: 2280 N; lifted off: 0.
        let t = Tire::new(228000.0, 100.0).unwrap();
        assert!((t.eval(-0.01, 0.0).force - 2280.0).abs() < 1e-9);
        assert_eq!(t.eval(0.001, -1.0).force, 0.0);
        assert_eq!(t.eval(-0.001, 10.0).force, 0.0, "rebounding faster than the tire recovers");
        // Jounce bumper: 1 cm past a 6 cm gap → 3000 N.
        let b = Bumper::new(BumperSide::Jounce, 0.06, 3e5).unwrap();
        assert_eq!(b.eval(-0.05, 0.0).force, 0.0);
        assert!((b.eval(-0.07, 0.0).force - 3000.0).abs() < 1e-9);
        // Progressive: 1 cm past the gap, k = 3e5 N/m and k₃ = 1e9 N/m³ push
        // 3e5·0.01 + 1e9·1e-6 = 3000 + 1000 N, at a rate of 3e5 + 3·1e9·1e-4 = 6e5 N/m;
        // a rebound stop pulls as much.
        let p = ProgressiveBumper::new(BumperSide::Jounce, 0.06, 3e5, 1e9).unwrap();
        assert_eq!(p.eval(-0.05, 0.0).force, 0.0);
        assert!((p.eval(-0.07, 0.0).force - 4000.0).abs() < 1e-9);
        assert!((p.eval(-0.07, 0.0).d_extension + 6e5).abs() < 1e-6);
        let r = ProgressiveBumper::new(BumperSide::Rebound, 0.06, 3e5, 1e9).unwrap();
        assert!((r.eval(0.07, 0.0).force + 4000.0).abs() < 1e-9);
    }

    /// The stepped damper's force is its schedule's coefficient times the rate law, in
    /// the zone the stroke is in; it steps exactly at each edge (an edge belongs to the
    /// zone above), and each switching function changes sign exactly there.
    #[test]
    fn the_smooth_step_is_a_c_infinity_step_with_its_slope() {
        assert_eq!(smooth_step(0.0), (0.0, 0.0));
        assert_eq!(smooth_step(1.0), (1.0, 0.0));
        assert_eq!(smooth_step(-3.0), (0.0, 0.0));
        assert_eq!(smooth_step(0.5).0, 0.5);
        for k in 1..100 {
            let x = k as f64 / 100.0;
            let (s, ds) = smooth_step(x);
            // Symmetric about ½, monotone, and its slope the central difference's
            // (h = 1e-6: truncation ~h²·s''' ≈ 1e-11, round-off ~1e-10).
            assert!((s + smooth_step(1.0 - x).0 - 1.0).abs() < 1e-15, "{x}");
            assert!(s >= smooth_step(x - 0.01).0 && (x > 0.9 || s > smooth_step(x - 0.01).0), "{x}");
            let fd = (smooth_step(x + 1e-6).0 - smooth_step(x - 1e-6).0) / 2e-6;
            assert!((ds - fd).abs() < 1e-8, "{x}: {ds} vs {fd}");
        }
        // Every derivative vanishes at the ends: s(x)/xⁿ → 0 for any n.
        assert!(smooth_step(0.02).0 < 1e-20);
    }

    #[test]
    fn a_hole_of_width_w_blends_one_zone_into_the_next() {
        let d =
            PositionDamper::stepped(DamperShape::Linear, vec![0.0, 0.01], vec![1000.0, 3000.0, 500.0], vec![2.0; 3])
                .unwrap()
                .with_hole_width(0.004)
                .unwrap();
        // Outside the windows: the zones' values; at an edge: halfway.
        assert_eq!(d.coefficient(-0.0021, -1.0), (1000.0, 0.0));
        assert_eq!(d.coefficient(0.0021, -1.0), (3000.0, 0.0));
        assert_eq!(d.coefficient(0.0, -1.0).0, 2000.0);
        assert_eq!(d.coefficient(0.01, -1.0).0, 1750.0);
        assert_eq!(d.coefficient(0.0121, -1.0), (500.0, 0.0));
        // A stroke exactly at a window's ends is the zone's value, flat (the blend is
        // exactly 0 and 1 there, with every derivative).
        assert_eq!(d.coefficient(-0.002, -1.0), (1000.0, 0.0));
        assert_eq!(d.coefficient(0.002, -1.0), (3000.0, 0.0));
        assert_eq!(d.coefficient(0.012, -1.0), (500.0, 0.0));
        // Its force is the blended coefficient's, and ∂f/∂e its slope's (f = −c·v).
        let e = 0.0007;
        let (c, dc) = d.coefficient(e, -0.3);
        let l = d.eval(e, -0.3);
        assert_eq!(l.force, 0.3 * c);
        let fd = (d.eval(e + 1e-7, -0.3).force - d.eval(e - 1e-7, -0.3).force) / 2e-7;
        assert!((l.d_extension - fd).abs() < 1e-6 * fd.abs(), "{} vs {fd}", l.d_extension);
        assert!(dc > 0.0);
        // Smooth: no switching functions; ideal steps keep theirs.
        assert_eq!(d.n_switches(), 0);
        let ideal = PositionDamper::stepped(DamperShape::Linear, vec![0.0, 0.01], vec![1.0; 3], vec![1.0; 3]).unwrap();
        assert_eq!(ideal.n_switches(), 2);
        // Transitions may touch but not overlap; widths are lengths.
        assert!(ideal.clone().with_hole_width(0.01).is_ok());
        let e = ideal.clone().with_hole_width(0.0101).unwrap_err().to_string();
        assert!(e.contains("hole_width") && e.contains("overlap"), "{e}");
        assert!(ideal.clone().with_hole_width(-0.001).is_err());
        assert!(ideal.with_hole_width(f64::NAN).is_err());
    }

    #[test]
    fn the_stepped_damper_follows_its_schedule_and_switches_at_the_holes() {
        let edges = vec![-0.02, 0.0, 0.03];
        let (comp, reb) = (vec![4000.0, 3000.0, 2000.0, 1500.0], vec![6000.0, 4500.0, 3000.0, 2200.0]);
        let d = PositionDamper::stepped(DamperShape::Quadratic, edges.clone(), comp.clone(), reb.clone()).unwrap();
        let zone = |e: f64| edges.iter().filter(|&&x| x <= e).count();
        for k in 0..=400 {
            let e = -0.05 + 2.5e-4 * k as f64;
            for v in [-0.8, -0.1, 0.05, 0.6] {
                let c = if v < 0.0 { comp[zone(e)] } else { reb[zone(e)] };
                assert_eq!(d.eval(e, v).force, -c * v * v.abs(), "at e = {e}, v = {v}");
                assert!(d.dissipation(e, v) > 0.0);
            }
        }
        let mut sw = [0.0; 3];
        for (k, &x) in edges.iter().enumerate() {
            let below = x - 1e-12;
            assert_eq!(d.eval(below, -0.5).force, comp[k] * 0.25);
            assert_eq!(d.eval(x, -0.5).force, comp[k + 1] * 0.25, "an edge is in the zone above");
            d.switches(below, 0.0, &mut sw);
            assert!(sw[k] < 0.0);
            d.switches(x, 0.0, &mut sw);
            assert_eq!(sw[k], 0.0);
        }
        assert_eq!(d.n_switches(), 3);
        // Within a zone it is the plain damper of that zone's coefficients, bit for bit.
        let plain = Damper::asymmetric(DamperShape::Quadratic, comp[1], reb[1]).unwrap();
        for v in [-0.7, -0.01, 0.0, 0.3] {
            assert_eq!(d.eval(-0.01, v), plain.eval(-0.01, v));
        }
        // Linear in rate: f = −c·v.
        let l = PositionDamper::stepped(DamperShape::Linear, vec![0.0], vec![1000.0, 2000.0], vec![1000.0, 2000.0])
            .unwrap();
        assert_eq!(l.eval(0.01, -0.3).force, 600.0);
        assert_eq!(l.eval(-0.01, 0.3).force, -300.0);
        // The smooth table: through its points, held at its ends, continuous everywhere.
        let t = PositionDamper::table(
            DamperShape::Linear,
            vec![-0.1, 0.0, 0.1],
            vec![2500.0, 1500.0, 1200.0],
            vec![3000.0, 1800.0, 1500.0],
        )
        .unwrap();
        assert_eq!(t.coefficient(0.0, -1.0), (1500.0, t.coefficient(0.0, -1.0).1));
        assert_eq!(t.coefficient(-0.3, -1.0), (2500.0, 0.0));
        assert_eq!(t.coefficient(0.2, 1.0), (1500.0, 0.0));
        assert!((t.coefficient(0.1 - 1e-9, 1.0).0 - 1500.0).abs() < 1e-4);
        // Refused: unsorted holes, a missing zone, a negative coefficient.
        assert!(PositionDamper::stepped(DamperShape::Linear, vec![0.0, -0.01], vec![1.0; 3], vec![1.0; 3]).is_err());
        assert!(PositionDamper::stepped(DamperShape::Linear, vec![0.0], vec![1.0], vec![1.0; 2]).is_err());
        assert!(PositionDamper::stepped(DamperShape::Linear, vec![0.0], vec![1.0, -1.0], vec![1.0; 2]).is_err());
        assert!(PositionDamper::stepped(DamperShape::Linear, vec![], vec![1.0], vec![1.0]).is_err());
    }

    #[test]
    fn rejects_unphysical_parameters() {
        assert!(LinearSpring::new(-1.0).is_err());
        assert!(LinearSpring::new(f64::NAN).is_err());
        assert!(Damper::new(DamperShape::Quadratic, -3.0).is_err());
        assert!(Bumper::new(BumperSide::Jounce, -0.01, 3e5).is_err());
        assert!(ProgressiveBumper::new(BumperSide::Jounce, 0.01, 3e5, -1.0).is_err());
        assert!(Tire::new(0.0, 100.0).is_err());
        assert!(Tire::new(1e5, f64::INFINITY).is_err());
        assert!(TableDamper::new(vec![-1.0, 1.0], vec![1.0, -1.0]).is_err(), "no point at rate 0");
        assert!(TableDamper::new(vec![-1.0, 0.0, 1.0], vec![-1.0, 0.0, 1.0]).is_err(), "produces energy");
        assert!(TableSpring::new(vec![-1.0, 0.0, 1.0], vec![-1.0, 0.0, 1.0]).is_err(), "negative stiffness");
    }
}
