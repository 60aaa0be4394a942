//! Several bulk points as one measurement, the steps `colony bulk` and Python share: every
//! point checked before any runs (a bad value fails in seconds), the runs counted, and the
//! results written (one directory for a single point, one per point plus a summary else).

use std::path::{Path, PathBuf};

use colony_core::Config;

use crate::options::fixed_area_config;
use crate::report::{Invocation, write_point, write_summary};
use crate::{BulkError, BulkOptions, PointResult, PointSpec, Result};

/// A point that cannot be measured: its label and why.
#[derive(Debug, thiserror::Error)]
#[error("point {label}: {error}")]
pub struct InvalidPoint {
    pub label: String,
    pub error: BulkError,
}

/// Checks every point of `specs` on `base` against the options and the engine's rules.
pub fn check_points(
    base: &Config,
    specs: &[PointSpec],
    o: &BulkOptions,
) -> std::result::Result<(), InvalidPoint> {
    for s in specs {
        let c = s.apply(base);
        let bad = |error| InvalidPoint {
            label: s.label(base),
            error,
        };
        o.validate(&c).map_err(bad)?;
        fixed_area_config(&c, o)
            .params()
            .map_err(|e| bad(BulkError::Core(e)))?;
    }
    Ok(())
}

/// Runs of one point: the fixed-area run and, unless `p_h_only`, one barostat run per
/// imposed pressure.
pub fn runs_per_point(o: &BulkOptions) -> usize {
    let growth = if o.p_h_only {
        0
    } else {
        o.pressures.as_ref().unwrap_or(&o.offsets).len()
    };
    1 + growth
}

/// What [`write_all`] wrote: each point's directory with its notes, and the summary's notes
/// (several points only).
#[derive(Debug, Default)]
pub struct Written {
    pub points: Vec<(PathBuf, Vec<String>)>,
    pub summary_notes: Vec<String>,
}

/// Writes each point (into `out` itself for a single point, else `out/LABEL`) and, for
/// several points, the summary table and plots into `out`.
pub fn write_all(
    out: &Path,
    points: &[PointResult],
    o: &BulkOptions,
    inv: &Invocation,
) -> Result<Written> {
    let single = points.len() == 1;
    let mut w = Written::default();
    for p in points {
        let dir = if single {
            out.to_path_buf()
        } else {
            out.join(&p.label)
        };
        let (_, notes) = write_point(&dir, p, o, inv)?;
        w.points.push((dir, notes));
    }
    if !single {
        w.summary_notes = write_summary(out, points, o, inv)?.1;
    }
    Ok(w)
}

/// The command line without this machine's paths: the program as `colony`, absolute paths
/// relative to `cwd` when inside it, else their file name (`--flag=/abs/path` too).
pub fn portable_command(args: impl Iterator<Item = String>, cwd: Option<&Path>) -> String {
    let portable = |a: &str| -> String {
        let (flag, value) = match a.split_once('=') {
            Some((f, v)) if f.starts_with("--") => (format!("{f}="), v),
            _ => (String::new(), a),
        };
        let p = Path::new(value);
        if !p.is_absolute() {
            return a.to_string();
        }
        let rel = cwd
            .and_then(|c| p.strip_prefix(c).ok())
            .filter(|r| !r.as_os_str().is_empty())
            .or_else(|| p.file_name().map(Path::new))
            .map_or_else(|| value.to_string(), |r| r.display().to_string());
        format!("{flag}{rel}")
    };
    let mut out: Vec<String> = Vec::new();
    for (i, a) in args.enumerate() {
        out.push(if i == 0 {
            "colony".into()
        } else {
            portable(&a)
        });
    }
    out.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn command_line_carries_no_machine_paths() {
        let cwd = Path::new("/home/u/work");
        let args = [
            "/opt/x/target/release/colony",
            "bulk",
            "/home/u/work/configs/bulk.toml",
            "--out",
            "/tmp/bk/eps2",
            "--G=16.4,22",
            "--out=/home/u/work/b",
            "rel/path",
        ]
        .map(String::from);
        assert_eq!(
            portable_command(args.into_iter(), Some(cwd)),
            "colony bulk configs/bulk.toml --out eps2 --G=16.4,22 --out=b rel/path"
        );
        let one = ["colony", "/"].map(String::from);
        assert_eq!(portable_command(one.into_iter(), None), "colony /");
    }

    #[test]
    fn runs_are_counted_per_point() {
        let mut o = BulkOptions {
            offsets: vec![-1.0, 0.0, 1.0],
            pressures: None,
            p_h_only: false,
            ..BulkOptions::default()
        };
        assert_eq!(runs_per_point(&o), 4);
        o.pressures = Some(vec![2.0]);
        assert_eq!(runs_per_point(&o), 2);
        o.p_h_only = true;
        assert_eq!(runs_per_point(&o), 1);
    }

    #[test]
    fn a_bad_point_is_named_before_any_runs() {
        let base = Config::default();
        let o = BulkOptions::default();
        let good = PointSpec::grid(&[16.4], &[], &[]);
        check_points(&base, &good, &o).unwrap();
        let bad = PointSpec::grid(&[16.4, -3.0], &[], &[]);
        let e = check_points(&base, &bad, &o).unwrap_err();
        assert_eq!(e.label, bad[1].label(&base));
        assert!(
            e.to_string().starts_with(&format!("point {}: ", e.label)),
            "{e}"
        );
    }
}
