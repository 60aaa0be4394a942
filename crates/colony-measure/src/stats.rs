//! The shared statistics ([`colony_stats`]) under their old path.

pub use colony_stats::{
    Estimate, linear_fit, mean_err, power_law_exponent, slope_with_block_error,
};
