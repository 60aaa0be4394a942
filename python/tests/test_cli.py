"""The Python package against the `colony` command line: same bits, same errors, same
analysis numbers."""

import json

import numpy as np
import pytest

import colony
from conftest import STRIP, run_cli

ARRAYS = ("particle_id", "position", "velocity", "cell_index", "cells_id", "cells_a",
          "cells_b", "cells_theta", "cells_parent", "cells_generation", "cells_birth_step")


def assert_same_frames(a, b):
    na, nb = colony.n_frames(a), colony.n_frames(b)
    assert na == nb and na > 1
    for f in range(na):
        x, y = colony.read_frame(a, f), colony.read_frame(b, f)
        assert x.step == y.step
        for k in ARRAYS:
            # Bit for bit: equal arrays of the same dtype.
            assert np.array_equal(getattr(x, k), getattr(y, k)), (f, k)


@pytest.fixture(scope="module")
def py_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("py") / "run"
    sim = colony.Simulation.from_toml(STRIP)
    summary = sim.run(out=d)
    assert summary["status"] == "completed" and summary["final_step"] == 400
    return d


def test_python_and_cli_trajectories_are_bit_identical(cli_run, py_run):
    assert_same_frames(cli_run / "trajectory.gsd", py_run / "trajectory.gsd")
    assert (cli_run / "timeseries.csv").read_text() == (py_run / "timeseries.csv").read_text()


def test_run_dir_draws_the_cli_plots(cli_run, py_run):
    for f in ("cells.png", "pressure.png", "snapshot.png"):
        assert (cli_run / "plots" / f).exists() and (py_run / "plots" / f).stat().st_size > 1000


def test_gsd_package_reads_the_same_bits(cli_run, py_run):
    gsd_hoomd = pytest.importorskip("gsd.hoomd", reason="the gsd package is not installed")
    with gsd_hoomd.open(cli_run / "trajectory.gsd") as a, gsd_hoomd.open(py_run / "trajectory.gsd") as b:
        assert len(a) == len(b)
        for fa, fb in zip(a, b):
            assert fa.configuration.step == fb.configuration.step
            assert np.array_equal(fa.particles.position, fb.particles.position)
            assert np.array_equal(fa.particles.velocity, fb.particles.velocity)


def test_in_run_measurements_match(cli_run, py_run):
    a = json.loads((cli_run / "analysis" / "phases.json").read_text())
    b = json.loads((py_run / "analysis" / "phases.json").read_text())
    # Everything but the wall-clock costs.
    for d in (a, b):
        for k in ("cost_fraction", "measure_seconds", "run_seconds"):
            d["in_run"].pop(k, None)
    assert a == b


def test_analyze_equals_cli_analyze(colony_bin, cli_run, tmp_path):
    out_cli = tmp_path / "cli-frames"
    run_cli(colony_bin, "analyze", cli_run, "--out", out_cli, "--no-plots")
    res = colony.analyze(cli_run, tmp_path / "py-frames")
    cli_phases = json.loads((out_cli / "phases.json").read_text())
    assert res["phases"] == cli_phases
    csvs = sorted(p.name for p in out_cli.glob("*.csv"))
    assert csvs, "the CLI wrote no profile CSV"
    for name in csvs:
        stem = name[:-4]
        assert stem in res, stem
        ref = colony.analysis._read_csv(out_cli / name, pandas=False)
        got = res[stem]
        assert list(ref) == list(got)
        for k in ref:
            if ref[k].dtype.kind == "f":
                assert np.array_equal(ref[k], got[k], equal_nan=True), (name, k)
            else:
                assert np.array_equal(ref[k], got[k]), (name, k)


@pytest.mark.parametrize(
    "body",
    [
        "[model]\nG = -1.0\n",
        "[model]\nGG = 1\n",
        "[run]\ndt = 0.0\n",
        "[run]\nsteps = 10\nduration = 1.0\n",
        "[geometry]\nkind = \"cube\"\n",
    ],
)
def test_bad_configs_raise_the_cli_message(colony_bin, tmp_path, body):
    p = tmp_path / "bad.toml"
    p.write_text(body)
    r = run_cli(colony_bin, "run", p, "--out", tmp_path / "o", check=False)
    assert r.returncode != 0
    with pytest.raises(colony.ConfigError) as e:
        colony.Simulation.from_toml(p)
    assert f"error: {e.value}" in r.stderr, (str(e.value), r.stderr)
    # Also from text and from a dict: the same message without the file name.
    with pytest.raises(colony.ConfigError) as e2:
        colony.Simulation.from_toml(body)
    assert str(e2.value) in str(e.value).replace(f"{p}: ", "")


def test_interrupted_run_dir_resumes_to_the_cli_bits(cli_run, tmp_path):
    d = tmp_path / "run"
    sim = colony.Simulation.from_toml(STRIP)

    def stop(snap):
        if snap.step == 250:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as e:
        sim.run(out=d, callback=stop, callback_every=50)
    assert sim.step == 250
    summary = json.loads((d / "summary.json").read_text())
    assert summary["status"] == "interrupted" and summary["last_frame_step"] == 200
    assert "step 250" in summary["message"] and e.value.summary == summary
    # The directory restarts from its last frame (colony run --restart DIR) ...
    again = colony.Simulation.from_gsd(d / "trajectory.gsd")
    assert again.step == 200
    # ... and so does the interrupted simulation when run into it again: the steps after
    # the last frame are redone, and the run ends as the CLI's did.
    sim.run(out=d)
    assert sim.step == 400
    a = colony.read_frame(cli_run / "trajectory.gsd", -1)
    b = colony.read_frame(d / "trajectory.gsd", -1)
    for k in ARRAYS:
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert (cli_run / "timeseries.csv").read_text() == (d / "timeseries.csv").read_text()


def test_run_dir_refuses_a_foreign_directory(py_run):
    sim = colony.Simulation.from_toml(STRIP)
    with pytest.raises(OSError, match="already holds a run"):
        sim.run(10, out=py_run)


def test_from_gsd_frame_and_config(cli_run):
    sim = colony.Simulation.from_gsd(cli_run / "trajectory.gsd", frame=1)
    assert sim.step == 100
    d = colony.Simulation.from_gsd(cli_run)
    assert d.step == 400 and d.config == (cli_run / "config.toml").read_text()
    with pytest.raises(colony.TrajectoryError):
        colony.Simulation.from_gsd(cli_run / "trajectory.gsd", frame=99)
