//! `colony._colony`: the engine of `colony-core` for Python. This layer only moves data
//! between the engine and numpy; the object model lives in the pure-Python `colony`
//! package on top of it.

use colony_core::error::ColonyError;
use colony_core::forces::Isa;
use colony_core::gsd_io::{self, Trajectory};
use colony_core::run::{self, Observer, Progress};
use colony_core::state::{Cells, Particles};
use colony_core::{Config, Simulation};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyNotADirectoryError, PyOSError,
    PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::ThreadPool;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

mod ops;
mod views;

create_exception!(
    _colony,
    ConfigError,
    PyValueError,
    "A config or state the engine refuses; the text is the CLI's (field, value, allowed range)."
);
create_exception!(
    _colony,
    TrajectoryError,
    PyValueError,
    "A trajectory that cannot be read as asked."
);
create_exception!(
    _colony,
    BlowUpError,
    PyRuntimeError,
    "The simulation blew up (non-finite or runaway state)."
);

/// An I/O error as the OSError subclass Python would raise for it, with the CLI's text.
fn os_err(kind: std::io::ErrorKind, msg: String) -> PyErr {
    use std::io::ErrorKind as K;
    match kind {
        K::NotFound => PyFileNotFoundError::new_err(msg),
        K::PermissionDenied | K::ReadOnlyFilesystem => PyPermissionError::new_err(msg),
        K::AlreadyExists => PyFileExistsError::new_err(msg),
        K::IsADirectory => PyIsADirectoryError::new_err(msg),
        K::NotADirectory => PyNotADirectoryError::new_err(msg),
        _ => PyOSError::new_err(msg),
    }
}

/// A trajectory to read: a missing file or a folder raise the OSError subclass Python's
/// `open` would (the trajectory reader reports them as trajectory errors).
fn readable(path: &Path) -> PyResult<()> {
    let m = std::fs::metadata(path).map_err(|e| to_py(ColonyError::io(path, e)))?;
    if m.is_dir() {
        return Err(os_err(
            std::io::ErrorKind::IsADirectory,
            format!("{}: a folder, not a trajectory file", path.display()),
        ));
    }
    Ok(())
}

fn to_py(e: ColonyError) -> PyErr {
    let msg = e.to_string();
    if let ColonyError::Io { source, .. } = &e {
        return os_err(source.kind(), msg);
    }
    match e {
        ColonyError::Config(_) | ColonyError::OutOfRange { .. } | ColonyError::Geometry(_) => {
            ConfigError::new_err(msg)
        }
        ColonyError::Trajectory { .. } => TrajectoryError::new_err(msg),
        ColonyError::BlowUp { .. } => BlowUpError::new_err(msg),
        ColonyError::Io { .. } | ColonyError::Busy(_) => PyOSError::new_err(msg),
    }
}

fn measure_err(e: colony_measure::MeasureError) -> PyErr {
    ConfigError::new_err(e.to_string())
}

fn flat2(v: impl ExactSizeIterator<Item = [f64; 2]>) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * v.len());
    for x in v {
        out.extend_from_slice(&x);
    }
    out
}

fn arr2<'py, T: numpy::Element>(
    py: Python<'py>,
    flat: Vec<T>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = flat.len() / cols;
    PyArray1::from_vec(py, flat).reshape([n, cols])
}

