//! The one table of ride metrics: each metric's name, what it is of, its unit and its
//! meaning. The Rust fields ([`crate::run`]) carry the same names; the CLI's table and
//! JSON, a study's output columns (`NAME.WHAT`), Python's dicts and the docs' outputs
//! table are made from this table, so a name read in one is the name in every other.
//! Adding a metric is one row here and its computation in [`crate::ride_metrics`].

use crate::run::{RideMetrics, RotationMetrics, SeatMetrics, StrutMetrics, TireMetrics};
use crate::weighting::Weighs;

/// What a metric is taken of, and what its `WHAT` names in a study's `NAME.WHAT`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Of {
    /// A seat (`WHAT`: the seat's name).
    Seat,
    /// A rotation of the body (`WHAT`: `pitch`, `roll`).
    Rotation,
    /// A tire (`WHAT`: the corner, or `max`).
    Tire,
    /// A strut (`WHAT`: the corner, or `max`).
    Strut,
}

impl Of {
    /// Every kind, in the order the metrics list them.
    pub const ALL: [Of; 4] = [Of::Seat, Of::Rotation, Of::Tire, Of::Strut];

    /// The key of its list in [`RideMetrics`], the CLI's JSON and Python's dict.
    pub fn plural(self) -> &'static str {
        match self {
            Of::Seat => "seats",
            Of::Rotation => "rotations",
            Of::Tire => "tires",
            Of::Strut => "struts",
        }
    }

    /// What `WHAT` names, for messages and the docs.
    pub fn what(self) -> &'static str {
        match self {
            Of::Seat => "<seat>",
            Of::Rotation => "pitch|roll",
            Of::Tire | Of::Strut => "<corner>|max",
        }
    }
}

/// How a metric is read from its item.
#[derive(Clone, Copy)]
enum Read {
    Seat(fn(&SeatMetrics) -> Option<f64>),
    Rotation(fn(&RotationMetrics) -> f64),
    Tire(fn(&TireMetrics) -> f64),
    Strut(fn(&StrutMetrics) -> f64),
}

/// One ride metric.
#[derive(Clone, Copy)]
pub struct Metric {
    /// Its one name: the Rust field, the JSON key, the study column's `NAME`, the dict key.
    pub name: &'static str,
    /// What it is of.
    pub of: Of,
    /// Its SI unit, as the channels spell units (`m/s^2`, `-` for a ratio).
    pub unit: &'static str,
    /// What it is, in a line.
    pub description: &'static str,
    /// The weighted signals it is computed from.
    pub weighs: Weighs,
    read: Read,
}

impl std::fmt::Debug for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Metric({})", self.name)
    }
}

