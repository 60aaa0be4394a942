//! `colony movie RUN`: one movie frame per trajectory frame, particles coloured by cell age,
//! local pressure or polarity, with the time in t·k_a (and in physical units when given).
//!
//! An MP4 when `ffmpeg` is on the PATH, otherwise an animated GIF. Every frame has the same
//! view (the union of all frames' extents) and the same colour range, so growth reads as
//! growth. The frames are [`colony_measure::movie`]'s, the encoding and the view
//! [`colony_plot::movie`]'s; this file parses the options, reads the run and writes the
//! titles and labels.

use anyhow::{Context, Result, bail};
use colony_core::Config;
use colony_core::gsd_io::Trajectory;
use colony_core::run::CONFIG;
use colony_measure::MeasureOptions;
use colony_measure::movie::{MovieFrame, color_range, movie_frame};
use colony_measure::options::OutputUnits;
use colony_plot::movie::{Format, auto_size, find_ffmpeg, fit_size, movie_view, time_decimals};
use colony_plot::{ColorMap, ScatterPlot};
use std::path::{Path, PathBuf};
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

impl From<ColorBy> for colony_measure::movie::ColorBy {
    fn from(c: ColorBy) -> Self {
        match c {
            ColorBy::Age => Self::Age,
            ColorBy::Pressure => Self::Pressure,
            ColorBy::Polarity => Self::Polarity,
        }
    }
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

/// The movie's colour map and bar label.
fn color_scale(by: ColorBy, time_label: &str) -> (ColorMap, String) {
    match by {
        ColorBy::Age => (ColorMap::Viridis, format!("cell age ({time_label})")),
        ColorBy::Pressure => (ColorMap::Diverging, "local pressure (ε/σ²)".to_string()),
        // A word, not "p·n": the bar label is drawn rotated.
        ColorBy::Polarity => (ColorMap::Diverging, "polarity (outward)".to_string()),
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
    let by = colony_measure::movie::ColorBy::from(a.color);
    let frames_idx: Vec<u64> = (0..n).step_by(a.stride).collect();
    let mut frames = Vec::with_capacity(frames_idx.len());
    for &f in &frames_idx {
        let st = traj
            .read(f as i64)
            .with_context(|| format!("{}: frame {f}", traj_path.display()))?;
        let frame = movie_frame(st, by, &params, &opts, units.time_scale)
            .with_context(|| format!("frame {f}"))?;
        frames.push(frame);
    }
    let bx = traj.read(frames_idx[frames_idx.len() - 1] as i64)?.sim_box;
    let view = movie_view(frames.iter().map(|f| (&f.x[..], &f.y[..])), bx.l);

    let range = color_range(by, &frames);
    let (cmap, bar_label) = color_scale(a.color, &units.time_label);
    let size = match &a.size {
        Some(s) => parse_size(s)?,
        None => auto_size(view),
    };
    let size = fit_size(size, format);
    let (x_label, y_label) = match physical.as_ref().and_then(|p| p.sigma.as_ref()) {
        Some(s) => (
            format!("x [σ = {} {}]", fmt_num(s.value), s.unit),
            format!("y [σ = {} {}]", fmt_num(s.value), s.unit),
        ),
        None => ("x [σ]".to_string(), "y [σ]".to_string()),
    };
    let what = by.what();
    let name = dir
        .file_name()
        .and_then(|s| s.to_str())
        .unwrap_or("run")
        .to_string();
    let decimals = time_decimals(&frames.iter().map(|f| f.t).collect::<Vec<_>>());
    let time_of_frame = |f: &MovieFrame| -> String {
        let mut time = format!("{} = {:.decimals$}", units.time_label, f.t);
        if let Some(s) = physical.as_ref().and_then(|p| p.inv_ka.as_ref()) {
            // t·k_a × (1/k_a) is the time in the unit of 1/k_a.
            time.push_str(&format!(" ({} {})", fmt_num(f.t_ka * s.value), s.unit));
        }
        time
    };
    let titles: [&dyn Fn(&MovieFrame) -> String; 4] = [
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
    let render = |k: usize| -> Result<Vec<u8>, colony_plot::PlotError> {
        let f = &frames[k];
        let plot = ScatterPlot::new(title(f))
            .labels(x_label.clone(), y_label.clone())
            .points(f.x.clone(), f.y.clone(), f.c.clone())
            .radius(0.5)
            .color_map(cmap)
            .value_range(range.0, range.1)
            .value_label(bar_label.clone())
            .view(view.0, view.1)
            .size(size.0, size.1);
        Ok(plot.render_rgb()?.0)
    };
    let movie = colony_plot::movie::Frames {
        size,
        fps: a.fps,
        n: frames.len(),
        render: &render,
    };
    colony_plot::movie::write_movie(format, ffmpeg.as_deref(), &out, &movie)?;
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
}
