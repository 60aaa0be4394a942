//! Claims and their verdicts: a pure function of the measured numbers, so the rule can be
//! tested on numbers that contradict a claim.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    Agrees,
    Disagrees,
    Inconclusive,
}

impl Verdict {
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Agrees => "agrees",
            Verdict::Disagrees => "disagrees",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// What a claim says about one measured number.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Target {
    /// value = `value` within a tolerance `tol` (added to the error in quadrature); the
    /// measurement decides only when its error is at most `resolution`.
    Equals {
        value: f64,
        tol: f64,
        resolution: f64,
    },
    /// value < `0`-like threshold, significant at 2 errors.
    Below(f64),
    /// value > threshold, significant at 2 errors.
    Above(f64),
    /// A fraction of cases (value in [0, 1], `error` unused) that follow the claim, over
    /// `n` decided cases: agrees from 0.8, disagrees below 0.5.
    Fraction { n: usize },
}

impl Target {
    /// [`Target::Equals`]: `value` within `tol`, decided by an error of at most `resolution`.
    pub const fn equals(value: f64, tol: f64, resolution: f64) -> Target {
        Target::Equals {
            value,
            tol,
            resolution,
        }
    }
    pub fn describe(&self) -> String {
        match self {
            Target::Equals { value, tol, .. } if *tol > 0.0 => format!("{value} ± {tol}"),
            Target::Equals { value, .. } => format!("{value}"),
            Target::Below(x) => format!("< {x}"),
            Target::Above(x) => format!("> {x}"),
            Target::Fraction { n } => format!("≥ 0.8 of {n} decided cases"),
        }
    }
}

/// Significance used for every claim: two standard errors.
pub const Z: f64 = 2.0;

/// The verdict on `target` of a measured `value ± error`, with the reason in words.
/// Missing or non-finite numbers are inconclusive, never agreement.
pub fn judge(target: &Target, value: Option<f64>, error: Option<f64>) -> (Verdict, String) {
    let Some(v) = value.filter(|v| v.is_finite()) else {
        return (Verdict::Inconclusive, "no measured value".into());
    };
    if let Target::Fraction { n } = target {
        return if *n == 0 {
            (Verdict::Inconclusive, "no case could be decided".into())
        } else if v >= 0.8 {
            (
                Verdict::Agrees,
                format!("{:.0}% of {n} cases follow it", 100.0 * v),
            )
        } else if v < 0.5 {
            (
                Verdict::Disagrees,
                format!("only {:.0}% of {n} cases follow it", 100.0 * v),
            )
        } else {
            (
                Verdict::Inconclusive,
                format!("{:.0}% of {n} cases follow it", 100.0 * v),
            )
        };
    }
    let Some(e) = error.filter(|e| e.is_finite() && *e >= 0.0) else {
        return (
            Verdict::Inconclusive,
            format!("{v:.4} has no error estimate"),
        );
    };
    match *target {
        Target::Equals {
            value: x,
            tol,
            resolution,
        } => {
            let s = (e * e + tol * tol).sqrt();
            let d = (v - x).abs();
            if d > Z * s {
                (
                    Verdict::Disagrees,
                    format!(
                        "{:.1} combined errors from {x}",
                        d / s.max(f64::MIN_POSITIVE)
                    ),
                )
            } else if e > resolution {
                (
                    Verdict::Inconclusive,
                    format!("error {e:.3} larger than the {resolution} needed to decide"),
                )
            } else {
                (
                    Verdict::Agrees,
                    format!("within {Z} combined errors of {x}"),
                )
            }
        }
        Target::Below(x) | Target::Above(x) => {
            let below = matches!(target, Target::Below(_));
            let z = if e > 0.0 {
                (v - x) / e
            } else if v == x {
                0.0
            } else {
                (v - x).signum() * f64::INFINITY
            };
            let follows = if below { z <= -Z } else { z >= Z };
            let against = if below { z >= Z } else { z <= -Z };
            if follows {
                (
                    Verdict::Agrees,
                    format!("{:.1} errors on the claimed side of {x}", z.abs()),
                )
            } else if against {
                (
                    Verdict::Disagrees,
                    format!("{:.1} errors on the wrong side of {x}", z.abs()),
                )
            } else {
                (
                    Verdict::Inconclusive,
                    format!("within {Z} errors of {x} ({z:+.1})"),
                )
            }
        }
        Target::Fraction { .. } => unreachable!("handled above"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eq(x: f64, tol: f64, res: f64) -> Target {
        Target::Equals {
            value: x,
            tol,
            resolution: res,
        }
    }

    #[test]
    fn exponent_two_agrees_disagrees_or_cannot_tell() {
        let t = eq(2.0, 0.1, 0.3);
        assert_eq!(judge(&t, Some(1.95), Some(0.05)).0, Verdict::Agrees);
        // N ∝ t^1.0 ± 0.05 contradicts N ∝ t².
        assert_eq!(judge(&t, Some(1.0), Some(0.05)).0, Verdict::Disagrees);
        // Compatible but far too uncertain to decide.
        assert_eq!(judge(&t, Some(1.8), Some(0.9)).0, Verdict::Inconclusive);
    }

    #[test]
    fn sign_claims_need_two_errors() {
        let t = Target::Below(0.0);
        assert_eq!(judge(&t, Some(-2.0), Some(0.3)).0, Verdict::Agrees);
        assert_eq!(judge(&t, Some(1.5), Some(0.3)).0, Verdict::Disagrees);
        assert_eq!(judge(&t, Some(-0.2), Some(0.3)).0, Verdict::Inconclusive);
        let t = Target::Above(0.0);
        assert_eq!(judge(&t, Some(-1.0), Some(0.1)).0, Verdict::Disagrees);
        assert_eq!(judge(&t, Some(0.0), Some(0.0)).0, Verdict::Inconclusive);
        assert_eq!(judge(&t, Some(1.0), Some(0.0)).0, Verdict::Agrees);
    }

    #[test]
    fn missing_numbers_never_agree() {
        let t = eq(0.5, 0.0, 1.0);
        assert_eq!(judge(&t, None, Some(0.1)).0, Verdict::Inconclusive);
        assert_eq!(
            judge(&t, Some(f64::NAN), Some(0.1)).0,
            Verdict::Inconclusive
        );
        assert_eq!(judge(&t, Some(0.5), None).0, Verdict::Inconclusive);
        assert_eq!(
            judge(&Target::Fraction { n: 0 }, Some(1.0), None).0,
            Verdict::Inconclusive
        );
    }

    #[test]
    fn fractions_of_cases() {
        assert_eq!(
            judge(&Target::Fraction { n: 5 }, Some(1.0), None).0,
            Verdict::Agrees
        );
        assert_eq!(
            judge(&Target::Fraction { n: 5 }, Some(0.2), None).0,
            Verdict::Disagrees
        );
        assert_eq!(
            judge(&Target::Fraction { n: 5 }, Some(0.6), None).0,
            Verdict::Inconclusive
        );
    }
}
