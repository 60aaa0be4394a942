//! Movies of scatter frames: an MP4 through `ffmpeg` (raw RGB frames piped to it) or an
//! animated GIF (one palette for the whole movie so colours do not flicker; each frame
//! stores only the rectangle that changed), plus the fixed view and frame size of a movie.
//!
//! The frames come from a callback (frame index → RGB bytes), so only one is in memory.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::PlotError;

/// Output container.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Gif,
    Mp4,
}

/// Errors of writing a movie; each names the file or program.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    #[error("could not create {path}: {err}")]
    Create { path: String, err: std::io::Error },
    #[error("could not write {path}: {err}")]
    Write { path: String, err: std::io::Error },
    #[error("could not start {path}: {err}")]
    Start { path: String, err: std::io::Error },
    #[error("{program} failed ({status}): {stderr}")]
    Ffmpeg {
        program: String,
        status: String,
        stderr: String,
    },
    #[error("drawing a movie frame: {0}")]
    Render(PlotError),
    #[error("a movie needs at least one frame")]
    NoFrames,
    #[error(transparent)]
    Gif(#[from] gif::EncodingError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// One frame's RGB bytes (width × height × 3), by frame index.
pub type Render<'a> = dyn Fn(usize) -> Result<Vec<u8>, PlotError> + 'a;

/// `ffmpeg` on the PATH, if any.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| {
            use std::os::unix::fs::PermissionsExt;
            std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
}

/// A movie's view: (x range, y range).
pub type View = ((f64, f64), (f64, f64));

/// The union of every frame's extent (plus a particle radius and a margin); a periodic
/// axis (`l[k]` its length) shows its whole box.
pub fn movie_view<'a>(
    frames: impl IntoIterator<Item = (&'a [f64], &'a [f64])>,
    l: [Option<f64>; 2],
) -> View {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for (xs, ys) in frames {
        for (x, y) in xs.iter().zip(ys) {
            for (k, v) in [*x, *y].into_iter().enumerate() {
                if v.is_finite() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
        }
    }
    let axis = |k: usize| -> (f64, f64) {
        if let Some(l) = l[k] {
            return (-0.5 * l, 0.5 * l);
        }
        if lo[k].partial_cmp(&hi[k]).is_none_or(|o| o.is_gt()) {
            return (-5.0, 5.0);
        }
        let (a, b) = (lo[k] - 0.5, hi[k] + 0.5);
        let pad = (0.04 * (b - a)).max(0.5);
        (a - pad, b + pad)
    };
    (axis(0), axis(1))
}

/// 900 px wide; the height fits the view's aspect ratio (the plot's title, axes and colour
/// bar take about 210 px across and 130 px down), within 360..1000 px.
pub fn auto_size(v: View) -> (u32, u32) {
    let w = 900.0;
    let (dx, dy) = (v.0.1 - v.0.0, v.1.1 - v.1.0);
    let h = 130.0 + (w - 210.0) * dy / dx;
    let h = (h.clamp(360.0, 1000.0) as u32) & !1;
    (900, h)
}

/// The frame size a format takes: even sides for an MP4 (H.264 in yuv420p needs them).
pub fn fit_size(size: (u32, u32), format: Format) -> (u32, u32) {
    match format {
        Format::Mp4 => (size.0 & !1, size.1 & !1),
        Format::Gif => size,
    }
}

/// Decimals of a time label that tell consecutive frames apart (2 to 6).
pub fn time_decimals(times: &[f64]) -> usize {
    let step = times
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if step.is_finite() {
        (-step.log10() - 1e-9).ceil().clamp(2.0, 6.0) as usize
    } else {
        2
    }
}

/// The frames of a movie: `n` of `size` pixels at `fps` frames per second, each drawn by
/// `render` when it is written.
pub struct Frames<'a> {
    pub size: (u32, u32),
    pub fps: f64,
    pub n: usize,
    pub render: &'a Render<'a>,
}

