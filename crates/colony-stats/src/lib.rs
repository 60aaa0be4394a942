//! `colony-stats`: the one value-with-error type ([`Estimate`]; [`ValueAndError`] where the
//! value itself may be missing) and the statistics that measure, bulk and theory share, so
//! each formula exists once:
//!
//! - [`series`]: mean and standard error, consecutive block means, the Flyvbjerg–Petersen
//!   blocking error of a correlated series, ratio estimators, MSER truncation;
//! - [`fit`]: least-squares lines (unweighted, weighted with errors in y and x), the slope
//!   of a series with a block error, power-law exponents, and a quadratic with parameter
//!   errors;
//! - [`growth`]: N ∝ (t − t0)^α with the time origin free, and the linearity of √N in t.

pub mod fit;
pub mod growth;
pub mod series;

pub use fit::{
    LineFit, QuadFit, line_fit, linear_fit, ols, power_law_exponent, quadratic_fit,
    slope_with_block_error,
};
pub use growth::{FreeOriginFit, SqrtLinearity, power_law_free_origin, sqrt_linearity};
pub use series::{
    BlockMean, MIN_BLOCKS, Truncation, block_error, block_mean, block_means, mean_err, mser,
    ratio_mean,
};

use serde::{Deserialize, Serialize};

/// A value with its standard error. `error` is `None` where none can be estimated (too
/// few points or blocks; written as null, never NaN). The other fields are written only
/// when set, so each producer keeps the JSON keys it always had: bulk numbers carry a
/// unit, fitted slopes the points and blocks they rest on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    pub value: f64,
    #[serde(default)]
    pub error: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Points the value was computed from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
    /// Blocks the error was computed from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blocks: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Estimate {
    /// A value with an error; a non-finite error becomes `None`.
    pub fn new(value: f64, error: Option<f64>) -> Self {
        Estimate {
            value,
            error: error.filter(|e| e.is_finite()),
            unit: None,
            points: None,
            blocks: None,
            note: None,
        }
    }

    /// [`Estimate::new`] with a unit.
    pub fn with_unit(value: f64, error: Option<f64>, unit: &str) -> Self {
        Self::new(value, error).unit(unit)
    }

    pub fn unit(mut self, unit: &str) -> Self {
        self.unit = Some(unit.to_string());
        self
    }

    pub fn counts(mut self, points: usize, blocks: usize) -> Self {
        self.points = Some(points);
        self.blocks = Some(blocks);
        self
    }

    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.note = Some(note.into());
        self
    }

    /// The error, NaN when unknown (for arithmetic that propagates the gap).
    pub fn err(&self) -> f64 {
        self.error.unwrap_or(f64::NAN)
    }

    /// The error, 0 when unknown (for propagation that treats an unknown error as none).
    pub fn err_or_zero(&self) -> f64 {
        self.error.map_or(0.0, f64::abs)
    }

    /// Relative error |error/value|.
    pub fn rel(&self) -> Option<f64> {
        self.error.map(|e| e / self.value.abs())
    }

    /// Value and error times `f`, with a new unit.
    pub fn scaled(&self, f: f64, unit: &str) -> Self {
        let mut s = self.clone();
        s.value *= f;
        s.error = s.error.map(|e| e * f.abs());
        s.unit = Some(unit.to_string());
        s
    }
}

/// A value and its standard error where either may be missing (a claim or target that
/// could not be measured, a value without an error). A record holds it with
/// `#[serde(flatten)]`, so it is written as the record's own two keys `value` and `error`
/// (null when missing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ValueAndError {
    pub value: Option<f64>,
    pub error: Option<f64>,
}

impl ValueAndError {
    pub fn new(value: Option<f64>, error: Option<f64>) -> Self {
        ValueAndError { value, error }
    }
}

impl From<&BlockMean> for Estimate {
    fn from(b: &BlockMean) -> Self {
        Estimate::new(b.mean, b.error).counts(b.n, b.blocks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flattened_value_and_error_keeps_the_records_keys() {
        #[derive(Serialize, Deserialize)]
        struct Claim {
            id: String,
            #[serde(flatten)]
            measured: ValueAndError,
            verdict: String,
        }
        let c = Claim {
            id: "a".into(),
            measured: ValueAndError::new(Some(1.5), None),
            verdict: "agrees".into(),
        };
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(
            json,
            r#"{"id":"a","value":1.5,"error":null,"verdict":"agrees"}"#
        );
        let back: Claim = serde_json::from_str(r#"{"id":"b","value":2,"verdict":"x"}"#).unwrap();
        assert_eq!(back.measured, ValueAndError::new(Some(2.0), None));
    }

    #[test]
    fn json_keys_are_those_of_each_producer() {
        let q = Estimate::with_unit(1.5, Some(0.25), "σ");
        assert_eq!(
            serde_json::to_string(&q).unwrap(),
            r#"{"value":1.5,"error":0.25,"unit":"σ"}"#
        );
        let e = Estimate::new(2.0, None).counts(10, 0).note("few");
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"value":2.0,"error":null,"points":10,"blocks":0,"note":"few"}"#
        );
        let back: Estimate = serde_json::from_str(r#"{"value":3.0}"#).unwrap();
        assert_eq!(back, Estimate::new(3.0, None));
        assert!(Estimate::new(1.0, Some(f64::NAN)).error.is_none());
        let s = q.scaled(-2.0, "m");
        assert_eq!(
            (s.value, s.error, s.unit.as_deref()),
            (-3.0, Some(0.5), Some("m"))
        );
    }
}