/// Every array of the state, copied, plus the box.
fn state_dict<'py>(py: Python<'py>, st: &colony_core::State) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let p = &st.particles;
    let c = &st.cells;
    d.set_item("particle_id", PyArray1::from_slice(py, &p.id))?;
    d.set_item("position", arr2(py, flat2(p.pos.iter().copied()), 2)?)?;
    d.set_item("velocity", arr2(py, flat2(p.vel.iter().copied()), 2)?)?;
    d.set_item("f_cr", arr2(py, flat2(p.f_cr.iter().copied()), 2)?)?;
    d.set_item("f_d", arr2(py, flat2(p.f_d.iter().copied()), 2)?)?;
    d.set_item("cell_index", PyArray1::from_slice(py, &p.cell))?;
    let cell_id: Vec<u64> = p.cell.iter().map(|&k| c.id[k as usize]).collect();
    d.set_item("cell_id", PyArray1::from_vec(py, cell_id))?;
    d.set_item("cells_id", PyArray1::from_slice(py, &c.id))?;
    d.set_item("cells_a", PyArray1::from_slice(py, &c.a))?;
    d.set_item("cells_b", PyArray1::from_slice(py, &c.b))?;
    d.set_item("cells_theta", PyArray1::from_slice(py, &c.theta))?;
    d.set_item("cells_birth_step", PyArray1::from_slice(py, &c.birth_step))?;
    d.set_item("cells_parent", PyArray1::from_slice(py, &c.parent))?;
    d.set_item("cells_generation", PyArray1::from_slice(py, &c.generation))?;
    d.set_item("box", (st.sim_box.l[0], st.sim_box.l[1]))?;
    d.set_item("step", st.step)?;
    d.set_item("next_particle_id", st.next_particle_id)?;
    d.set_item("next_cell_id", st.next_cell_id)?;
    d.set_item("n_divisions", st.n_divisions)?;
    d.set_item("n_apoptoses", st.n_apoptoses)?;
    Ok(d)
}

/// The force parts per particle (storage order): pair parts summed with Newton's third
/// law, particle parts as they are.
fn force_dict<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
    let n = sim.state().particles.len();
    let mut parts = [vec![[0.0f64; 2]; n], vec![[0.0; 2]; n], vec![[0.0; 2]; n]];
    for t in sim.pair_terms() {
        let (i, j) = (t.i as usize, t.j as usize);
        for (acc, f) in parts
            .iter_mut()
            .zip([t.conservative, t.dissipative, t.random])
        {
            acc[i] = [acc[i][0] + f[0], acc[i][1] + f[1]];
            acc[j] = [acc[j][0] - f[0], acc[j][1] - f[1]];
        }
    }
    let pt = sim.particle_terms();
    let d = PyDict::new(py);
    for (name, v) in ["conservative", "dissipative", "random"]
        .into_iter()
        .zip(parts)
    {
        d.set_item(name, arr2(py, flat2(v.into_iter()), 2)?)?;
    }
    d.set_item(
        "friction",
        arr2(py, flat2(pt.iter().map(|t| t.friction)), 2)?,
    )?;
    d.set_item("noise", arr2(py, flat2(pt.iter().map(|t| t.noise)), 2)?)?;
    d.set_item(
        "motility",
        arr2(py, flat2(pt.iter().map(|t| t.motility)), 2)?,
    )?;
    d.set_item("extra", arr2(py, flat2(pt.iter().map(|t| t.extra)), 2)?)?;
    Ok(d)
}

fn item<'py>(d: &Bound<'py, PyDict>, k: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(k)?
        .ok_or_else(|| ConfigError::new_err(format!("state: missing `{k}`")))
}

fn bad(k: &str, e: PyErr) -> PyErr {
    ConfigError::new_err(format!("state `{k}`: {e}"))
}

fn scalar(d: &Bound<'_, PyDict>, k: &str) -> PyResult<u64> {
    item(d, k)?.extract::<u64>().map_err(|e| bad(k, e))
}

