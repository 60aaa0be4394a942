//! Writing frames: the HOOMD chunks for other programs, the exact state under `log/`.

use super::CONFIG_CHUNK;
use super::layout::repair_for_append;
use crate::error::{ColonyError, Result};
use crate::state::State;
use hoomd_gsd::file_layer::{GsdFile, Mode};
use std::path::{Path, PathBuf};

pub struct TrajectoryWriter {
    file: GsdFile,
    path: PathBuf,
    frames: u64,
}

/// A write error with its causes: the GSD layer says only "I/O error", the cause says
/// which one (e.g. "No space left on device").
fn werr(path: &Path, e: impl std::error::Error) -> ColonyError {
    let mut msg = e.to_string();
    let mut src = e.source();
    while let Some(s) = src {
        let t = s.to_string();
        if !msg.contains(&t) {
            msg = format!("{msg}: {t}");
        }
        src = s.source();
    }
    ColonyError::traj(path, format!("write failed: {msg}"))
}

impl TrajectoryWriter {
    /// Creates (or truncates) a trajectory.
    ///
    /// ```
    /// use colony_core::gsd_io::{Trajectory, TrajectoryWriter};
    /// let sim = colony_core::Simulation::from_config(&Default::default()).unwrap();
    /// let dir = tempfile::tempdir().unwrap();
    /// let path = dir.path().join("t.gsd");
    /// let mut w = TrajectoryWriter::create(&path).unwrap();
    /// w.write(sim.state(), None).unwrap();
    /// drop(w);
    /// let t = Trajectory::open(&path).unwrap();
    /// assert_eq!(t.n_frames(), 1);
    /// assert_eq!(t.read(0).unwrap().cells.len(), 1);
    /// ```
    pub fn create(path: &Path) -> Result<Self> {
        let file = GsdFile::create(path, "colony", "hoomd", (1, 4)).map_err(|e| werr(path, e))?;
        Ok(TrajectoryWriter {
            file,
            path: path.to_path_buf(),
            frames: 0,
        })
    }

