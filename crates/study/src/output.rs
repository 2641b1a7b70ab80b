//! What a design reports: ride metrics by seat, tire and strut (or their worst), and
//! the peak or r.m.s. of any channel, each named as its results column.

use std::fmt;

use jounce_mbd::Model;
use jounce_ride::catalog::{metric, Metric, Of};
use jounce_ride::{ChannelStats, RideMetrics, Seat};
use jounce_vehicles::CarModel;

/// One output column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    /// `NAME.WHAT`, a ride metric of [`jounce_ride::METRICS`] of one item: a seat
    /// (`wk_rms.driver`), a rotation (`we_rms.pitch`), a corner's tire or strut
    /// (`tire_dynamic.front`), or the largest over the corners (`strut_peak.max`).
    Metric(&'static Metric, String),
    /// `peak.<channel>`: the largest |value| over the metrics' window.
    Peak(String),
    /// `rms.<channel>`: the r.m.s. value over the window.
    Rms(String),
    /// `AGG:output`, an output aggregated over the study's `[scenarios]` (load cases,
    /// road seeds: crate::spec::Scenarios): its mean, largest, smallest or a quantile.
    Over(Aggregate, Box<Output>),
}

/// How an output is aggregated over a design's scenarios.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aggregate {
    /// `mean`: the mean.
    Mean,
    /// `max`: the largest (the worst case of a quantity to keep low).
    Max,
    /// `min`: the smallest.
    Min,
    /// `q<p>` (`q0.9`): the p-quantile, linear between order statistics (Hyndman and
    /// Fan's type 7, numpy's default), p in (0, 1).
    Quantile(f64),
}

// A quantile's p is a finite number in (0, 1), checked where it is parsed.
impl Eq for Aggregate {}

impl Aggregate {
    fn parse(s: &str) -> Result<Aggregate, String> {
        match s {
            "mean" => Ok(Aggregate::Mean),
            "max" => Ok(Aggregate::Max),
            "min" => Ok(Aggregate::Min),
            q => match q.strip_prefix('q').and_then(|p| p.parse::<f64>().ok()) {
                Some(p) if p > 0.0 && p < 1.0 => Ok(Aggregate::Quantile(p)),
                _ => Err(format!("`{s}:` is no aggregate: mean, max, min or q<p> with p in (0, 1), e.g. q0.9")),
            },
        }
    }

    /// The aggregate of `values` (at least one, all finite).
    pub fn of(self, values: &[f64]) -> f64 {
        match self {
            Aggregate::Mean => values.iter().sum::<f64>() / values.len() as f64,
            Aggregate::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Aggregate::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Aggregate::Quantile(p) => {
                let mut v = values.to_vec();
                v.sort_by(f64::total_cmp);
                let h = (v.len() - 1) as f64 * p;
                let (lo, frac) = (h.floor() as usize, h - h.floor());
                if lo + 1 < v.len() {
                    v[lo] + frac * (v[lo + 1] - v[lo])
                } else {
                    v[lo]
                }
            }
        }
    }
}

impl fmt::Display for Aggregate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Aggregate::Mean => f.write_str("mean"),
            Aggregate::Max => f.write_str("max"),
            Aggregate::Min => f.write_str("min"),
            Aggregate::Quantile(p) => write!(f, "q{p}"),
        }
    }
}

/// What an output name may be, for the error of one that is not.
fn kinds() -> String {
    let mut by_kind: Vec<String> = Of::ALL
        .iter()
        .map(|k| format!("{}.{}", jounce_ride::catalog::of(*k).map(|m| m.name).collect::<Vec<_>>().join("|"), k.what()))
        .collect();
    by_kind.push("peak|rms.<channel>".into());
    format!("an output is NAME.WHAT: {}", by_kind.join(", "))
}

impl Output {
    /// Parses an output name and checks it against `car` (its corners, channels and
    /// body) and the study's `seats`; the error says what is allowed.
    pub fn parse(s: &str, car: &CarModel, seats: &[Seat]) -> Result<Self, String> {
        if let Some((agg, inner)) = s.split_once(':') {
            let inner = Output::parse(inner, car, seats)?;
            if matches!(inner, Output::Over(..)) {
                return Err("one aggregate to an output".into());
            }
            return Ok(Output::Over(Aggregate::parse(agg)?, Box::new(inner)));
        }
        let (kind, what) = s.split_once('.').ok_or_else(kinds)?;
        if let Some(m) = metric(kind) {
            let known: Vec<String> = match m.of {
                Of::Seat => seats.iter().map(|t| t.name.clone()).collect(),
                Of::Rotation => car.body(car.handles.body).dof_names().iter().skip(1).map(|d| d.to_string()).collect(),
                Of::Tire | Of::Strut => car.handles.corners.iter().map(|c| c.name.clone()).collect(),
            };
            let corner = matches!(m.of, Of::Tire | Of::Strut);
            if !(known.iter().any(|k| k == what) || corner && what == "max") {
                let has = known.join(", ");
                return Err(match m.of {
                    Of::Seat => format!("no seat `{what}` in the study's [[seats]] or the car's [[seat]] (has: {has})"),
                    Of::Rotation => format!("the body has no rotation `{what}` (has: {has})"),
                    _ => format!("no corner `{what}` in this model (has: {has}, or max)"),
                });
            }
            if m.name == "seat_value" && seats.iter().any(|t| t.name == what && !t.cushion) {
                return Err(format!(
                    "`{what}` is a point of the body, not a seat on a cushion: a SEAT value is a car's [[seat]]'s"
                ));
            }
            return Ok(Output::Metric(m, what.into()));
        }
        match kind {
            "peak" | "rms" => {
                if car.channel_index(what).is_none() {
                    return Err(format!("no channel `{what}` (`jounce channels` lists them)"));
                }
                Ok(if kind == "peak" { Output::Peak(what.into()) } else { Output::Rms(what.into()) })
            }
            _ => Err(format!("unknown kind `{kind}`: {}", kinds())),
        }
    }