/// Writes the frames to `out` (through a temporary file beside it, renamed over it once
/// complete).
pub fn write_movie(
    format: Format,
    ffmpeg: Option<&Path>,
    out: &Path,
    frames: &Frames<'_>,
) -> Result<(), MovieError> {
    if frames.n == 0 {
        return Err(MovieError::NoFrames);
    }
    let tmp = temp_beside(out);
    let r = match (format, ffmpeg) {
        (Format::Gif, _) => write_gif(&tmp, frames),
        (Format::Mp4, Some(ff)) => write_mp4(ff, &tmp, frames),
        (Format::Mp4, None) => Err(MovieError::Start {
            path: "ffmpeg".into(),
            err: std::io::Error::new(std::io::ErrorKind::NotFound, "not on the PATH"),
        }),
    };
    match r {
        Ok(()) => std::fs::rename(&tmp, out).map_err(|err| MovieError::Write {
            path: out.display().to_string(),
            err,
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// A temporary path beside `out`.
fn temp_beside(out: &Path) -> PathBuf {
    let name = out.file_name().and_then(|n| n.to_str()).unwrap_or("movie");
    out.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn write_gif(tmp: &Path, frames: &Frames<'_>) -> Result<(), MovieError> {
    let &Frames {
        size,
        fps,
        n,
        render,
    } = frames;
    let draw = |k| render(k).map_err(MovieError::Render);
    let (w, h) = (size.0 as u16, size.1 as u16);
    // The palette from the last frame: the largest colony, and the colour bar holds
    // every colour of the map in every frame.
    let last = draw(n - 1)?;
    let rgba: Vec<u8> = last
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1], p[2], 255])
        .collect();
    let nq = color_quant::NeuQuant::new(10, 256, &rgba);
    let palette = nq.color_map_rgb();
    let mut cache: std::collections::HashMap<[u8; 3], u8> = std::collections::HashMap::new();
    let mut index = |rgb: &[u8]| -> u8 {
        let key = [rgb[0], rgb[1], rgb[2]];
        *cache
            .entry(key)
            .or_insert_with(|| nq.index_of(&[rgb[0], rgb[1], rgb[2], 255]) as u8)
    };
    let file = std::fs::File::create(tmp).map_err(|err| MovieError::Create {
        path: tmp.display().to_string(),
        err,
    })?;
    let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &palette)?;
    enc.set_repeat(gif::Repeat::Infinite)?;
    let delay = (100.0 / fps).round().clamp(2.0, 65535.0) as u16;
    let mut prev: Option<Vec<u8>> = None;
    for k in 0..n {
        let rgb = if k + 1 == n { last.clone() } else { draw(k)? };
        let idx: Vec<u8> = rgb.chunks_exact(3).map(&mut index).collect();
        // Only the rectangle that changed since the previous frame (kept on screen).
        let (x0, y0, x1, y1) = match &prev {
            Some(p) => {
                changed_rect(p, &idx, size.0 as usize, size.1 as usize).unwrap_or((0, 0, 1, 1))
            }
            None => (0, 0, size.0 as usize, size.1 as usize),
        };
        let mut buf = Vec::with_capacity((x1 - x0) * (y1 - y0));
        for row in y0..y1 {
            let base = row * size.0 as usize;
            buf.extend_from_slice(&idx[base + x0..base + x1]);
        }
        let frame = gif::Frame {
            left: x0 as u16,
            top: y0 as u16,
            width: (x1 - x0) as u16,
            height: (y1 - y0) as u16,
            buffer: std::borrow::Cow::Owned(buf),
            // The last frame stays a second before the loop starts again.
            delay: if k + 1 == n { delay.max(100) } else { delay },
            dispose: gif::DisposalMethod::Keep,
            ..gif::Frame::default()
        };
        enc.write_frame(&frame)?;
        prev = Some(idx);
    }
    let mut w = enc.into_inner()?;
    w.flush()?;
    Ok(())
}

/// Bounding box [x0, x1) × [y0, y1) of the pixels that differ, or `None` when none does.
pub fn changed_rect(
    a: &[u8],
    b: &[u8],
    w: usize,
    h: usize,
) -> Option<(usize, usize, usize, usize)> {
    let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0, 0);
    for y in 0..h {
        let (ra, rb) = (&a[y * w..(y + 1) * w], &b[y * w..(y + 1) * w]);
        if ra == rb {
            continue;
        }
        let first = ra.iter().zip(rb).position(|(p, q)| p != q).unwrap_or(0);
        let last = w - ra
            .iter()
            .rev()
            .zip(rb.iter().rev())
            .position(|(p, q)| p != q)
            .unwrap_or(0);
        x0 = x0.min(first);
        x1 = x1.max(last);
        y0 = y0.min(y);
        y1 = y + 1;
    }
    (x1 > x0).then_some((x0, y0, x1, y1))
}

