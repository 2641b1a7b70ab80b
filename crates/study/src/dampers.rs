//! The damper comparison of docs/dampers.md: the seed paper's question — which shock
//! absorber gives "both wheel-road adherence and passengers comfort" — asked of four
//! damper families on the reference bicycle, each scaled over a range, on the
//! reference sine and on a class-C road.
//!
//! Every point is a one-design [`Study`] run by [`crate::run::evaluate`], the code every
//! study design goes through (build, compile where it pays, RK4, ride metrics), so a
//! point here is what `jounce study run` gives for the same car.

use std::path::PathBuf;

use jounce_vehicles::spec::{DamperShape, DamperSpec, SwitchRule};

use crate::output::Output;
use crate::spec::Study;
use jounce_case::CaseSpec;

/// A damper family, at its nominal coefficients times a scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    /// `F = c·v`, c = 1200 N·s/m nominal.
    PassiveLinear,
    /// `F = c·v·|v|`, c = 3000 N·s²/m² nominal: the reference case's damper.
    PassiveQuadratic,
    /// Niculescu's self-adjustable damper: quadratic, its coefficient stepped at three
    /// hole edges along the stroke (harder the deeper it is compressed).
    Stepped,
    /// Continuous skyhook on a linear valve between 300 and 3500 N·s/m (c_sky 2500
    /// N·s/m), sampled at 500 Hz through a 40-Hz valve lag.
    Skyhook,
}

/// Hole edges of the stepped damper \[m\] along the stroke from the design position.
pub const HOLES: [f64; 3] = [-0.008, 0.002, 0.009];
/// The stepped damper's zone coefficients in compression and rebound [N·s²/m²].
pub const STEPPED: ([f64; 4], [f64; 4]) = ([4500.0, 3000.0, 2200.0, 1800.0], [6000.0, 4200.0, 3200.0, 2600.0]);

impl Family {
    /// Every family, in the order of the table.
    pub const ALL: [Family; 4] = [Family::PassiveLinear, Family::PassiveQuadratic, Family::Stepped, Family::Skyhook];

    /// Short name (the results' `family` column).
    pub fn name(self) -> &'static str {
        match self {
            Family::PassiveLinear => "passive_linear",
            Family::PassiveQuadratic => "passive_quadratic",
            Family::Stepped => "stepped",
            Family::Skyhook => "skyhook",
        }
    }

    /// The damper at `scale` times the nominal coefficients (every coefficient: both
    /// zones' of the stepped damper, the skyhook valve's bounds and gain).
    pub fn damper(self, scale: f64) -> DamperSpec {
        match self {
            Family::PassiveLinear => DamperSpec::Linear { c: 1200.0 * scale },
            Family::PassiveQuadratic => DamperSpec::Quadratic { c: 3000.0 * scale },
            Family::Stepped => DamperSpec::PositionStepped {
                law: DamperShape::Quadratic,
                holes: HOLES.to_vec(),
                c: STEPPED.0.iter().map(|c| c * scale).collect(),
                rebound: Some(STEPPED.1.iter().map(|c| c * scale).collect()),
                hole_width: 0.0,
            },
            Family::Skyhook => DamperSpec::Skyhook {
                law: DamperShape::Linear,
                rule: SwitchRule::Continuous,
                c_min: 300.0 * scale,
                c_max: 3500.0 * scale,
                c_sky: Some(2500.0 * scale),
                sample_hz: 500.0,
                bandwidth_hz: 40.0,
            },
        }
    }
}

/// A road of the comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Road {
    /// The reference case: a 3 cm, 3 Hz sine at 60 km/h, 6 s with the first left out.
    Sine,
    /// ISO 8608 class C (seed 1) at 80 km/h, 20 s with the first left out.
    ClassC,
}

impl Road {
    /// Both, in the order of the table.
    pub const ALL: [Road; 2] = [Road::Sine, Road::ClassC];

