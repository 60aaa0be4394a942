"""Zero-copy state views and attached operations (GSD writer, table, measurements,
callbacks) against the command line's run of the same config."""

import gc
import json

import numpy as np
import pytest

import colony
from conftest import STRIP, run_cli
from test_cli import assert_same_frames


def test_views_are_zero_copy_and_survive_runs():
    sim = colony.Simulation.from_toml(STRIP)
    v = sim.state
    x, ids = v.position, v.particle_id
    # Zero-copy: the engine's memory, behind a guard object, not an array of our own.
    assert not x.flags.owndata and isinstance(x.base, colony._colony.ViewGuard)
    assert v.position is x and np.shares_memory(v.position, x)
    assert not x.base.detached
    with pytest.raises(ValueError):
        x.flags.writeable = True
    before = (x.copy(), ids.copy())
    snap = sim.snapshot()
    assert np.array_equal(snap.position, x)
    sim.run(60)
    # The array still reads the state it was taken from (its memory was handed over).
    assert x.base.detached
    assert np.array_equal(x, before[0]) and np.array_equal(ids, before[1])
    with pytest.raises(colony.StaleViewError):
        v.position
    assert not np.array_equal(sim.state.position, before[0])
    # Dropping the engine keeps a live view's memory.
    y = sim.state.velocity
    ref = y.copy()
    del sim, v
    gc.collect()
    assert np.array_equal(y, ref)


def test_views_cost_nothing_to_the_run_bits():
    """Holding views across runs (storage handed over) leaves the run's bits unchanged."""
    a = colony.Simulation.from_toml(STRIP)
    b = colony.Simulation.from_toml(STRIP)
    held = []
    for _ in range(4):
        held.append(a.state.position)
        a.run(50)
        b.run(50)
    assert np.array_equal(a.state.position, b.state.position)
    assert np.array_equal(a.state.velocity, b.state.velocity)


def test_attached_writers_and_measure_give_the_cli_bits(cli_run, tmp_path):
    """GSD frames at the CLI's trajectory_every, a table at its timeseries_every and the
    [measure] measurements attached from Python reproduce `colony run` bit for bit."""
    sim = colony.Simulation.from_toml(STRIP)
    g = colony.write.GSD(tmp_path / "t.gsd", trigger=100)
    t = colony.write.Table(tmp_path / "ts.csv", trigger=50)
    m = colony.measure.Measure(tmp_path / "m")
    for op in (g, t, m):
        sim.operations.append(op)
    seen = []
    sim.operations.append(colony.Callback(lambda s: seen.append(s.step), trigger=150))
    sim.run(170)
    assert not m.done
    sim.run()  # continues to the config's 400 steps
    assert seen == [150, 300]
    assert m.done
    assert_same_frames(cli_run / "trajectory.gsd", tmp_path / "t.gsd")
    assert (cli_run / "timeseries.csv").read_text() == (tmp_path / "ts.csv").read_text()
    a = json.loads((cli_run / "analysis" / "phases.json").read_text())
    b = m.results["phases"]
    for d in (a, b):
        for k in ("cost_fraction", "measure_seconds", "run_seconds"):
            d["in_run"].pop(k, None)
    assert a == b
    # The frames carry the config: a run continues from any of them.
    sim2 = colony.Simulation.from_gsd(tmp_path / "t.gsd", frame=2)
    assert sim2.step == 200


def test_operations_check_their_inputs(tmp_path):
    sim = colony.Simulation.from_toml(STRIP)
    (tmp_path / "exists.gsd").write_bytes(b"")
    with pytest.raises(FileExistsError, match="exists"):
        sim.operations.append(colony.write.GSD(tmp_path / "exists.gsd", trigger=10))
    with pytest.raises(ValueError, match="trigger"):
        colony.write.Table(tmp_path / "x.csv", trigger=0)
    with pytest.raises(ValueError, match="mode"):
        colony.write.Table(tmp_path / "x.csv", trigger=5, mode="r")
    # A bad [measure] key is refused when attached, with the config's message.
    with pytest.raises(colony.ConfigError, match="bin_width"):
        sim.operations.append(colony.measure.Measure(tmp_path / "m", bin_width=-1.0))
    assert len(sim.operations) == 0
    t = colony.write.Table(tmp_path / "x.csv", trigger=5)
    sim.operations.append(t)
    with pytest.raises(ValueError, match="already attached"):
        sim.operations.append(t)
    with pytest.raises(ValueError, match="out="):
        sim.run(10, out=tmp_path / "run")
    sim.run(10)
    assert sim.operations.remove(t) == [str(tmp_path / "x.csv")]
    rows = (tmp_path / "x.csv").read_text().splitlines()
    assert [r.split(",")[0] for r in rows[1:]] == ["0", "5", "10"]


