//! The bad-input corpus: every case of tests/corpus/*.toml runs `colony` in a fresh
//! directory and checks the exit code and the first line of stderr. None may panic
//! (exit 101) or hang. `COLONY_CORPUS_BIN=path` runs the corpus against another build
//! and prints each case's verdict (clear / panic / silently accepted / misleading)
//! instead of failing, to compare builds.

use hoomd_gsd::file_layer::{GsdFile, Type};
use serde::Deserialize;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

mod common;
use common::{g_sweep, small_disk, spawn_in, stdout_ok, write};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Corpus {
    case: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    name: String,
    args: Vec<String>,
    /// Files written before the run, name -> text.
    #[serde(default)]
    files: std::collections::BTreeMap<String, String>,
    /// Copy the fixture run into ./run first.
    #[serde(default)]
    run: bool,
    /// Copy the fixture sweep (two finished points, `G=10` and `G=12`) into ./sw first.
    #[serde(default)]
    sweep: bool,
    /// File operations after that (see `prep`).
    #[serde(default)]
    prep: Vec<String>,
    /// Expected exit code.
    code: i32,
    /// Expected substring of the first line of stderr.
    first: String,
    /// What the build before issue 15 gave when not a plain clear error (for the record).
    #[serde(default)]
    before: Option<String>,
}

fn bin() -> PathBuf {
    std::env::var_os("COLONY_CORPUS_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_colony")))
}

fn fixture_cfg(steps: u64) -> String {
    small_disk(steps, 150, 250, Some(50))
}

/// An empty directory `colony-corpus-{what}-PID` in the temp dir, which `make` fills;
/// what `make` returns.
fn fresh(what: &str, make: impl FnOnce(&Path) -> PathBuf) -> PathBuf {
    let d = std::env::temp_dir().join(format!("colony-corpus-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    make(&d)
}

/// One small run shared by the cases (copied per case, so none sees another's changes).
fn fixture() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        fresh("fixture", |d| {
            write(d, "f.toml", &fixture_cfg(1500));
            stdout_ok(&["run", "f.toml", "--out", "run", "--threads", "1"], d);
            d.join("run")
        })
    })
}

/// A small sweep of two finished points over model.G, each with its in-run analysis
/// (copied per case like the run).
fn fixture_sweep() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| fresh("sweep", |d| g_sweep(d, &fixture_cfg(300))))
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// A HOOMD-schema file as another program writes it: positions (and optionally bodies
/// and a step) for `n` particles in a 20x20 box, `frames` frames.
fn foreign(path: &Path, n: usize, body: Option<Vec<i32>>, step: bool, frames: usize) {
    let mut f = GsdFile::create(path, "other", "hoomd", (1, 4)).unwrap();
    for fr in 0..frames {
        if step {
            f.write_scalars("configuration/step", [100 * fr as u64])
                .unwrap();
        }
        if fr == 0 {
            f.write_scalars("configuration/box", [20.0f32, 20.0, 1.0, 0.0, 0.0, 0.0])
                .unwrap();
            f.write_scalars("particles/N", [n as u32]).unwrap();
            if let Some(b) = &body {
                f.write_scalars("particles/body", b.iter().copied())
                    .unwrap();
            }
        }
        let pos = (0..n).map(|i| {
            let (c, k) = ((i / 2) as f32, (i % 2) as f32);
            [
                (c % 6.0) * 2.5 - 6.0 + k,
                (c / 6.0).floor() * 2.5 - 6.0,
                0.0f32,
            ]
        });
        f.write_arrays("particles/position", pos).unwrap();
        f.end_frame().unwrap();
    }
    f.sync_all().unwrap();
}

