//! Errors raised while a model is built. Nothing in the hot path returns an error:
//! every invariant is checked here, once.

use thiserror::Error;

/// A value refused — the one shape of every parameter error of jounce (a car's, a study's,
/// a case's, a solver setting's, a road file's): where it is (a dotted path of keys), the
/// value as given, why, its unit, and where it was read. A library fills in the key as
/// far as it knows it; each caller prefixes its own part ([`ParamError::within`]) and the
/// edge that read a file adds the file and line ([`ParamError::read_at`]). Python's
/// exceptions carry the same fields.
#[derive(Debug, Clone, PartialEq, Error)]
pub struct ParamError {
    /// The path of keys to the value, dotted: `stiffness` inside a law,
    /// `front.spring.stiffness` in a car config, `case.dt` in a study, `--dt` on the CLI.
    pub key: String,
    /// The offending value, as written.
    pub value: String,
    /// Why it is refused.
    pub reason: String,
    /// The value's SI unit (`N/m`), where it has one.
    pub unit: Option<&'static str>,
    /// Where it was read (a file, and a line where one applies); boxed, so that a
    /// `Result` of it stays small.
    pub at: Option<Box<Place>>,
}

/// Where a value was read: a file (or `dict`, `preset`, `--flag`) and its line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Place {
    /// The file's path (or what stands for it: `reference preset`, `dict`).
    pub file: String,
    /// Its line, 1 the first, where one applies.
    pub line: Option<u64>,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(p) = &self.at {
            match p.line {
                Some(l) => write!(f, "{}:{l}: ", p.file)?,
                None => write!(f, "{}: ", p.file)?,
            }
        }
        match (self.key.is_empty(), self.value.is_empty()) {
            (true, _) => write!(f, "{}", self.reason),
            (false, true) => write!(f, "{}: {}", self.key, self.reason),
            (false, false) => write!(f, "{} = {}: {}", self.key, cut(&self.value), self.reason),
        }
    }
}

impl ParamError {
    /// A refused value `value` of `key`, and why.
    pub fn new(key: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        ParamError { key: key.into(), value: value.to_string(), reason: reason.into(), unit: None, at: None }
    }

    /// The same, with the value's unit.
    pub fn with_unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    /// The error with its key inside `prefix` (`stiffness` within `front.spring` is
    /// `front.spring.stiffness`; an indexed key joins without a dot: `stations[2]`).
    pub fn within(mut self, prefix: &str) -> Self {
        if !prefix.is_empty() {
            self.key = match (self.key.is_empty(), self.key.starts_with('[')) {
                (true, _) => prefix.to_string(),
                (false, true) => format!("{prefix}{}", self.key),
                (false, false) => format!("{prefix}.{}", self.key),
            };
        }
        self
    }

    /// The error with its key spelled by `spell` (a front end's own spelling: `--t-end`).
    pub fn spelled(mut self, spell: impl Fn(&str) -> String) -> Self {
        self.key = spell(&self.key);
        self
    }

    /// The error, read from `file` at `line`.
    pub fn read_at(mut self, file: impl Into<String>, line: Option<u64>) -> Self {
        self.at = Some(Box::new(Place { file: file.into(), line }));
        self
    }
}

/// Longest value an error message echoes \[characters\]; longer ones (a 100 000-point
/// table) are cut, with their length said.
pub const MAX_SHOWN: usize = 200;

/// `value`, or its first [`MAX_SHOWN`] characters and its length.
pub fn cut(value: &str) -> String {
    let n = value.chars().count();
    if n <= MAX_SHOWN {
        return value.to_string();
    }
    let head: String = value.chars().take(MAX_SHOWN).collect();
    format!("{head}… ({n} characters in all)")
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(what: &str, value: f64, unit: &'static str) -> Result<f64, ParamError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(what, value, format!("must be positive [{unit}]")).with_unit(unit))
    }
}

/// Checks that `value` is finite and not negative.
pub fn non_negative(what: &str, value: f64, unit: &'static str) -> Result<f64, ParamError> {
    finite(what, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(what, value, format!("must not be negative [{unit}]")).with_unit(unit))
    }
}

/// Checks that `value` is a finite number (not NaN, not infinite).
pub fn finite(what: &str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::new(what, value, "must be a finite number"))
    }
}

/// Why a model could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BuildError {
    /// A body, law or profile parameter is not physical.
    #[error("{owner}: {source}")]
    Param {
        /// The named item the parameter belongs to.
        owner: String,
        /// The parameter error.
        source: ParamError,
    },
    /// Two items share a name (names become output channels, so they must be unique).
    #[error("duplicate name `{name}`")]
    DuplicateName {
        /// The repeated name.
        name: String,
    },
    /// A point lies where its body cannot carry it (e.g. a lateral offset on a planar body).
    #[error("point [{x}, {y}] on body `{body}`: {reason}")]
    BadPoint {
        /// Body name.
        body: String,
        /// Longitudinal offset \[m\].
        x: f64,
        /// Lateral offset \[m\].
        y: f64,
        /// Why it is refused.
        reason: String,
    },
    /// An element whose measure touches no body degree of freedom.
    #[error("element `{element}` acts on no body")]
    ElementActsOnNoBody {
        /// Element name.
        element: String,
    },
    /// An element whose law gives a non-zero force at zero deflection although it is
    /// measured from static equilibrium (it would change the equilibrium after the fact).
    #[error("element `{element}` is measured from static equilibrium but its law gives {force} N there (must be 0)")]
    StaticOriginPreload {
        /// Element name.
        element: String,
        /// The law's force at zero deflection and rate \[N\].
        force: f64,
    },
    /// An element's law returned a non-finite force or derivative at the free configuration.
    #[error("element `{element}`: its law returned a non-finite value")]
    NonFiniteLaw {
        /// Element name.
        element: String,
    },
    /// The static equilibrium could not be found.
    #[error("static equilibrium not found: {reason}")]
    Equilibrium {
        /// What went wrong (singular stiffness: a body that nothing supports; no convergence).
        reason: String,
    },
    /// The design position is not well posed (unknowns and conditions do not match), or
    /// names a coordinate twice or one that does not exist.
    #[error("design position: {reason}")]
    Design {
        /// What is wrong, naming the coordinates and elements.
        reason: String,
    },
    /// A controller or commanded element that cannot work as given.
    #[error("controller `{controller}`: {reason}")]
    Control {
        /// The controller's (or commanded element's) name.
        controller: String,
        /// What is wrong.
        reason: String,
    },
    /// A model with no body.
    #[error("a model needs at least one body")]
    Empty,
}
