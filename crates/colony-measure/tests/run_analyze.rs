//! The profiles measured during a run and those of `analyze` on its trajectory agree;
//! the written tables, `phases.json` and plots are complete and free of NaN.

mod common;

use colony_core::{Simulation, init, run};
use colony_measure::observer::{ANALYSIS_DIR, MeasureObserver};
use colony_measure::{TrajectoryRequest, analyze_and_write};
use common::*;
use std::collections::BTreeMap;
use std::path::Path;

/// Frames, timeseries rows, profile and series samples all every 100 steps, so the run and
/// the trajectory analysis see the same states.
pub const RUN: &str = include_str!("configs/measured_strip.toml");

pub fn run_with_measure(text: &str, out: &Path) {
    let cfg = config(text);
    let p = cfg.params().unwrap();
    let st = init::initial_state(&cfg, &p).unwrap();
    let mut sim = Simulation::new(p, st).unwrap();
    let total = cfg.total_steps().unwrap();
    let mut obs = MeasureObserver::new(&cfg, &sim, 0, total).unwrap();
    run::run(&cfg, &mut sim, out, total, false, 1, &mut obs).unwrap();
    obs.finish(&mut sim, out).unwrap();
}

fn read_csv(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn close(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) => (x - y).abs() <= 1e-8 * (1.0 + x.abs().max(y.abs())),
        _ => a == b,
    }
}

#[test]
fn run_and_trajectory_analysis_agree() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    run_with_measure(RUN, out);
    let inrun = out.join(ANALYSIS_DIR);
    let post = out.join("analysis-post");
    let (an, files) = analyze_and_write(out, &TrajectoryRequest::default(), Some(&post)).unwrap();
    assert!(files.len() > 20);
    // Every profile table is the same, value for value.
    let mut compared = 0;
    for e in std::fs::read_dir(&inrun).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        if !name.ends_with(".csv") || name == "series.csv" {
            continue;
        }
        let (a, b) = (read_csv(&inrun.join(&name)), read_csv(&post.join(&name)));
        assert_eq!(a.len(), b.len(), "{name}: row count");
        assert!(a.len() > 2, "{name}: no rows");
        for (ra, rb) in a.iter().zip(&b) {
            for (x, y) in ra.iter().zip(rb) {
                assert!(close(x, y), "{name}: {ra:?} vs {rb:?}");
            }
        }
        compared += 1;
    }
    assert!(compared >= 25, "compared {compared} tables");
    // The time series agree where both have rows (the trajectory also has step 0).
    let (a, b) = (
        read_csv(&inrun.join("series.csv")),
        read_csv(&post.join("series.csv")),
    );
    let by_step = |t: &[Vec<String>]| -> BTreeMap<String, Vec<String>> {
        t.iter()
            .skip(1)
            .map(|r| (r[0].clone(), r.clone()))
            .collect()
    };
    let (ma, mb) = (by_step(&a), by_step(&b));
    assert_eq!(ma.len(), 30);
    for (step, ra) in &ma {
        let rb = &mb[step];
        for (x, y) in ra.iter().zip(rb) {
            assert!(close(x, y), "series at step {step}: {ra:?} vs {rb:?}");
        }
    }
    // Scalars of phases.json agree.
    let ja: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(inrun.join("phases.json")).unwrap()).unwrap();
    let jb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(post.join("phases.json")).unwrap()).unwrap();
    for path in [
        &["bulk_pressure", "value"][..],
        &["speed", "value", "value"],
        &["traction_balance", "front", "max_deviation", "value"],
        &["tension_T", "value"],
    ] {
        let get =
            |j: &serde_json::Value| path.iter().fold(j.clone(), |v, k| v[*k].clone()).as_f64();
        let (x, y) = (get(&ja).unwrap(), get(&jb).unwrap());
        assert!(
            (x - y).abs() <= 1e-8 * (1.0 + x.abs()),
            "{path:?}: {x} vs {y}"
        );
    }
    assert_eq!(ja["phase"]["phase"], jb["phase"]["phase"]);
    let cost = ja["in_run"]["cost_fraction"].as_f64().unwrap();
    assert!(cost > 0.0 && cost < 1.0);
    // Complete outputs without NaN.
    for d in [&inrun, &post] {
        for f in [
            "phases.json",
            "series.csv",
            "snapshot_pressure.png",
            "snapshot_polarization.png",
            "snapshot_age.png",
            "stress_front.png",
            "stress_lab.png",
            "traction_balance_front.png",
            "velocity_polarization_front.png",
            "density_rates_front.png",
            "n_of_t.png",
            "nb_vs_n.png",
            "front.png",
            "front_traction_balance.csv",
        ] {
            assert!(d.join(f).is_file(), "{} missing", d.join(f).display());
        }
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "csv") {
                for row in read_csv(&p).iter().skip(1) {
                    for v in row {
                        let l = v.to_lowercase();
                        assert!(
                            !l.contains("nan") && !l.contains("inf"),
                            "{}: {row:?}",
                            p.display()
                        );
                    }
                }
            }
        }
    }
    assert_eq!(an.series.len(), 31);
}

/// A colony writes its outer edge, holes and the all-contour count beside each other.
#[test]
fn a_colony_run_writes_its_edge() {
    let text = include_str!("configs/measured_colony.toml");
    let dir = tempfile::tempdir().unwrap();
    run_with_measure(text, dir.path());
    let a = dir.path().join(ANALYSIS_DIR);
    assert!(a.join("edge.png").is_file());
    let rows = read_csv(&a.join("series.csv"));
    let col = |name: &str| rows[0].iter().position(|c| c == name).unwrap();
    let (nb, all, holes) = (
        col("boundary_cells"),
        col("boundary_cells_all"),
        col("holes"),
    );
    // The old columns first, as before: readers by position keep working.
    let old = "step,t,cells,boundary_cells,x0_left,x0_right,half_width,r0,com_x,com_y,clusters,largest_cluster_fraction,divisions,apoptoses";
    assert_eq!(rows[0][..14].join(","), old);
    for r in &rows[1..] {
        let (b, ba): (usize, usize) = (r[nb].parse().unwrap(), r[all].parse().unwrap());
        assert!(b > 0 && b <= ba + 2, "outer edge {b}, all contours {ba}");
        assert!(r[holes].parse::<usize>().is_ok());
    }
    let ph: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("phases.json")).unwrap()).unwrap();
    for k in [
        "boundary_cells",
        "boundary_cells_all",
        "r0",
        "edge_roughness",
        "holes",
        "hole_area",
    ] {
        assert!(!ph["final"][k].is_null(), "final.{k} missing");
    }
    assert_eq!(ph["edge"]["measured"], true);
}
