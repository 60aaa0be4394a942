//! What a progress line shows beyond the run loop's own numbers.

use colony_core::run::Progress;

/// The time t·k_a the run reaches at its last step, extrapolated from the time per step so
/// far (steps count from 0, also on a restart); 0 before the first step.
pub fn t_ka_at_end(p: &Progress) -> f64 {
    if p.step > 0 {
        p.t_ka / p.step as f64 * p.total_steps as f64
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_end_time_scales_with_the_steps() {
        let mut p = Progress {
            step: 250,
            start_step: 100,
            total_steps: 1000,
            t_ka: 0.5,
            cells: 10,
            particle_steps_per_s: 1e6,
            eta_s: 3.0,
        };
        assert_eq!(t_ka_at_end(&p), 2.0);
        p.step = 0;
        assert_eq!(t_ka_at_end(&p), 0.0);
    }
}
