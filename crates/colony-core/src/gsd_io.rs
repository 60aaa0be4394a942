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

const HEADER: u64 = 256;
const ENTRY: u64 = 32;
const NAME: u64 = 64;
const MAGIC: u64 = 0x65df_65df_65df_65df;
/// Sizes of a new file's index (entries) and name list (names), right after the header.
const FIRST_INDEX: u64 = 128;
const FIRST_NAMES: u64 = 16;

/// Where a damaged file stops being usable.
#[derive(Clone, Debug, PartialEq)]
pub struct Damage {
    /// Frames 0..complete_frames are intact.
    pub complete_frames: u64,
    pub reason: String,
}

#[derive(Clone, Copy, Debug)]
struct Entry {
    frame: u64,
    n: u64,
    location: u64,
    m: u32,
    id: u16,
    data_type: u8,
}

fn type_size(t: u8) -> Option<u64> {
    Some(match t {
        1 | 5 | 11 => 1,
        2 | 6 => 2,
        3 | 7 | 9 => 4,
        4 | 8 | 10 => 8,
        _ => return None,
    })
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_ne_bytes(b[at..at + 8].try_into().unwrap_or([0; 8]))
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_ne_bytes(b[at..at + 4].try_into().unwrap_or([0; 4]))
}

fn cstr(b: &[u8]) -> String {
    let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
    String::from_utf8_lossy(&b[..end]).into_owned()
}

/// The layout of a GSD file, checked entry by entry. `hoomd-gsd` asserts (panics) on an
/// index entry pointing past the end of the file, which is what a truncated tail
/// leaves, so every file is checked here before (or instead of) handing it to it.
struct Layout {
    schema: String,
    /// Index and name-list places used, and those the header names.
    place: [u64; 4],
    header_place: [u64; 4],
    index_location: u64,
    index_allocated: u64,
    namelist_end: u64,
    /// Index entries in file order, all valid, up to the first invalid one.
    entries: Vec<Entry>,
    names: Vec<String>,
    /// Frames in the kept entries, and the reason the rest was dropped.
    frames: u64,
    damage: Option<String>,
}

type Found = (Vec<Entry>, Vec<String>, Option<String>);

/// The names and the valid index entries at the given index and name-list places.
fn read_index(
    file: &mut std::fs::File,
    path: &Path,
    len: u64,
    [
        index_location,
        index_allocated,
        namelist_location,
        namelist_allocated,
    ]: [u64; 4],
) -> Result<Found> {
    use std::io::{Read, Seek, SeekFrom};
    let io = |e| ColonyError::io(path, e);
    let read_span = |file: &mut std::fs::File, loc: u64, n: u64| -> Result<Vec<u8>> {
        let avail = len.saturating_sub(loc).min(n);
        let mut b = vec![0u8; avail as usize];
        file.seek(SeekFrom::Start(loc)).map_err(io)?;
        file.read_exact(&mut b).map_err(io)?;
        Ok(b)
    };
    let namelist_end = namelist_location + namelist_allocated * NAME;
    let nl = read_span(file, namelist_location, namelist_allocated * NAME)?;
    let mut names = Vec::new();
    let mut rest = &nl[..];
    while let Some(end) = rest.iter().position(|&c| c == 0) {
        if end == 0 {
            break;
        }
        match std::str::from_utf8(&rest[..end]) {
            Ok(n) => names.push(n.to_string()),
            Err(_) => break,
        }
        rest = &rest[end + 1..];
    }
    let idx = read_span(file, index_location, index_allocated * ENTRY)?;
    let mut entries: Vec<Entry> = Vec::new();
    let mut damage = None;
    let mut ended = false;
    for raw in idx.chunks_exact(ENTRY as usize) {
        let e = Entry {
            frame: u64_at(raw, 0),
            n: u64_at(raw, 8),
            location: u64_at(raw, 16),
            m: u32_at(raw, 24),
            id: u16::from_ne_bytes([raw[28], raw[29]]),
            data_type: raw[30],
        };
        if e.location == 0 {
            ended = true;
            break;
        }
        let prev = entries.last().map_or(0, |p| p.frame);
        let bytes =
            type_size(e.data_type).and_then(|s| e.n.checked_mul(u64::from(e.m))?.checked_mul(s));
        let why = if e.frame < prev {
            Some(format!(
                "index entry {} goes back to frame {}",
                entries.len(),
                e.frame
            ))
        } else if bytes.is_none() || raw[31] != 0 || usize::from(e.id) >= names.len() {
            Some(format!(
                "index entry {} of frame {} is corrupt",
                entries.len(),
                e.frame
            ))
        } else if e.location < HEADER
            || bytes
                .and_then(|b| b.checked_add(e.location))
                .is_none_or(|end| end > len)
        {
            Some(format!(
                "frame {}: a data chunk ends past the end of the file ({len} bytes): the file is cut off",
                e.frame
            ))
        } else {
            None
        };
        if let Some(w) = why {
            // The frame of a bad entry, and every later one, is incomplete.
            let bad = e.frame.max(prev);
            entries.retain(|x| x.frame < bad);
            damage = Some(w);
            break;
        }
        entries.push(e);
    }
    if damage.is_none() && !ended && (idx.len() as u64) < index_allocated * ENTRY {
        // The index itself is cut: its last frame may miss entries.
        let last = entries.last().map_or(0, |e| e.frame);
        entries.retain(|x| x.frame < last);
        damage = Some(format!(
            "the chunk index is cut off at byte {len}: the file is truncated"
        ));
    }
    if damage.is_none() && (index_location + index_allocated * ENTRY > len || namelist_end > len) {
        // Only unused space is missing, but hoomd-gsd refuses such a file.
        damage = Some(format!(
            "the file is cut off at byte {len}, inside its chunk index or name list (all {} frame(s) before it are intact)",
            entries.last().map_or(0, |e| e.frame + 1)
        ));
    }
    Ok((entries, names, damage))
}