/// `OP:ARGS` applied in the case directory.
fn prep(dir: &Path, op: &str) {
    let parts: Vec<&str> = op.split(':').collect();
    let path = |s: &str| dir.join(s);
    let set_len = |p: &Path, n: u64| {
        std::fs::OpenOptions::new()
            .write(true)
            .open(p)
            .unwrap()
            .set_len(n)
            .unwrap()
    };
    let len = |p: &Path| std::fs::metadata(p).unwrap().len();
    match parts.as_slice() {
        // Drop the last N bytes.
        ["cut", p, n] => {
            let p = path(p);
            set_len(&p, len(&p).saturating_sub(n.parse().unwrap()));
        }
        // Keep the first N bytes.
        ["keep", p, n] => set_len(&path(p), n.parse().unwrap()),
        // Overwrite LEN bytes at OFF (negative: from the end) with BYTE.
        ["poke", p, off, l, byte] => {
            use std::io::{Seek, SeekFrom};
            let p = path(p);
            let mut f = std::fs::OpenOptions::new().write(true).open(&p).unwrap();
            let off: i64 = off.parse().unwrap();
            let at = if off < 0 { len(&p) as i64 + off } else { off };
            f.seek(SeekFrom::Start(at as u64)).unwrap();
            let b: u8 = u8::from_str_radix(byte, 16).unwrap();
            f.write_all(&vec![b; l.parse().unwrap()]).unwrap();
        }
        ["rm", p] => {
            let p = path(p);
            if p.is_dir() {
                std::fs::remove_dir_all(p).unwrap()
            } else {
                std::fs::remove_file(p).unwrap()
            }
        }
        ["mkdir", p] => std::fs::create_dir_all(path(p)).unwrap(),
        ["copy", a, b] => {
            std::fs::copy(path(a), path(b)).unwrap();
        }
        ["foreign", p, kind] => {
            let p = path(p);
            match *kind {
                "pairs" => foreign(&p, 24, None, false, 1),
                "pairs-step" => foreign(&p, 24, None, true, 3),
                "body" => foreign(&p, 24, Some((0..24).map(|i| i / 2).collect()), false, 1),
                "odd" => foreign(&p, 23, None, false, 1),
                "body-three" => foreign(&p, 24, Some((0..24).map(|i| i / 3).collect()), false, 1),
                "body-free" => foreign(&p, 24, Some(vec![-1; 24]), false, 1),
                "empty" => foreign(&p, 0, None, false, 0),
                other => panic!("unknown foreign kind {other}"),
            }
        }
        // A colony frame rewritten with one chunk changed (to damage a state).
        ["state", p, what] => rewrite_state(&path(p), what),
        _ => panic!("unknown prep op `{op}`"),
    }
}

/// Copies chunk `name` of `frame` unchanged (one column).
fn copy_scalars<T: Type>(src: &GsdFile, out: &mut GsdFile, frame: u64, name: &str) {
    out.write_scalars(name, src.iter_scalars::<T>(frame, name).unwrap())
        .unwrap();
}

/// Copies chunk `name` of `frame` unchanged (`M` columns).
fn copy_arrays<T: Type, const M: usize>(src: &GsdFile, out: &mut GsdFile, frame: u64, name: &str) {
    out.write_arrays(name, src.iter_arrays::<T, M>(frame, name).unwrap())
        .unwrap();
}

/// Copies the last frame of a colony trajectory into a one-frame file with `what`
/// damaged: nan (a NaN position), counters (zeroed id counters), dupcell (a cell id
/// twice), dupparticle (a particle id twice).
fn rewrite_state(path: &Path, what: &str) {
    use hoomd_gsd::file_layer::Mode;
    let src = GsdFile::open(path, Mode::Read).unwrap();
    let last = src.n_frames() - 1;
    let names: Vec<String> = src.name_id().keys().cloned().collect();
    let tmp = path.with_extension("new");
    let mut out = GsdFile::create(&tmp, "colony", "hoomd", (1, 4)).unwrap();
    let frame = |name: &str| if name == "colony/config" { 0 } else { last };
    for name in names {
        let Some(e) = src.find_chunk(frame(&name), &name) else {
            continue;
        };
        use hoomd_gsd::file_layer::DataType as T;
        match (e.data_type(), e.columns()) {
            (Some(T::String), _) => {
                let s = src.read_string(0, &name).unwrap();
                out.write_string(&name, &s).unwrap();
            }
            (Some(T::F64), 2) => {
                let mut v: Vec<[f64; 2]> = src.iter_arrays(last, &name).unwrap().collect();
                if what == "nan" && name == "log/particles/position_f64" {
                    v[3][0] = f64::NAN;
                }
                out.write_arrays(&name, v).unwrap();
            }
            (Some(T::F64), 1) => copy_scalars::<f64>(&src, &mut out, last, &name),
            (Some(T::F32), 3) => copy_arrays::<f32, 3>(&src, &mut out, last, &name),
            (Some(T::F32), 1) => copy_scalars::<f32>(&src, &mut out, last, &name),
            (Some(T::U64), 1) => {
                let mut v: Vec<u64> = src.iter_scalars(last, &name).unwrap().collect();
                match (what, name.as_str()) {
                    ("counters", "log/colony/counters") => {
                        v[0] = 0;
                        v[1] = 0;
                    }
                    ("dupcell", "log/cells/id") => v[1] = v[0],
                    ("dupparticle", "log/particles/id") => v[2] = v[0],
                    _ => {}
                }
                out.write_scalars(&name, v).unwrap();
            }
            (Some(T::U32), 1) => copy_scalars::<u32>(&src, &mut out, last, &name),
            (Some(T::U8), 1) => copy_scalars::<u8>(&src, &mut out, last, &name),
            (Some(T::I8), 2) => copy_arrays::<i8, 2>(&src, &mut out, last, &name),
            other => panic!("{name}: unexpected chunk type {other:?}"),
        }
    }
    out.end_frame().unwrap();
    out.sync_all().unwrap();
    drop(out);
    std::fs::rename(tmp, path).unwrap();
}