impl PartialEq for Metric {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Eq for Metric {}

/// Every ride metric.
pub const METRICS: &[Metric] = &[
    Metric {
        name: "wk_rms",
        of: Of::Seat,
        unit: "m/s^2",
        description: "Wk-weighted r.m.s. vertical acceleration (ISO 2631-1 6.4)",
        weighs: Weighs::SEATS,
        read: Read::Seat(|s| Some(s.wk_rms)),
    },
    Metric {
        name: "unweighted_rms",
        of: Of::Seat,
        unit: "m/s^2",
        description: "unweighted r.m.s. vertical acceleration",
        weighs: Weighs::NOTHING,
        read: Read::Seat(|s| Some(s.unweighted_rms)),
    },
    Metric {
        name: "vdv",
        of: Of::Seat,
        unit: "m/s^1.75",
        description: "vibration dose value of the Wk-weighted acceleration (ISO 2631-1 6.3.2)",
        weighs: Weighs::SEATS,
        read: Read::Seat(|s| Some(s.vdv)),
    },
    Metric {
        name: "mtvv",
        of: Of::Seat,
        unit: "m/s^2",
        description: "maximum transient vibration value, the largest 1-s running r.m.s. (ISO 2631-1 6.3.3)",
        weighs: Weighs::SEATS,
        read: Read::Seat(|s| Some(s.mtvv)),
    },
    Metric {
        name: "crest",
        of: Of::Seat,
        unit: "-",
        description: "crest factor of the Wk-weighted acceleration, peak over r.m.s. (ISO 2631-1 6.2.1)",
        weighs: Weighs::SEATS,
        read: Read::Seat(|s| Some(s.crest)),
    },
    Metric {
        name: "evdv",
        of: Of::Seat,
        unit: "m/s^1.75",
        description: "estimated vibration dose value, 1.4·a_w·T^¼ (ISO 2631-1 6.3)",
        weighs: Weighs::SEATS,
        read: Read::Seat(|s| Some(s.evdv)),
    },
    Metric {
        name: "vtv",
        of: Of::Seat,
        unit: "m/s^2",
        description: "vibration total value for comfort: z with the body's roll and pitch (ISO 2631-1 6.5, 8.2)",
        weighs: Weighs { seats: true, floors: false, rotations: true },
        read: Read::Seat(|s| Some(s.vtv)),
    },
    Metric {
        name: "seat_value",
        of: Of::Seat,
        unit: "-",
        description: "SEAT value of a seat on its cushion: its Wk r.m.s. over its floor's",
        weighs: Weighs { seats: true, floors: true, rotations: false },
        read: Read::Seat(|s| s.seat_value),
    },
    Metric {
        name: "we_rms",
        of: Of::Rotation,
        unit: "rad/s^2",
        description: "We-weighted r.m.s. angular acceleration of the body",
        weighs: Weighs { seats: false, floors: false, rotations: true },
        read: Read::Rotation(|r| r.we_rms),
    },
    Metric {
        name: "static_load",
        of: Of::Tire,
        unit: "N",
        description: "static tire load (the axle's for the bicycle)",
        weighs: Weighs::NOTHING,
        read: Read::Tire(|t| t.static_load),
    },
    Metric {
        name: "tire_dynamic",
        of: Of::Tire,
        unit: "-",
        description: "r.m.s. dynamic tire load over the static load",
        weighs: Weighs::NOTHING,
        read: Read::Tire(|t| t.tire_dynamic),
    },
    Metric {
        name: "lift_off",
        of: Of::Tire,
        unit: "s",
        description: "time the tire is off the road (load 0)",
        weighs: Weighs::NOTHING,
        read: Read::Tire(|t| t.lift_off),
    },
    Metric {
        name: "strut_rms",
        of: Of::Strut,
        unit: "m",
        description: "r.m.s. suspension deflection from static",
        weighs: Weighs::NOTHING,
        read: Read::Strut(|s| s.strut_rms),
    },
    Metric {
        name: "strut_peak",
        of: Of::Strut,
        unit: "m",
        description: "largest |suspension deflection| from static",
        weighs: Weighs::NOTHING,
        read: Read::Strut(|s| s.strut_peak),
    },
    Metric {
        name: "strut_compression",
        of: Of::Strut,
        unit: "m",
        description: "largest compression from static (bump travel used)",
        weighs: Weighs::NOTHING,
        read: Read::Strut(|s| s.strut_compression),
    },
    Metric {
        name: "strut_rebound",
        of: Of::Strut,
        unit: "m",
        description: "largest extension from static (rebound travel used)",
        weighs: Weighs::NOTHING,
        read: Read::Strut(|s| s.strut_rebound),
    },
    Metric {
        name: "stop_contact",
        of: Of::Strut,
        unit: "s",
        description: "time a bump or rebound stop is in contact",
        weighs: Weighs::NOTHING,
        read: Read::Strut(|s| s.stop_contact),
    },
];

/// The metric named `name`.
pub fn metric(name: &str) -> Option<&'static Metric> {
    METRICS.iter().find(|m| m.name == name)
}

/// The metrics of one kind, in table order.
pub fn of(kind: Of) -> impl Iterator<Item = &'static Metric> {
    METRICS.iter().filter(move |m| m.of == kind)
}

/// One item of a run's metrics (a seat, a rotation, a tire, a strut) by its name.
pub struct Item<'a> {
    /// What it is.
    pub of: Of,
    /// Its name (the seat's, the angle's, the corner's).
    pub name: &'a str,
    /// Its metrics with their values (`None`: the metric does not apply, e.g. the SEAT
    /// value of a point of the body).
    pub values: Vec<(&'static Metric, Option<f64>)>,
}

impl RideMetrics {
    /// Every item with its metrics from [`METRICS`], in the order of [`Of::ALL`]: what
    /// the CLI's table and JSON and Python's dict are written from.
    pub fn items(&self) -> Vec<Item<'_>> {
        let names = |kind: Of| -> Vec<&str> {
            match kind {
                Of::Seat => self.seats.iter().map(|s| s.seat.name.as_str()).collect(),
                Of::Rotation => self.rotations.iter().map(|r| r.name.as_str()).collect(),
                Of::Tire => self.tires.iter().map(|t| t.name.as_str()).collect(),
                Of::Strut => self.struts.iter().map(|s| s.name.as_str()).collect(),
            }
        };
        // Each item's values read as `value` reads them (the items of a kind have distinct
        // names: seats are checked so, the others are the car's angles and corners).
        let mut out = vec![];
        for kind in Of::ALL {
            for name in names(kind) {
                out.push(Item { of: kind, name, values: of(kind).map(|m| (m, self.value(m, name))).collect() });
            }
        }
        out
    }

    /// The value of `metric` for the item named `name` (`max`: the largest over the
    /// corners, for a tire or strut metric); `None` if there is no such item or the
    /// metric does not apply to it.
    pub fn value(&self, metric: &Metric, name: &str) -> Option<f64> {
        match metric.read {
            Read::Seat(f) => self.seats.iter().find(|s| s.seat.name == name).and_then(f),
            Read::Rotation(f) => self.rotations.iter().find(|r| r.name == name).map(f),
            Read::Tire(f) => pick(&self.tires, |t| &t.name, f, name),
            Read::Strut(f) => pick(&self.struts, |s| &s.name, f, name),
        }
    }
}

