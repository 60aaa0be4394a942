//! Writes theory profiles (CSV) and a theory-vs-"measurement" comparison figure into the
//! directory given as first argument, to show how the CLI is meant to call this crate.
//!
//! `cargo run -p colony-theory --example theory_demo -- /tmp/theory`

use colony_theory::{
    BulkParams, ComparisonCurve, ComparisonFigure, DEFAULT_DX, MeasuredProfile, Motility,
    PiecewiseStrip, RadialColony, StripFront, front_grid, profile_table,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    std::fs::create_dir_all(&dir)?;
    let grid = front_grid(15.0, 151)?;
    let mut fig = Vec::new();
    for (i, p_h) in [-0.15, 0.05, 0.3].into_iter().enumerate() {
        let bulk = BulkParams::new(p_h, 1.1, 0.2, 1.0)?;
        let strip = PiecewiseStrip::from_dk_dx(bulk, 0.03, DEFAULT_DX, 60.0)?;
        let table = profile_table(&strip, &grid)?;
        table.write_csv(std::fs::File::create(dir.join(format!("strip_{i}.csv")))?)?;
        fig.push((format!("P_H = {p_h}"), table, strip.front_speed()));
    }
    let fake: Vec<Vec<f64>> = fig
        .iter()
        .map(|(_, t, _)| t.p_x.iter().map(|p| p * 1.05).collect())
        .collect();
    let err = vec![0.01; grid.len()];
    let mut f = ComparisonFigure::new("non-motile strips (piecewise, Δx = 0.7σ)");
    for (k, (label, t, v)) in fig.iter().enumerate() {
        f = f.curve(ComparisonCurve {
            label,
            theory: t,
            measured: Some(MeasuredProfile {
                x_minus_x0: &grid,
                p_x: &fake[k],
                p_x_err: Some(&err),
                v: Some(&t.v),
                v_err: None,
            }),
            speed_theory: *v,
            speed_measured: Some((v * 1.03, 0.002)),
        });
    }
    f.save_png(dir.join("strip_compare.png"))?;

    let bulk = BulkParams::new(-0.15, 1.1, 0.2, 1.0)?;
    let m = Motility::new(0.3, 1.0)?;
    let front = StripFront::motile(bulk, 0.03, m)?;
    let t = profile_table(&front, &grid)?;
    ComparisonFigure::new("motile front")
        .curve(ComparisonCurve {
            label: "T = 0.3",
            theory: &t,
            measured: None,
            speed_theory: front.front_speed(),
            speed_measured: None,
        })
        .save_png(dir.join("motile.png"))?;
    let disk = RadialColony::new(bulk, 0.03, 20.0, Some(m))?.solve(201)?;
    disk.write_csv(std::fs::File::create(dir.join("radial.csv"))?)?;
    Ok(())
}
