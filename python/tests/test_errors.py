"""Config input (numpy values) and the classes and texts of errors."""

import os
import threading
import time
import tomllib

import numpy as np
import pytest

import colony
from conftest import STRIP


def strip_dict():
    return tomllib.loads(STRIP)


def test_numpy_scalars_are_config_values():
    d = strip_dict()
    d["model"]["G"] = np.linspace(15.0, 17.0, 5)[3]  # np.float64(16.5)
    d["model"]["epsilon"] = np.float32(2.0)
    d["run"]["seed"] = np.int64(7)
    d["run"]["steps"] = np.arange(500)[400]
    d["measure"]["window"] = [np.float64(0.001), np.float64(0.004)]
    sim = colony.Simulation.from_dict(d)
    plain = strip_dict()
    plain["model"]["G"] = 16.5
    plain["measure"]["window"] = [0.001, 0.004]
    assert sim.config == colony.Simulation.from_dict(plain).config
    assert sim.total_steps == 400 and sim.params["seed"] == 7


def test_numpy_arrays_are_refused_with_the_field_named():
    d = strip_dict()
    d["model"]["G"] = np.array([15.0])
    with pytest.raises(TypeError, match=r"model\.G"):
        colony.Simulation.from_dict(d)


def test_missing_and_folder_configs_raise_os_errors(tmp_path):
    missing = tmp_path / "nope.toml"
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        colony.Simulation.from_toml(missing)
    with pytest.raises(FileNotFoundError, match="nope"):
        colony.Simulation.from_toml(str(tmp_path / "nope"))  # no .toml, not TOML text
    with pytest.raises(IsADirectoryError):
        colony.Simulation.from_toml(tmp_path)
    with pytest.raises(FileNotFoundError, match="none.gsd"):
        colony.Simulation.from_gsd(tmp_path / "none.gsd")
    with pytest.raises(FileNotFoundError, match="none.gsd"):
        colony.read_frame(tmp_path / "none.gsd")
    with pytest.raises(IsADirectoryError):
        colony.n_frames(tmp_path)
    with pytest.raises(FileNotFoundError):
        colony.bulk.measure(tmp_path / "bulk.toml")


@pytest.mark.parametrize("bad", [None, [1, 2, 3], "[run]\nsteps = 10\n"])
def test_from_dict_wants_a_dict(bad):
    with pytest.raises(TypeError, match="config"):
        colony.Simulation.from_dict(bad)


def test_wrong_argument_types_name_the_argument(tmp_path):
    sim = colony.Simulation.from_toml(STRIP)
    with pytest.raises(TypeError, match="steps"):
        sim.run("100")
    with pytest.raises(TypeError, match="steps"):
        sim.run(10.5)
    with pytest.raises(TypeError, match="out"):
        sim.run(10, out=3)
    with pytest.raises(TypeError, match="Snapshot"):
        sim.state = {"position": np.zeros((2, 2))}
    with pytest.raises(TypeError, match="src"):
        colony.Simulation.from_toml({"run": {}})
    with pytest.raises(TypeError, match="trigger"):
        colony.write.GSD(trigger="often", filename=tmp_path / "x.gsd")
    with pytest.raises(TypeError, match="threads"):
        colony.Simulation.from_toml(STRIP, threads="4")
    sim.run(np.int64(10))  # numpy integers are integers
    assert sim.step == 10


def read_only_dir(tmp_path):
    if os.geteuid() != 0:
        d = tmp_path / "ro"
        d.mkdir()
        d.chmod(0o500)
        return d
    # Root writes anywhere but in /sys.
    try:
        open("/sys/colony-probe", "w")
    except PermissionError:
        return "/sys"
    pytest.skip("running as root with a writable /sys: no read-only folder to test with")


def test_files_that_cannot_be_written_raise_os_errors(tmp_path):
    sim = colony.Simulation.from_toml(STRIP)
    (tmp_path / "exists.gsd").write_bytes(b"")
    with pytest.raises(FileExistsError, match="exists.gsd"):
        sim.operations.append(colony.write.GSD(trigger=10, filename=tmp_path / "exists.gsd"))
    ro = read_only_dir(tmp_path)
    with pytest.raises(PermissionError):
        sim.operations.append(colony.write.GSD(trigger=10, filename=f"{ro}/t.gsd"))
    with pytest.raises(PermissionError):
        sim.operations.append(colony.write.Table(trigger=10, filename=f"{ro}/t.csv"))
    with pytest.raises(PermissionError):
        sim.run(10, out=f"{ro}/run")
    assert len(sim.operations) == 0 and sim.step == 0
    sim.run(100, out=tmp_path / "run", plots=False)
    fresh = colony.Simulation.from_toml(STRIP)
    with pytest.raises(FileExistsError, match="force=True"):
        fresh.run(100, out=tmp_path / "run")


def test_one_simulation_in_two_threads_is_refused_clearly():
    sim = colony.Simulation.from_toml(STRIP)
    stop = threading.Event()
    started = threading.Event()

    def cb(snap):
        started.set()
        if stop.is_set():
            raise RuntimeError("stop")

    errors = []

    def worker():
        try:
            sim.run(10**6, callback=cb, callback_every=10)
        except RuntimeError as e:
            errors.append(e)

    t = threading.Thread(target=worker)
    t.start()
    try:
        assert started.wait(30)
        with pytest.raises(colony.BusyError, match="another thread"):
            sim.run(10)
    finally:
        stop.set()
        t.join(30)
    assert errors and str(errors[0]) == "stop"
    sim.run(10)  # usable again


def test_analyze_pandas_without_pandas(cli_run):
    try:
        import pandas  # noqa: F401
        pytest.skip("pandas is installed")
    except ImportError:
        pass
    with pytest.raises(ImportError, match="pip install pandas"):
        colony.analyze(cli_run, pandas=True)
