//! `Engine`: a simulation for Python, its config and the ops attached to it.

use crate::convert::{arr2, force_dict, rows2, scalar, state_dict, vec1};
use crate::errors::{ConfigError, readable, to_py};
use crate::threads::{interruptible, pool};
use crate::{ops, views};
use colony_core::error::ColonyError;
use colony_core::gsd_io::Trajectory;
use colony_core::state::{Cells, Particles};
use colony_core::{Config, Simulation};
use numpy::{PyArray1, PyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::ThreadPool;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;

/// A simulation: its config (for run lengths and outputs) and the engine.
#[pyclass(module = "colony._colony")]
pub(crate) struct Engine {
    pub(crate) cfg: Config,
    pub(crate) sim: Simulation,
    /// Bumped whenever the state may have changed (steps, edits): views check it.
    pub(crate) generation: u64,
    /// The guard of the zero-copy views of the current storage.
    pub(crate) views: views::Views,
    /// Attached writers and measurements, in attachment order.
    pub(crate) ops: Vec<ops::Op>,
    pub(crate) next_op: u64,
    /// The worker threads that run its steps.
    pub(crate) pool: Arc<ThreadPool>,
    /// The run directory and generation of a `run_dir` stopped from Python.
    pub(crate) stopped_at: Option<(PathBuf, u64)>,
}

impl Drop for Engine {
    fn drop(&mut self) {
        // Live zero-copy views keep the storage they borrow.
        Python::attach(|py| self.views.release(py, &mut self.sim));
    }
}

/// `cfg` with its `[measure]` table replaced by `measure` (TOML text of the table's
/// keys), checked as a whole config.
pub(crate) fn with_measure(cfg: &Config, measure: &str) -> Result<Config, ColonyError> {
    let mut doc: toml::Table = toml::from_str(&cfg.to_toml_string())
        .map_err(|e| ColonyError::Config(format!("the config: {e}")))?;
    let m: toml::Table =
        toml::from_str(measure).map_err(|e| ColonyError::Config(format!("measure: {e}")))?;
    doc.insert("measure".into(), toml::Value::Table(m));
    let text = toml::to_string(&doc).map_err(|e| ColonyError::Config(e.to_string()))?;
    Config::from_toml_str(&text)
}

/// The engine of a state, as `colony run` builds it (from a config or a restart frame).
pub(crate) fn new_sim(
    p: colony_core::Params,
    st: colony_core::State,
    cfg: &Config,
) -> Result<Simulation, ColonyError> {
    let mut sim = Simulation::with_kind(p, st, cfg.run.backend)?;
    // The CLI's kernel choice (every kernel gives the same bits).
    sim.set_isa(colony_runner::bench::isa_from_env().0);
    Ok(sim)
}

impl Engine {
    fn take_id(&mut self) -> u64 {
        self.next_op += 1;
        self.next_op
    }

    /// Attaches the op `make` builds from its id and `trigger`; returns the id.
    fn attach(
        &mut self,
        trigger: (String, u64, u64),
        make: impl FnOnce(u64, ops::Trigger) -> Result<ops::Op, ColonyError>,
    ) -> PyResult<u64> {
        let t = ops::Trigger::new(&trigger.0, trigger.1, trigger.2).map_err(to_py)?;
        let id = self.take_id();
        self.ops.push(make(id, t).map_err(to_py)?);
        Ok(id)
    }

    fn new(
        cfg: Config,
        state: Option<colony_core::State>,
        pool: Arc<ThreadPool>,
    ) -> Result<Self, ColonyError> {
        let p = cfg.params()?;
        cfg.total_steps()?;
        let st = match state {
            Some(s) => {
                cfg.check_state_box(&s)?;
                s
            }
            None => colony_core::init::initial_state(&cfg, &p)?,
        };
        let sim = new_sim(p, st, &cfg)?;
        Ok(Engine {
            cfg,
            sim,
            generation: 0,
            views: views::Views::default(),
            ops: Vec::new(),
            next_op: 0,
            pool,
            stopped_at: None,
        })
    }
}
#[pymethods]
impl Engine {
    /// A simulation from TOML text; `path` (when the text came from a file) prefixes
    /// errors as the CLI does.
    /// `threads` worker threads (0: one per core).
    #[staticmethod]
    #[pyo3(signature = (text, path=None, threads=0))]
    fn from_toml(text: Option<&str>, path: Option<PathBuf>, threads: usize) -> PyResult<Self> {
        let cfg = match (&path, text) {
            (Some(p), _) => Config::from_file(p),
            (None, Some(t)) => Config::from_toml_str(t),
            (None, None) => return Err(PyValueError::new_err("give TOML text or a path")),
        }
        .map_err(to_py)?;
        Engine::new(cfg, None, pool(threads)?).map_err(to_py)
    }

    /// A simulation continuing `frame` of a trajectory; the config is `config` (TOML
    /// text), else the one stored in the trajectory.
    #[staticmethod]
    #[pyo3(signature = (path, frame=-1, config=None, threads=0))]
    fn from_gsd(path: PathBuf, frame: i64, config: Option<&str>, threads: usize) -> PyResult<Self> {
        let pool = pool(threads)?;
        readable(&path)?;
        let t = Trajectory::open(&path).map_err(to_py)?;
        let st = t.read(frame).map_err(to_py)?;
        let text = match config {
            Some(c) => c.to_string(),
            None => t.config().ok_or_else(|| {
                ConfigError::new_err(format!(
                    "{}: the trajectory holds no config; give one",
                    path.display()
                ))
            })?,
        };
        let cfg = Config::from_toml_str(&text).map_err(to_py)?;
        Engine::new(cfg, Some(st), pool).map_err(to_py)
    }

    /// The number of worker threads of its runs.
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    #[getter]
    fn step(&self) -> u64 {
        self.sim.state().step
    }
    #[getter]
    fn time(&self) -> f64 {
        let p = self.sim.params();
        self.sim.state().step as f64 * p.dt * p.k_a
    }
    #[getter]
    fn cells(&self) -> usize {
        self.sim.state().cells.len()
    }
    #[getter]
    fn particles(&self) -> usize {
        self.sim.state().particles.len()
    }
    #[getter]
    fn generation(&self) -> u64 {
        self.generation
    }
    /// The run length of the config, in steps counted from 0.
    #[getter]
    fn total_steps(&self) -> PyResult<u64> {
        self.cfg.total_steps().map_err(to_py)
    }
    #[getter]
    fn config_toml(&self) -> String {
        self.cfg.to_toml_string()
    }
    /// The validated parameters in simulation units, as JSON.
    #[getter]
    fn params_json(&self) -> String {
        serde_json::to_string(self.sim.params()).unwrap_or_default()
    }

    /// `n` steps without the GIL. Stops at the first error, or between two steps on
    /// Ctrl-C (raising KeyboardInterrupt); the state is then the one after the last
    /// complete step.
    fn advance(&mut self, py: Python<'_>, n: u64) -> PyResult<(u64, u64)> {
        self.views.release(py, &mut self.sim);
        self.generation += 1;
        let (sim, ops) = (&mut self.sim, &mut self.ops);
        let (res, raised) = interruptible(py, &self.pool, |stop| {
            let (mut div, mut apo) = (0, 0);
            if !ops.is_empty() {
                ops::fire(ops, sim, true)?;
            }
            for _ in 0..n {
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                if !ops.is_empty() {
                    let next = sim.state().step + 1;
                    sim.set_want_virial(ops.iter().any(|o| o.wants_virial(next)));
                }
                let i = sim.step()?;
                div += i.divisions as u64;
                apo += i.apoptoses as u64;
                if !ops.is_empty() {
                    ops::fire(ops, sim, false)?;
                }
            }
            Ok((div, apo))
        });
        let r = res.map_err(to_py)?;
        match raised {
            Some(e) => Err(e),
            None => Ok(r),
        }
    }

    /// Attaches a GSD writer (frames at the steps `trigger` names, the first at the
    /// next run's start when due); `mode` "x" refuses an existing file, "w" replaces it,
    /// "a" appends. Returns the op's id.
    fn attach_gsd(
        &mut self,
        path: PathBuf,
        trigger: (String, u64, u64),
        mode: &str,
    ) -> PyResult<u64> {
        let cfg = self.cfg.clone();
        self.attach(trigger, |id, t| ops::Op::gsd(id, path, t, mode, &cfg))
    }

    /// Attaches a time-series table (the columns of timeseries.csv) at the steps
    /// `trigger` names.
    fn attach_table(
        &mut self,
        path: PathBuf,
        trigger: (String, u64, u64),
        mode: &str,
    ) -> PyResult<u64> {
        self.attach(trigger, |id, t| ops::Op::table(id, path, t, mode))
    }

    /// Attaches the in-run measurements from now to step `stop`, with `measure` (TOML
    /// text of a `[measure]` table) replacing the config's; they write `out/analysis/`
    /// when finished.
    #[pyo3(signature = (out, stop, measure=None))]
    fn attach_measure(
        &mut self,
        py: Python<'_>,
        out: PathBuf,
        stop: u64,
        measure: Option<&str>,
    ) -> PyResult<u64> {
        let cfg = match measure {
            Some(m) => with_measure(&self.cfg, m).map_err(to_py)?,
            None => self.cfg.clone(),
        };
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let id = self.take_id();
        self.ops
            .push(ops::Op::measure(id, out, &cfg, &self.sim, stop).map_err(to_py)?);
        Ok(id)
    }

    /// Finishes and removes op `id`; returns the files it wrote.
    fn detach(&mut self, py: Python<'_>, id: u64) -> PyResult<Vec<PathBuf>> {
        let Some(k) = self.ops.iter().position(|o| o.id == id) else {
            return Ok(Vec::new());
        };
        self.views.release(py, &mut self.sim);
        let mut op = self.ops.remove(k);
        op.finish(&mut self.sim).map_err(to_py)
    }

    /// Finishes the measurements that reached their stop step (they stay attached,
    /// idle); returns (id, files) of each.
    fn finish_due(&mut self, py: Python<'_>) -> PyResult<Vec<(u64, Vec<PathBuf>)>> {
        let step = self.sim.state().step;
        let mut done = Vec::new();
        for k in 0..self.ops.len() {
            if self.ops[k].measure_done(step) {
                self.views.release(py, &mut self.sim);
                let files = self.ops[k].finish(&mut self.sim).map_err(to_py)?;
                done.push((self.ops[k].id, files));
            }
        }
        Ok(done)
    }

    /// Ids of the attached ops.
    #[getter]
    fn attached(&self) -> Vec<u64> {
        self.ops.iter().map(|o| o.id).collect()
    }

    /// Zero-copy read-only arrays of the state storage (forces brought up to date
    /// first), valid memory for as long as they live; see `views.rs`.
    fn views<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let d = self.views.arrays(py, &self.sim)?;
        d.set_item(
            "box",
            (self.sim.state().sim_box.l[0], self.sim.state().sim_box.l[1]),
        )?;
        d.set_item("step", self.sim.state().step)?;
        d.set_item("generation", self.generation)?;
        Ok(d)
    }

    /// Boundary, fronts, radius and clusters of the current state, with the definitions
    /// of `colony analyze` (MODEL.md): boundary particles leave an empty sector wider than
    /// `angle` degrees among their neighbours within `radius`; a cell is on the boundary
    /// when one of its particles is; r0 is the mean distance of boundary cells from the
    /// centre of mass; strip fronts are the outermost particles per row of height `row`;
    /// clusters link particles closer than `link`.
    #[pyo3(signature = (radius=1.8, angle=90.0, link=1.8, row=1.0))]
    fn shape<'py>(
        &mut self,
        py: Python<'py>,
        radius: f64,
        angle: f64,
        link: f64,
        row: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        for (name, v) in [("radius", radius), ("link", link), ("row", row)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new_err(format!(
                    "{name} = {v}: a length > 0 (σ)"
                )));
            }
        }
        if !(angle > 0.0 && angle < 360.0) {
            return Err(ConfigError::new_err(format!(
                "angle = {angle}: degrees in (0, 360)"
            )));
        }
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let s = colony_measure::Sample::from_sim(&self.sim, colony_measure::Needs::NONE);
        use colony_measure::shape;
        let bp = shape::boundary_particles(&s, radius, angle);
        let bc = shape::boundary_cells(&s, radius, angle);
        let d = PyDict::new(py);
        d.set_item("boundary_particles", PyArray1::from_vec(py, bp))?;
        d.set_item("n_boundary_cells", bc.iter().filter(|b| **b).count())?;
        d.set_item("r0", shape::colony_radius(&s, &bc))?;
        d.set_item("boundary_cells", PyArray1::from_vec(py, bc))?;
        match shape::strip_fronts(&s, row) {
            Some(f) => {
                d.set_item("x0_left", f.left)?;
                d.set_item("x0_right", f.right)?;
                d.set_item("half_width", f.half_width())?;
            }
            None => {
                for k in ["x0_left", "x0_right", "half_width"] {
                    d.set_item(k, py.None())?;
                }
            }
        }
        let c = shape::clusters(&s, link);
        d.set_item("n_clusters", c.n_clusters)?;
        d.set_item("largest_cluster_fraction", c.largest_fraction)?;
        // An open colony: the outer edge of its largest cluster and its holes, which
        // `colony analyze` reports as the colony's N_b and r0 (the angular-gap count above
        // includes the cells around holes).
        match colony_measure::edge::colony_edge(&s, &c, link, link * link) {
            Ok(e) => {
                let o = PyDict::new(py);
                o.set_item("n_boundary_cells", e.cells)?;
                o.set_item("r0", e.r0)?;
                o.set_item("roughness", e.roughness)?;
                o.set_item("holes", e.holes.len())?;
                o.set_item("hole_area", e.hole_area())?;
                o.set_item("hole_cells", e.hole_cells())?;
                o.set_item("boundary_cells", PyArray1::from_vec(py, e.outer_cell))?;
                d.set_item("outer_edge", o)?;
            }
            Err(_) => d.set_item("outer_edge", py.None())?,
        }
        d.set_item("cluster_label", PyArray1::from_vec(py, c.cell_label))?;
        Ok(d)
    }

    /// Per-particle local pressure: −½ tr of the stress in the disk of `radius` about
    /// each particle (pair virial and kinetic part about the disk's mean velocity).
    fn local_pressure<'py>(
        &mut self,
        py: Python<'py>,
        radius: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(ConfigError::new_err(format!(
                "radius = {radius}: a length > 0 (σ)"
            )));
        }
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let needs = colony_measure::Needs {
            virial: true,
            pairs: false,
            noise: true,
        };
        let s = colony_measure::Sample::from_sim(&self.sim, needs);
        let w = s.virial.clone().unwrap_or_default();
        let mass = self.sim.params().mass;
        let pool = &self.pool;
        let p = py.detach(|| {
            pool.install(|| colony_measure::analysis::local_pressure(&s, &w, radius, mass))
        });
        Ok(PyArray1::from_vec(py, p))
    }

    /// The force parts per particle (copies: the engine stores only their sums).
    fn forces<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        force_dict(py, &self.sim)
    }

    /// `total` steps into the run directory `out`, as `colony run` runs them
    /// (`colony_runner`: same files, same frames, same bits, the `[measure]` measurements
    /// when the config has them, the run plots when `plots`). Returns the summary as JSON and the measurement files. Ctrl-C
    /// (or the callback's exception) stops it between two steps: the state is then the
    /// trajectory's last frame and summary.json's status "interrupted".
    #[pyo3(signature = (out, total, every=None, callback=None, callback_every=0, progress=None, force=false, plots=true))]
    #[allow(clippy::too_many_arguments)]
    fn run_dir(
        &mut self,
        py: Python<'_>,
        out: PathBuf,
        total: u64,
        every: Option<u64>,
        callback: Option<Py<PyAny>>,
        callback_every: u64,
        progress: Option<Py<PyAny>>,
        force: bool,
        plots: bool,
    ) -> PyResult<(String, Vec<PathBuf>)> {
        self.run_into(
            py,
            out,
            total,
            every,
            (callback, callback_every),
            progress,
            force,
            plots,
        )
    }

    /// Copies of every state array, with forces brought up to date first.
    fn arrays<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let d = state_dict(py, self.sim.state())?;
        d.set_item("forces", force_dict(py, &self.sim)?)?;
        d.set_item("generation", self.generation)?;
        Ok(d)
    }

    /// Replaces the state with the arrays of `d` (the keys of `arrays()`); checked, and
    /// undone when inconsistent.
    fn set_state(&mut self, py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<()> {
        let pos = rows2(d, "position")?;
        let vel = rows2(d, "velocity")?;
        let n = pos.len();
        let particles = Particles {
            id: vec1(d, "particle_id")?,
            pos,
            vel,
            f_cr: vec![[0.0; 2]; n],
            f_d: vec![[0.0; 2]; n],
            cell: vec1(d, "cell_index")?,
        };
        let cells = Cells {
            id: vec1(d, "cells_id")?,
            a: vec1(d, "cells_a")?,
            b: vec1(d, "cells_b")?,
            theta: vec1(d, "cells_theta")?,
            birth_step: vec1(d, "cells_birth_step")?,
            parent: vec1(d, "cells_parent")?,
            generation: vec1(d, "cells_generation")?,
        };
        let next_p = scalar(d, "next_particle_id")?;
        let next_c = scalar(d, "next_cell_id")?;
        let max_p = particles.id.iter().max().map_or(0, |m| m + 1);
        let max_c = cells.id.iter().max().map_or(0, |m| m + 1);
        self.views.release(py, &mut self.sim);
        self.generation += 1;
        self.sim
            .edit_state(|st| {
                st.particles = particles;
                st.cells = cells;
                // New ids must stay unique.
                st.next_particle_id = next_p.max(max_p);
                st.next_cell_id = next_c.max(max_c);
            })
            .map_err(to_py)
    }

    /// Per-particle pair virial W_i = ½ Σ_j r_ij ⊗ F_ij, (N, 4) as [xx, xy, yx, yy].
    fn per_particle_virial<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let w = self.sim.per_particle_virial();
        arr2(py, w.into_iter().flatten().collect(), 4)
    }

    fn potential_energy(&mut self, py: Python<'_>) -> PyResult<f64> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        Ok(self.sim.potential_energy())
    }

    fn kinetic_temperature(&self) -> f64 {
        self.sim.kinetic_temperature()
    }

    /// Pair virial of the current forces [xx, xy, yx, yy] and the pressure (periodic
    /// boxes) or None.
    fn virial(&mut self, py: Python<'_>) -> PyResult<([f64; 4], Option<f64>)> {
        self.views.release(py, &mut self.sim);
        self.sim.prepare().map_err(to_py)?;
        let v = self.sim.compute_virial();
        let p = self.sim.state().sim_box.area().map(|a| v.pressure(a));
        Ok((v.pair, p))
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation(step={}, cells={}, particles={})",
            self.sim.state().step,
            self.sim.state().cells.len(),
            self.sim.state().particles.len()
        )
    }
}
