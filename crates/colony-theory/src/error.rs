//! Error type: every formula that has no solution, or a parameter outside its domain, says so.

use crate::Phase;

/// Errors of the continuum theory.
#[derive(Debug, thiserror::Error)]
pub enum TheoryError {
    /// A parameter outside its physical or mathematical domain.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as in MODEL.md (e.g. "rho", "kappa", "dx").
        name: &'static str,
        /// The offending value.
        value: f64,
        /// Why it is rejected.
        reason: String,
    },
    /// An optional parameter that this computation needs was not given.
    #[error("missing parameter {name}: {reason}")]
    MissingParameter {
        /// Parameter name.
        name: &'static str,
        /// What it is needed for.
        reason: &'static str,
    },
    /// The colony has no finite steady size for these parameters.
    #[error("no finite steady size in phase {phase:?} (P_H = {p_h}, P_H^C = {p_h_c}): {reason}")]
    NoFiniteSize {
        /// The phase the parameters fall in.
        phase: Phase,
        /// Homeostatic pressure.
        p_h: f64,
        /// Critical homeostatic pressure.
        p_h_c: f64,
        /// What happens instead.
        reason: String,
    },
    /// Arrays that must match in length do not.
    #[error("length mismatch in {what}: {detail}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// The lengths.
        detail: String,
    },
    /// A fit could not be made (too few points, profile not decaying, ...).
    #[error("fit failed: {0}")]
    Fit(String),
    /// A numerical solver could not produce a trustworthy answer.
    #[error("numerical solution failed: {0}")]
    Numerical(String),
    /// Inputs of a prediction that cannot be used (the message says which and why).
    #[error("{0}")]
    Input(String),
    /// Rendering a comparison figure failed.
    #[error(transparent)]
    Plot(#[from] colony_plot::PlotError),
    /// Writing a CSV table failed.
    #[error("could not write table: {0}")]
    Io(#[from] std::io::Error),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, TheoryError>;

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TheoryError::InvalidParameter {
            name,
            value,
            reason: "must be finite".to_string(),
        })
    }
}

/// Checks that `value` is finite and strictly positive; `why` explains what it means physically.
pub(crate) fn positive(name: &'static str, value: f64, why: &str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TheoryError::InvalidParameter {
            name,
            value,
            reason: format!("must be finite and > 0 ({why})"),
        })
    }
}
