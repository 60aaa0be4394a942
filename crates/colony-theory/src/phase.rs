//! Phase classification I/II/III from P_H and the critical pressure P_H^C.

use serde::{Deserialize, Serialize};

/// Growth phases of MODEL.md §8/§10 that the continuum theory can predict (IV, scattered,
/// is beyond a continuum description).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Phase {
    /// I: finite size (P_H ≤ P_H^C): bulk death outweighs surface growth at large size.
    I,
    /// II: unbounded growth under tension (P_H^C < P_H ≤ 0), held by retrograde-flow friction.
    II,
    /// III: unbounded growth under pressure (P_H > 0 and P_H > P_H^C).
    III,
}

/// A phase together with the numbers it was decided from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PhaseDecision {
    /// The phase.
    pub phase: Phase,
    /// Homeostatic pressure P_H used.
    pub p_h: f64,
    /// Critical homeostatic pressure P_H^C used.
    pub p_h_c: f64,
    /// Predicted expansion speed of a large colony, v(x0) for x0 ≫ λ (≤ 0 in phase I).
    pub front_speed: f64,
}

/// Classifies: I if P_H ≤ P_H^C (marginal counts as not growing), else III if P_H > 0, else II.
pub fn classify(p_h: f64, p_h_c: f64, front_speed: f64) -> PhaseDecision {
    let phase = if p_h <= p_h_c {
        Phase::I
    } else if p_h > 0.0 {
        Phase::III
    } else {
        Phase::II
    };
    PhaseDecision {
        phase,
        p_h,
        p_h_c,
        front_speed,
    }
}