fn rows2(d: &Bound<'_, PyDict>, k: &str) -> PyResult<Vec<[f64; 2]>> {
    let a = item(d, k)?;
    let a = a
        .cast::<PyArray2<f64>>()
        .map_err(|e| bad(k, e.into()))?
        .readonly();
    let a = a.as_array();
    if a.ncols() != 2 {
        return Err(ConfigError::new_err(format!(
            "state `{k}`: shape ({}, {}), expected (N, 2)",
            a.nrows(),
            a.ncols()
        )));
    }
    Ok(a.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

fn vec1<T: numpy::Element + Copy>(d: &Bound<'_, PyDict>, k: &str) -> PyResult<Vec<T>> {
    let a = item(d, k)?;
    let a = a
        .cast::<PyArray1<T>>()
        .map_err(|e| bad(k, e.into()))?
        .readonly();
    Ok(a.as_array().iter().copied().collect())
}

/// The worker threads of runs with `threads` threads (0: RAYON_NUM_THREADS, else one
/// per core, the CLI's default), one pool per count shared by every simulation. A run is
/// driven from one of its threads, as `colony run` drives it from inside its pool: driven
/// from outside, each parallel loop of a step would wait for a hand-over between threads
/// (about 20% slower on small colonies).
fn pool(threads: usize) -> PyResult<Arc<ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());
    // `colony run --threads`'s bound: far above the cores is a typo or oversubscription.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = 4 * cores.max(16);
    if threads > max {
        return Err(PyValueError::new_err(format!(
            "threads = {threads}: at most {max} (four times the {cores} cores, or 64); 0 uses one per core"
        )));
    }
    let mut pools = POOLS.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, p)) = pools.iter().find(|(t, _)| *t == threads) {
        return Ok(p.clone());
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .or_else(|_| rayon::ThreadPoolBuilder::new().num_threads(1).build())
        .map_err(|e| PyRuntimeError::new_err(format!("no worker threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((threads, p.clone()));
    Ok(p)
}

/// How often the calling thread looks for Ctrl-C while a job runs in a pool.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Runs `f` on `pool` with the GIL released, while the calling thread watches for
/// Ctrl-C: Python runs its signal handlers on the main thread only, and a job inside
/// the pool never is that thread. When a handler raises (KeyboardInterrupt), `stop` is
/// set for `f` to see between two steps; the exception comes back once `f` returned.
fn interruptible<R: Send>(
    py: Python<'_>,
    pool: &ThreadPool,
    f: impl FnOnce(&AtomicBool) -> R + Send,
) -> (R, Option<PyErr>) {
    let (out, raised) = py.detach(move || {
        let stop = AtomicBool::new(false);
        let mut raised = None;
        let (tx, rx) = std::sync::mpsc::channel();
        let out = pool.in_place_scope(|s| {
            let stop = &stop;
            s.spawn(move |_| {
                let _ = tx.send(f(stop));
            });
            loop {
                match rx.recv_timeout(SIGNAL_POLL) {
                    Ok(r) => return Some(r),
                    // `f` panicked: the scope passes the panic on.
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return None,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                }
                if raised.is_none()
                    && let Err(e) = Python::attach(|py| py.check_signals())
                {
                    raised = Some(e);
                    stop.store(true, Ordering::Relaxed);
                }
            }
        });
        (out, raised)
    });
    (out.expect("the job sent its result"), raised)
}

/// The error an observer returns to stop a run from Python.
fn stopped(out: &Path) -> ColonyError {
    ColonyError::io(
        out,
        std::io::Error::new(std::io::ErrorKind::Interrupted, "stopped from Python"),
    )
}

/// Thrown through `colony_bulk` (which has no cancel hook) to stop its runs on Ctrl-C;
/// `resume_unwind` does not call the panic hook.
struct Cancelled;

/// Bulk measurements running: while any is, the panic that `std::thread::scope` raises
/// after a thread was cancelled is not printed (the first panic, if real, still is).
static CANCELLING: AtomicUsize = AtomicUsize::new(0);

fn quiet_cancel_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let prev = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let msg = info.payload().downcast_ref::<&str>().copied();
            if CANCELLING.load(Ordering::SeqCst) > 0 && msg == Some("a scoped thread panicked") {
                return;
            }
            prev(info)
        }));
    });
}

/// A simulation: its config (for run lengths and outputs) and the engine.
#[pyclass(module = "colony._colony")]
struct Engine {
    cfg: Config,
    sim: Simulation,
    /// Bumped whenever the state may have changed (steps, edits): views check it.
    generation: u64,
    /// The guard of the zero-copy views of the current storage.
    views: views::Views,
    /// Attached writers and measurements, in attachment order.
    ops: Vec<ops::Op>,
    next_op: u64,
    /// The worker threads that run its steps.
    pool: Arc<ThreadPool>,
    /// The run directory and generation of a `run_dir` stopped from Python.
    stopped_at: Option<(PathBuf, u64)>,
}

