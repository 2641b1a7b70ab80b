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
            Output::Metric(..) => None,
            Output::Peak(ch) | Output::Rms(ch) => Some(model.channel_index(ch).expect("checked in parse")),
        }
    }

    /// This output of a run: its `metrics`, and for a channel output its channel's peak
    /// and r.m.s. over the metrics' window. Checked against the car by [`Output::parse`],
    /// so every item it names is in the metrics.
    pub fn value(&self, metrics: &RideMetrics, channel: Option<ChannelStats>) -> f64 {
        let stats = || channel.expect("a channel output's peak and r.m.s. (Output::channel)");
        match self {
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
        }
    }
}
