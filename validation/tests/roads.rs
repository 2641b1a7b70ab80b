//! `validate` for the car a user brings, on every road kind a config can name and every
//! model: each row passes or says why it does not apply, never a false FAIL, never an
//! error; and a check made to fail to run is an error row among the others.

use jounce_validation::{validate, validate_with, Status};
use jounce_vehicles::spec::{ProfileSpec, RoadSpec};
use jounce_vehicles::{reference_case, Axle, Layout, VehicleSpec};

fn iso(class: &str, seed: u64) -> ProfileSpec {
    ProfileSpec::iso8608_class(class, 200.0, seed)
}

/// Every road kind: flat, sine, bump, smooth step, ISO 8608, a parallel ISO 8608 track,
/// a road file (written here: a 2 cm, 4 m swell sampled every 5 cm) and a track on an
/// OpenCRG surface (the same swell, as a grid).
fn roads(dir: &std::path::Path) -> Vec<(&'static str, RoadSpec)> {
    let file = dir.join("road.csv");
    let mut csv = String::from("station [m],height [mm]\n");
    for i in 0..=2000 {
        let x = 0.05 * i as f64;
        csv += &format!("{x},{}\n", 10.0 * (1.0 - (2.0 * std::f64::consts::PI * x / 4.0).cos()));
    }
    std::fs::write(&file, csv).unwrap();
    // And an OpenCRG surface: the swell across a 2-m wide grid, tilted 1 % to the left
    // (so the track at v = 0.4 m is 4 mm above the reference line's swell).
    let surface = dir.join("road.crg");
    let swell: Vec<f64> =
        (0..=2000).map(|i| 0.01 * (1.0 - (2.0 * std::f64::consts::PI * 0.05 * i as f64 / 4.0).cos())).collect();
    let tilted: Vec<Vec<f64>> =
        [-1.0, 0.0, 1.0].iter().map(|&v| swell.iter().map(|z| z + 0.01 * v).collect()).collect();
    let tracks: Vec<&[f64]> = tilted.iter().map(|t| t.as_slice()).collect();
    let crg = jounce_roads::crg::Crg::from_tracks(0.0, 0.05, vec![-1.0, 0.0, 1.0], &tracks).unwrap();
    std::fs::write(&surface, crg.to_bytes(jounce_roads::crg::Format::Ldfi, "a swell, tilted")).unwrap();
    let one = |p: ProfileSpec| RoadSpec { left: p, right: None };
    vec![
        ("flat", one(ProfileSpec::Flat {})),
        ("sine", reference_case().road),
        ("bump", one(ProfileSpec::Bump { height: 0.05, length: 2.0, start: 5.0 })),
        ("smooth_step", one(ProfileSpec::SmoothStep { height: 0.03, length: 1.0, start: 5.0 })),
        ("iso8608", one(iso("C", 1))),
        (
            "iso8608_parallel",
            RoadSpec { left: iso("C", 1), right: Some(ProfileSpec::Iso8608Parallel { track_width: None }) },
        ),
        ("file", one(ProfileSpec::File { path: file.to_string_lossy().into_owned(), column: None, footprint: None })),
        ("crg", one(ProfileSpec::Crg { path: surface.to_string_lossy().into_owned(), v: 0.4, footprint: None })),
    ]
}

fn on(road: &RoadSpec) -> VehicleSpec {
    let mut s = reference_case();
    s.road = road.clone();
    s
}

#[test]
fn every_check_passes_or_says_why_not_on_every_road_and_model() {
    let dir = tempfile::tempdir().unwrap();
    let mut bad = vec![];
    for (name, road) in roads(dir.path()) {
        for layout in [Layout::Quarter(Axle::Front), Layout::Bicycle, Layout::Full] {
            if road.right.is_some() && layout != Layout::Full {
                // Two tracks need the full car: the others refuse the config, by key.
                let e = validate(&on(&road), layout, name).unwrap_err().to_string();
                assert!(e.contains("road.right") && e.contains("full car"), "{e}");
                continue;
            }
            let r = validate(&on(&road), layout, name).unwrap();
            for c in &r.results {
                match c.status {
                    Status::Pass => {}
                    Status::NotApplicable if !c.note.is_empty() => {}
                    _ => bad.push(format!("{name} {layout}: {} {:?} {} {}", c.id, c.status, c.measured, c.note)),
                }
            }
            // Nothing is waved through: n/a only where the car or the road takes the
            // check's premise away — a car at rest on the flat road, two different
            // tracks under the full car.
            // (Every damper's row, one per corner, as "damping-law".)
            let mut na: Vec<&str> = r
                .results
                .iter()
                .filter(|c| c.status == Status::NotApplicable)
                .map(|c| if c.id.starts_with("damping-law/") { "damping-law" } else { c.id.as_str() })
                .collect();
            na.dedup();
            na.sort_unstable();
            let expected: &[&str] = match name {
                "flat" => &["damping-law", "energy/balance", "equivalence"],
                "iso8608_parallel" => &["equivalence", "frf", "modes", "paper"],
                _ => &[],
            };
            if na != expected {
                bad.push(format!("{name} {layout}: not applicable {na:?}, expected {expected:?}"));
            }
            assert!(r.passed(), "{}", r.table());
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn a_check_that_cannot_run_is_an_error_row_among_the_others() {
    let spec = reference_case();
    let whole = validate(&spec, Layout::Bicycle, "reference").unwrap();
    let r = validate_with(&spec, Layout::Bicycle, "reference", &["energy/balance"]).unwrap();
    let e: Vec<_> = r.results.iter().filter(|c| c.status == Status::Error).collect();
    assert_eq!(e.len(), 1, "{}", r.table());
    assert_eq!(e[0].id, "energy/balance");
    assert!(e[0].note.contains("made to fail to run"), "{}", e[0].note);
    // Every other row is there, as it is without the broken group.
    let others = |rep: &jounce_validation::Report| -> Vec<String> {
        rep.results.iter().filter(|c| c.id != "energy/balance").map(|c| format!("{} {:?}", c.id, c.status)).collect()
    };
    assert_eq!(others(&r), others(&whole));
    assert!(whole.passed() && !r.passed());
    assert!(r.table().contains("ERROR") && r.markdown().contains("could not run"));
    let json: serde_json::Value = serde_json::from_str(&r.json()).unwrap();
    let row = json["results"].as_array().unwrap().iter().find(|c| c["id"] == "energy/balance").unwrap();
    assert_eq!(row["status"], "error");
    assert_eq!(row["passed"], false);
    assert!(row["measured"].is_null());
}
