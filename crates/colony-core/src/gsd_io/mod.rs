//! Trajectories in GSD with the HOOMD schema (readable by OVITO, freud and the `gsd`
//! package). Every frame also carries the exact f64 state, the cells and the id
//! counters under `log/`, so any frame restarts a run bit for bit.

mod layout;
mod read;
mod write;

pub use layout::{Damage, keep_frames, repair_for_append};
pub use read::Trajectory;
pub use write::TrajectoryWriter;

use crate::error::Result;
use crate::state::State;
use std::path::Path;

/// Chunk holding the run's TOML configuration (frame 0).
pub const CONFIG_CHUNK: &str = "colony/config";

/// Chunks every colony frame carries; a frame lacking one was cut short.
const REQUIRED: [&str; 13] = [
    "configuration/step",
    "log/particles/id",
    "log/particles/cell_id",
    "log/particles/position_f64",
    "log/particles/velocity_f64",
    "log/cells/id",
    "log/cells/theta",
    "log/cells/birth_step",
    "log/cells/parent",
    "log/cells/generation",
    "log/colony/counters",
    "log/colony/box",
    "log/colony/periodic",
];

/// Reads the state of one frame of a trajectory.
pub fn read_state(path: &Path, frame: i64) -> Result<State> {
    Trajectory::open(path)?.read(frame)
}
