//! `colony movie`: one movie frame per trajectory frame, GIF without ffmpeg, MP4 through
//! ffmpeg when it is on the PATH (a stand-in ffmpeg checks what is piped to it).

use colony_core::gsd_io::Trajectory;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::all_text_ok;

fn colony() -> &'static str {
    env!("CARGO_BIN_EXE_colony")
}

fn run_with_path(args: &[&str], path: Option<&Path>) -> Output {
    let mut c = Command::new(colony());
    c.args(args);
    if let Some(p) = path {
        c.env("PATH", p);
    }
    c.output().expect("colony runs")
}

fn ok(args: &[&str], path: Option<&Path>) -> String {
    all_text_ok(&run_with_path(args, path), args)
}

/// A short strip: 1500 steps, a frame every 100 (16 frames), about 90 cells.
fn short_run(dir: &Path) -> PathBuf {
    let cfg = dir.join("strip.toml");
    std::fs::write(
        &cfg,
        "[run]\nsteps = 1500\ndt = 1e-3\nseed = 3\n[model]\nunits = \"reduced\"\nG = 16.4\nepsilon = 2.0\n\
         [geometry]\nkind = \"strip\"\nLy = 15.0\n[init]\nkind = \"band\"\nwidth = 10.0\ndensity = 0.5\n\
         [output]\ntrajectory_every = 100\ntimeseries_every = 100\n",
    )
    .unwrap();
    let out = dir.join("run");
    ok(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ],
        None,
    );
    out
}

fn traj_frames(run: &Path) -> usize {
    Trajectory::open(&run.join("trajectory.gsd"))
        .unwrap()
        .n_frames() as usize
}

/// Decodes a GIF: (width, height, frames composited to RGBA).
fn read_gif(path: &Path) -> (u16, u16, Vec<Vec<u8>>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts
        .read_info(std::fs::File::open(path).unwrap())
        .expect("a GIF");
    let (w, h) = (d.width(), d.height());
    let mut canvas = vec![0u8; w as usize * h as usize * 4];
    let mut frames = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        // Frames after the first hold only the rectangle that changed (kept on screen).
        for row in 0..f.height as usize {
            for col in 0..f.width as usize {
                let src = (row * f.width as usize + col) * 4;
                let dst = ((row + f.top as usize) * w as usize + col + f.left as usize) * 4;
                canvas[dst..dst + 4].copy_from_slice(&f.buffer[src..src + 4]);
            }
        }
        frames.push(canvas.clone());
    }
    (w, h, frames)
}

/// Pixels that are clearly coloured (not white, grey or black: the particles and the bar).
fn coloured(rgba: &[u8]) -> usize {
    rgba.chunks_exact(4)
        .filter(|p| {
            let (mx, mn) = (p[0].max(p[1]).max(p[2]), p[0].min(p[1]).min(p[2]));
            mx - mn > 60
        })
        .count()
}

#[test]
fn gif_has_one_frame_per_trajectory_frame_and_shows_growth() {
    let tmp = tempfile::tempdir().unwrap();
    let run = short_run(tmp.path());
    let n = traj_frames(&run);
    assert_eq!(n, 16);
    // No ffmpeg on this PATH: the default is DIR/movie.gif.
    let empty = tmp.path().join("no-ffmpeg");
    std::fs::create_dir(&empty).unwrap();
    let out = ok(&["movie", run.to_str().unwrap()], Some(&empty));
    assert!(out.contains(&format!("{n} frames")), "{out}");
    let (w, h, frames) = read_gif(&run.join("movie.gif"));
    assert_eq!(frames.len(), n);
    assert_eq!(w, 900);
    assert!((360..=1000).contains(&h), "height {h}");
    // The strip grows (80 to about 90 cells): more coloured pixels at the end (same view).
    let (first, last) = (coloured(&frames[0]), coloured(&frames[n - 1]));
    assert!(last > first, "coloured pixels {first} -> {last}");
    // Every frame differs from the one before (the time label at least changes).
    assert!(frames.windows(2).all(|p| p[0] != p[1]));

    for (color, file) in [("pressure", "p.gif"), ("polarity", "q.gif")] {
        let path = tmp.path().join(file);
        let out = ok(
            &[
                "movie",
                run.to_str().unwrap(),
                "--color",
                color,
                "--out",
                path.to_str().unwrap(),
                "--physical",
                "inv_ka=120h,sigma=20um",
                "--size",
                "640x480",
                "--stride",
                "3",
            ],
            None,
        );
        assert!(out.contains(&color.to_string()), "{out}");
        let (w, h, frames) = read_gif(&path);
        assert_eq!((w, h), (640, 480));
        assert_eq!(frames.len(), n.div_ceil(3), "{out}");
        assert!(coloured(&frames[0]) > 1000);
    }
}