    /// The channel of a channel output (`peak.…`, `rms.…`), whose peak and r.m.s. the
    /// run's metrics must keep.
    pub fn channel(&self, model: &Model) -> Option<usize> {
        match self {
            Output::Over(_, inner) => inner.channel(model),
            Output::Metric(..) => None,
            Output::Peak(ch) | Output::Rms(ch) => Some(model.channel_index(ch).expect("checked in parse")),
        }
    }

    /// The weighted signals its value is computed from (its metric's,
    /// [`jounce_ride::Metric::weighs`]; none for a channel output): a design weights the
    /// union over the study's outputs and no more.
    pub fn weighs(&self) -> jounce_ride::Weighs {
        match self {
            Output::Over(_, inner) => inner.weighs(),
            Output::Metric(m, _) => m.weighs,
            Output::Peak(_) | Output::Rms(_) => jounce_ride::Weighs::NOTHING,
        }
    }

    /// This output of a run: its `metrics`, and for a channel output its channel's peak
    /// and r.m.s. over the metrics' window. Checked against the car by [`Output::parse`],
    /// so every item it names is in the metrics. An aggregated output's value of one run
    /// is its inner output's (the aggregate is taken over the scenarios' runs).
    pub fn value(&self, metrics: &RideMetrics, channel: Option<ChannelStats>) -> f64 {
        let stats = || channel.expect("a channel output's peak and r.m.s. (Output::channel)");
        match self {
            Output::Over(_, inner) => inner.value(metrics, channel),
            Output::Metric(m, what) => {
                metrics.value(m, what).expect("an item of this car's metrics, checked when the output was parsed")
            }
            Output::Peak(_) => stats().peak,
            Output::Rms(_) => stats().rms,
        }
    }

    /// Its unit, and what it is in words: from the metric table, or the channel's own.
    pub fn describe(&self, model: &Model) -> (String, String) {
        match self {
            Output::Over(agg, inner) => {
                let (unit, what) = inner.describe(model);
                let how = match agg {
                    Aggregate::Mean => "mean".to_string(),
                    Aggregate::Max => "worst (max)".to_string(),
                    Aggregate::Min => "min".to_string(),
                    Aggregate::Quantile(p) => format!("{p}-quantile"),
                };
                (unit, format!("{what}, {how} over the scenarios"))
            }
            Output::Metric(m, what) => {
                // The metric's meaning without its standard's clause (the axis has no room).
                let d = m.description.split(" (").next().unwrap_or(m.description);
                (m.unit.to_string(), format!("{what}: {d}"))
            }
            Output::Peak(ch) | Output::Rms(ch) => {
                let c = model.channels().iter().find(|c| &c.name == ch).expect("checked in parse");
                let how = if matches!(self, Output::Peak(_)) { "peak |value|" } else { "r.m.s." };
                (c.unit.to_string(), format!("{how} of {}", c.description))
            }
        }
    }
}

impl fmt::Display for Output {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Output::Metric(m, what) => f.write_str(&m.column(what)),
            Output::Peak(c) => write!(f, "peak.{c}"),
            Output::Rms(c) => write!(f, "rms.{c}"),
            Output::Over(agg, inner) => write!(f, "{agg}:{inner}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each aggregate against its definition on a hand-made sample; the quantile against
    /// numpy's `quantile(v, p)` (type 7) at its ends and between order statistics.
    #[test]
    fn aggregates_are_their_definitions() {
        let v = [3.0, 1.0, 4.0, 1.5, 9.0];
        assert_eq!(Aggregate::Mean.of(&v), 18.5 / 5.0);
        assert_eq!(Aggregate::Max.of(&v), 9.0);
        assert_eq!(Aggregate::Min.of(&v), 1.0);
        // Sorted 1, 1.5, 3, 4, 9: p = 0.5 is the middle; p = 0.9 is 4 + 0.6·(9 − 4).
        assert_eq!(Aggregate::Quantile(0.5).of(&v), 3.0);
        assert!((Aggregate::Quantile(0.9).of(&v) - 7.0).abs() < 1e-15);
        assert_eq!(Aggregate::Quantile(0.25).of(&v), 1.5);
        assert_eq!(Aggregate::Quantile(0.9).of(&[2.0]), 2.0);
        for bad in ["q1", "q0", "qx", "median", "q-0.5", "qNaN"] {
            assert!(Aggregate::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(Aggregate::parse("q0.9"), Ok(Aggregate::Quantile(0.9)));
        assert_eq!(Aggregate::Quantile(0.9).to_string(), "q0.9");
    }
}