impl Drop for Engine {
    fn drop(&mut self) {
        // Live zero-copy views keep the storage they borrow.
        Python::attach(|py| self.views.release(py, &mut self.sim));
    }
}

/// A warning without the GIL: on stderr, as the CLI's log would show it.
fn log_warning(msg: &str) {
    eprintln!("colony: warning: {msg}");
}

/// `cfg` with its `[measure]` table replaced by `measure` (TOML text of the table's
/// keys), checked as a whole config.
fn with_measure(cfg: &Config, measure: &str) -> Result<Config, ColonyError> {
    let mut doc: toml::Table = toml::from_str(&cfg.to_toml_string())
        .map_err(|e| ColonyError::Config(format!("the config: {e}")))?;
    let m: toml::Table =
        toml::from_str(measure).map_err(|e| ColonyError::Config(format!("measure: {e}")))?;
    doc.insert("measure".into(), toml::Value::Table(m));
    let text = toml::to_string(&doc).map_err(|e| ColonyError::Config(e.to_string()))?;
    Config::from_toml_str(&text)
}

/// The engine of a state, as `colony run` builds it (from a config or a restart frame).
fn new_sim(
    p: colony_core::Params,
    st: colony_core::State,
    cfg: &Config,
) -> Result<Simulation, ColonyError> {
    let mut sim = Simulation::with_kind(p, st, cfg.run.backend)?;
    // The CLI's kernel choice (every kernel gives the same bits).
    let isa = std::env::var("COLONY_ISA")
        .ok()
        .and_then(|v| Isa::from_name(&v))
        .unwrap_or_else(Isa::detect);
    sim.set_isa(isa);
    Ok(sim)
}

impl Engine {
    fn take_id(&mut self) -> u64 {
        self.next_op += 1;
        self.next_op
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

/// Observer of a run with outputs: Ctrl-C (through `stop`), the Python callback and the
/// progress display, each taking the GIL only when due.
struct PyObserver<'a> {
    stop: &'a AtomicBool,
    callback: Option<(Py<PyAny>, u64)>,
    progress: Option<Py<PyAny>>,
    err: Option<PyErr>,
    /// Whether the run was stopped from Python (Ctrl-C or the callback's exception).
    stopped: bool,
    out: PathBuf,
}

impl Observer for PyObserver<'_> {
    fn progress(&mut self, p: &Progress) {
        if let Some(f) = &self.progress {
            Python::attach(|py| {
                // A failing progress display must not stop the run.
                let _ = f.call1(py, (p.step, p.total_steps, p.cells));
            });
        }
    }

    fn after_step(&mut self, sim: &Simulation) -> colony_core::Result<()> {
        if self.stop.load(Ordering::Relaxed) {
            self.stopped = true;
            return Err(stopped(&self.out));
        }
        let s = sim.state().step;
        let Some((f, every)) = &self.callback else {
            return Ok(());
        };
        if !s.is_multiple_of(*every) {
            return Ok(());
        }
        let r = Python::attach(|py| -> PyResult<()> {
            let d = state_dict(py, sim.state())?;
            d.set_item("forces", force_dict(py, sim)?)?;
            f.call1(py, (d,))?;
            Ok(())
        });
        r.map_err(|e| {
            self.err = Some(e);
            self.stopped = true;
            stopped(&self.out)
        })
    }
}

