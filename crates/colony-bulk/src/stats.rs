//! The shared statistics ([`colony_stats`]) under their old path: blocking errors
//! (Flyvbjerg–Petersen), MSER truncation, the weighted straight-line fit.

pub use colony_stats::{
    BlockMean, LineFit, MIN_BLOCKS, Truncation, block_mean, line_fit, mser, ratio_mean,
};
