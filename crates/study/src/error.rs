//! What can go wrong with a study before or around its runs (a design's own failure is
//! a row of the results, never one of these).

use thiserror::Error;

/// A study that cannot be run, resumed or merged.
#[derive(Debug, Error)]
pub enum StudyError {
    /// The study file or its base config could not be read (bad input).
    #[error("{path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// A results file could not be written (or read while writing).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// The study file is not valid TOML or has an unknown or missing key.
    #[error(transparent)]
    Parse(jounce_vehicles::error::ParseError),
    /// A setting of the study with a value it cannot take (its key dotted in the study
    /// file: `factors[1].range`).
    #[error(transparent)]
    Invalid(jounce_mbd::ParamError),
    /// The factors do not name config keys of a number (set at the first design's
    /// values, the base car no longer parses).
    #[error("the factors ({keys}) are not all config keys of a number: {source}")]
    Factor {
        /// The factors' keys.
        keys: String,
        /// The config's error.
        source: Box<jounce_vehicles::ConfigError>,
    },
    /// The base config itself is not a car.
    #[error("the base config: {source}")]
    Base {
        /// The config's error.
        source: Box<jounce_vehicles::ConfigError>,
    },
    /// A results file that is not this study's (another header, other factor values at
    /// a design, a design twice, a design missing from a merge).
    #[error("{path}{}: {reason}", line.map(|l| format!(" line {l}")).unwrap_or_default())]
    Results {
        /// The file.
        path: String,
        /// The line, where one is at fault.
        line: Option<u64>,
        /// Why.
        reason: String,
    },
    /// Writing the Parquet table failed.
    #[error("{path}: writing Parquet: {message}")]
    Parquet {
        /// The file.
        path: String,
        /// The writer's message.
        message: String,
    },
    /// The run was stopped (the caller's stop flag); finished batches are saved.
    #[error("stopped after {done} of {total} designs; the results so far are saved, and a rerun resumes")]
    Stopped {
        /// Designs done (in this shard).
        done: usize,
        /// Designs in this shard.
        total: usize,
    },
}

impl StudyError {
    /// The study file's error `e` in `text` (read from `origin`), with the key, value and
    /// line it is about where they can be found, as a car config's are.
    pub fn parse(origin: &str, text: &str, e: &toml::de::Error) -> Self {
        StudyError::Parse(jounce_vehicles::error::ParseError::new(origin, text, e))
    }

    /// The error in the one parameter-error shape (key, value, reason, unit, where it was
    /// read), as [`jounce_vehicles::ConfigError::fields`] gives a car's: a factor's or the
    /// base car's error is the config's own; a results file's names its line.
    pub fn fields(&self) -> Option<jounce_mbd::ParamError> {
        use jounce_mbd::ParamError;
        match self {
            StudyError::Invalid(e) => Some(e.clone()),
            StudyError::Parse(p) => Some(p.fields()),
            StudyError::Factor { source, .. } | StudyError::Base { source } => source.fields(),
            StudyError::Read { path, source } => {
                Some(ParamError::new("", "", source.to_string()).read_at(path.clone(), None))
            }
            StudyError::Results { path, line, reason } => {
                Some(ParamError::new("", "", reason.clone()).read_at(path.clone(), *line))
            }
            StudyError::Io { .. } | StudyError::Parquet { .. } | StudyError::Stopped { .. } => None,
        }
    }
}
