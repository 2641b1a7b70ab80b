//! The `road` command: a case's sampled road (a generated or read profile) as a road
//! file, which a config can then name (`{ type = "file", path = … }`) to run the same
//! road again, bit for bit, on any machine.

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
    output::write_output(&out, |w| Ok(jounce_roads::file::write(w, stations, &heights)?))
}
