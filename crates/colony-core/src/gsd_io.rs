//! Trajectories in GSD with the HOOMD schema (readable by OVITO, freud and the `gsd`
//! package). Every frame also carries the exact f64 state, the cells and the id
//! counters under `log/`, so any frame restarts a run bit for bit.

use crate::error::{ColonyError, Result};
use crate::geometry::SimBox;
use crate::state::{Cells, Particles, State};
use hoomd_gsd::file_layer::{GsdFile, Mode};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Chunk holding the run's TOML configuration (frame 0).
pub const CONFIG_CHUNK: &str = "colony/config";

pub struct TrajectoryWriter {
    file: GsdFile,
    path: PathBuf,
    frames: u64,
}

fn werr(path: &Path, e: impl std::fmt::Display) -> ColonyError {
    ColonyError::traj(path, format!("write failed: {e}"))
}

impl TrajectoryWriter {
    /// Creates (or truncates) a trajectory.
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
        f.write_scalars(
            "configuration/box",
            [bl[0] as f32, bl[1] as f32, 1.0, 0.0, 0.0, 0.0],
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

/// Read access to a trajectory written by [`TrajectoryWriter`].
pub struct Trajectory {
    file: GsdFile,
    path: PathBuf,
}

impl Trajectory {
    pub fn open(path: &Path) -> Result<Self> {
        if !path.exists() {
            return Err(ColonyError::traj(path, "file not found"));
        }
        let file = GsdFile::open(path, Mode::Read)
            .map_err(|e| ColonyError::traj(path, format!("not a readable GSD file ({e})")))?;
        Ok(Trajectory {
            file,
            path: path.to_path_buf(),
        })
    }

    pub fn n_frames(&self) -> u64 {
        self.file.n_frames()
    }

    /// Resolves a possibly negative frame index.
    pub fn index(&self, frame: i64) -> Result<u64> {
        let n = self.n_frames() as i64;
        let f = if frame < 0 { n + frame } else { frame };
        if n == 0 {
            return Err(ColonyError::traj(&self.path, "holds no complete frame"));
        }
        if f < 0 || f >= n {
            return Err(ColonyError::traj(
                &self.path,
                format!(
                    "frame {frame} out of range: the file has {n} frames (0..{n}, or -1 for the last)"
                ),
            ));
        }
        Ok(f as u64)
    }

    /// The configuration stored with the run, if any.
    pub fn config(&self) -> Option<String> {
        self.file.read_string(0, CONFIG_CHUNK).ok()
    }

    fn scalars<T: hoomd_gsd::file_layer::Type>(&self, frame: u64, name: &str) -> Result<Vec<T>> {
        self.file
            .iter_scalars::<T>(frame, name)
            .map(|it| it.collect())
            .map_err(|e| {
                ColonyError::traj(
                    &self.path,
                    format!("frame {frame}: missing or bad chunk {name} ({e})"),
                )
            })
    }

    fn arrays<T: hoomd_gsd::file_layer::Type, const M: usize>(
        &self,
        frame: u64,
        name: &str,
    ) -> Result<Vec<[T; M]>> {
        self.file
            .iter_arrays::<T, M>(frame, name)
            .map(|it| it.collect())
            .map_err(|e| {
                ColonyError::traj(
                    &self.path,
                    format!("frame {frame}: missing or bad chunk {name} ({e})"),
                )
            })
    }

    pub fn step(&self, frame: u64) -> Result<u64> {
        Ok(self.scalars::<u64>(frame, "configuration/step")?[0])
    }

    /// The full state of a frame.
    pub fn read(&self, frame: i64) -> Result<State> {
        let f = self.index(frame)?;
        let step = self.step(f)?;
        let pid = self.scalars::<u64>(f, "log/particles/id")?;
        let pcell = self.scalars::<u64>(f, "log/particles/cell_id")?;
        let pos = self.arrays::<f64, 2>(f, "log/particles/position_f64")?;
        let vel = self.arrays::<f64, 2>(f, "log/particles/velocity_f64")?;
        let cid = self.scalars::<u64>(f, "log/cells/id")?;
        let theta = self.scalars::<f64>(f, "log/cells/theta")?;
        let birth = self.scalars::<u64>(f, "log/cells/birth_step")?;
        let parent = self.scalars::<u64>(f, "log/cells/parent")?;
        let generation = self.scalars::<u32>(f, "log/cells/generation")?;
        let counters = self.scalars::<u64>(f, "log/colony/counters")?;
        let bl = self.scalars::<f64>(f, "log/colony/box")?;
        let per = self.scalars::<u8>(f, "log/colony/periodic")?;
        let n = pid.len();
        let nc = cid.len();
        let bad = |m: &str| Err(ColonyError::traj(&self.path, format!("frame {f}: {m}")));
        if pcell.len() != n || pos.len() != n || vel.len() != n || 2 * nc != n {
            return bad("particle and cell arrays have inconsistent lengths");
        }
        if [theta.len(), birth.len(), parent.len(), generation.len()]
            .iter()
            .any(|&l| l != nc)
            || counters.len() != 4
            || bl.len() != 2
            || per.len() != 2
        {
            return bad("cell or counter arrays have inconsistent lengths");
        }
        let index: HashMap<u64, u32> = cid
            .iter()
            .enumerate()
            .map(|(k, &c)| (c, k as u32))
            .collect();
        let mut a = vec![u32::MAX; nc];
        let mut b = vec![u32::MAX; nc];
        let mut cell = Vec::with_capacity(n);
        for (i, c) in pcell.iter().enumerate() {
            let Some(&k) = index.get(c) else {
                return bad(&format!("particle {} names unknown cell {c}", pid[i]));
            };
            cell.push(k);
            let k = k as usize;
            if a[k] == u32::MAX {
                a[k] = i as u32;
            } else if b[k] == u32::MAX {
                b[k] = i as u32;
            } else {
                return bad(&format!("cell {c} has more than two particles"));
            }
        }
        for k in 0..nc {
            if b[k] == u32::MAX {
                return bad(&format!("cell {} has fewer than two particles", cid[k]));
            }
            if pid[a[k] as usize] > pid[b[k] as usize] {
                std::mem::swap(&mut a[k], &mut b[k]);
            }
        }
        let l = |k: usize| if per[k] == 1 { Some(bl[k]) } else { None };
        let st = State {
            sim_box: SimBox { l: [l(0), l(1)] },
            particles: Particles {
                id: pid,
                pos,
                vel,
                f_cr: vec![[0.0; 2]; n],
                f_d: vec![[0.0; 2]; n],
                cell,
            },
            cells: Cells {
                id: cid,
                a,
                b,
                theta,
                birth_step: birth,
                parent,
                generation,
            },
            step,
            next_particle_id: counters[0],
            next_cell_id: counters[1],
            n_divisions: counters[2],
            n_apoptoses: counters[3],
        };
        st.check_consistency()?;
        Ok(st)
    }
}

/// Reads the state of one frame of a trajectory.
pub fn read_state(path: &Path, frame: i64) -> Result<State> {
    Trajectory::open(path)?.read(frame)
}
