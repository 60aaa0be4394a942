//! The run directory of every group of every figure at every scale it has, and the points
//! planned in it, against a committed list: runs already on disk (hours of simulation) are
//! found by these names (`KIND-HASH` of the base config and analyses), so a change to a
//! figure's definition that renames a directory or a point must be deliberate.
//!
//! After such a deliberate change: `COLONY_PAPER_BLESS=1 cargo test -p colony-paper --test
//! group_dirs` rewrites tests/data/group_dirs.txt; review its diff.

use colony_paper::Scale;
use colony_paper::figure::run_dir_name;
use std::fmt::Write;

fn listing() -> String {
    let mut s = String::new();
    for f in colony_paper::figs::all() {
        if !f.implemented() {
            writeln!(s, "{} not implemented", f.id).unwrap();
            continue;
        }
        for sc in Scale::ALL {
            if !f.has_scale(sc) {
                writeln!(s, "{} {}: no such scale", f.id, sc.name()).unwrap();
                continue;
            }
            for g in f.groups(sc) {
                writeln!(
                    s,
                    "{} {} {} {} est={:e}",
                    f.id,
                    sc.name(),
                    g.name,
                    run_dir_name(&g),
                    g.est_particle_steps
                )
                .unwrap();
                for p in &g.points {
                    let set: Vec<String> = p.set.iter().map(|(k, v)| format!("{k}={v}")).collect();
                    writeln!(s, "    {} {}", p.name, set.join(" ")).unwrap();
                }
            }
        }
    }
    s
}

#[test]
fn every_group_keeps_its_run_directory_and_points() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/group_dirs.txt");
    let now = listing();
    if std::env::var_os("COLONY_PAPER_BLESS").is_some() {
        std::fs::write(&path, &now).unwrap();
        return;
    }
    let golden = std::fs::read_to_string(&path).unwrap();
    if now != golden {
        let first = now
            .lines()
            .zip(golden.lines())
            .find(|(a, b)| a != b)
            .map(|(a, b)| format!("now:    {a}\ngolden: {b}"))
            .unwrap_or_else(|| "one listing is a prefix of the other".into());
        panic!("run directories or points changed; first difference:\n{first}");
    }
}
