//! Bad input gives a clear error, never a panic or a NaN in a table.

mod common;

use colony_core::{Simulation, init, run};
use colony_measure::observer::MeasureObserver;
use colony_measure::{
    MeasureError, MeasureOptions, TrajectoryRequest, analyze_and_write, analyze_trajectory,
};
use common::*;
use std::path::Path;

const SHORT: &str = include_str!("configs/short_strip.toml");

fn short_run(out: &Path) {
    let cfg = config(SHORT);
    let p = cfg.params().unwrap();
    let st = init::initial_state(&cfg, &p).unwrap();
    let mut sim = Simulation::new(p, st).unwrap();
    run::run(&cfg, &mut sim, out, 1200, false, 1, &mut run::NoObserver).unwrap();
}

fn with(o: MeasureOptions) -> TrajectoryRequest {
    TrajectoryRequest {
        options: Some(MeasureOptions { plots: false, ..o }),
        ..Default::default()
    }
}

fn err(input: &Path, req: &TrajectoryRequest) -> String {
    match analyze_trajectory(input, req) {
        Ok(_) => panic!("analysis of {} should fail", input.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_inputs_are_named_errors() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    short_run(&run_dir);
    let ok = analyze_trajectory(&run_dir, &with(MeasureOptions::default()));
    assert!(ok.is_ok(), "the short run analyses: {:?}", ok.err());

    // Missing input.
    let e = err(&dir.path().join("nope"), &TrajectoryRequest::default());
    assert!(e.contains("does not exist"), "{e}");
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = err(&empty, &TrajectoryRequest::default());
    assert!(e.contains("trajectory.gsd"), "{e}");

    // Truncated trajectories: cut inside the header, and in the middle of the frames.
    let gsd = run_dir.join("trajectory.gsd");
    let bytes = std::fs::read(&gsd).unwrap();
    for (k, cut) in [100, bytes.len() / 2, bytes.len() - 10]
        .into_iter()
        .enumerate()
    {
        let t = dir.path().join(format!("cut{k}.gsd"));
        std::fs::write(&t, &bytes[..cut]).unwrap();
        let mut req = with(MeasureOptions::default());
        req.config = Some(config(SHORT));
        match analyze_trajectory(&t, &req) {
            Err(e) => assert!(!e.to_string().is_empty()),
            // A file cut after complete frames may still hold them: then it must analyse.
            Ok(a) => assert!(!a.series.is_empty()),
        }
    }

    // Frames without the fields the analysis needs: a plain HOOMD file.
    let plain = dir.path().join("plain.gsd");
    {
        let mut f =
            hoomd_gsd::file_layer::GsdFile::create(&plain, "other", "hoomd", (1, 4)).unwrap();
        f.write_scalars("configuration/step", [0u64]).unwrap();
        f.write_scalars("particles/N", [2u32]).unwrap();
        f.write_arrays("particles/position", [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0]])
            .unwrap();
        f.end_frame().unwrap();
    }
    let mut req = with(MeasureOptions::default());
    req.config = Some(config(SHORT));
    let e = err(&plain, &req);
    assert!(e.contains("holds no colony state"), "{e}");
    // ... and without a config anywhere: the missing state is said first.
    let e = err(&plain, &with(MeasureOptions::default()));
    assert!(e.contains("holds no colony state"), "{e}");

    // Options that do not fit this run: a window longer than it, a window holding a
    // single frame, a profile of another geometry.
    let window = |w| MeasureOptions {
        window: Some(w),
        ..Default::default()
    };
    let radial = MeasureOptions {
        profiles: Some(vec![colony_measure::ProfileKind::Radial]),
        ..Default::default()
    };
    for (options, want) in [
        (window([0.0, 5.0]), "longer than the run"),
        (window([0.009, 0.011]), "too few samples"),
        (radial, "does not apply"),
    ] {
        let e = err(&run_dir, &with(options));
        assert!(e.contains(want), "{e}");
    }

    // A bin width that leaves empty bins inside the tissue.
    let r = analyze_trajectory(
        &run_dir,
        &with(MeasureOptions {
            bin_width: 0.002,
            ..Default::default()
        }),
    );
    assert!(
        matches!(r, Err(MeasureError::EmptyBins(_))),
        "{:?}",
        r.err()
    );

    // Frame range errors.
    let req = TrajectoryRequest {
        from: Some(4),
        to: Some(2),
        ..with(MeasureOptions::default())
    };
    assert!(err(&run_dir, &req).contains("comes after"));
    let req = TrajectoryRequest {
        to: Some(99),
        ..with(MeasureOptions::default())
    };
    assert!(err(&run_dir, &req).contains("out of range"));

    // Written tables never hold NaN even for the smallest analysis.
    let (_, files) = analyze_and_write(
        &run_dir,
        &with(MeasureOptions::default()),
        Some(&dir.path().join("a")),
    )
    .unwrap();
    for f in files
        .iter()
        .filter(|f| f.extension().is_some_and(|x| x == "csv"))
    {
        let t = std::fs::read_to_string(f).unwrap().to_lowercase();
        assert!(!t.contains("nan") && !t.contains(",inf"), "{}", f.display());
    }
}

#[test]
fn in_run_options_are_checked_before_the_run() {
    let mk = |measure: &str| {
        let cfg = config(&format!("{SHORT}\n[measure]\n{measure}\n"));
        let p = cfg.params().unwrap();
        let st = init::initial_state(&cfg, &p).unwrap();
        let sim = Simulation::new(p, st).unwrap();
        MeasureObserver::new(&cfg, &sim, 0, cfg.total_steps().unwrap())
            .err()
            .map(|e| e.to_string())
    };
    assert!(mk("every = 100").is_none());
    assert!(
        mk("window = [0.0, 1.0]")
            .unwrap()
            .contains("longer than the run")
    );
    assert!(mk("every = 1000").unwrap().contains("too few samples"));
    assert!(mk("bin_width = 0.0").unwrap().contains("bin_width"));
    assert!(mk("unknown_key = 1").unwrap().contains("unknown_key"));
    assert!(
        mk("profiles = [\"radial\"]")
            .unwrap()
            .contains("does not apply")
    );
}
