//! Typed inputs of [`crate::predict`]: the bulk numbers with errors ([`TheoryInput`], the
//! table `colony bulk` writes into bulk.json) and the view of a whole bulk.json that
//! finds them ([`BulkFile`]).

use colony_stats::Estimate;
use serde::{Deserialize, Serialize};

/// The bulk numbers the theory needs, in simulation units (σ = ε = m = 1, time τ), with
/// standard errors where measured.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TheoryInput {
    pub p_h: f64,
    pub p_h_error: Option<f64>,
    pub rho: f64,
    pub rho_error: Option<f64>,
    pub kappa: f64,
    pub kappa_error: Option<f64>,
    pub gamma: f64,
    #[serde(default)]
    pub v0: f64,
    pub k_a: f64,
    #[serde(default)]
    pub units: String,
}

/// The simulation parameters that the theory compares between a run and its bulk numbers.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct RunParams {
    pub g: Option<f64>,
    pub epsilon: Option<f64>,
    pub v0: Option<f64>,
    pub gamma_b: Option<f64>,
    pub k_a: Option<f64>,
    pub gamma_c: Option<f64>,
    pub gamma_t: Option<f64>,
    pub kbt: Option<f64>,
}

impl RunParams {
    /// (name, value) of each parameter given.
    pub fn known(&self) -> Vec<(&'static str, f64)> {
        [
            ("g", self.g),
            ("epsilon", self.epsilon),
            ("v0", self.v0),
            ("gamma_b", self.gamma_b),
            ("k_a", self.k_a),
            ("gamma_c", self.gamma_c),
            ("gamma_t", self.gamma_t),
            ("kbt", self.kbt),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }

    /// (name, this value, `other`'s value) of each parameter both give and that differs
    /// beyond round-off (10⁻⁹ relative, absolute below 1).
    pub fn differences(&self, other: &RunParams) -> Vec<(&'static str, f64, f64)> {
        let theirs = other.known();
        self.known()
            .into_iter()
            .filter_map(|(k, a)| {
                let &(_, b) = theirs.iter().find(|(n, _)| *n == k)?;
                ((a - b).abs() > 1e-9 * a.abs().max(b.abs()).max(1.0)).then_some((k, a, b))
            })
            .collect()
    }
}

/// `theory_input` as written, every field optional so a missing one can be named.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct PartialInput {
    pub p_h: Option<f64>,
    pub p_h_error: Option<f64>,
    pub rho: Option<f64>,
    pub rho_error: Option<f64>,
    pub kappa: Option<f64>,
    pub kappa_error: Option<f64>,
    pub gamma: Option<f64>,
    pub v0: Option<f64>,
    pub k_a: Option<f64>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct HomeostaticPart {
    pub p_h: Option<Estimate>,
    pub rho_h: Option<Estimate>,
}

#[derive(Clone, Debug, Default, Deserialize)]
pub struct FitPart {
    pub kappa: Option<Estimate>,
}

/// What the theory reads of a bulk.json: the `theory_input` table, or else the full
/// measurement's fields (homeostatic.p_h, homeostatic.rho_h, fit.kappa and the
/// simulation parameters). Other keys are ignored.
#[derive(Clone, Debug, Default, Deserialize)]
pub struct BulkFile {
    pub label: Option<String>,
    #[serde(default)]
    pub problems: Vec<String>,
    pub theory_input: Option<PartialInput>,
    pub homeostatic: Option<HomeostaticPart>,
    pub fit: Option<FitPart>,
    pub params_simulation_units: Option<RunParams>,
}

impl BulkFile {
    /// The bulk numbers. With a `theory_input` table every value comes from it: a missing
    /// one is an error, never replaced by one from elsewhere. The error names the missing
    /// field and, without the table, the problems the bulk measurement reported.
    pub fn theory_input(&self) -> Result<TheoryInput, String> {
        if let Some(t) = &self.theory_input {
            let need = |name: &str, v: Option<f64>| {
                v.ok_or_else(|| {
                    format!(
                        "missing `theory_input.{name}` (a number; the theory_input table must give it)"
                    )
                })
            };
            return Ok(TheoryInput {
                p_h: need("p_h", t.p_h)?,
                p_h_error: t.p_h_error,
                rho: need("rho", t.rho)?,
                rho_error: t.rho_error,
                kappa: need("kappa", t.kappa)?,
                kappa_error: t.kappa_error,
                gamma: need("gamma", t.gamma)?,
                v0: t.v0.unwrap_or(0.0),
                k_a: need("k_a", t.k_a)?,
                units: String::new(),
            });
        }
        let h = self.homeostatic.clone().unwrap_or_default();
        let kappa = self.fit.as_ref().and_then(|f| f.kappa.clone());
        let prm = self.params_simulation_units.clone().unwrap_or_default();
        let problems = if self.problems.is_empty() {
            String::new()
        } else {
            format!(
                "; the bulk measurement reported: {}",
                self.problems.join("; ")
            )
        };
        let need = |name: &str, alt: &str, v: Option<f64>| {
            v.ok_or_else(|| format!("missing `theory_input.{name}` (or `{alt}`){problems}"))
        };
        Ok(TheoryInput {
            p_h: need(
                "p_h",
                "homeostatic.p_h.value",
                h.p_h.as_ref().map(|q| q.value),
            )?,
            p_h_error: h.p_h.as_ref().and_then(|q| q.error),
            rho: need(
                "rho",
                "homeostatic.rho_h.value",
                h.rho_h.as_ref().map(|q| q.value),
            )?,
            rho_error: h.rho_h.as_ref().and_then(|q| q.error),
            kappa: need("kappa", "fit.kappa.value", kappa.as_ref().map(|q| q.value))?,
            kappa_error: kappa.as_ref().and_then(|q| q.error),
            gamma: need("gamma", "params_simulation_units.gamma_b", prm.gamma_b)?,
            v0: prm.v0.unwrap_or(0.0),
            k_a: need("k_a", "params_simulation_units.k_a", prm.k_a)?,
            units: String::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_the_parameters_both_give_that_differ() {
        let run = RunParams {
            g: Some(0.5),
            k_a: Some(0.01),
            v0: Some(1.0),
            ..Default::default()
        };
        let bulk = RunParams {
            g: Some(0.5 + 1e-12),
            k_a: Some(0.02),
            kbt: Some(0.1),
            ..Default::default()
        };
        assert_eq!(run.differences(&bulk), [("k_a", 0.01, 0.02)]);
        assert!(run.differences(&RunParams::default()).is_empty());
    }
}
