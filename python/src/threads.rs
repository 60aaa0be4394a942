//! Worker threads: one pool per thread count, and jobs on them that Ctrl-C stops.

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::ThreadPool;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The worker threads of runs with `threads` threads (0: RAYON_NUM_THREADS, else one
/// per core, the CLI's default), one pool per count shared by every simulation. A run is
/// driven from one of its threads, as `colony run` drives it from inside its pool: driven
/// from outside, each parallel loop of a step would wait for a hand-over between threads
/// (about 20% slower on small colonies).
pub(crate) fn pool(threads: usize) -> PyResult<Arc<ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());
    // `colony run --threads`'s bound.
    let (max, cores) = colony_runner::thread_limit();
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
pub(crate) const SIGNAL_POLL: Duration = Duration::from_millis(20);

/// Runs `f` on `pool` with the GIL released, while the calling thread watches for
/// Ctrl-C: Python runs its signal handlers on the main thread only, and a job inside
/// the pool never is that thread. When a handler raises (KeyboardInterrupt), `stop` is
/// set for `f` to see between two steps; the exception comes back once `f` returned.
pub(crate) fn interruptible<R: Send>(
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

/// Thrown through `colony_bulk` (which has no cancel hook) to stop its runs on Ctrl-C;
/// `resume_unwind` does not call the panic hook.
pub(crate) struct Cancelled;

/// Bulk measurements running: while any is, the panic that `std::thread::scope` raises
/// after a thread was cancelled is not printed (the first panic, if real, still is).
pub(crate) static CANCELLING: AtomicUsize = AtomicUsize::new(0);

pub(crate) fn quiet_cancel_panics() {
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

/// A warning without the GIL: on stderr, as the CLI's log would show it.
pub(crate) fn log_warning(msg: &str) {
    eprintln!("colony: warning: {msg}");
}
