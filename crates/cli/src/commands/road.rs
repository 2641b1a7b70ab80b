//! The `road` command: a case's sampled road (a generated or read profile) as a road
//! file, which a config can then name (`{ type = "file", path = … }`) to run the same
//! road again, bit for bit, on any machine — or, to a `.crg` path, as an ASAM OpenCRG
//! surface (`{ type = "crg", path = …, v = … }`) for the tools that read those.

use std::path::PathBuf;

use anyhow::Result;
use jounce_mbd::Profile;

use crate::args::CaseArgs;
use crate::{output, BadInput};

/// `jounce road -o FILE`: the case's tracks, `left` and (where the model has a second
/// track) `right`, as CSV.
pub(crate) fn road(case: CaseArgs, out: PathBuf) -> Result<()> {
    let model = case.model()?;
    let mut columns: Vec<(&str, &jounce_mbd::road::Sampled)> = vec![];
    for (name, track) in ["left", "right"].into_iter().zip(model.tracks()) {
        match track.profile() {
            Profile::Sampled(s) => columns.push((name, s)),
            other => {
                return Err(BadInput(format!(
                    "road.{name} is not a sampled road (it is {}): only generated (iso8608) and file roads are \
                     written as files",
                    other.kind()
                ))
                .into())
            }
        }
    }
    let stations = columns[0].1.stations();
    if columns.iter().any(|(_, s)| s.stations() != stations) {
        return Err(
            BadInput("the two tracks are sampled at different stations: one file cannot hold both".into()).into()
        );
    }
    let heights: Vec<(&str, &[f64])> = columns.iter().map(|(n, s)| (*n, s.heights())).collect();
    if out.extension().is_some_and(|e| e.eq_ignore_ascii_case("crg")) {
        let half = 0.5 * case.spec()?.body.track_front;
        let bytes = crg(stations, &heights, half)?;
        return output::write_output(&out, |w| Ok(w.write_all(&bytes)?));
    }
    output::write_output(&out, |w| Ok(jounce_roads::file::write(w, stations, &heights)?))
}

/// The tracks as an OpenCRG surface (KDBI: the heights' bits kept): the right track at
/// `v = −half`, the left at `+half` (one track: under both), on cross sections
/// `stations[0] + i·Δ`, which must be the stations (evenly spaced).
fn crg(stations: &[f64], heights: &[(&str, &[f64])], half: f64) -> Result<Vec<u8>> {
    let du = stations[1] - stations[0];
    let first = stations[0];
    if let Some(i) = stations.iter().enumerate().position(|(i, &x)| x != first + i as f64 * du) {
        return Err(BadInput(format!(
            "station {} m is not {first} + {i}·{du} m: an OpenCRG grid is evenly spaced; resample the road",
            stations[i]
        ))
        .into());
    }
    let left = heights[0].1;
    let right = heights.get(1).map_or(left, |h| h.1);
    let surface = jounce_roads::crg::Crg::from_tracks(first, du, vec![-half, half], &[right, left])
        .map_err(|e| BadInput(e.to_string()))?;
    Ok(surface.to_bytes(
        jounce_roads::crg::Format::Kdbi,
        &format!(
            "written by jounce {}: the right track at v = {}, the left at v = {half}",
            env!("CARGO_PKG_VERSION"),
            -half
        ),
    ))
}
