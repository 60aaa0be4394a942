//! `colony movie RUN`: one movie frame per trajectory frame, particles coloured by cell age,
//! local pressure or polarity, with the time in t·k_a (and in physical units when given).
//!
//! An MP4 when `ffmpeg` is on the PATH (raw RGB frames piped to it), otherwise an animated
//! GIF (the `gif` crate, one palette for the whole movie so colours do not flicker; each
//! frame stores only the rectangle that changed). Every frame has the same view (the
//! union of all frames' extents) and the same colour range, so growth reads as growth.

use anyhow::{Context, Result, bail};
use colony_core::gsd_io::Trajectory;
use colony_core::run::CONFIG;
use colony_core::{Config, Simulation};
use colony_measure::options::OutputUnits;
use colony_measure::sample::{Needs, Sample};
use colony_measure::{Geometry, MeasureOptions};
use colony_plot::{ColorMap, ScatterPlot};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

#[derive(clap::Args)]
pub struct MovieArgs {
    /// Run directory (with trajectory.gsd) or a GSD file.
    pub input: PathBuf,
    /// Output file: .mp4 (needs ffmpeg on the PATH) or .gif. Default: DIR/movie.mp4 when
    /// ffmpeg is on the PATH, else DIR/movie.gif.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Colour by: age (cell age), pressure (local pressure, disk of
    /// [measure].snapshot_radius) or polarity (p·n, n outward).
    #[arg(long, default_value = "age")]
    pub color: ColorBy,
    /// Frames per second.
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    /// Frame size WIDTHxHEIGHT in pixels (default: 900 wide, the height from the colony's
    /// aspect ratio).
    #[arg(long)]
    pub size: Option<String>,
    /// Physical units for the time (and lengths): inv_ka=120h[,sigma=20um] (the
    /// `colony theory --physical` keys; others are ignored).
    #[arg(long)]
    pub physical: Option<String>,
    /// Use every n-th trajectory frame (1 = all).
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ColorBy {
    Age,
    Pressure,
    Polarity,
}

/// Output container.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    Gif,
    Mp4,
}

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

/// The output path and format: from `--out`'s extension, else MP4 when ffmpeg exists.
pub fn choose_output(
    out: Option<&Path>,
    run_dir: &Path,
    ffmpeg: Option<&Path>,
) -> Result<(PathBuf, Format)> {
    match out {
        None => Ok(if ffmpeg.is_some() {
            (run_dir.join("movie.mp4"), Format::Mp4)
        } else {
            (run_dir.join("movie.gif"), Format::Gif)
        }),
        Some(p) => {
            let ext = p
                .extension()
                .and_then(|e| e.to_str())
                .map(str::to_ascii_lowercase);
            match ext.as_deref() {
                Some("gif") => Ok((p.to_path_buf(), Format::Gif)),
                Some("mp4") if ffmpeg.is_some() => Ok((p.to_path_buf(), Format::Mp4)),
                Some("mp4") => bail!(
                    "--out {}: an MP4 needs ffmpeg on the PATH, and there is none (install it, or write a .gif)",
                    p.display()
                ),
                _ => bail!("--out {}: the movie must end in .mp4 or .gif", p.display()),
            }
        }
    }
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--size `{s}`: write WIDTHxHEIGHT, e.g. 900x600"))?;
    let p = |v: &str| -> Result<u32> {
        let n: u32 = v
            .trim()
            .parse()
            .with_context(|| format!("--size `{s}`: `{v}` is not a whole number of pixels"))?;
        if !(64..=4096).contains(&n) {
            bail!("--size `{s}`: each side must be in 64..=4096 px");
        }
        Ok(n)
    };
    Ok((p(w)?, p(h)?))
}

/// One frame's data: time, cell count, particle positions and colour values.
struct FrameData {
    t: f64,
    cells: usize,
    x: Vec<f64>,
    y: Vec<f64>,
    c: Vec<f64>,
}

