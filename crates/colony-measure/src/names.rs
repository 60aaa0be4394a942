//! Option values by the names `[measure]` gives them (the serde names), for the command
//! line: `lab`, `front`, `radial`; `particle`, `bond`.

use crate::options::{ProfileKind, StressAssignment};

impl ProfileKind {
    /// Every kind, in the order the names are listed.
    pub const ALL: [ProfileKind; 3] = [ProfileKind::Lab, ProfileKind::Front, ProfileKind::Radial];

    /// The kind named `s` (as [`ProfileKind::name`] spells it).
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }
}

impl StressAssignment {
    /// The assignment named `s`: `particle` or `bond`.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "particle" => Some(StressAssignment::Particle),
            "bond" => Some(StressAssignment::Bond),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_config_names() {
        for k in ProfileKind::ALL {
            assert_eq!(ProfileKind::from_name(k.name()), Some(k));
            // The name [measure].profiles takes in a config.
            let v: ProfileKind = serde_json::from_str(&format!("\"{}\"", k.name())).unwrap();
            assert_eq!(v, k);
        }
        assert_eq!(ProfileKind::from_name("Lab"), None);
        for (n, a) in [
            ("particle", StressAssignment::Particle),
            ("bond", StressAssignment::Bond),
        ] {
            assert_eq!(StressAssignment::from_name(n), Some(a));
            let v: StressAssignment = serde_json::from_str(&format!("\"{n}\"")).unwrap();
            assert_eq!(v, a);
        }
        assert_eq!(StressAssignment::from_name("pair"), None);
    }
}
