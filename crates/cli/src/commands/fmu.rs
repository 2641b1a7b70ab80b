//! The `fmu` command: a case as an FMI 3.0 co-simulation FMU (crates/fmu), for the tools
//! that take a vehicle model that way (Simulink, Dymola, CarMaker, a HIL bench, fmpy).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use jounce_fmu::{FmuSpec, RoadMode};
use jounce_vehicles::spec::ProfileSpec;

use crate::args::{CaseArgs, FmiVersionArg, FmuRoadArg};
use crate::{output, BadInput};

/// What `jounce fmu` was asked for.
pub(crate) struct FmuArgs {
    pub(crate) case: CaseArgs,
    pub(crate) dt: f64,
    pub(crate) t_end: f64,
    pub(crate) road: FmuRoadArg,
    pub(crate) outputs: Option<Vec<String>>,
    pub(crate) fmi_version: FmiVersionArg,
    pub(crate) library: Option<PathBuf>,
    pub(crate) output: PathBuf,
}

/// The FMU's shared library: `--library`, else `libjounce_fmu.so` beside this executable
/// (where `cargo build --release -p jounce-fmu` puts it beside `jounce`).
fn library(given: Option<&Path>) -> Result<(PathBuf, Vec<u8>)> {
    let path = match given {
        Some(p) => p.to_path_buf(),
        None => {
            let exe = std::env::current_exe().context("finding the jounce executable")?;
            let dir = exe.parent().unwrap_or(Path::new("."));
            let candidates = [dir.join("libjounce_fmu.so"), dir.join("deps").join("libjounce_fmu.so")];
            match candidates.iter().find(|p| p.is_file()) {
                Some(p) => p.clone(),
                None => {
                    return Err(BadInput(format!(
                        "--library: the FMU's shared library is not beside {} (libjounce_fmu.so): build it with \
                         `cargo build --release -p jounce-fmu`, or name it with --library",
                        exe.display()
                    ))
                    .into())
                }
            }
        }
    };
    let bytes =
        std::fs::read(&path).map_err(|e| BadInput(format!("--library: cannot read {}: {e}", path.display())))?;
    if !bytes.starts_with(b"\x7fELF") {
        return Err(BadInput(format!(
            "--library = {}: not a shared library (an ELF file): the FMU's binary is jounce-fmu's cdylib",
            path.display()
        ))
        .into());
    }
    Ok((path, bytes))
}

/// `jounce fmu -o car.fmu`.
pub(crate) fn fmu(a: FmuArgs) -> Result<()> {
    // Everything is checked, and the archive made in memory, before the file is written:
    // the car first (a config that is no file or no car is the user's error, exit 2).
    let spec = a.case.car()?;
    let text = a.case.parameters()?;
    let origin = a.case.config.as_ref().map_or_else(|| "the preset".to_string(), |p| p.display().to_string());
    let mut car: toml::Table = toml::from_str(&text).map_err(|e| BadInput(format!("{origin}: {}", e.message())))?;
    // The road files the config names travel inside the FMU, under resources/roads/.
    // Each file once, under its own name (a second file of the same name gets its
    // track's prefix).
    let mut files: Vec<(String, Vec<u8>)> = vec![];
    let mut packed: Vec<(PathBuf, String)> = vec![];
    for (side, track) in [("left", Some(&spec.road.left)), ("right", spec.road.right.as_ref())] {
        if let Some(ProfileSpec::File { path, .. } | ProfileSpec::Crg { path, .. }) = track {
            // The car's paths are resolved from the config's folder already.
            let from = PathBuf::from(path);
            let inside = match packed.iter().find(|(p, _)| *p == from) {
                Some((_, inside)) => inside.clone(),
                None => {
                    let name =
                        Path::new(path).file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                    let mut inside = format!("roads/{name}");
                    if packed.iter().any(|(_, i)| *i == inside) {
                        inside = format!("roads/{side}-{name}");
                    }
                    let bytes = std::fs::read(&from)
                        .map_err(|e| BadInput(format!("road.{side}.path: cannot read {}: {e}", from.display())))?;
                    files.push((inside.clone(), bytes));
                    packed.push((from, inside.clone()));
                    inside
                }
            };
            jounce_vehicles::spec::dotted::set(&mut car, &format!("road.{side}.path"), toml::Value::String(inside))
                .map_err(BadInput)?;
        }
    }
    let mut case = toml::Table::new();
    let model_name = match a.case.layout() {
        jounce_vehicles::Layout::Quarter(axle) => {
            case.insert("corner".into(), axle.name().into());
            "quarter"
        }
        jounce_vehicles::Layout::Bicycle => "bicycle",
        jounce_vehicles::Layout::Full => "full",
    };
    case.insert("model".into(), model_name.into());
    if let Some(l) = &a.case.load_case {
        case.insert("load_case".into(), l.clone().into());
    }
    case.insert("dt".into(), a.dt.into());
    case.insert("t_end".into(), a.t_end.into());
    let road = match a.road {
        FmuRoadArg::Inside => RoadMode::Inside,
        FmuRoadArg::Inputs => RoadMode::Inputs,
    };
    let outputs = match a.outputs {
        Some(o) => o,
        None => jounce_fmu::default_outputs(&a.case.model()?.model),
    };
    let fmu_spec = FmuSpec { road, outputs, case, car };
    // The description is made from the resources as the library will read them: the
    // road files from a folder holding them under the names the FMU gives them.
    let staging = tempfile::tempdir().context("a temporary folder for the FMU's resources")?;
    for (name, bytes) in &files {
        let p = staging.path().join(name);
        std::fs::create_dir_all(p.parent().expect("a file in roads/"))?;
        std::fs::write(&p, bytes)?;
    }
    let described = jounce_fmu::describe(fmu_spec, staging.path()).map_err(|e| BadInput(e.to_string()))?;
    let (_, lib) = library(a.library.as_deref())?;
    let version = match a.fmi_version {
        FmiVersionArg::V2 => jounce_fmu::FmiVersion::V2,
        FmiVersionArg::V3 => jounce_fmu::FmiVersion::V3,
    };
    let bytes = jounce_fmu::package(&described, version, &lib, &files).map_err(|e| BadInput(e.to_string()))?;
    output::write_output(&a.output, |w| Ok(w.write_all(&bytes)?))
}
