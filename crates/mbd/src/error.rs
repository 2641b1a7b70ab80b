//! Errors raised while a model is built. Nothing in the hot path returns an error:
//! every invariant is checked here, once.

use thiserror::Error;

/// A parameter of a body, law, profile or element that is not physical.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{what} = {value}: {reason}")]
pub struct ParamError {
    /// Name of the parameter, e.g. `stiffness`.
    pub what: String,
    /// The offending value, as written.
    pub value: String,
    /// Why it is refused.
    pub reason: String,
}

impl ParamError {
    /// Builds a parameter error.
    pub fn new(what: impl Into<String>, value: impl ToString, reason: impl Into<String>) -> Self {
        ParamError { what: what.into(), value: value.to_string(), reason: reason.into() }
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn positive(what: &str, value: f64, unit: &str) -> Result<f64, ParamError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(what, value, format!("must be positive [{unit}]")))
    }
}

/// Checks that `value` is finite and not negative.
pub fn non_negative(what: &str, value: f64, unit: &str) -> Result<f64, ParamError> {
    finite(what, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(ParamError::new(what, value, format!("must not be negative [{unit}]")))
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
