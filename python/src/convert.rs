//! Copies between the engine's state and Python dicts of numpy arrays.

use crate::errors::ConfigError;
use colony_core::Simulation;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) fn flat2(v: impl ExactSizeIterator<Item = [f64; 2]>) -> Vec<f64> {
    let mut out = Vec::with_capacity(2 * v.len());
    for x in v {
        out.extend_from_slice(&x);
    }
    out
}

pub(crate) fn arr2<'py, T: numpy::Element>(
    py: Python<'py>,
    flat: Vec<T>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = flat.len() / cols;
    PyArray1::from_vec(py, flat).reshape([n, cols])
}

/// Every array of the state, copied, plus the box.
pub(crate) fn state_dict<'py>(
    py: Python<'py>,
    st: &colony_core::State,
) -> PyResult<Bound<'py, PyDict>> {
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
pub(crate) fn force_dict<'py>(py: Python<'py>, sim: &Simulation) -> PyResult<Bound<'py, PyDict>> {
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

pub(crate) fn scalar(d: &Bound<'_, PyDict>, k: &str) -> PyResult<u64> {
    item(d, k)?.extract::<u64>().map_err(|e| bad(k, e))
}

pub(crate) fn rows2(d: &Bound<'_, PyDict>, k: &str) -> PyResult<Vec<[f64; 2]>> {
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

pub(crate) fn vec1<T: numpy::Element + Copy>(d: &Bound<'_, PyDict>, k: &str) -> PyResult<Vec<T>> {
    let a = item(d, k)?;
    let a = a
        .cast::<PyArray1<T>>()
        .map_err(|e| bad(k, e.into()))?
        .readonly();
    Ok(a.as_array().iter().copied().collect())
}

pub(crate) fn table_dict<'py>(
    py: Python<'py>,
    t: &colony_theory::ProfileTable,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("x_minus_x0", PyArray1::from_slice(py, &t.x_minus_x0))?;
    d.set_item("p_x", PyArray1::from_slice(py, &t.p_x))?;
    d.set_item("v", PyArray1::from_slice(py, &t.v))?;
    Ok(d)
}