#[test]
fn mp4_goes_through_ffmpeg_on_the_path_and_is_refused_without_it() {
    let tmp = tempfile::tempdir().unwrap();
    let run = short_run(tmp.path());
    let n = traj_frames(&run);
    // A stand-in ffmpeg: records its arguments and copies the piped frames into the
    // output file (its last argument).
    let bin = tmp.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fake = bin.join("ffmpeg");
    std::fs::write(
        &fake,
        "#!/bin/sh\nfor a in \"$@\"; do last=\"$a\"; done\necho \"$@\" > \"${0%/*}/args\"\n/bin/cat > \"$last\"\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();

    let out = ok(
        &["movie", run.to_str().unwrap(), "--size", "641x481"],
        Some(&bin),
    );
    let mp4 = run.join("movie.mp4");
    assert!(out.contains("movie.mp4"), "{out}");
    let args = std::fs::read_to_string(bin.join("args")).unwrap();
    // Even sides for yuv420p: 641x481 is drawn at 640x480.
    assert!(
        args.contains("-s 640x480") && args.contains("rgb24"),
        "{args}"
    );
    assert_eq!(
        std::fs::metadata(&mp4).unwrap().len() as usize,
        n * 640 * 480 * 3,
        "one raw frame per trajectory frame"
    );
    assert!(!run.join("movie.gif").exists());

    // Without ffmpeg an .mp4 is refused, naming the way out.
    let empty = tmp.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = run_with_path(
        &["movie", run.to_str().unwrap(), "--out", "x.mp4"],
        Some(&empty),
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("ffmpeg") && err.contains(".gif"), "{err}");

    // A failing ffmpeg is reported with what it said, and leaves no file behind.
    std::fs::write(
        &fake,
        "#!/bin/sh\n/bin/cat > /dev/null\necho 'no encoder' >&2\nexit 1\n",
    )
    .unwrap();
    let bad = tmp.path().join("bad.mp4");
    let o = run_with_path(
        &[
            "movie",
            run.to_str().unwrap(),
            "--out",
            bad.to_str().unwrap(),
        ],
        Some(&bin),
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("no encoder"));
    assert!(!bad.exists());
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());

    // A real ffmpeg, where there is one: an MP4 with one frame per trajectory frame.
    let real = std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("ffprobe"))
            .find(|f| f.is_file())
    });
    if let Some(ffprobe) = real {
        let path = tmp.path().join("real.mp4");
        ok(
            &[
                "movie",
                run.to_str().unwrap(),
                "--out",
                path.to_str().unwrap(),
            ],
            None,
        );
        let o = Command::new(ffprobe)
            .args([
                "-v",
                "error",
                "-count_frames",
                "-select_streams",
                "v:0",
                "-show_entries",
                "stream=nb_read_frames",
                "-of",
                "csv=p=0",
            ])
            .arg(&path)
            .output()
            .unwrap();
        let frames: usize = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
        assert_eq!(frames, n);
    } else {
        eprintln!("no ffmpeg/ffprobe on the PATH: the real MP4 encoding is not tested here");
    }
}

#[test]
fn bad_arguments_name_the_option() {
    let tmp = tempfile::tempdir().unwrap();
    let run = short_run(tmp.path());
    let r = run.to_str().unwrap();
    for (args, want) in [
        (vec!["movie", r, "--out", "m.avi"], ".mp4 or .gif"),
        (vec!["movie", r, "--fps", "0"], "--fps"),
        (vec!["movie", r, "--size", "10x10"], "--size"),
        (vec!["movie", r, "--physical", "inv_ka=3parsec"], "inv_ka"),
        (vec!["movie", r, "--stride", "0"], "--stride"),
        (vec!["movie", "/nonexistent/run"], "does not exist"),
    ] {
        let o = run_with_path(&args, None);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}