fn write_mp4(ffmpeg: &Path, tmp: &Path, frames: &Frames<'_>) -> Result<(), MovieError> {
    let &Frames {
        size,
        fps,
        n,
        render,
    } = frames;
    let mut child = Command::new(ffmpeg)
        .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
        .args(["-pix_fmt", "rgb24", "-s", &format!("{}x{}", size.0, size.1)])
        .args(["-framerate", &format!("{fps}"), "-i", "-"])
        .args([
            "-pix_fmt",
            "yuv420p",
            "-movflags",
            "+faststart",
            "-f",
            "mp4",
        ])
        .arg(tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|err| MovieError::Start {
            path: ffmpeg.display().to_string(),
            err,
        })?;
    let mut stdin = child
        .stdin
        .take()
        .ok_or_else(|| std::io::Error::other("ffmpeg's stdin"))?;
    let mut write_err = None;
    for k in 0..n {
        let rgb = render(k).map_err(MovieError::Render)?;
        // An ffmpeg that already gave up gets no more frames (its error says why).
        if child.try_wait()?.is_some() {
            write_err = Some(std::io::Error::other("ffmpeg ended before the last frame"));
            break;
        }
        if let Err(e) = stdin.write_all(&rgb) {
            write_err = Some(e);
            break;
        }
    }
    drop(stdin);
    let o = child.wait_with_output()?;
    if !o.status.success() || write_err.is_some() {
        return Err(MovieError::Ffmpeg {
            program: ffmpeg.display().to_string(),
            status: o.status.to_string(),
            stderr: String::from_utf8_lossy(&o.stderr).trim().to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changed_rect_bounds_the_difference() {
        let a = vec![0u8; 20];
        let mut b = a.clone();
        assert_eq!(changed_rect(&a, &b, 5, 4), None);
        b[5 + 1] = 1; // (1, 1)
        b[2 * 5 + 3] = 1; // (3, 2)
        assert_eq!(changed_rect(&a, &b, 5, 4), Some((1, 1, 4, 3)));
    }

    #[test]
    fn the_view_covers_every_frame_and_a_periodic_axis_whole() {
        let (x1, y1) = (vec![0.0, 10.0], vec![0.0, 1.0]);
        let (x2, y2) = (vec![-10.0], vec![f64::NAN]);
        let v = movie_view([(&x1[..], &y1[..]), (&x2[..], &y2[..])], [None, Some(8.0)]);
        // x: -10.5..10.5 padded by 4% of its width; y: the whole periodic box.
        let pad = 0.04 * 21.0;
        assert!((v.0.0 - (-10.5 - pad)).abs() < 1e-12 && (v.0.1 - (10.5 + pad)).abs() < 1e-12);
        assert_eq!(v.1, (-4.0, 4.0));
        assert_eq!(movie_view([], [None, None]), ((-5.0, 5.0), (-5.0, 5.0)));
    }

    #[test]
    fn sizes_fit_the_view_and_the_format() {
        // A square view: 130 + 690 px of plot height.
        assert_eq!(auto_size(((0.0, 1.0), (0.0, 1.0))), (900, 820));
        // A flat strip is held at 360 px, a tall one at 1000.
        assert_eq!(auto_size(((0.0, 100.0), (0.0, 1.0))), (900, 360));
        assert_eq!(auto_size(((0.0, 1.0), (0.0, 100.0))), (900, 1000));
        assert_eq!(fit_size((641, 481), Format::Mp4), (640, 480));
        assert_eq!(fit_size((641, 481), Format::Gif), (641, 481));
    }

    #[test]
    fn time_labels_tell_consecutive_frames_apart() {
        assert_eq!(time_decimals(&[0.0, 0.5, 1.0]), 2);
        assert_eq!(time_decimals(&[0.0, 0.001, 0.002]), 3);
        assert_eq!(time_decimals(&[0.0, 0.0012]), 3);
        assert_eq!(time_decimals(&[1.0]), 2);
        assert_eq!(time_decimals(&[0.0, 1e-9]), 6);
    }

    #[test]
    fn a_gif_has_every_frame_and_replaces_the_file_whole() {
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("m.gif");
        let (w, h) = (8u32, 6u32);
        let render = |k: usize| -> Result<Vec<u8>, PlotError> {
            let mut rgb = vec![255u8; (w * h * 3) as usize];
            rgb[3 * k] = 0; // one pixel per frame turns dark
            Ok(rgb)
        };
        let frames = |n, render| Frames {
            size: (w, h),
            fps: 10.0,
            n,
            render,
        };
        write_movie(Format::Gif, None, &out, &frames(3, &render)).unwrap();
        let mut dec = gif::DecodeOptions::new()
            .read_info(std::fs::File::open(&out).unwrap())
            .unwrap();
        assert_eq!((dec.width(), dec.height()), (8, 6));
        let mut read = 0;
        while dec.read_next_frame().unwrap().is_some() {
            read += 1;
        }
        assert_eq!(read, 3);
        assert_eq!(
            std::fs::read_dir(d.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        let e = write_movie(Format::Gif, None, &out, &frames(0, &render)).unwrap_err();
        assert!(matches!(e, MovieError::NoFrames));
        let bad = |_: usize| -> Result<Vec<u8>, PlotError> {
            Err(PlotError::InvalidArgument("x".into()))
        };
        let e = write_movie(Format::Gif, None, &out, &frames(2, &bad)).unwrap_err();
        assert!(e.to_string().starts_with("drawing a movie frame"), "{e}");
        assert!(out.exists(), "a failed movie leaves the old file");
    }
}