    /// Short name (the results' `road` column).
    pub fn name(self) -> &'static str {
        match self {
            Road::Sine => "sine",
            Road::ClassC => "class_c",
        }
    }

    fn case(self) -> CaseSpec {
        let (t_end, speed_kmh, road) = match self {
            Road::Sine => (6.0, None, None),
            Road::ClassC => {
                let road: toml::Table =
                    toml::from_str("left = { type = \"iso8608\", class = \"C\", length = 500.0, seed = 1 }")
                        .expect("a road table");
                (20.0, Some(80.0), Some(road))
            }
        };
        CaseSpec { t_end, speed_kmh, road, ..CaseSpec::default() }
    }
}

/// A load of the comparison: the car as built, or laden by a load case.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// The reference car at its design load (the paper's 1276 kg body), standing at its
    /// design position.
    Design,
    /// The same car with [`LADEN`] aboard: it sinks 19 mm at the front struts and 45 mm
    /// at the rear, past the stepped damper's first hole (8 mm into compression).
    Laden,
}

/// The laden load case: four passengers of 75 kg (one beside the driver, x = 0.3 m; three
/// behind, x = −0.6 m) and 100 kg of luggage in the boot (x = −2.0 m), from the empty
/// body's CG: +400 kg. (The issue's +300 kg of luggage with four passengers, 600 kg, puts
/// the reference car's rear struts 62 mm deep, on their jounce stops at rest.)
pub const LADEN: &str = "[[load_case]]\nname = \"laden\"\npayload = [{ mass = 75.0, x = 0.3 }, { mass = 225.0, x = \
                         -0.6 }, { mass = 100.0, x = -2.0 }]\n";

impl Load {
    /// Both, in the order of the table.
    pub const ALL: [Load; 2] = [Load::Design, Load::Laden];

    /// Short name (the results' `load` column).
    pub fn name(self) -> &'static str {
        match self {
            Load::Design => "design",
            Load::Laden => "laden",
        }
    }
}

/// The outputs of every point, in the results' column order: comfort (Wk r.m.s. at a
/// driver's seat 0.5 m ahead of the empty body's CG), road holding (dynamic tire load
/// r.m.s. over static, worse axle, then each), working space (strut r.m.s., worse axle),
/// the time a tire spends off the road and a strut on its stops (worse axle) \[s\].
pub const OUTPUTS: [&str; 7] = [
    "wk_rms.driver",
    "tire_dynamic.max",
    "tire_dynamic.front",
    "tire_dynamic.rear",
    "strut_rms.max",
    "lift_off.max",
    "stop_contact.max",
];

/// One point of the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Family.
    pub family: Family,
    /// Road.
    pub road: Road,
    /// Load.
    pub load: Load,
    /// Scale of the nominal coefficients \[-\].
    pub scale: f64,
    /// [`OUTPUTS`], or why the point failed.
    pub values: Result<Vec<f64>, String>,
}

/// The one-design study of `family` at `scale` on `road`, carrying `load`.
pub fn study(family: Family, road: Road, load: Load, scale: f64) -> Result<Study, String> {
    let text = jounce_vehicles::REFERENCE_TOML;
    let mut base: toml::Table = toml::from_str(text).expect("the preset parses");
    if load == Load::Laden {
        let laden: toml::Table = toml::from_str(LADEN).expect("the load case parses");
        base.extend(laden);
        base.insert("load".into(), toml::Value::String("laden".into()));
    }
    let damper = toml::Value::try_from(family.damper(scale)).map_err(|e| e.to_string())?;
    for axle in ["front", "rear"] {
        crate::spec::set(&mut base, &format!("{axle}.damper"), damper.clone())?;
    }
    let case = road.case();
    case.apply_car(&mut base);
    let seats = vec![jounce_ride::Seat::floor("driver", 0.5, 0.0)];
    let spec = jounce_vehicles::VehicleSpec::from_table(base.clone(), "reference preset", &PathBuf::new())
        .map_err(|e| e.to_string())?;
    let model = jounce_vehicles::build(&spec, case.layout().map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
    let outputs = OUTPUTS.iter().map(|o| Output::parse(o, &model, &seats)).collect::<Result<Vec<_>, _>>()?;
    let labels = outputs.iter().map(|o| o.describe(&model)).map(|(u, w)| format!("{w} [{u}]")).collect();
    Ok(Study {
        origin: format!("{} on {}, {} load, at {scale}", family.name(), road.name(), load.name()),
        dir: PathBuf::new(),
        base,
        case,
        seats,
        factors: vec![],
        points: vec![vec![]],
        outputs,
        labels,
        inputs: vec![],
        optimizer: None,
        scenarios: vec![],
        check: vec![],
    })
}

/// Runs one point.
pub fn point(family: Family, road: Road, load: Load, scale: f64) -> Point {
    let values = crate::run::guarded(|| {
        crate::run::evaluate(
            &study(family, road, load, scale).map_err(crate::run::Failure::Infeasible)?,
            &[],
            false,
            None,
        )
    })
    .map_err(|f| f.to_string());
    Point { family, road, load, scale, values }
}

/// `n` scales spaced evenly in log from 1/4 to 4 (the nominal, 1, among them for odd `n`).
pub fn scales(n: usize) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![1.0],
        _ => (0..n).map(|k| 0.25 * 16f64.powf(k as f64 / (n - 1) as f64)).collect(),
    }
}