/// The movie's fixed colour range and bar label.
fn color_scale(
    by: ColorBy,
    frames: &[FrameData],
    time_label: &str,
) -> (ColorMap, (f64, f64), String) {
    match by {
        ColorBy::Age => {
            let hi = frames
                .iter()
                .flat_map(|f| f.c.iter().copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max);
            (
                ColorMap::Viridis,
                (0.0, if hi > 0.0 { hi } else { 1.0 }),
                format!("cell age ({time_label})"),
            )
        }
        ColorBy::Pressure => {
            // Each frame's 98th percentile of |P| (a few noisy particles do not wash it out),
            // the median over the frames (nor does a transient, such as a packed start).
            let mut per: Vec<f64> = frames
                .iter()
                .filter_map(|f| {
                    let mut a: Vec<f64> =
                        f.c.iter()
                            .map(|v| v.abs())
                            .filter(|v| v.is_finite())
                            .collect();
                    a.sort_by(f64::total_cmp);
                    a.get((a.len() as f64 * 0.98) as usize).copied()
                })
                .collect();
            per.sort_by(f64::total_cmp);
            let m = per.get(per.len() / 2).copied().unwrap_or(1.0).max(1e-12);
            (
                ColorMap::Diverging,
                (-m, m),
                "local pressure (ε/σ²)".to_string(),
            )
        }
        ColorBy::Polarity => (
            ColorMap::Diverging,
            (-1.0, 1.0),
            // A word, not "p·n": the bar label is drawn rotated.
            "polarity (outward)".to_string(),
        ),
    }
}