fn cases() -> Vec<(String, Case)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut all = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let c: Corpus = toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let group = f.file_stem().unwrap().to_string_lossy().into_owned();
        all.extend(c.case.into_iter().map(|c| (group.clone(), c)));
    }
    all
}

/// Runs with a deadline, so a case that should fail fast cannot hang the suite.
fn run_case(dir: &Path, args: &[String]) -> (i32, String) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut child = spawn_in(&bin(), &args, dir, Stdio::piped());
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let t0 = Instant::now();
    let code = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st.code().unwrap_or(-1);
        }
        if t0.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            break -2;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    (code, reader.join().unwrap())
}

#[test]
fn bad_input_corpus() {
    let compare = std::env::var_os("COLONY_CORPUS_BIN").is_some();
    let all = cases();
    assert!(all.len() >= 300, "the corpus holds {} cases", all.len());
    let mut names = std::collections::HashSet::new();
    let mut failures = Vec::new();
    let mut verdicts: std::collections::BTreeMap<&str, usize> = Default::default();
    let t0 = Instant::now();
    for (group, c) in &all {
        assert!(
            names.insert(c.name.clone()),
            "duplicate case name {}",
            c.name
        );
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        if c.run {
            copy_dir(fixture(), &dir.join("run"));
        }
        if c.sweep {
            copy_dir(fixture_sweep(), &dir.join("sw"));
        }
        for (name, text) in &c.files {
            let p = dir.join(name);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent).unwrap();
            }
            std::fs::write(p, text).unwrap();
        }
        for op in &c.prep {
            prep(dir, op);
        }
        let (code, err) = run_case(dir, &c.args);
        let first = err.lines().next().unwrap_or("");
        let verdict = if code == 101 || err.contains("panicked") {
            "panic"
        } else if code == -2 {
            "hang"
        } else if code == 0 && c.code != 0 {
            "silently accepted"
        } else if c.code == 0 && code != 0 {
            // Refuses what should work (e.g. a file whose earlier frames are intact).
            "misleading"
        } else if c.code == 0 && !c.first.is_empty() && !first.contains(&c.first) {
            // Expected a warning on a run that goes on.
            "silently accepted"
        } else if code == c.code && first.contains(&c.first) {
            "clear"
        } else if compare {
            c.before.as_deref().unwrap_or("clear")
        } else {
            "misleading"
        };
        *verdicts.entry(verdict).or_default() += 1;
        if compare {
            println!("{group}/{}: {verdict}: {first}", c.name);
        } else if verdict != "clear" {
            failures.push(format!(
                "{group}/{}: {verdict}: `colony {}` exit {code} (expected {}), first line `{first}` (expected `{}`)\n{err}",
                c.name,
                c.args.join(" "),
                c.code,
                c.first
            ));
        }
    }
    println!(
        "{} cases in {:.1} s: {verdicts:?}",
        all.len(),
        t0.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(fixture().parent().unwrap());
    let _ = std::fs::remove_dir_all(fixture_sweep().parent().unwrap());
    assert!(
        failures.is_empty(),
        "{} case(s) failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