/// Every family at every load on every road at every scale, in that order (loads
/// outermost), run on `threads` threads (0: one per core); the same points whatever the
/// number.
pub fn comparison(scales: &[f64], threads: usize) -> Result<Vec<Point>, String> {
    use rayon::prelude::*;
    let mut jobs: Vec<(Family, Road, Load, f64)> = vec![];
    for &l in &Load::ALL {
        for &r in &Road::ALL {
            for &f in &Family::ALL {
                jobs.extend(scales.iter().map(|&s| (f, r, l, s)));
            }
        }
    }
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    Ok(pool.install(|| jobs.into_par_iter().map(|(f, r, l, s)| point(f, r, l, s)).collect()))
}

/// Reads what [`to_csv`] wrote.
pub fn from_csv(text: &str) -> Result<Vec<Point>, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = r.headers().map_err(|e| e.to_string())?.iter().map(String::from).collect();
    if head != header() {
        return Err(format!("header {head:?} is not the comparison's {:?}", header()));
    }
    let mut out = vec![];
    for (i, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| format!("row {}: {e}", i + 1))?;
        let by_name = |n: &str, all: &[&'static str]| all.iter().position(|a| *a == n);
        let fams: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
        let roads: Vec<&str> = Road::ALL.iter().map(|r| r.name()).collect();
        let family =
            by_name(&rec[0], &fams).map(|k| Family::ALL[k]).ok_or(format!("row {}: family {}", i + 1, &rec[0]))?;
        let road = by_name(&rec[1], &roads).map(|k| Road::ALL[k]).ok_or(format!("row {}: road {}", i + 1, &rec[1]))?;
        let loads: Vec<&str> = Load::ALL.iter().map(|l| l.name()).collect();
        let load = by_name(&rec[2], &loads).map(|k| Load::ALL[k]).ok_or(format!("row {}: load {}", i + 1, &rec[2]))?;
        let num = |s: &str| s.parse::<f64>().map_err(|e| format!("row {}: `{s}`: {e}", i + 1));
        let scale = num(&rec[3])?;
        let error = &rec[4 + OUTPUTS.len()];
        let values = if error.is_empty() {
            Ok((4..4 + OUTPUTS.len()).map(|k| num(&rec[k])).collect::<Result<Vec<_>, _>>()?)
        } else {
            Err(error.to_string())
        };
        out.push(Point { family, road, load, scale, values });
    }
    Ok(out)
}

/// Three significant figures.
fn sig3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// The nominal designs (scale 1) as a Markdown table: comfort and road holding on each
/// road at each load, and each against the reference damper (passive quadratic) on that
/// road at that load.
pub fn table(points: &[Point]) -> String {
    let nominal = |f: Family, r: Road, l: Load| {
        points
            .iter()
            .find(|p| p.family == f && p.road == r && p.load == l && p.scale == 1.0)
            .and_then(|p| p.values.as_ref().ok())
    };
    let mut s = String::from(
        "| damper | load | sine: comfort [m/s²] | sine: road holding [-] | class C: comfort [m/s²] | class C: road holding [-] |\n\
         |---|---|---:|---:|---:|---:|\n",
    );
    for (l, f) in Load::ALL.iter().flat_map(|&l| Family::ALL.iter().map(move |&f| (l, f))) {
        s.push_str(&format!("| {} | {} |", f.name(), l.name()));
        for r in Road::ALL {
            let reference = nominal(Family::PassiveQuadratic, r, l);
            for k in [0, 1] {
                let cell = match (nominal(f, r, l), reference) {
                    (Some(v), Some(base)) if f != Family::PassiveQuadratic => {
                        format!(" {} ({:+.0} %) |", sig3(v[k]), 100.0 * (v[k] / base[k] - 1.0))
                    }
                    (Some(v), _) => format!(" {} |", sig3(v[k])),
                    (None, _) => " failed |".into(),
                };
                s.push_str(&cell);
            }
        }
        s.push('\n');
    }
    s
}

