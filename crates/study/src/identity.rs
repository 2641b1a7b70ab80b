//! A study's identity: everything that defines a row of its results except the
//! design's factor values (which each row carries and a resume checks bit for bit).
//!
//! A results file records only factor values, so without this a rerun after a change
//! of `t_end`, the seat, the solver, the road or the base car would keep the old rows
//! beside new ones ("4 already done, 4 run") and mix two setups in one table. The
//! identity is written beside the results (`<results>.identity`, JSON) before the first
//! design runs, checked before a resume and before a merge, and a mismatch is refused
//! naming what differs.
//!
//! It is a flat map of dotted names to canonical text: the base car's resolved values
//! (`car.…`, the case's speed and road applied, the factors' own keys left out, since
//! each design sets them), the contents of the road files it reads (`car.road.….path`
//! gets a `#fnv64` twin), the case (`case.…`), the seats, the factor keys and the
//! outputs, and the version of the program (its physics) and of its metrics
//! (`jounce_ride::METRICS_REVISION`). Two setups with the same map
//! make the same rows.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::StudyError;
use crate::spec::Study;

/// The identity of a study: dotted names to canonical values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Identity(pub BTreeMap<String, String>);

/// The file beside `results` that holds its identity.
pub fn identity_path(results: &Path) -> PathBuf {
    beside(results, ".identity")
}

/// `path` with `suffix` appended to its file name (`r.csv` → `r.csv.lock`): a file that
/// belongs to it, in its folder.
pub fn beside(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// FNV-1a, 64 bits: a stable digest (the standard library's hasher may change between
/// Rust releases), enough to tell two setups apart, not a security measure.
pub fn fnv64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
}

fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                flatten(&format!("{prefix}.{k}"), v, out);
            }
        }
        toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => {
            for (i, v) in a.iter().enumerate() {
                flatten(&format!("{prefix}.{i}"), v, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

impl Study {
    /// This study's identity (see the module docs).
    pub fn identity(&self) -> Identity {
        let mut m = BTreeMap::new();
        m.insert("jounce".to_string(), env!("CARGO_PKG_VERSION").to_string());
        m.insert("metrics".to_string(), jounce_ride::METRICS_REVISION.to_string());
        let mut car = BTreeMap::new();
        flatten("car", &toml::Value::Table(self.base.clone()), &mut car);
        let factor_keys: Vec<String> = self.factors.iter().map(|f| format!("car.{}", f.key)).collect();
        for (k, v) in car {
            // A factor's base value never reaches a row: every design sets it.
            if factor_keys.iter().any(|f| k == *f || k.starts_with(&format!("{f}."))) {
                continue;
            }
            if k.starts_with("car.road.") && k.ends_with(".path") {
                let file: String = v.trim_matches('"').to_string();
                let digest =
                    match jounce_io::read_bytes(&self.dir.join(&file), jounce_roads::file::FILE_LIMIT, "a road file") {
                        Ok(bytes) => format!("{:016x}", fnv64(&bytes)),
                        Err(e) => format!("unreadable: {}", e.reason),
                    };
                m.insert(format!("{k}#fnv64"), digest);
            }
            m.insert(k, v);
        }
        // What the case records does not change a row, so it is not part of the identity.
        for (k, v) in self.case.identity().into_iter().filter(|(k, _)| *k != "record") {
            m.insert(format!("case.{k}"), v);
        }
        let seats: Vec<String> = self.seats.iter().map(|s| format!("{}@{},{}", s.name, s.x, s.y)).collect();
        m.insert("seats".into(), seats.join(" "));
        m.insert("factors".into(), self.keys().join(" "));
        m.insert("outputs".into(), self.output_names().join(" "));
        // Only a study with scenarios has this key (and only a search the next): the identity
        // of one without is as it was.
        if !self.scenarios.is_empty() {
            let sc: Vec<String> = self
                .scenarios
                .iter()
                .map(|s| s.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(","))
                .collect();
            m.insert("scenarios".into(), sc.join(" "));
        }
        if !self.check.is_empty() {
            let sc: Vec<String> = self
                .check
                .iter()
                .map(|s| s.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(","))
                .collect();
            m.insert("check".into(), sc.join(" "));
        }
        if let Some(o) = &self.optimizer {
            m.insert("optimizer".into(), format!("{:?}", o.spec));
        }
        Identity(m)
    }
}

impl Identity {
    /// The digest of the whole map.
    pub fn fingerprint(&self) -> String {
        let text: String = self.0.iter().map(|(k, v)| format!("{k}={v}\n")).collect();
        format!("{:016x}", fnv64(text.as_bytes()))
    }

    /// As JSON: the fingerprint and the map.
    pub fn to_json(&self) -> String {
        let mut o = serde_json::Map::new();
        o.insert("fingerprint".into(), self.fingerprint().into());
        o.insert(
            "identity".into(),
            serde_json::Value::Object(self.0.iter().map(|(k, v)| (k.clone(), v.clone().into())).collect()),
        );
        serde_json::to_string_pretty(&serde_json::Value::Object(o)).expect("a map of strings serializes") + "\n"
    }

    /// Reads the identity of `results` (its `.identity` file).
    pub fn read(results: &Path) -> Result<Identity, StudyError> {
        let path = identity_path(results);
        let bad = |reason: String| StudyError::Results { path: results.display().to_string(), line: None, reason };
        let text = jounce_io::read_text(&path, crate::spec::CONFIG_LIMIT, "an identity file").map_err(|e| {
            bad(format!(
                "its identity file {} cannot be read ({}): without it nothing says which setup made these rows; \
                 remove the results, or write elsewhere with -o",
                path.display(),
                e.reason
            ))
        })?;
        let v: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad(format!("its identity file {} is not jounce's: {e}", path.display())))?;
        let map = v["identity"]
            .as_object()
            .ok_or_else(|| bad(format!("its identity file {} has no `identity` object", path.display())))?;
        Ok(Identity(map.iter().map(|(k, v)| (k.clone(), v.as_str().unwrap_or_default().to_string())).collect()))
    }

    /// What differs between `self` (this study) and `other` (a file's), up to `limit`
    /// entries: `name (file: x, now: y)`.
    pub fn differences(&self, other: &Identity, limit: usize) -> Vec<String> {
        let none = "(absent)".to_string();
        let mut keys: Vec<&String> = self.0.keys().chain(other.0.keys()).collect();
        keys.sort();
        keys.dedup();
        keys.into_iter()
            .filter(|k| self.0.get(*k) != other.0.get(*k))
            .take(limit)
            .map(|k| {
                format!("{k} (file: {}, now: {})", other.0.get(k).unwrap_or(&none), self.0.get(k).unwrap_or(&none))
            })
            .collect()
    }

    /// Refuses `results` unless its identity is `self`.
    pub fn check(&self, results: &Path) -> Result<(), StudyError> {
        let theirs = Identity::read(results)?;
        if theirs == *self {
            return Ok(());
        }
        let all = self.differences(&theirs, usize::MAX);
        let (d, n) = (&all[..all.len().min(8)], all.len());
        Err(StudyError::Results {
            path: results.display().to_string(),
            line: None,
            reason: format!(
                "made by another setup, so its rows are not this study's: {}{}; remove it (and its .identity), or \
                 write elsewhere with -o",
                d.join(", "),
                if n > d.len() { format!(" and {} more", n - d.len()) } else { String::new() }
            ),
        })
    }
}
