//! Roads as surfaces: every road kind yields its tracks by lateral offset, and each
//! track is what the road's own generator or reader gives for that line, bit for bit.

use std::path::PathBuf;

use jounce_mbd::Profile;
use jounce_roads::{crg, Iso8608, RoadClass, Surface};

fn heights(p: &Profile) -> Vec<u64> {
    match p {
        Profile::Sampled(s) => s.heights().iter().map(|h| h.to_bits()).collect(),
        other => panic!("a sampled track, not {}", other.kind()),
    }
}

fn road() -> Iso8608 {
    Iso8608::class(RoadClass::C, 100.0, 11)
}

#[test]
fn a_uniform_surface_is_the_same_profile_under_every_line() {
    let sine = Profile::Sine { amplitude: 0.03, wavelength: 5.5, start: 0.0 };
    let s = Surface::Uniform(sine.clone());
    for v in [-0.77, 0.0, 0.77, 12.0] {
        assert_eq!(format!("{:?}", s.track(v).unwrap()), format!("{sine:?}"));
    }
    assert!(s.track(f64::NAN).unwrap_err().to_string().contains("finite"));
}

#[test]
fn an_iso8608_surface_is_its_road_and_the_parallel_tracks_beside_it() {
    let r = road();
    // The tracks of a car 1.539 m wide, the generated road under its left wheels.
    let w = 1.539;
    let half = 0.5 * w;
    let s = Surface::Iso8608 { road: r.clone(), v0: half };
    // Its own line: the generated road.
    assert!(heights(&s.track(half).unwrap()) == heights(&Profile::Sampled(r.profile().unwrap())));
    // The line w to the right: the parallel track at that distance, as generated.
    let (_, right) = r.parallel_tracks(w).unwrap();
    assert!(heights(&s.track(half - w).unwrap()) == right.iter().map(|h| h.to_bits()).collect::<Vec<_>>());
    // The pair model knows distances, not sides (a line as far to the left would be
    // the same track): a line at another distance is another track.
    assert!(heights(&s.track(half - 1.0).unwrap()) != heights(&s.track(half - w).unwrap()));
}

#[test]
fn an_opencrg_surface_is_the_grid_along_any_line() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opencrg/handmade_banked.crg");
    let c = crg::read(&path).unwrap();
    let s = Surface::Crg(c.clone());
    for v in [-1.0, 0.0, 0.4, 2.5] {
        assert!(heights(&s.track(v).unwrap()) == heights(&Profile::Sampled(c.track(v).unwrap())), "v = {v}");
    }
    // Banked: a line to the left is another track than one to the right.
    assert!(heights(&s.track(-1.0).unwrap()) != heights(&s.track(1.0).unwrap()));
}