/// After a run into `out` was stopped from Python at a complete step: summary.json
/// says so and how to continue. The directory's last frame stays the last periodic one,
/// so that continuing from it gives the bits of an uninterrupted run (as a restart of a
/// killed `colony run` does).
fn finish_stopped(sim: &Simulation, out: &Path, why: &str) -> Result<(), ColonyError> {
    let step = sim.state().step;
    let path = out.join(run::SUMMARY);
    let text = std::fs::read_to_string(&path).map_err(|e| ColonyError::io(&path, e))?;
    let mut doc: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| ColonyError::Config(format!("{}: {e}", path.display())))?;
    let last = doc["last_frame_step"].clone();
    doc["status"] = "interrupted".into();
    doc["message"] = format!(
        "{why} at step {step}; the last frame is step {last}: sim.run(out=...) again on this directory, or `colony run --restart {}`, continues from it (the steps after it are redone, giving the bits of an uninterrupted run)",
        out.display()
    )
    .into();
    let json = serde_json::to_vec_pretty(&doc).unwrap_or_default();
    run::write_atomic(&path, &json)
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
        let t = ops::Trigger::new(&trigger.0, trigger.1, trigger.2).map_err(to_py)?;
        let id = self.take_id();
        self.ops
            .push(ops::Op::gsd(id, path, t, mode, &self.cfg).map_err(to_py)?);
        Ok(id)
    }

    /// Attaches a time-series table (the columns of timeseries.csv) at the steps
    /// `trigger` names.
    fn attach_table(
        &mut self,
        path: PathBuf,
        trigger: (String, u64, u64),
        mode: &str,
    ) -> PyResult<u64> {
        let t = ops::Trigger::new(&trigger.0, trigger.1, trigger.2).map_err(to_py)?;
        let id = self.take_id();
        self.ops
            .push(ops::Op::table(id, path, t, mode).map_err(to_py)?);
        Ok(id)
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

    /// `colony_core::run::run` to `total` steps into `out`, as `colony run` does (same
    /// files, same frames, same bits), followed by the `[measure]` measurements when the
    /// config has them. Returns the summary as JSON and the measurement files. Ctrl-C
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
        let mut cfg = self.cfg.clone();
        if let Some(e) = every {
            cfg.output.trajectory_every = e;
        }
        let traj = out.join(run::TRAJECTORY);
        // Stopped from Python into this directory, and unchanged since: continue from
        // the directory's last frame, as a restart from it would.
        if self
            .stopped_at
            .take()
            .is_some_and(|(d, g)| d == out && g == self.generation)
        {
            let st = Trajectory::open(&traj)
                .and_then(|t| t.read(-1))
                .map_err(to_py)?;
            self.views.release(py, &mut self.sim);
            self.generation += 1;
            self.sim = new_sim(self.sim.params().clone(), st, &self.cfg).map_err(to_py)?;
        }
        // Continue in place when the directory's last frame is this state.
        let resume = traj.exists()
            && Trajectory::open(&traj)
                .and_then(|t| t.step(t.n_frames().saturating_sub(1)))
                .is_ok_and(|s| s == self.sim.state().step);
        if traj.exists() && !resume && !force {
            return Err(PyFileExistsError::new_err(format!(
                "{} already holds a run whose last frame is not step {}: give another directory, or force=True to replace it",
                out.display(),
                self.sim.state().step
            )));
        }
        if self.sim.state().step >= total {
            return Err(ConfigError::new_err(format!(
                "the state is at step {} and the run would end at step {total}: nothing to run",
                self.sim.state().step
            )));
        }
        if !self.ops.is_empty() {
            return Err(ConfigError::new_err(
                "run(out=...) writes its own run directory: detach the attached writers and measurements first (or run without out=)",
            ));
        }
        // A folder one cannot write to fails here with the system's error (the writers
        // would report it as a trajectory error).
        let existed = traj.exists();
        std::fs::create_dir_all(&out)
            .and_then(|_| {
                std::fs::OpenOptions::new()
                    .write(true)
                    .create(true)
                    .truncate(false)
                    .open(&traj)
            })
            .and_then(|_| match existed {
                true => Ok(()),
                false => std::fs::remove_file(&traj),
            })
            .map_err(|e| to_py(ColonyError::io(&traj, e)))?;
        self.views.release(py, &mut self.sim);
        self.generation += 1;
        let threads = self.pool.current_num_threads();
        let callback = callback
            .filter(|_| callback_every > 0)
            .map(|f| (f, callback_every));
        let sim = &mut self.sim;
        let start = sim.state().step;
        let (res, raised) = interruptible(py, &self.pool, |stop| {
            let mut obs = PyObserver {
                stop,
                callback,
                progress,
                err: None,
                stopped: false,
                out: out.clone(),
            };
            let res = (|| -> Result<_, ColonyError> {
                let mut measure = match cfg.measure {
                    Some(_) => Some(
                        colony_measure::MeasureObserver::new(&cfg, sim, start, total)
                            .map_err(|e| ColonyError::Config(e.to_string()))?,
                    ),
                    None => None,
                };
                let s = match measure.as_mut() {
                    Some(m) => {
                        let mut both = colony_measure::FanOut {
                            first: &mut obs,
                            second: m,
                        };
                        run::run(&cfg, sim, &out, total, resume, threads, &mut both)
                    }
                    None => run::run(&cfg, sim, &out, total, resume, threads, &mut obs),
                };
                let s = s?;
                let mut files = match measure {
                    Some(m) => m
                        .finish(sim, &out)
                        .map_err(|e| ColonyError::Config(e.to_string()))?,
                    None => Vec::new(),
                };
                // The CLI's run plots; a run's results stand without them.
                if plots {
                    let p = sim.params();
                    match colony_measure::runplots::write(&out, p.k_a, p.dt, p.kbt) {
                        Ok(()) => files.extend(
                            ["cells.png", "pressure.png", "snapshot.png"]
                                .map(|f| out.join("plots").join(f))
                                .into_iter()
                                .filter(|f| f.exists()),
                        ),
                        Err(e) => log_warning(&format!("plots not written: {e}")),
                    }
                }
                Ok((s, files))
            })();
            if obs.stopped {
                let why = if obs.err.is_some() {
                    "stopped by the callback's exception"
                } else {
                    "interrupted (KeyboardInterrupt)"
                };
                if let Err(e) = finish_stopped(sim, &out, why) {
                    log_warning(&format!("the interrupted run's summary: {e}"));
                }
            }
            (res, obs.err, obs.stopped)
        });
        let (res, cb_err, was_stopped) = res;
        if was_stopped {
            self.stopped_at = Some((out.clone(), self.generation));
        }
        if let Some(e) = raised.or(cb_err) {
            return Err(e);
        }
        let (s, files) = res.map_err(to_py)?;
        Ok((serde_json::to_string(&s).unwrap_or_default(), files))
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

/// One frame of a trajectory read by colony's own reader.
#[pyfunction]
#[pyo3(signature = (path, frame=-1))]
fn read_frame<'py>(py: Python<'py>, path: PathBuf, frame: i64) -> PyResult<Bound<'py, PyDict>> {
    readable(&path)?;
    let st = gsd_io::read_state(&path, frame).map_err(to_py)?;
    state_dict(py, &st)
}