/// `read` of the item named `name` of `items`, or the largest over them for `max`.
fn pick<T>(items: &[T], name_of: fn(&T) -> &String, read: fn(&T) -> f64, name: &str) -> Option<f64> {
    if name == "max" {
        return items.iter().map(read).reduce(f64::max);
    }
    items.iter().find(|t| name_of(t) == name).map(read)
}

impl Metric {
    /// Its column in a study's results, for the item `what` (`wk_rms.driver`).
    pub fn column(&self, what: &str) -> String {
        format!("{}.{what}", self.name)
    }
}

/// The docs' outputs table (Markdown), made from [`METRICS`]: docs/studies.md holds it
/// between `<!-- outputs -->` markers, and tests/docs.rs keeps the page equal to it.
pub fn markdown() -> String {
    // A `|` inside a cell would end it: Markdown's escape.
    let cell = |s: &str| s.replace('|', "\\|");
    let mut s = String::from("| output | of | unit | meaning |\n|---|---|---|---|\n");
    for m in METRICS {
        s += &format!(
            "| `{}.{}` | {} | {} | {} |\n",
            m.name,
            cell(m.of.what()),
            m.of.plural(),
            m.unit,
            cell(m.description)
        );
    }
    s += "| `peak.<channel>` | channels | the channel's | largest \\|value\\| of any channel (`jounce channels`) over the window |\n";
    s += "| `rms.<channel>` | channels | the channel's | r.m.s. of any channel over the window |\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_every_kind_has_metrics() {
        for (i, m) in METRICS.iter().enumerate() {
            assert!(METRICS[..i].iter().all(|o| o.name != m.name), "{} twice", m.name);
            assert!(!m.unit.is_empty() && !m.description.is_empty());
        }
        for k in Of::ALL {
            assert!(of(k).count() > 0, "{k:?}");
        }
    }

    /// Each metric reads the field of its own name: a metric whose accessor read another
    /// field would give that field's value under its name. Every field is set to a
    /// distinct value, and each metric must find the value of the field it is named for.
    #[test]
    fn each_metric_reads_the_field_of_its_name() {
        use crate::run::Seat;
        let seat = SeatMetrics {
            seat: Seat::floor("s", 0.0, 0.0),
            wk_rms: 1.0,
            unweighted_rms: 2.0,
            vdv: 3.0,
            mtvv: 4.0,
            crest: 5.0,
            evdv: 6.0,
            vtv: 7.0,
            seat_value: Some(8.0),
        };
        let m = RideMetrics {
            from: 0.0,
            first: 0,
            duration: 1.0,
            dt: 1.0,
            seats: vec![seat],
            rotations: vec![RotationMetrics { name: "pitch".into(), we_rms: 9.0 }],
            tires: vec![TireMetrics { name: "front".into(), static_load: 10.0, tire_dynamic: 11.0, lift_off: 12.0 }],
            struts: vec![StrutMetrics {
                name: "front".into(),
                strut_rms: 13.0,
                strut_peak: 14.0,
                strut_compression: 15.0,
                strut_rebound: 16.0,
                stop_contact: 17.0,
            }],
        };
        // The fields by name, from their Debug form (what `{:?}` prints is the field names).
        let debug = format!("{m:?}");
        for metric in METRICS {
            let what = match metric.of {
                Of::Seat => "s",
                Of::Rotation => "pitch",
                _ => "front",
            };
            let v = m.value(metric, what).unwrap();
            let field = format!(
                "{}: {}",
                metric.name,
                if metric.name == "seat_value" { format!("Some({v:?})") } else { format!("{v:?}") }
            );
            assert!(debug.contains(&field), "{} reads {v}, not its field: {debug}", metric.name);
        }
        // A point of the body has no SEAT value; `max` over the corners.
        assert_eq!(m.value(metric("tire_dynamic").unwrap(), "max"), Some(11.0));
        assert_eq!(m.value(metric("tire_dynamic").unwrap(), "rear"), None);
    }
}
