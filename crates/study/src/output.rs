//! What a design reports: ride metrics by seat, tire and strut (or their worst), and
//! the peak or r.m.s. of any channel, each named as its results column.

use std::fmt;

use jounce_mbd::Model;
use jounce_ride::{RideMetrics, Seat};
use jounce_solvers::Trace;

/// A seat metric (ISO 2631-1, Wk-weighted where named so).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeatMetric {
    /// Wk-weighted r.m.s. acceleration \[m/s²\].
    WkRms,
    /// Vibration dose value \[m/s^1.75\].
    Vdv,
    /// Maximum transient vibration value (1-s running r.m.s.) \[m/s²\].
    Mtvv,
    /// Crest factor \[-\].
    Crest,
    /// Estimated VDV, 1.4·a_w·T^¼ \[m/s^1.75\].
    Evdv,
    /// Vibration total value for comfort (z with roll and pitch) \[m/s²\].
    Vtv,
    /// SEAT value of a seat on its cushion: Wk r.m.s. on the seat over the floor's \[-\].
    SeatValue,
}

/// A corner metric (a tire's or a strut's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CornerMetric {
    /// r.m.s. dynamic tire load over static load \[-\].
    TireDynamic,
    /// Time with the tire off the road \[s\].
    LiftOff,
    /// r.m.s. suspension deflection from static \[m\].
    StrutRms,
    /// Peak suspension deflection from static \[m\].
    StrutPeak,
    /// Time on a bump stop \[s\].
    StopContact,
}

/// Which corner: a named one (`front`, `rear_left`, …) or the largest over all.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Corner {
    /// One corner.
    Named(String),
    /// The maximum over the corners.
    Max,
}

/// One output column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Output {
    /// `wk_rms.<seat>`, `vdv.<seat>`, `mtvv.<seat>`, `crest.<seat>`, `evdv.<seat>`,
    /// `vtv.<seat>`.
    Seat(SeatMetric, String),
    /// `we_rms.pitch`, `we_rms.roll`: We-weighted body rotation \[rad/s²\].
    Rotation(String),
    /// `tire_dynamic.<corner>`, `lift_off.…`, `strut_rms.…`, `strut_peak.…`,
    /// `stop_contact.…`; `<corner>` may be `max`.
    Corner(CornerMetric, Corner),
    /// `peak.<channel>`: the largest |value| over the metrics' window.
    Peak(String),
    /// `rms.<channel>`: the r.m.s. value over the window.
    Rms(String),
}

const SEATS: [(&str, SeatMetric); 7] = [
    ("wk_rms", SeatMetric::WkRms),
    ("vdv", SeatMetric::Vdv),
    ("mtvv", SeatMetric::Mtvv),
    ("crest", SeatMetric::Crest),
    ("evdv", SeatMetric::Evdv),
    ("vtv", SeatMetric::Vtv),
    ("seat_value", SeatMetric::SeatValue),
];
const CORNERS: [(&str, CornerMetric); 5] = [
    ("tire_dynamic", CornerMetric::TireDynamic),
    ("lift_off", CornerMetric::LiftOff),
    ("strut_rms", CornerMetric::StrutRms),
    ("strut_peak", CornerMetric::StrutPeak),
    ("stop_contact", CornerMetric::StopContact),
];

/// The corners of a model's tires (`tire.front` → `front`).
fn corners(model: &Model) -> Vec<String> {
    model.element_names().filter_map(|(_, n)| n.strip_prefix("tire.").map(str::to_string)).collect()
}