pub fn run(a: MovieArgs) -> Result<()> {
    let started = Instant::now();
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 100.0) {
        bail!("--fps {}: must be in (0, 100]", a.fps);
    }
    if a.stride == 0 {
        bail!("--stride 0: must be at least 1");
    }
    let physical = a
        .physical
        .as_deref()
        .map(|s| colony_theory::PhysicalSpec::time_or_length(s, "--physical"))
        .transpose()?;
    let (dir, traj_path) = colony_measure::trajectory::locate(&a.input)?;
    let ffmpeg = find_ffmpeg();
    let (out, format) = choose_output(a.out.as_deref(), &dir, ffmpeg.as_deref())?;
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty())
        && !parent.is_dir()
    {
        bail!(
            "--out {}: directory {} does not exist",
            out.display(),
            parent.display()
        );
    }
    let traj = Trajectory::open(&traj_path)?;
    if !traj.is_colony() {
        bail!(
            "{} holds no colony state (a GSD file from another program, schema `{}`)",
            traj_path.display(),
            traj.schema()
        );
    }
    let n = traj.n_frames();
    if n == 0 {
        bail!("{} holds no complete frame", traj_path.display());
    }
    let cfg = if dir.join(CONFIG).exists() {
        Config::from_file(&dir.join(CONFIG))?
    } else {
        match traj.config() {
            Some(t) => Config::from_toml_str(&t)?,
            None => bail!(
                "{} stores no config and {} has no {CONFIG}",
                traj_path.display(),
                dir.display()
            ),
        }
    };
    let params = cfg.params()?;
    let opts = MeasureOptions::from_config(&cfg).unwrap_or_default();
    let units = colony_measure::analysis::Units::new(OutputUnits::Reduced, params.k_a);
    let time_of = |step: u64| step as f64 * params.dt * units.time_scale;

    let frames_idx: Vec<u64> = (0..n).step_by(a.stride).collect();
    let mut frames = Vec::with_capacity(frames_idx.len());
    for &f in &frames_idx {
        let st = traj
            .read(f as i64)
            .with_context(|| format!("{}: frame {f}", traj_path.display()))?;
        let geometry = Geometry::of(&st.sim_box)?;
        let cells = st.cells.len();
        let t = time_of(st.step);
        let s = if a.color == ColorBy::Pressure && !st.particles.is_empty() {
            let mut sim =
                Simulation::new(params.clone(), st).with_context(|| format!("frame {f}"))?;
            sim.prepare().with_context(|| format!("frame {f}"))?;
            // Without the zero-mean pair noise: the same mean pressure, half the flicker.
            Sample::from_sim(
                &sim,
                Needs {
                    virial: true,
                    pairs: false,
                    noise: false,
                },
            )
        } else {
            Sample::from_state(&st, None)
        };
        let c: Vec<f64> = match a.color {
            ColorBy::Age => s
                .cell_of
                .iter()
                .map(|&k| time_of(s.step.saturating_sub(s.birth_step[k as usize])))
                .collect(),
            ColorBy::Pressure => match &s.virial {
                Some(v) => colony_measure::analysis::local_pressure(
                    &s,
                    v,
                    opts.snapshot_radius,
                    params.mass,
                ),
                None => Vec::new(),
            },
            ColorBy::Polarity => {
                let com = s.com();
                let centre = colony_measure::shape::strip_fronts(&s, opts.front_row)
                    .map_or(0.0, |f| f.centre());
                s.pos
                    .iter()
                    .zip(&s.cell_of)
                    .map(|(p, &k)| {
                        let th = s.theta[k as usize];
                        let e = colony_measure::analysis::outward(geometry, *p, com, centre);
                        th.cos() * e[0] + th.sin() * e[1]
                    })
                    .collect()
            }
        };
        let (x, y) = s.pos.iter().map(|p| (p[0], p[1])).unzip();
        frames.push(FrameData { t, cells, x, y, c });
    }
    let bx = traj.read(frames_idx[frames_idx.len() - 1] as i64)?.sim_box;
    let view = movie_view(&frames, bx.l);

    let (cmap, range, bar_label) = color_scale(a.color, &frames, &units.time_label);
    let size = match &a.size {
        Some(s) => parse_size(s)?,
        None => auto_size(view),
    };
    // Even sides: H.264 in yuv420p needs them.
    let size = if format == Format::Mp4 {
        (size.0 & !1, size.1 & !1)
    } else {
        size
    };
    let (x_label, y_label) = match physical.as_ref().and_then(|p| p.sigma.as_ref()) {
        Some(s) => (
            format!("x [σ = {} {}]", fmt_num(s.value), s.unit),
            format!("y [σ = {} {}]", fmt_num(s.value), s.unit),
        ),
        None => ("x [σ]".to_string(), "y [σ]".to_string()),
    };
    let what = match a.color {
        ColorBy::Age => "cell age",
        ColorBy::Pressure => "local pressure",
        ColorBy::Polarity => "polarity",
    };
    let name = dir
        .file_name()
        .and_then(|s| s.to_str())
        .unwrap_or("run")
        .to_string();
    // Enough decimals to tell consecutive frames apart (two at least).
    let step_t = frames
        .windows(2)
        .map(|w| w[1].t - w[0].t)
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    let decimals = if step_t.is_finite() {
        (-step_t.log10() - 1e-9).ceil().clamp(2.0, 6.0) as usize
    } else {
        2
    };
    let time_of_frame = |f: &FrameData| -> String {
        let mut time = format!("{} = {:.decimals$}", units.time_label, f.t);
        if let Some(s) = physical.as_ref().and_then(|p| p.inv_ka.as_ref()) {
            // t·k_a × (1/k_a) is the time in the unit of 1/k_a.
            let tk = if units.time_label == "t·k_a" {
                f.t
            } else {
                f.t * params.k_a
            };
            time.push_str(&format!(" ({} {})", fmt_num(tk * s.value), s.unit));
        }
        time
    };
    let titles: [&dyn Fn(&FrameData) -> String; 4] = [
        &|f| {
            format!(
                "{name}: {what}, {}, N = {} cells",
                time_of_frame(f),
                f.cells
            )
        },
        &|f| format!("{what}, {}, N = {} cells", time_of_frame(f), f.cells),
        &|f| format!("{}, N = {}", time_of_frame(f), f.cells),
        &|f| time_of_frame(f),
    ];
    // The most informative title that fits one line in every frame: a title that wraps in
    // some frames only would move the plot between frames.
    let title = titles
        .iter()
        .find(|t| {
            frames.iter().all(|f| {
                ScatterPlot::new(t(f))
                    .size(size.0, size.1)
                    .title_lines()
                    .len()
                    <= 1
            })
        })
        .unwrap_or(&titles[3]);
    let render = |f: &FrameData| -> Result<Vec<u8>> {
        let plot = ScatterPlot::new(title(f))
            .labels(x_label.clone(), y_label.clone())
            .points(f.x.clone(), f.y.clone(), f.c.clone())
            .radius(0.5)
            .color_map(cmap)
            .value_range(range.0, range.1)
            .value_label(bar_label.clone())
            .view(view.0, view.1)
            .size(size.0, size.1);
        Ok(plot.render_rgb().context("drawing a movie frame")?.0)
    };

    match format {
        Format::Gif => write_gif(&out, size, a.fps, &frames, &render)?,
        Format::Mp4 => {
            let ff = ffmpeg.as_deref().context("ffmpeg is not on the PATH")?;
            write_mp4(ff, &out, size, a.fps, &frames, &render)?;
        }
    }
    let bytes = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
    println!(
        "movie: {} frames ({} of the trajectory's {n}), {}x{} px, {} fps, coloured by {what}: {} ({:.1} MB, {:.1} s)",
        frames.len(),
        if a.stride == 1 {
            "all".to_string()
        } else {
            format!("one in {}", a.stride)
        },
        size.0,
        size.1,
        fmt_num(a.fps),
        out.display(),
        bytes as f64 / 1e6,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// A number without trailing zeros (120, 2.5, 0.167).
fn fmt_num(v: f64) -> String {
    if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

type View = ((f64, f64), (f64, f64));

/// The union of every frame's extent (plus a particle radius and a margin); a periodic
/// axis shows its whole box.
fn movie_view(frames: &[FrameData], l: [Option<f64>; 2]) -> View {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for f in frames {
        for (x, y) in f.x.iter().zip(&f.y) {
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
fn auto_size(v: View) -> (u32, u32) {
    let w = 900.0;
    let (dx, dy) = (v.0.1 - v.0.0, v.1.1 - v.1.0);
    let h = 130.0 + (w - 210.0) * dy / dx;
    let h = (h.clamp(360.0, 1000.0) as u32) & !1;
    (900, h)
}

type Render<'a> = dyn Fn(&FrameData) -> Result<Vec<u8>> + 'a;

/// A temporary path beside `out` (renamed over it once complete).
fn temp_beside(out: &Path) -> PathBuf {
    let name = out.file_name().and_then(|n| n.to_str()).unwrap_or("movie");
    out.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

fn finish(tmp: &Path, out: &Path, r: Result<()>) -> Result<()> {
    match r {
        Ok(()) => {
            std::fs::rename(tmp, out).with_context(|| format!("could not write {}", out.display()))
        }
        Err(e) => {
            let _ = std::fs::remove_file(tmp);
            Err(e)
        }
    }
}

fn write_gif(
    out: &Path,
    size: (u32, u32),
    fps: f64,
    frames: &[FrameData],
    render: &Render<'_>,
) -> Result<()> {
    let tmp = temp_beside(out);
    let r = (|| -> Result<()> {
        let (w, h) = (size.0 as u16, size.1 as u16);
        // The palette from the last frame: the largest colony, and the colour bar holds
        // every colour of the map in every frame.
        let last = render(&frames[frames.len() - 1])?;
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
        let file = std::fs::File::create(&tmp)
            .with_context(|| format!("could not create {}", tmp.display()))?;
        let mut enc = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &palette)?;
        enc.set_repeat(gif::Repeat::Infinite)?;
        let delay = (100.0 / fps).round().clamp(2.0, 65535.0) as u16;
        let mut prev: Option<Vec<u8>> = None;
        for (k, f) in frames.iter().enumerate() {
            let rgb = if k + 1 == frames.len() {
                last.clone()
            } else {
                render(f)?
            };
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
                delay: if k + 1 == frames.len() {
                    delay.max(100)
                } else {
                    delay
                },
                dispose: gif::DisposalMethod::Keep,
                ..gif::Frame::default()
            };
            enc.write_frame(&frame)?;
            prev = Some(idx);
        }
        let mut w = enc.into_inner()?;
        w.flush()?;
        Ok(())
    })();
    finish(&tmp, out, r)
}

/// Bounding box [x0, x1) × [y0, y1) of the pixels that differ, or `None` when none does.
fn changed_rect(a: &[u8], b: &[u8], w: usize, h: usize) -> Option<(usize, usize, usize, usize)> {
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

fn write_mp4(
    ffmpeg: &Path,
    out: &Path,
    size: (u32, u32),
    fps: f64,
    frames: &[FrameData],
    render: &Render<'_>,
) -> Result<()> {
    let tmp = temp_beside(out);
    let r = (|| -> Result<()> {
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
            .arg(&tmp)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("could not start {}", ffmpeg.display()))?;
        let mut stdin = child.stdin.take().context("ffmpeg's stdin")?;
        let mut write_err = None;
        for f in frames {
            let rgb = render(f)?;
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
            bail!(
                "{} failed ({}): {}",
                ffmpeg.display(),
                o.status,
                String::from_utf8_lossy(&o.stderr).trim()
            );
        }
        Ok(())
    })();
    finish(&tmp, out, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_follows_the_extension_and_falls_back_to_gif() {
        let d = Path::new("run");
        let ff = Path::new("/usr/bin/ffmpeg");
        assert_eq!(
            choose_output(None, d, Some(ff)).unwrap(),
            (d.join("movie.mp4"), Format::Mp4)
        );
        assert_eq!(
            choose_output(None, d, None).unwrap(),
            (d.join("movie.gif"), Format::Gif)
        );
        let g = Path::new("a.GIF");
        assert_eq!(choose_output(Some(g), d, Some(ff)).unwrap().1, Format::Gif);
        let e = choose_output(Some(Path::new("a.mp4")), d, None).unwrap_err();
        assert!(e.to_string().contains("ffmpeg"), "{e}");
        let e = choose_output(Some(Path::new("a.avi")), d, None).unwrap_err();
        assert!(e.to_string().contains(".mp4 or .gif"), "{e}");
    }

    #[test]
    fn changed_rect_bounds_the_difference() {
        let a = vec![0u8; 20];
        let mut b = a.clone();
        assert_eq!(changed_rect(&a, &b, 5, 4), None);
        b[5 + 1] = 1; // (1, 1)
        b[2 * 5 + 3] = 1; // (3, 2)
        assert_eq!(changed_rect(&a, &b, 5, 4), Some((1, 1, 4, 3)));
    }
}
