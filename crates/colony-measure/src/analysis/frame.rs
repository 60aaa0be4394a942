//! What one sample gives: the colony edge, events since the last sample, pressures,
//! outward directions and the snapshot of the last frame.

use super::*;

/// The outer edge and holes of a colony's largest cluster; `None` for strips and bulk,
/// whose periodic axis the alpha shape does not follow (they keep the angular-gap rule).
pub(super) fn colony_edge(
    ctx: &Context,
    s: &Sample,
    cl: &shape::Clusters,
) -> Option<crate::edge::ColonyEdge> {
    if ctx.geometry != Geometry::Colony {
        return None;
    }
    let o = &ctx.opts;
    crate::edge::colony_edge(s, cl, o.edge_link(), o.hole_min_area()).ok()
}

/// √2·R_g about `com`: the radius of the disk with the same radius of gyration.
pub(super) fn edge_radius(s: &Sample, com: [f64; 2]) -> f64 {
    let n = s.pos.len().max(1) as f64;
    let rg2 = s
        .pos
        .iter()
        .map(|p| (p[0] - com[0]).powi(2) + (p[1] - com[1]).powi(2))
        .sum::<f64>()
        / n;
    (2.0 * rg2).sqrt()
}

/// Total virial pressure of a periodic box: (tr ΣW + tr ΣK)/(2A), kinetic part about the
/// mean velocity (as the engine's total virial).
pub fn box_pressure(s: &Sample, virial: &[[f64; 4]], area: f64, mass: f64) -> f64 {
    let vm = s.mean_velocity();
    let mut tr = 0.0;
    for (w, v) in virial.iter().zip(&s.vel) {
        let u = [v[0] - vm[0], v[1] - vm[1]];
        tr += w[0] + w[3] + mass * (u[0] * u[0] + u[1] * u[1]);
    }
    tr / (2.0 * area)
}

/// By x, then y (an order independent of storage and hashing).
fn sort_points(v: &mut [[f64; 2]]) {
    v.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
}

/// Divisions and apoptoses between `prev` and `s`: a cell born since `prev` marks one
/// division of its parent (one per distinct parent, so a daughter that divided again
/// counts too); a cell of `prev` that is gone and left no newborn child died.
pub(super) fn events_since(prev: &PrevCells, s: &Sample, dt: f64) -> Option<Events> {
    if s.step <= prev.step {
        return None;
    }
    let bx = s.sim_box;
    let centres = s.cell_centres();
    let mut groups: HashMap<u64, ([f64; 2], [f64; 2], f64)> = HashMap::new();
    for (c, &p) in centres.iter().enumerate() {
        let id = s.cell_id[c];
        if prev.centre.contains_key(&id) || s.birth_step[c] < prev.step {
            continue;
        }
        let g = groups.entry(s.parent[c]).or_insert((p, [0.0, 0.0], 0.0));
        // Average about the first daughter by minimum image (strips are periodic in y).
        let d = bx.min_image([p[0] - g.0[0], p[1] - g.0[1]]);
        g.1[0] += d[0];
        g.1[1] += d[1];
        g.2 += 1.0;
    }
    let present: HashSet<u64> = s.cell_id.iter().copied().collect();
    let mut divisions: Vec<[f64; 2]> = groups
        .values()
        .map(|(r, d, n)| bx.wrap([r[0] + d[0] / n, r[1] + d[1] / n]))
        .collect();
    sort_points(&mut divisions);
    let mut apoptoses: Vec<[f64; 2]> = prev
        .centre
        .iter()
        .filter(|(id, _)| !present.contains(id) && !groups.contains_key(id))
        .map(|(_, p)| *p)
        .collect();
    sort_points(&mut apoptoses);
    Some(Events {
        dt: (s.step - prev.step) as f64 * dt,
        divisions,
        apoptoses,
    })
}

/// The outward direction at a position: radial from the centre of mass (colony), away
/// from the strip centre (strip), +x (bulk).
pub fn outward(geometry: Geometry, p: [f64; 2], com: [f64; 2], centre: f64) -> [f64; 2] {
    match geometry {
        Geometry::Colony => {
            let d = [p[0] - com[0], p[1] - com[1]];
            let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if r > 1e-12 {
                [d[0] / r, d[1] / r]
            } else {
                [1.0, 0.0]
            }
        }
        Geometry::Strip => [if p[0] >= centre { 1.0 } else { -1.0 }, 0.0],
        Geometry::Bulk => [1.0, 0.0],
    }
}

/// Per-particle local pressure: −½ tr of the stress of the disk of radius R about each
/// particle, kinetic part about the disk's mean velocity.
pub fn local_pressure(s: &Sample, virial: &[[f64; 4]], radius: f64, mass: f64) -> Vec<f64> {
    use rayon::prelude::*;
    let grid = crate::grid::Grid::new(&s.pos, s.sim_box, radius);
    let area = std::f64::consts::PI * radius * radius;
    (0..s.pos.len())
        .into_par_iter()
        .map(|i| {
            let mut idx = vec![i];
            grid.for_neighbors(i, |j, _| idx.push(j));
            let n = idx.len() as f64;
            let (mut tw, mut su, mut suu) = (0.0, [0.0; 2], 0.0);
            for &j in &idx {
                let w = virial[j];
                let v = s.vel[j];
                tw += w[0] + w[3];
                su[0] += v[0];
                su[1] += v[1];
                suu += v[0] * v[0] + v[1] * v[1];
            }
            let tk = mass * (suu - (su[0] * su[0] + su[1] * su[1]) / n);
            (tw + tk) / (2.0 * area)
        })
        .collect()
}

pub(super) fn snapshot(
    ctx: &Context,
    s: &Sample,
    sums: &HashMap<u64, (f64, u32)>,
    samples: usize,
) -> Snapshot {
    let o = &ctx.opts;
    let com = s.com();
    let centre = shape::strip_fronts(s, o.front_row).map_or(0.0, |f| f.centre());
    let now = match &s.virial {
        Some(v) => local_pressure(s, v, o.snapshot_radius, ctx.params.mass),
        None => vec![0.0; s.n_particles()],
    };
    // Time average by particle where the window's last block saw it; else this frame.
    let local: Vec<f64> = s
        .particle_id
        .iter()
        .zip(&now)
        .map(|(id, p)| match sums.get(id) {
            Some(&(sum, n)) if n > 0 => sum / n as f64,
            _ => *p,
        })
        .collect();
    let bc = shape::boundary_particles(s, o.boundary_radius, o.boundary_angle);
    let mut pol = Vec::with_capacity(s.n_particles());
    let mut age = Vec::with_capacity(s.n_particles());
    for i in 0..s.n_particles() {
        let c = s.cell_of[i] as usize;
        let th = s.theta[c];
        let e = outward(ctx.geometry, s.pos[i], com, centre);
        pol.push(th.cos() * e[0] + th.sin() * e[1]);
        age.push(ctx.time_of(s.step.saturating_sub(s.birth_step[c])));
    }
    Snapshot {
        step: s.step,
        t: ctx.time_of(s.step),
        pos: s.pos.clone(),
        local_pressure: local,
        averaged_over: samples.max(1),
        polarization: pol,
        age,
        boundary: bc,
        edge: colony_edge(ctx, s, &shape::clusters(s, o.cluster_link)),
    }
}
