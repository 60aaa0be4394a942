//! Zero-copy, read-only numpy views of the engine's state storage.
//!
//! The arrays borrow the engine's own vectors and name a [`ViewGuard`] as their numpy
//! base. Before the engine changes its storage (a step, an edit, a reorder) while any
//! such array is alive, it hands the storage over to the guard with
//! `Simulation::split_off_state` and continues on an identical copy: the arrays keep
//! pointing at valid memory (the state they were taken from) and the run's bits do not
//! change. Without live views nothing is copied.

use colony_core::Simulation;
use colony_core::state::State;
use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{Element, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Keeps the memory of zero-copy views alive: nothing while the engine still owns it,
/// the handed-over state once the engine has moved on.
#[pyclass(module = "colony._colony")]
pub struct ViewGuard {
    kept: Option<State>,
}

#[pymethods]
impl ViewGuard {
    /// Whether the engine has moved on: the views then show the state they were taken
    /// from, no longer the simulation's.
    #[getter]
    fn detached(&self) -> bool {
        self.kept.is_some()
    }
}

/// The guard of the views handed out for the engine's current storage, if any.
#[derive(Default)]
pub struct Views {
    guard: Option<Py<ViewGuard>>,
}

impl Views {
    /// Called before anything that may move, reorder or free the state storage: if a view
    /// is still referenced, its memory goes to the guard and `sim` continues on a copy.
    pub fn release(&mut self, py: Python<'_>, sim: &mut Simulation) {
        if let Some(g) = self.guard.take() {
            // One reference is ours; any other is a live numpy array.
            // SAFETY: a valid object pointer, read under the GIL.
            if unsafe { pyo3::ffi::Py_REFCNT(g.as_ptr()) } > 1 {
                g.borrow_mut(py).kept = Some(sim.split_off_state());
            }
        }
    }

    /// The zero-copy arrays of `sim`'s state (which must be up to date: call `prepare`
    /// first), read-only, with one guard for all of them.
    pub fn arrays<'py>(
        &mut self,
        py: Python<'py>,
        sim: &Simulation,
    ) -> PyResult<Bound<'py, PyDict>> {
        let guard = match &self.guard {
            Some(g) => g.clone_ref(py),
            None => {
                let g = Py::new(py, ViewGuard { kept: None })?;
                self.guard = Some(g.clone_ref(py));
                g
            }
        };
        let base = guard.bind(py).clone().into_any();
        let st = sim.state();
        let (p, c) = (&st.particles, &st.cells);
        let d = PyDict::new(py);
        // SAFETY: every array borrows a vector of `sim`'s state and names the guard as its
        // base. The engine calls `release` before any change to that storage, which moves
        // the vectors (heap buffers untouched) into the guard while the guard is
        // referenced, so the memory outlives every array. The arrays are read-only.
        unsafe {
            d.set_item("position", rows2(&p.pos, &base))?;
            d.set_item("velocity", rows2(&p.vel, &base))?;
            d.set_item("particle_id", col1(&p.id, &base))?;
            d.set_item("cell_index", col1(&p.cell, &base))?;
            d.set_item("cells_id", col1(&c.id, &base))?;
            d.set_item("cells_a", col1(&c.a, &base))?;
            d.set_item("cells_b", col1(&c.b, &base))?;
            d.set_item("cells_theta", col1(&c.theta, &base))?;
            d.set_item("cells_birth_step", col1(&c.birth_step, &base))?;
            d.set_item("cells_parent", col1(&c.parent, &base))?;
            d.set_item("cells_generation", col1(&c.generation, &base))?;
        }
        d.set_item("guard", guard)?;
        Ok(d)
    }
}

/// A read-only (n, 2) array over `v`'s memory. Safety: see [`Views::arrays`].
unsafe fn rows2<'py>(v: &[[f64; 2]], base: &Bound<'py, PyAny>) -> Bound<'py, PyArray2<f64>> {
    // SAFETY: [f64; 2] rows are contiguous f64 pairs.
    let view = unsafe { ArrayView2::from_shape_ptr((v.len(), 2), v.as_ptr().cast::<f64>()) };
    let a = unsafe { PyArray2::borrow_from_array(&view, base.clone()) };
    readonly(a)
}

/// A read-only 1-d array over `v`'s memory. Safety: see [`Views::arrays`].
unsafe fn col1<'py, T: Element>(v: &[T], base: &Bound<'py, PyAny>) -> Bound<'py, PyArray1<T>> {
    let view = ArrayView1::from(v);
    let a = unsafe { PyArray1::borrow_from_array(&view, base.clone()) };
    readonly(a)
}

fn readonly<'py, T: Element, D: numpy::ndarray::Dimension>(
    a: Bound<'py, numpy::PyArray<T, D>>,
) -> Bound<'py, numpy::PyArray<T, D>> {
    // An array without its own data whose base is not an array cannot be made writeable
    // again from Python.
    let ro = a.readwrite().make_nonwriteable();
    let out = (*ro).clone();
    drop(ro);
    out
}