def test_a_removed_measure_writes_what_it_has(tmp_path):
    sim = colony.Simulation.from_toml(STRIP)
    m = colony.measure.Measure(tmp_path / "m", stop=400, every=20, window=[0.001, 0.004])
    sim.operations.append(m)
    sim.run(250)
    files = sim.operations.remove(m)
    assert files and m.done
    assert (tmp_path / "m" / "analysis" / "phases.json").exists()


def test_shape_equals_the_cli_final_snapshot(cli_run):
    """Boundary cells, fronts and clusters of a state, as the CLI's final analysis."""
    ph = json.loads((cli_run / "analysis" / "phases.json").read_text())["final"]
    sim = colony.Simulation.from_gsd(cli_run, frame=-1)
    s = sim.shape()
    assert s["n_boundary_cells"] == ph["boundary_cells"]
    assert s["boundary_cells"].shape == (sim.cells,) and s["boundary_cells"].dtype == bool
    assert s["x0_left"] == pytest.approx(ph["x0_left"], abs=1e-12)
    assert s["x0_right"] == pytest.approx(ph["x0_right"], abs=1e-12)
    assert s["largest_cluster_fraction"] == 1.0 and s["r0"] is not None
    with pytest.raises(colony.ConfigError, match="angle"):
        sim.shape(angle=400)
    p = sim.local_pressure(2.5)
    assert p.shape == (sim.particles,) and np.isfinite(p).all()


COLONY = """
[run]
steps = 3000
seed = 3
[geometry]
kind = "colony"
[init]
kind = "disk"
radius = 7.0
[output]
trajectory_every = 1000
[measure]
every = 100
series_every = 1000
"""


def test_shape_outer_edge_equals_the_cli_colony_snapshot(colony_bin, tmp_path):
    """A colony's outer edge (N_b, r0, holes) as the CLI's final analysis reports it."""
    cfg = tmp_path / "colony.toml"
    cfg.write_text(COLONY)
    run_cli(colony_bin, "run", cfg, "--out", tmp_path / "run", "--threads", "1")
    ph = json.loads((tmp_path / "run" / "analysis" / "phases.json").read_text())["final"]
    sim = colony.Simulation.from_gsd(tmp_path / "run", frame=-1)
    e = sim.shape()["outer_edge"]
    assert e["n_boundary_cells"] == ph["boundary_cells"]
    assert e["r0"] == pytest.approx(ph["r0"], rel=1e-12)
    assert e["holes"] == ph["holes"]
    assert e["boundary_cells"].shape == (sim.cells,)
    # The angular-gap count also holds the cells around holes: never fewer.
    assert sim.shape()["n_boundary_cells"] >= e["n_boundary_cells"]


def test_theory_in_physical_units():
    """The paper's motile strip scales: v0* = 238.5 is 40 µm/h at σ = 20 µm, 1/k_a = 120 h."""
    phys = {"sigma": "20um", "inv_ka": "120h", "epsilon": "2e-12J"}
    r = colony.theory.predict(-2.0, 0.6, 0.0034, 22.36, 0.01, v0=2.385,
                              speed=(0.006, 0.0005), physical=phys)
    ph = r["physical"]
    assert ph["v0"]["unit"] == "µm/h"
    assert ph["v0"]["value"] == pytest.approx(238.5 * 20 / 120)
    # 0.006 σ/τ = 0.6 σ·k_a = 0.1 µm/h.
    assert ph["speed_measured"]["value"] == pytest.approx(0.1)
    # ε/σ² = 2e-12 J / (20 µm)² = 5 mN/m.
    assert ph["p_h"]["value"] == pytest.approx(-2.0 * 5.0)
    same = colony.theory.predict(-2.0, 0.6, 0.0034, 22.36, 0.01, v0=2.385, speed=(0.006, 0.0005),
                                 physical={"sigma": 20e-6, "inv_ka": 432000.0, "epsilon": 2e-12})
    for k, v in ph.items():
        if isinstance(v, dict) and "value" in v:
            assert same["physical"][k]["value"] == pytest.approx(v["value"], rel=1e-12), k
    with pytest.raises(ValueError, match="sigma"):
        colony.theory.predict(-2.0, 0.6, 0.0034, 22.36, 0.01, physical={"sigma": "20h", "inv_ka": 1, "epsilon": 1})
    with pytest.raises(ValueError, match="missing"):
        colony.theory.predict(-2.0, 0.6, 0.0034, 22.36, 0.01, physical={"sigma": 1})
