//! The `--physical` spec as written: `sigma=20um,inv_ka=120h,epsilon=2e-12J[,height=5um]`,
//! each scale kept with the number and unit it was given in (for labels) and its SI value.
//!
//! One parser for every command: `colony theory` needs σ, 1/k_a and ε
//! ([`PhysicalSpec::units`]); `colony movie` labels times and lengths and needs only one of
//! 1/k_a and σ ([`PhysicalSpec::time_or_length`]).

use crate::error::{Result, TheoryError};
use crate::units::PhysicalUnits;

const HOUR: f64 = 3600.0;

/// One scale as given: the number, its unit (`um` spelled `µm`) and the value in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicalScale {
    /// The number as written (120 of `120h`).
    pub value: f64,
    /// The unit as written, `um` spelled `µm` (`h` of `120h`; empty for a bare number).
    pub unit: String,
    /// The value in m, s or J.
    pub si: f64,
}

/// The scales of a `--physical` spec; a key not given is `None`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PhysicalSpec {
    /// σ (a length).
    pub sigma: Option<PhysicalScale>,
    /// 1/k_a (a time).
    pub inv_ka: Option<PhysicalScale>,
    /// ε (an energy in J).
    pub epsilon: Option<PhysicalScale>,
    /// The monolayer height (a length).
    pub height: Option<PhysicalScale>,
}

