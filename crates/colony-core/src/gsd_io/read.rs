//! Reading frames: colony's exact state, or any HOOMD-schema frame as two-particle
//! cells.

use super::layout::{Damage, Entry, Layout, scan, type_size};
use super::{CONFIG_CHUNK, REQUIRED};
use crate::error::{ColonyError, Result};
use crate::geometry::SimBox;
use crate::state::{Cells, Particles, State};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Read access to a GSD trajectory, ours or another HOOMD-schema program's. Chunks
/// are read through the checked index of `scan`, never past the end of the file.
pub struct Trajectory {
    pub(super) file: std::sync::Mutex<std::fs::File>,
    pub(super) path: PathBuf,
    pub(super) layout: Layout,
    pub(super) chunks: HashMap<(u64, String), Entry>,
    pub(super) damage: Option<Damage>,
    /// Index entries belonging to the complete frames.
    pub(super) complete_entries: u64,
    pub(super) frames: u64,
    pub(super) ours: bool,
}

impl Trajectory {
    pub fn open(path: &Path) -> Result<Self> {
        if !path.exists() {
            return Err(ColonyError::traj(path, "file not found"));
        }
        if path.is_dir() {
            return Err(ColonyError::traj(path, "is a directory, not a GSD file"));
        }
        let mut file = std::fs::File::open(path).map_err(|e| ColonyError::io(path, e))?;
        let layout = scan(path, &mut file)?;
        let mut chunks = HashMap::new();
        for e in &layout.entries {
            chunks.insert((e.frame, layout.names[e.id as usize].clone()), *e);
        }
        let ours = chunks.contains_key(&(0, "log/particles/position_f64".to_string()));
        let mut frames = layout.frames;
        let mut reason = layout.damage.clone();
        if ours {
            // A run killed while writing the index can leave a frame with some chunks.
            let missing = |f: u64| {
                REQUIRED
                    .iter()
                    .find(|n| !chunks.contains_key(&(f, n.to_string())))
                    .map(|n| (f, *n))
            };
            if let Some((f, miss)) = (0..frames).find_map(missing) {
                reason = Some(format!("frame {f} is incomplete (no chunk {miss})"));
                frames = f;
            }
        }
        let complete_entries = layout.entries.iter().filter(|e| e.frame < frames).count() as u64;
        let damage = reason.map(|r| Damage {
            complete_frames: frames,
            reason: r,
        });
        Ok(Trajectory {
            file: std::sync::Mutex::new(file),
            path: path.to_path_buf(),
            layout,
            chunks,
            damage,
            complete_entries,
            frames,
            ours,
        })
    }

    /// Number of complete frames.
    pub fn n_frames(&self) -> u64 {
        self.frames
    }

    /// Why the file stops early, if it is damaged.
    pub fn damage(&self) -> Option<&Damage> {
        self.damage.as_ref()
    }

    /// Whether the file was written by colony (it carries the exact state).
    pub fn is_colony(&self) -> bool {
        self.ours
    }

    pub fn schema(&self) -> &str {
        &self.layout.schema
    }

    /// Resolves a possibly negative frame index.
    pub fn index(&self, frame: i64) -> Result<u64> {
        let n = self.n_frames() as i64;
        let f = if frame < 0 { n + frame } else { frame };
        if n == 0 {
            return Err(ColonyError::traj(
                &self.path,
                match &self.damage {
                    Some(d) => format!("holds no complete frame: {}", d.reason),
                    None => "holds no complete frame".to_string(),
                },
            ));
        }
        if f < 0 || f >= n {
            let tail = match &self.damage {
                Some(d) => format!(" (the rest is damaged: {})", d.reason),
                None => String::new(),
            };
            return Err(ColonyError::traj(
                &self.path,
                format!(
                    "frame {frame} out of range: the file has {n} complete frames (0..{n}, or -1 for the last){tail}"
                ),
            ));
        }
        Ok(f as u64)
    }

    /// The configuration stored with the run, if any.
    pub fn config(&self) -> Option<String> {
        let b = self.raw(0, CONFIG_CHUNK, 11, 1).ok()?;
        String::from_utf8(b).ok()
    }