#[pyfunction]
fn n_frames(path: PathBuf) -> PyResult<u64> {
    readable(&path)?;
    Ok(Trajectory::open(&path).map_err(to_py)?.n_frames())
}

/// `colony analyze INPUT --out OUT` (with `--no-plots` unless `plots`): writes the
/// analysis and returns the files written. Ctrl-C returns at once with KeyboardInterrupt
/// and nothing is written: the analysis has no place to stop early, so it finishes on
/// its worker thread and drops its results.
#[pyfunction]
#[pyo3(signature = (input, out=None, plots=false, start=None, stop=None, stride=1, threads=0))]
#[allow(clippy::too_many_arguments)]
fn analyze(
    py: Python<'_>,
    input: PathBuf,
    out: Option<PathBuf>,
    plots: bool,
    start: Option<i64>,
    stop: Option<i64>,
    stride: usize,
    threads: usize,
) -> PyResult<(PathBuf, Vec<PathBuf>)> {
    if stride == 0 {
        return Err(ConfigError::new_err("stride = 0: at least 1"));
    }
    let pool = pool(threads)?;
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let job_cancel = cancel.clone();
    pool.spawn(move || {
        let r = (|| -> PyResult<(PathBuf, Vec<PathBuf>)> {
            let (dir, _) = colony_measure::trajectory::locate(&input).map_err(measure_err)?;
            let out = match out {
                Some(o) => o,
                None => colony_measure::trajectory::default_out(&input).map_err(measure_err)?,
            };
            // The options as the CLI builds them: the run's [measure], else the defaults.
            let cfg_path = dir.join(run::CONFIG);
            let mut o = if cfg_path.exists() {
                let cfg = Config::from_file(&cfg_path).map_err(to_py)?;
                colony_measure::MeasureOptions::from_config(&cfg).map_err(measure_err)?
            } else {
                colony_measure::MeasureOptions::default()
            };
            o.plots = plots;
            o.validate().map_err(measure_err)?;
            let req = colony_measure::TrajectoryRequest {
                from: start,
                to: stop,
                stride,
                options: Some(o),
                config: None,
            };
            let a = colony_measure::trajectory::analyze_trajectory(&input, &req)
                .map_err(measure_err)?;
            if job_cancel.load(Ordering::SeqCst) {
                return Ok((out, Vec::new()));
            }
            let files = colony_measure::output::write_analysis(&a, &out, serde_json::json!({}))
                .map_err(measure_err)?;
            Ok((out, files))
        })();
        let _ = tx.send(r);
    });
    py.detach(move || {
        loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(r) => return r,
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(PyRuntimeError::new_err("the analysis panicked"));
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            }
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                cancel.store(true, Ordering::SeqCst);
                return Err(e);
            }
        }
    })
}