    /// Opens an existing trajectory to append frames.
    pub fn append(path: &Path) -> Result<Self> {
        // A damaged tail (killed run, full disk) would make hoomd-gsd panic: drop it.
        repair_for_append(path)?;
        let file = GsdFile::open(path, Mode::Write).map_err(|e| werr(path, e))?;
        let frames = file.n_frames();
        Ok(TrajectoryWriter {
            file,
            path: path.to_path_buf(),
            frames,
        })
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Writes one complete frame and syncs it to disk, so a killed run leaves a file
    /// readable up to its last frame. `config` is stored with the first frame.
    pub fn write(&mut self, st: &State, config: Option<&str>) -> Result<()> {
        self.write_with_lz(st, config, 0.0)
    }

    /// [`TrajectoryWriter::write`] with the box's Lz given (tests write files of earlier
    /// versions, which stored Lz = 1).
    fn write_with_lz(&mut self, st: &State, config: Option<&str>, lz: f32) -> Result<()> {
        let n = st.particles.len();
        if n == 0 {
            return Err(ColonyError::traj(
                &self.path,
                "no particles left to write (the tissue died out)",
            ));
        }
        let p = &self.path.clone();
        let f = &mut self.file;
        let e = |x: hoomd_gsd::file_layer::WriteError| werr(p, x);
        let wrapped: Vec<[f64; 2]> = st
            .particles
            .pos
            .iter()
            .map(|r| st.sim_box.wrap(*r))
            .collect();
        let mut bl = [0.0f64; 2];
        for (k, b) in bl.iter_mut().enumerate() {
            *b = match st.sim_box.l[k] {
                Some(l) => l,
                None => 2.0 * (wrapped.iter().map(|r| r[k].abs()).fold(0.0, f64::max) + 3.0),
            };
        }
        f.write_scalars("configuration/step", [st.step])
            .map_err(e)?;
        f.write_scalars("configuration/dimensions", [2u8])
            .map_err(e)?;
        // Lz = 0: HOOMD's (and freud's) convention for a 2D box. Files written with
        // Lz = 1 before still read: the reader never looks at Lz.
        f.write_scalars(
            "configuration/box",
            [bl[0] as f32, bl[1] as f32, lz, 0.0, 0.0, 0.0],
        )
        .map_err(e)?;
        f.write_scalars("particles/N", [n as u32]).map_err(e)?;
        f.write_arrays("particles/types", [[b'A' as i8, 0i8]])
            .map_err(e)?;
        f.write_scalars("particles/typeid", std::iter::repeat_n(0u32, n))
            .map_err(e)?;
        f.write_arrays(
            "particles/position",
            wrapped.iter().map(|r| [r[0] as f32, r[1] as f32, 0.0]),
        )
        .map_err(e)?;
        f.write_arrays(
            "particles/velocity",
            st.particles
                .vel
                .iter()
                .map(|v| [v[0] as f32, v[1] as f32, 0.0]),
        )
        .map_err(e)?;
        let cells = &st.cells;
        let pc = &st.particles.cell;
        f.write_scalars("log/particles/id", st.particles.id.iter().copied())
            .map_err(e)?;
        f.write_scalars(
            "log/particles/cell_id",
            pc.iter().map(|&c| cells.id[c as usize]),
        )
        .map_err(e)?;
        f.write_scalars(
            "log/particles/polarity",
            pc.iter().map(|&c| cells.theta[c as usize]),
        )
        .map_err(e)?;
        f.write_arrays(
            "log/particles/position_f64",
            st.particles.pos.iter().copied(),
        )
        .map_err(e)?;
        f.write_arrays(
            "log/particles/velocity_f64",
            st.particles.vel.iter().copied(),
        )
        .map_err(e)?;
        f.write_scalars("log/cells/id", cells.id.iter().copied())
            .map_err(e)?;
        f.write_scalars("log/cells/theta", cells.theta.iter().copied())
            .map_err(e)?;
        f.write_scalars("log/cells/birth_step", cells.birth_step.iter().copied())
            .map_err(e)?;
        f.write_scalars("log/cells/parent", cells.parent.iter().copied())
            .map_err(e)?;
        f.write_scalars("log/cells/generation", cells.generation.iter().copied())
            .map_err(e)?;
        f.write_scalars(
            "log/colony/counters",
            [
                st.next_particle_id,
                st.next_cell_id,
                st.n_divisions,
                st.n_apoptoses,
            ],
        )
        .map_err(e)?;
        f.write_scalars(
            "log/colony/box",
            [
                st.sim_box.l[0].unwrap_or(0.0),
                st.sim_box.l[1].unwrap_or(0.0),
            ],
        )
        .map_err(e)?;
        f.write_scalars(
            "log/colony/periodic",
            [
                u8::from(st.sim_box.l[0].is_some()),
                u8::from(st.sim_box.l[1].is_some()),
            ],
        )
        .map_err(e)?;
        if let Some(c) = config {
            f.write_string(CONFIG_CHUNK, c).map_err(e)?;
        }
        f.end_frame().map_err(|x| werr(p, x))?;
        f.sync_all().map_err(|x| werr(p, x))?;
        self.frames += 1;
        Ok(())
    }
}

#[cfg(test)]
mod box_tests {
    use super::*;
    use crate::geometry::SimBox;
    use crate::gsd_io::{Trajectory, read_state};
    use crate::state::NewCell;

    fn one_cell(l: [Option<f64>; 2]) -> State {
        let mut st = State::new(SimBox { l });
        st.add_cell(NewCell {
            pos_a: [0.0, 0.0],
            pos_b: [0.5, 0.0],
            vel_a: [0.0; 2],
            vel_b: [0.0; 2],
            theta: 0.0,
            parent: u64::MAX,
            generation: 0,
        })
        .unwrap();
        st
    }

    fn box6(path: &Path) -> Vec<f32> {
        let t = Trajectory::open(path).unwrap();
        t.scalars::<f32>(0, "configuration/box").unwrap()
    }

    #[test]
    fn two_d_frames_have_lz_zero_and_old_lz_one_files_read() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.gsd");
        let mut w = TrajectoryWriter::create(&p).unwrap();
        w.write(&one_cell([Some(12.0), Some(8.0)]), None).unwrap();
        drop(w);
        assert_eq!(box6(&p), vec![12.0, 8.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(
            read_state(&p, 0).unwrap().sim_box.l,
            [Some(12.0), Some(8.0)]
        );

        // A file of an earlier version: Lz = 1.
        let old = dir.path().join("old.gsd");
        let mut w = TrajectoryWriter::create(&old).unwrap();
        w.write_with_lz(&one_cell([Some(12.0), None]), None, 1.0)
            .unwrap();
        drop(w);
        assert_eq!(box6(&old)[2], 1.0);
        let st = read_state(&old, 0).unwrap();
        assert_eq!(st.sim_box.l[0], Some(12.0));
        assert_eq!(st.sim_box.l[1], None);
    }
}