fn scan(path: &Path, file: &mut std::fs::File) -> Result<Layout> {
    use std::io::{Read, Seek, SeekFrom};
    let io = |e| ColonyError::io(path, e);
    let len = file.seek(SeekFrom::End(0)).map_err(io)?;
    if len < HEADER {
        return Err(ColonyError::traj(
            path,
            format!(
                "not a GSD file: {len} bytes, shorter than the 256-byte GSD header (empty or cut off at the start)"
            ),
        ));
    }
    let mut h = [0u8; 256];
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    file.read_exact(&mut h).map_err(io)?;
    if u64_at(&h, 0) != MAGIC {
        return Err(ColonyError::traj(
            path,
            "not a GSD file (no GSD magic number at its start)",
        ));
    }
    let version = u32_at(&h, 44);
    if version >> 16 != 2 {
        return Err(ColonyError::traj(
            path,
            format!(
                "GSD file format {}.{} is not supported (only 2.x; convert it with the gsd package)",
                version >> 16,
                version & 0xffff
            ),
        ));
    }
    let schema = cstr(&h[112..176]);
    let index_location = u64_at(&h, 8);
    let index_allocated = u64_at(&h, 16);
    let namelist_location = u64_at(&h, 24);
    let namelist_allocated = u64_at(&h, 32);
    let sane = |loc: u64, n: u64, size: u64| {
        loc >= HEADER
            && n > 0
            && n.checked_mul(size)
                .and_then(|b| b.checked_add(loc))
                .is_some()
    };
    if !sane(index_location, index_allocated, ENTRY)
        || !sane(namelist_location, namelist_allocated, NAME)
    {
        return Err(ColonyError::traj(
            path,
            "damaged GSD header: its index or name list location is impossible",
        ));
    }
    let mut place = [
        index_location,
        index_allocated,
        namelist_location,
        namelist_allocated,
    ];
    let (mut entries, mut names, mut damage) = read_index(file, path, len, place)?;
    // A cut through an index moved to the end of the file: the file's first index still
    // holds the frames written before it moved.
    let first = [
        HEADER,
        FIRST_INDEX,
        HEADER + FIRST_INDEX * ENTRY,
        FIRST_NAMES,
    ];
    if entries.is_empty() && damage.is_some() && index_location != HEADER {
        let mut alt = first;
        if namelist_location + namelist_allocated * NAME <= len {
            alt[2] = namelist_location;
            alt[3] = namelist_allocated;
        }
        let (e2, n2, d2) = read_index(file, path, len, alt)?;
        if !e2.is_empty() {
            let k = e2.last().map_or(0, |e| e.frame + 1);
            damage = Some(format!(
                "the file is cut off at byte {len}, through its chunk index; frames 0..{k} are read from its first index{}",
                d2.map(|d| format!(" ({d})")).unwrap_or_default()
            ));
            entries = e2;
            names = n2;
            place = alt;
        }
    }
    let frames = entries.last().map_or(0, |e| e.frame + 1);
    Ok(Layout {
        schema,
        index_location: place[0],
        index_allocated: place[1],
        namelist_end: place[2] + place[3] * NAME,
        place,
        header_place: [
            index_location,
            index_allocated,
            namelist_location,
            namelist_allocated,
        ],
        entries,
        names,
        frames,
        damage,
    })
}

/// Makes a damaged trajectory appendable again: index entries of incomplete frames are
/// zeroed (GSD ends its index at the first zero entry) and a cut-off index or name list
/// is padded with zeros. Returns the damage found, `None` for an intact file.
pub fn repair_for_append(path: &Path) -> Result<Option<Damage>> {
    keep_frames(path, None)
}