/// Whether a path holds a colony run directory or trajectory (for error messages).
#[pyfunction]
fn locate(input: PathBuf) -> PyResult<(PathBuf, PathBuf)> {
    colony_measure::trajectory::locate(Path::new(&input)).map_err(measure_err)
}

fn table_dict<'py>(
    py: Python<'py>,
    t: &colony_theory::ProfileTable,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x_minus_x0", PyArray1::from_slice(py, &t.x_minus_x0))?;
    d.set_item("p_x", PyArray1::from_slice(py, &t.p_x))?;
    d.set_item("v", PyArray1::from_slice(py, &t.v))?;
    Ok(d)
}

/// `colony_theory::predict` on bulk numbers in simulation units: the theory.json
/// document (as JSON) and the main and delta-strip profile tables.
#[pyfunction]
#[pyo3(signature = (p_h, rho, kappa, gamma, k_a, v0=0.0, p_h_error=None, rho_error=None, kappa_error=None, speed=None, dk_dx=None, x0=None, dx=None, depth=None, points=401, label="python", physical=None))]
#[allow(clippy::too_many_arguments)]
fn theory_predict<'py>(
    py: Python<'py>,
    p_h: f64,
    rho: f64,
    kappa: f64,
    gamma: f64,
    k_a: f64,
    v0: f64,
    p_h_error: Option<f64>,
    rho_error: Option<f64>,
    kappa_error: Option<f64>,
    speed: Option<(f64, f64)>,
    dk_dx: Option<f64>,
    x0: Option<f64>,
    dx: Option<f64>,
    depth: Option<f64>,
    points: usize,
    label: &str,
    physical: Option<(f64, f64, f64, Option<f64>)>,
) -> PyResult<(String, Bound<'py, PyDict>, Bound<'py, PyDict>)> {
    let bulk = colony_theory::TheoryInput {
        p_h,
        p_h_error,
        rho,
        rho_error,
        kappa,
        kappa_error,
        gamma,
        v0,
        k_a,
        units: "simulation".into(),
    };
    let mut req = colony_theory::TheoryRequest::new(bulk, label);
    req.speed = speed;
    req.dk_dx = dk_dx;
    req.x0 = x0;
    if let Some(dx) = dx {
        req.dx = dx;
    }
    req.depth = depth;
    req.points = points;
    if let Some((sigma_m, inv_ka_s, epsilon_j, height_m)) = physical {
        req.physical = Some(
            colony_theory::PhysicalUnits::new(sigma_m, inv_ka_s, epsilon_j, height_m)
                .map_err(|e| PyValueError::new_err(e.to_string()))?,
        );
    }
    let r = colony_theory::predict(&req).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let json = serde_json::to_string(&r).unwrap_or_default();
    Ok((
        json,
        table_dict(py, &r.tables.main)?,
        table_dict(py, &r.tables.delta)?,
    ))
}