    /// Whether `frame` holds chunk `name`.
    pub fn has(&self, frame: u64, name: &str) -> bool {
        self.chunks.contains_key(&(frame, name.to_string()))
    }

    /// The bytes of a chunk, checked for type and columns.
    fn raw(&self, frame: u64, name: &str, data_type: u8, m: u32) -> Result<Vec<u8>> {
        use std::io::{Read, Seek, SeekFrom};
        let bad = |m: String| ColonyError::traj(&self.path, format!("frame {frame}: {m}"));
        let e = self
            .chunks
            .get(&(frame, name.to_string()))
            .ok_or_else(|| bad(format!("missing chunk {name}")))?;
        if e.data_type != data_type || e.m != m {
            return Err(bad(format!(
                "chunk {name} has type {} with {} column(s), expected type {data_type} with {m}",
                e.data_type, e.m
            )));
        }
        let size = type_size(e.data_type).unwrap_or(1);
        let n = e.n * u64::from(e.m) * size;
        let mut b = vec![0u8; n as usize];
        let mut f = self
            .file
            .lock()
            .map_err(|_| bad("file lock poisoned".into()))?;
        f.seek(SeekFrom::Start(e.location))
            .and_then(|_| f.read_exact(&mut b))
            .map_err(|x| ColonyError::io(&self.path, x))?;
        Ok(b)
    }

    /// A chunk as scalars (one column).
    pub fn scalars<T: hoomd_gsd::file_layer::Type>(
        &self,
        frame: u64,
        name: &str,
    ) -> Result<Vec<T>> {
        let size = std::mem::size_of::<T>();
        let b = self.raw(frame, name, T::gsd_data_type(), 1)?;
        Ok(b.chunks_exact(size).map(T::from_ne_byte_slice).collect())
    }

    /// A chunk as rows of `M` columns.
    pub fn arrays<T: hoomd_gsd::file_layer::Type, const M: usize>(
        &self,
        frame: u64,
        name: &str,
    ) -> Result<Vec<[T; M]>> {
        let size = std::mem::size_of::<T>();
        let b = self.raw(frame, name, T::gsd_data_type(), M as u32)?;
        Ok(b.chunks_exact(size * M)
            .map(|row| {
                std::array::from_fn(|k| T::from_ne_byte_slice(&row[k * size..(k + 1) * size]))
            })
            .collect())
    }

    /// The step of a frame. HOOMD leaves out a chunk equal to its default, so a
    /// foreign frame without one takes frame 0's, else step 0.
    pub fn step(&self, frame: u64) -> Result<u64> {
        let name = "configuration/step";
        let f = if self.ours {
            frame
        } else {
            match self.foreign_frame(frame, name) {
                Some(f) => f,
                None => return Ok(0),
            }
        };
        self.scalars::<u64>(f, name)?
            .first()
            .copied()
            .ok_or_else(|| {
                ColonyError::traj(&self.path, format!("frame {frame}: empty chunk {name}"))
            })
    }

    /// The full state of a frame.
    pub fn read(&self, frame: i64) -> Result<State> {
        let f = self.index(frame)?;
        if !self.ours {
            return Err(ColonyError::traj(
                &self.path,
                format!(
                    "frame {f} holds no colony state (log/particles/position_f64): a GSD file from another program (schema `{}`) can only start a run through init.kind = \"frame\"",
                    self.layout.schema
                ),
            ));
        }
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
        let mut index: HashMap<u64, u32> = HashMap::with_capacity(nc);
        for (k, &c) in cid.iter().enumerate() {
            if index.insert(c, k as u32).is_some() {
                return bad(&format!("cell id {c} appears twice in log/cells/id"));
            }
        }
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
        st.validate()
            .map_err(|m| ColonyError::traj(&self.path, format!("frame {f}: {m}")))?;
        Ok(st)
    }

    /// The frame's chunk `name`, or frame 0's when the frame leaves it out (HOOMD).
    fn foreign_frame(&self, f: u64, name: &str) -> Option<u64> {
        if self.has(f, name) {
            Some(f)
        } else if self.has(0, name) {
            Some(0)
        } else {
            None
        }
    }