/// Like [`repair_for_append`], and also drops frames `keep..` (e.g. a last frame whose
/// contents are unreadable) so a continued run appends after frame `keep - 1`.
pub fn keep_frames(path: &Path, keep: Option<u64>) -> Result<Option<Damage>> {
    use std::io::{Seek, SeekFrom, Write};
    let mut t = Trajectory::open(path)?;
    if let Some(k) = keep.filter(|&k| k < t.frames) {
        t.frames = k;
        t.complete_entries = t.layout.entries.iter().filter(|e| e.frame < k).count() as u64;
        t.damage.get_or_insert(Damage {
            complete_frames: k,
            reason: format!("frames from {k} on are dropped"),
        });
    }
    let Some(mut d) = t.damage.clone() else {
        return Ok(None);
    };
    d.complete_frames = t.frames;
    if d.complete_frames == 0 {
        return Err(ColonyError::traj(
            path,
            format!("holds no complete frame ({})", d.reason),
        ));
    }
    let l = &t.layout;
    let first = l.index_location + t.complete_entries * ENTRY;
    let idx_end = l.index_location + l.index_allocated * ENTRY;
    let pad_to = idx_end.max(l.namelist_end);
    let (place, header_place) = (l.place, l.header_place);
    drop(t);
    let io = |e| ColonyError::io(path, e);
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(io)?;
    let len = f.seek(SeekFrom::End(0)).map_err(io)?;
    if pad_to > len {
        f.set_len(pad_to).map_err(io)?;
    }
    if place != header_place {
        let mut h = [0u8; 32];
        for (k, v) in place.iter().enumerate() {
            h[8 * k..8 * k + 8].copy_from_slice(&v.to_ne_bytes());
        }
        f.seek(SeekFrom::Start(8)).map_err(io)?;
        f.write_all(&h).map_err(io)?;
    }
    f.seek(SeekFrom::Start(first)).map_err(io)?;
    f.write_all(&vec![0u8; (idx_end - first) as usize])
        .map_err(io)?;
    f.sync_all().map_err(io)?;
    Ok(Some(d))
}

/// Read access to a GSD trajectory, ours or another HOOMD-schema program's. Chunks
/// are read through the checked index of `scan`, never past the end of the file.
pub struct Trajectory {
    file: std::sync::Mutex<std::fs::File>,
    path: PathBuf,
    layout: Layout,
    chunks: HashMap<(u64, String), Entry>,
    damage: Option<Damage>,
    /// Index entries belonging to the complete frames.
    complete_entries: u64,
    frames: u64,
    ours: bool,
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
            if let Some(f) = (0..frames).find(|&f| {
                REQUIRED
                    .iter()
                    .any(|n| !chunks.contains_key(&(f, n.to_string())))
            }) {
                let miss = REQUIRED
                    .iter()
                    .find(|n| !chunks.contains_key(&(f, n.to_string())))
                    .copied()
                    .unwrap_or_default();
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
        let f = if self.has(frame, name) || self.ours {
            frame
        } else if self.has(0, name) {
            0
        } else {
            return Ok(0);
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
        let pos_f = self
            .foreign_frame(f, "particles/position")
            .ok_or_else(|| bad("no particles/position chunk: nothing to start from".into()))?;
        let pos3 = self.arrays::<f32, 3>(pos_f, "particles/position")?;
        let n = pos3.len();
        if let Some(nf) = self.foreign_frame(f, "particles/N") {
            let nn = self.scalars::<u32>(nf, "particles/N")?;
            if nn.first().is_some_and(|&x| x as usize != n) {
                return Err(bad(format!(
                    "particles/N = {} but particles/position has {n} rows",
                    nn[0]
                )));
            }
        }
        if n == 0 {
            return Err(bad("holds no particles".into()));
        }
        let vel3 = match self.foreign_frame(f, "particles/velocity") {
            Some(vf) => self.arrays::<f32, 3>(vf, "particles/velocity")?,
            None => vec![[0.0; 3]; n],
        };
        if vel3.len() != n {
            return Err(bad(
                "particles/velocity and particles/position differ in length".into(),
            ));
        }
        let body = match self.foreign_frame(f, "particles/body") {
            Some(bf) => Some(self.scalars::<i32>(bf, "particles/body")?),
            None => None,
        };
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
        let box6 = match self.foreign_frame(f, "configuration/box") {
            Some(bf) => self.scalars::<f32>(bf, "configuration/box")?,
            None => vec![],
        };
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

/// Reads the state of one frame of a trajectory.
pub fn read_state(path: &Path, frame: i64) -> Result<State> {
    Trajectory::open(path)?.read(frame)
}

#[cfg(test)]
mod box_tests {
    use super::*;
    use crate::geometry::SimBox;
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