/// The header of [`to_csv`].
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = ["family", "road", "load", "scale"].iter().map(|s| s.to_string()).collect();
    h.extend(OUTPUTS.iter().map(|s| s.to_string()));
    h.push("error".into());
    h
}

/// The points as CSV, numbers shortest round-trip.
pub fn to_csv(points: &[Point]) -> String {
    let mut w = csv::Writer::from_writer(vec![]);
    w.write_record(header()).expect("in memory");
    for p in points {
        let mut rec = vec![
            p.family.name().to_string(),
            p.road.name().to_string(),
            p.load.name().to_string(),
            p.scale.to_string(),
        ];
        match &p.values {
            Ok(v) => {
                rec.extend(v.iter().map(|x| x.to_string()));
                rec.push(String::new());
            }
            Err(e) => {
                rec.extend(OUTPUTS.iter().map(|_| String::new()));
                rec.push(e.clone());
            }
        }
        w.write_record(rec).expect("in memory");
    }
    String::from_utf8(w.into_inner().expect("in memory")).expect("UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_reads_back_and_the_table_compares_with_the_reference() {
        let pts = vec![
            Point {
                family: Family::PassiveQuadratic,
                road: Road::Sine,
                load: Load::Design,
                scale: 1.0,
                values: Ok(vec![1.0, 0.2, 0.1, 0.2, 0.01, 0.0, 0.0]),
            },
            Point {
                family: Family::Skyhook,
                road: Road::Sine,
                load: Load::Design,
                scale: 1.0,
                values: Ok(vec![0.75, 0.25, 0.1, 0.25, 0.02, 0.1, 0.0]),
            },
            Point {
                family: Family::Skyhook,
                road: Road::ClassC,
                load: Load::Laden,
                scale: 0.25,
                values: Err("the run failed".into()),
            },
        ];
        assert_eq!(from_csv(&to_csv(&pts)).unwrap(), pts);
        let t = table(&pts);
        // 0.75 against 1.0: −25 %; 0.25 against 0.2: +25 %; class C has no nominal point.
        assert!(t.contains("| skyhook | design | 0.750 (-25 %) | 0.250 (+25 %) | failed | failed |"), "{t}");
        assert!(t.contains("| passive_quadratic | design | 1.00 | 0.200 |"), "{t}");
        assert!(t.contains("| skyhook | laden | failed | failed | failed | failed |"), "{t}");
        assert!(from_csv("family,road\n").is_err());
    }

    #[test]
    fn scales_run_from_a_quarter_to_four_through_one() {
        let s = scales(9);
        assert_eq!(s.len(), 9);
        assert_eq!(s[0], 0.25);
        assert!((s[4] - 1.0).abs() < 1e-15 && (s[8] - 4.0).abs() < 1e-14, "{s:?}");
        assert_eq!(scales(1), [1.0]);
    }

    #[test]
    fn the_nominal_quadratic_family_is_the_reference_car() {
        let s = study(Family::PassiveQuadratic, Road::Sine, Load::Design, 1.0).unwrap();
        let text = jounce_vehicles::PRESETS[0].1;
        let reference: toml::Table = toml::from_str(text).unwrap();
        assert_eq!(s.base, reference);
        // Scaled, only the dampers change.
        let half = study(Family::PassiveQuadratic, Road::Sine, Load::Design, 0.5).unwrap();
        assert_eq!(crate::spec::get(&half.base, "front.damper.c").and_then(|v| v.as_float()), Some(1500.0));
        assert_eq!(crate::spec::get(&half.base, "rear.damper.c").and_then(|v| v.as_float()), Some(1500.0));
    }
}
