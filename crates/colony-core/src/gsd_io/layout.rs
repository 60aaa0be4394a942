//! The file's layout read byte by byte (header, chunk index, name list), checked entry
//! by entry, and the repair of a damaged tail.

use super::Trajectory;
use crate::error::{ColonyError, Result};
use std::path::Path;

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
pub(super) struct Entry {
    pub(super) frame: u64,
    pub(super) n: u64,
    pub(super) location: u64,
    pub(super) m: u32,
    pub(super) id: u16,
    pub(super) data_type: u8,
}

pub(super) fn type_size(t: u8) -> Option<u64> {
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
pub(super) struct Layout {
    pub(super) schema: String,
    /// Index and name-list places used, and those the header names.
    pub(super) place: [u64; 4],
    pub(super) header_place: [u64; 4],
    pub(super) index_location: u64,
    pub(super) index_allocated: u64,
    pub(super) namelist_end: u64,
    /// Index entries in file order, all valid, up to the first invalid one.
    pub(super) entries: Vec<Entry>,
    pub(super) names: Vec<String>,
    /// Frames in the kept entries, and the reason the rest was dropped.
    pub(super) frames: u64,
    pub(super) damage: Option<String>,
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

pub(super) fn scan(path: &Path, file: &mut std::fs::File) -> Result<Layout> {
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