/// `colony bulk` from Python: P_H, ρ_H, κ and λ of each (G, ε, v0) point of a bulk config
/// (TOML text with an optional `[bulk]` table). Writes what the CLI writes into `out`
/// (one directory per point when there are several) and returns each point's bulk.json.
#[pyfunction]
#[pyo3(signature = (text, g=Vec::new(), epsilon=Vec::new(), v0=Vec::new(), out=None, threads=1))]
fn bulk_measure(
    py: Python<'_>,
    text: &str,
    g: Vec<f64>,
    epsilon: Vec<f64>,
    v0: Vec<f64>,
    out: Option<PathBuf>,
    threads: usize,
) -> PyResult<Vec<String>> {
    use colony_bulk::{BulkError, BulkInput, PointSpec, report};
    let err = |e: BulkError| match e {
        BulkError::Core(c) => to_py(c),
        other => ConfigError::new_err(other.to_string()),
    };
    let input = BulkInput::from_toml_str(text).map_err(err)?;
    let specs = PointSpec::grid(&g, &epsilon, &v0);
    // Every point is checked before any runs, as the CLI does.
    for s in &specs {
        let c = s.apply(&input.config);
        input.options.validate(&c).map_err(err)?;
        colony_bulk::options::fixed_area_config(&c, &input.options)
            .params()
            .map_err(to_py)?;
    }
    let threads = threads.max(1);
    let t0 = std::time::Instant::now();
    // Ctrl-C: the progress callback of each run (once per block) unwinds it.
    quiet_cancel_panics();
    let (points, raised) = interruptible(py, &*pool(1)?, |stop| {
        let cancel = |_: &colony_bulk::runner::ProgressEvent| {
            if stop.load(Ordering::Relaxed) {
                std::panic::resume_unwind(Box::new(Cancelled));
            }
        };
        CANCELLING.fetch_add(1, Ordering::SeqCst);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            colony_bulk::measure_points(&input.config, &specs, &input.options, threads, &cancel)
        }));
        CANCELLING.fetch_sub(1, Ordering::SeqCst);
        match r {
            Ok(p) => Some(p),
            Err(_) if stop.load(Ordering::Relaxed) => None,
            Err(panic) => std::panic::resume_unwind(panic),
        }
    });
    if let Some(e) = raised {
        return Err(e);
    }
    let points = points.expect("only a stopped measurement has no points");
    let tmp;
    let out = match out {
        Some(o) => o,
        None => {
            tmp = std::env::temp_dir().join(format!("colony-bulk-{}", std::process::id()));
            tmp.clone()
        }
    };
    let inv = report::Invocation {
        command: "colony.bulk.measure (Python)".into(),
        threads,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    let single = points.len() == 1;
    let mut jsons = Vec::new();
    for p in &points {
        let dir = if single {
            out.clone()
        } else {
            out.join(&p.label)
        };
        report::write_point(&dir, p, &input.options, &inv).map_err(err)?;
        let f = dir.join("bulk.json");
        jsons.push(
            std::fs::read_to_string(&f).map_err(|e| {
                pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", f.display()))
            })?,
        );
    }
    if !single {
        report::write_summary(&out, &points, &input.options, &inv).map_err(err)?;
    }
    Ok(jsons)
}

#[pymodule]
fn _colony(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // run.backend = "gpu" as in the command line.
    colony_gpu::register();
    m.add_class::<Engine>()?;
    m.add_class::<views::ViewGuard>()?;
    m.add_function(wrap_pyfunction!(read_frame, m)?)?;
    m.add_function(wrap_pyfunction!(n_frames, m)?)?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(locate, m)?)?;
    m.add_function(wrap_pyfunction!(theory_predict, m)?)?;
    m.add_function(wrap_pyfunction!(bulk_measure, m)?)?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("TrajectoryError", py.get_type::<TrajectoryError>())?;
    m.add("BlowUpError", py.get_type::<BlowUpError>())?;
    m.add("VERSION", colony_core::VERSION)?;
    Ok(())
}