impl Output {
    /// Parses an output name and checks it against `model` (its corners, channels and
    /// body) and the study's `seats`; the error says what is allowed.
    pub fn parse(s: &str, model: &Model, seats: &[Seat]) -> Result<Self, String> {
        let (kind, what) = s.split_once('.').ok_or_else(|| {
            "an output is KIND.WHAT: wk_rms|vdv|mtvv|crest|evdv|vtv.<seat>, we_rms.pitch|roll, \
             tire_dynamic|lift_off|strut_rms|strut_peak|stop_contact.<corner>|max, peak|rms.<channel>"
                .to_string()
        })?;
        if let Some((_, m)) = SEATS.iter().find(|(k, _)| *k == kind) {
            let Some(seat) = seats.iter().find(|t| t.name == what) else {
                let names: Vec<&str> = seats.iter().map(|t| t.name.as_str()).collect();
                return Err(format!(
                    "no seat `{what}` in the study's [[seats]] or the car's [[seat]] (has: {})",
                    names.join(", ")
                ));
            };
            if *m == SeatMetric::SeatValue && !seat.cushion {
                return Err(format!(
                    "`{what}` is a point of the body, not a seat on a cushion: a SEAT value is a car's [[seat]]'s"
                ));
            }
            return Ok(Output::Seat(*m, what.into()));
        }
        if let Some((_, m)) = CORNERS.iter().find(|(k, _)| *k == kind) {
            if what == "max" {
                return Ok(Output::Corner(*m, Corner::Max));
            }
            let c = corners(model);
            if !c.iter().any(|n| n == what) {
                return Err(format!("no corner `{what}` in this model (has: {}, or max)", c.join(", ")));
            }
            return Ok(Output::Corner(*m, Corner::Named(what.into())));
        }
        match kind {
            "we_rms" => {
                let body = model.body_by_name("body").map(|id| model.body(id));
                let dofs: Vec<&str> = body.map(|b| b.dof_names().iter().skip(1).copied().collect()).unwrap_or_default();
                if !dofs.contains(&what) {
                    return Err(format!("the body has no rotation `{what}` (has: {})", dofs.join(", ")));
                }
                Ok(Output::Rotation(what.into()))
            }
            "peak" | "rms" => {
                if model.channel_index(what).is_none() {
                    return Err(format!("no channel `{what}` (`jounce channels` lists them)"));
                }
                Ok(if kind == "peak" { Output::Peak(what.into()) } else { Output::Rms(what.into()) })
            }
            _ => Err(format!("unknown kind `{kind}`")),
        }
    }

    /// This output of a run: its `metrics`, and for the channel outputs the `trace` over
    /// the metrics' window.
    pub fn value(&self, model: &Model, metrics: &RideMetrics, trace: &Trace) -> f64 {
        let pick = |m: CornerMetric, c: &Corner| -> f64 {
            let of = |name: &str| -> Option<f64> {
                Some(match m {
                    CornerMetric::TireDynamic | CornerMetric::LiftOff => {
                        let t = metrics.tires.iter().find(|t| t.name.strip_prefix("tire.") == Some(name))?;
                        if m == CornerMetric::TireDynamic {
                            t.dynamic_ratio
                        } else {
                            t.lift_off
                        }
                    }
                    _ => {
                        let s = metrics.struts.iter().find(|s| s.name.strip_prefix("spring.") == Some(name))?;
                        match m {
                            CornerMetric::StrutRms => s.rms,
                            CornerMetric::StrutPeak => s.peak,
                            _ => s.stop_contact,
                        }
                    }
                })
            };
            match c {
                Corner::Named(n) => of(n).unwrap_or(f64::NAN),
                Corner::Max => corners(model).iter().filter_map(|n| of(n)).fold(f64::NEG_INFINITY, f64::max),
            }
        };
        match self {
            Output::Seat(m, name) => {
                let s = metrics.seats.iter().find(|s| &s.seat.name == name).expect("a seat of the study");
                match m {
                    SeatMetric::WkRms => s.wk_rms,
                    SeatMetric::Vdv => s.vdv,
                    SeatMetric::Mtvv => s.mtvv,
                    SeatMetric::Crest => s.crest,
                    SeatMetric::Evdv => s.evdv,
                    SeatMetric::Vtv => s.vtv,
                    SeatMetric::SeatValue => s.seat_value.unwrap_or(f64::NAN),
                }
            }
            Output::Rotation(d) => metrics.rotations.iter().find(|(n, _)| n == d).map_or(f64::NAN, |r| r.1),
            Output::Corner(m, c) => pick(*m, c),
            Output::Peak(ch) | Output::Rms(ch) => {
                let i = model.channel_index(ch).expect("checked in parse");
                // The metrics' own window and helpers.
                let column: Vec<f64> = trace.rows[metrics.first..].iter().map(|r| r[i]).collect();
                if matches!(self, Output::Peak(_)) {
                    jounce_ride::metrics::peak(&column)
                } else {
                    jounce_ride::metrics::rms(&column)
                }
            }
        }
    }
}

impl fmt::Display for Output {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Output::Seat(m, s) => write!(f, "{}.{s}", SEATS.iter().find(|(_, k)| k == m).expect("listed").0),
            Output::Rotation(d) => write!(f, "we_rms.{d}"),
            Output::Corner(m, c) => {
                let k = CORNERS.iter().find(|(_, k)| k == m).expect("listed").0;
                match c {
                    Corner::Named(n) => write!(f, "{k}.{n}"),
                    Corner::Max => write!(f, "{k}.max"),
                }
            }
            Output::Peak(c) => write!(f, "peak.{c}"),
            Output::Rms(c) => write!(f, "rms.{c}"),
        }
    }
}