impl PhysicalSpec {
    /// Parses `KEY=VALUE` pairs separated by commas (spaces around keys, numbers and units
    /// allowed): lengths in m, mm, um or µm, nm; times in s, min, h, d; the energy in J or
    /// bare. `what` names the spec in messages (e.g. the option it came from).
    pub fn parse(spec: &str, what: &str) -> Result<Self> {
        let err = |m: String| TheoryError::Input(m);
        let mut p = Self::default();
        for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| err(format!("{what}: `{part}` is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            let (n, unit) = v.split_at(number_end(v));
            let unit = unit.trim();
            let value: f64 = n
                .parse()
                .map_err(|_| err(format!("{what}: `{n}` in `{part}` is not a number")))?;
            let length = |u: &str| -> Result<(f64, String)> {
                let f = match u {
                    "m" => 1.0,
                    "mm" => 1e-3,
                    "um" | "µm" => 1e-6,
                    "nm" => 1e-9,
                    _ => {
                        return Err(err(format!(
                            "{what} {k}: unknown length unit `{u}` (m, mm, um, nm)"
                        )));
                    }
                };
                Ok((
                    f,
                    if u == "um" {
                        "µm".into()
                    } else {
                        u.to_string()
                    },
                ))
            };
            let scale = |(f, unit): (f64, String)| PhysicalScale {
                value,
                unit,
                si: value * f,
            };
            match k {
                "sigma" => p.sigma = Some(scale(length(unit)?)),
                "height" => p.height = Some(scale(length(unit)?)),
                "inv_ka" => {
                    let f = match unit {
                        "s" => 1.0,
                        "min" => 60.0,
                        "h" => HOUR,
                        "d" => 24.0 * HOUR,
                        _ => {
                            return Err(err(format!(
                                "{what} inv_ka: unknown time unit `{unit}` (s, min, h, d)"
                            )));
                        }
                    };
                    p.inv_ka = Some(scale((f, unit.to_string())));
                }
                "epsilon" => {
                    if !(unit == "J" || unit.is_empty()) {
                        return Err(err(format!(
                            "{what} epsilon: give the energy in J, e.g. 2e-12J"
                        )));
                    }
                    p.epsilon = Some(scale((1.0, unit.to_string())));
                }
                _ => {
                    return Err(err(format!(
                        "{what}: unknown key `{k}` (sigma, inv_ka, epsilon, height)"
                    )));
                }
            }
        }
        Ok(p)
    }

    /// The SI scales of the theory: σ, 1/k_a and ε are needed, the height is optional;
    /// each finite and > 0.
    pub fn units(&self, what: &str) -> Result<PhysicalUnits> {
        let need = |o: &Option<PhysicalScale>, k: &str| {
            o.as_ref().map(|s| s.si).ok_or_else(|| {
                TheoryError::Input(format!(
                    "{what} needs {k}= (e.g. sigma=20um,inv_ka=120h,epsilon=2e-12J)"
                ))
            })
        };
        PhysicalUnits::new(
            need(&self.sigma, "sigma")?,
            need(&self.inv_ka, "inv_ka")?,
            need(&self.epsilon, "epsilon")?,
            self.height.as_ref().map(|s| s.si),
        )
    }

    /// Parses a spec that labels times (1/k_a) and lengths (σ): at least one of the two,
    /// each finite and > 0; ε and the height may be given (as for the theory) and are not
    /// needed.
    pub fn time_or_length(spec: &str, what: &str) -> Result<Self> {
        let p = Self::parse(spec, what)?;
        for (k, s) in [("inv_ka", &p.inv_ka), ("sigma", &p.sigma)] {
            if let Some(s) = s
                && !(s.value.is_finite() && s.value > 0.0)
            {
                return Err(TheoryError::Input(format!(
                    "{what} {k} = {}{}: must be a finite number > 0",
                    s.value, s.unit
                )));
            }
        }
        if p.inv_ka.is_none() && p.sigma.is_none() {
            return Err(TheoryError::Input(format!(
                "{what} needs inv_ka= or sigma= (e.g. inv_ka=120h,sigma=20um)"
            )));
        }
        Ok(p)
    }
}

/// Where the number of `2e-12J` ends: at the first character that is neither a digit, a
/// sign, a point nor an exponent's `e` (one between a digit and a digit or sign).
fn number_end(v: &str) -> usize {
    let b = v.as_bytes();
    (0..b.len())
        .find(|&i| {
            let c = b[i];
            let exponent = (c == b'e' || c == b'E')
                && i > 0
                && b[i - 1].is_ascii_digit()
                && b.get(i + 1)
                    .is_some_and(|n| n.is_ascii_digit() || *n == b'-' || *n == b'+');
            !(c.is_ascii_digit() || c == b'.' || c == b'-' || c == b'+' || exponent)
        })
        .unwrap_or(v.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_keep_their_written_unit_and_si_value() {
        let p = PhysicalSpec::parse("sigma=20um, inv_ka = 120 h ,epsilon=2e-12J", "x").unwrap();
        let s = p.sigma.unwrap();
        assert_eq!((s.value, s.unit.as_str()), (20.0, "µm"));
        assert!((s.si - 20e-6).abs() < 1e-18);
        let t = p.inv_ka.unwrap();
        assert_eq!((t.value, t.unit.as_str()), (120.0, "h"));
        assert!((t.si - 432000.0).abs() < 1e-6);
        assert_eq!(p.epsilon.unwrap().si, 2e-12);
        assert_eq!(p.height, None);
        let mm = PhysicalSpec::parse("height=0.005mm", "x").unwrap();
        assert!((mm.height.unwrap().si - 5e-6).abs() < 1e-18);
    }

    #[test]
    fn a_movie_spec_needs_a_time_or_a_length_only() {
        // The movie's syntax: one or two of inv_ka and sigma; the theory's other keys pass.
        let p = PhysicalSpec::time_or_length("inv_ka=120h", "--physical").unwrap();
        assert_eq!(p.inv_ka.unwrap().unit, "h");
        assert!(p.sigma.is_none());
        let p = PhysicalSpec::time_or_length("sigma=20um,inv_ka=5d,epsilon=2e-12J", "--physical")
            .unwrap();
        assert_eq!(p.sigma.unwrap().unit, "µm");
        let e = PhysicalSpec::time_or_length("epsilon=1J", "--physical").unwrap_err();
        assert_eq!(
            e.to_string(),
            "--physical needs inv_ka= or sigma= (e.g. inv_ka=120h,sigma=20um)"
        );
        let e = PhysicalSpec::time_or_length("inv_ka=-1h", "--physical").unwrap_err();
        assert!(e.to_string().contains("--physical inv_ka = -1h"), "{e}");
        let e = PhysicalSpec::time_or_length("inv_ka=120parsec", "--physical").unwrap_err();
        assert!(
            e.to_string()
                .contains("--physical inv_ka: unknown time unit `parsec`"),
            "{e}"
        );
        let e = PhysicalSpec::time_or_length("speed=1", "--physical").unwrap_err();
        assert!(e.to_string().contains("unknown key `speed`"), "{e}");
        // The theory's needs are not the movie's: σ and 1/k_a without ε are not units.
        let p = PhysicalSpec::time_or_length("sigma=20um,inv_ka=120h", "--physical").unwrap();
        let e = p.units("--physical").unwrap_err();
        assert!(e.to_string().contains("needs epsilon="), "{e}");
    }

    #[test]
    fn malformed_parts_are_named() {
        for (spec, want) in [
            ("sigma:1m", "`sigma:1m` is not key=value"),
            ("sigma=um", "`` in `sigma=um` is not a number"),
            ("sigma=1e-x5m", "is not a number"),
            ("epsilon=2eV", "give the energy in J"),
        ] {
            let e = PhysicalSpec::parse(spec, "x").unwrap_err();
            assert!(e.to_string().contains(want), "{spec}: {e}");
        }
    }
}