    /// [`Self::scalars`] of [`Self::foreign_frame`]; None when no frame has the chunk.
    fn foreign_scalars<T: hoomd_gsd::file_layer::Type>(
        &self,
        f: u64,
        name: &str,
    ) -> Result<Option<Vec<T>>> {
        let at = self.foreign_frame(f, name);
        at.map(|g| self.scalars(g, name)).transpose()
    }

    /// [`Self::arrays`] of [`Self::foreign_frame`]; None when no frame has the chunk.
    fn foreign_arrays<T: hoomd_gsd::file_layer::Type, const M: usize>(
        &self,
        f: u64,
        name: &str,
    ) -> Result<Option<Vec<[T; M]>>> {
        let at = self.foreign_frame(f, name);
        at.map(|g| self.arrays(g, name)).transpose()
    }

    /// A frame of any HOOMD-schema file as two-particle cells: particles sharing a
    /// `particles/body` id (each body exactly two particles) form a cell, else
    /// consecutive particles (0,1), (2,3), ... do. Polarities are 0, the step is the
    /// frame's `configuration/step` (0 when absent, as in HOOMD).
    pub fn read_foreign(&self, frame: i64) -> Result<State> {
        if self.ours {
            return self.read(frame);
        }
        let f = self.index(frame)?;
        let bad = |m: String| ColonyError::traj(&self.path, format!("frame {f}: {m}"));
        let pos3 = self
            .foreign_arrays::<f32, 3>(f, "particles/position")?
            .ok_or_else(|| bad("no particles/position chunk: nothing to start from".into()))?;
        let n = pos3.len();
        if let Some(nn) = self.foreign_scalars::<u32>(f, "particles/N")?
            && nn.first().is_some_and(|&x| x as usize != n)
        {
            return Err(bad(format!(
                "particles/N = {} but particles/position has {n} rows",
                nn[0]
            )));
        }
        if n == 0 {
            return Err(bad("holds no particles".into()));
        }
        let vel3 = self
            .foreign_arrays::<f32, 3>(f, "particles/velocity")?
            .unwrap_or_else(|| vec![[0.0; 3]; n]);
        if vel3.len() != n {
            return Err(bad(
                "particles/velocity and particles/position differ in length".into(),
            ));
        }
        let body = self.foreign_scalars::<i32>(f, "particles/body")?;
        let pairs: Vec<[usize; 2]> = match &body {
            Some(b) if b.len() == n && b.iter().any(|&x| x >= 0) => {
                let mut by: std::collections::BTreeMap<i32, Vec<usize>> = Default::default();
                for (i, &x) in b.iter().enumerate() {
                    by.entry(x).or_default().push(i);
                }
                if let Some((id, m)) = by.iter().find(|(id, m)| **id < 0 || m.len() != 2) {
                    return Err(bad(format!(
                        "cannot form two-particle cells: particles/body {id} has {} particle(s), every body must have exactly 2 (and no particle may be free, body -1)",
                        m.len()
                    )));
                }
                by.values().map(|m| [m[0], m[1]]).collect()
            }
            _ if n % 2 == 0 => (0..n / 2).map(|k| [2 * k, 2 * k + 1]).collect(),
            _ => {
                return Err(bad(format!(
                    "cannot form two-particle cells: no particles/body chunk to pair particles by, and N = {n} is odd, so consecutive pairs do not work either"
                )));
            }
        };
        let box6 = self
            .foreign_scalars::<f32>(f, "configuration/box")?
            .unwrap_or_default();
        let l = |k: usize| {
            box6.get(k)
                .map(|&x| f64::from(x))
                .filter(|x| x.is_finite() && *x > 0.0)
        };
        let mut st = State::new(SimBox { l: [l(0), l(1)] });
        for p in &pairs {
            let get = |i: usize| {
                (
                    [f64::from(pos3[i][0]), f64::from(pos3[i][1])],
                    [f64::from(vel3[i][0]), f64::from(vel3[i][1])],
                )
            };
            let (pa, va) = get(p[0]);
            let (pb, vb) = get(p[1]);
            st.add_cell(crate::state::NewCell {
                pos_a: pa,
                pos_b: pb,
                vel_a: va,
                vel_b: vb,
                theta: 0.0,
                parent: crate::state::NO_PARENT,
                generation: 0,
            })?;
        }
        st.step = self.step(f)?;
        st.validate().map_err(bad)?;
        Ok(st)
    }
}
