"""Shared fixtures: the CLI binary and a small strip config (a few hundred steps)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# A strip of about 80 cells: fast (well under a second per run), with division, noise
# and in-run measurements.
STRIP = """
[run]
steps = 400
dt = 1e-3
seed = 7

[model]
units = "reduced"
G = 16.4
epsilon = 2.0
v0 = 0.0

[geometry]
kind = "strip"
Ly = 15.0

[init]
kind = "band"
width = 10.0
density = 0.5

[output]
trajectory_every = 100
timeseries_every = 50

[measure]
every = 20
bin_width = 1.0
"""


def bulk_config(measure):
    """A small bulk measurement of P_H alone, `measure` long (in 1/k_a)."""
    return f"""
[run]
seed = 4
[model]
G = 18.0
epsilon = 1.0
[bulk]
box = [12.0, 12.0]
relax_max = 0.5
measure = {measure}
p_h_only = true
"""


def _binary():
    env = os.environ.get("COLONY_BIN")
    if env:
        return Path(env)
    for p in (REPO / "target" / "release" / "colony", shutil.which("colony")):
        if p and Path(p).exists():
            return Path(p)
    return None


@pytest.fixture(scope="session")
def colony_bin():
    b = _binary()
    if b is None:
        pytest.skip("no colony binary: build it with `cargo build --release` or set COLONY_BIN")
    return b


@pytest.fixture
def strip_toml(tmp_path):
    p = tmp_path / "strip.toml"
    p.write_text(STRIP)
    return p


def run_cli(colony_bin, *args, check=True):
    r = subprocess.run(
        [str(colony_bin), *map(str, args)], capture_output=True, text=True, timeout=120
    )
    if check and r.returncode != 0:
        raise AssertionError(f"colony {' '.join(map(str, args))} failed:\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli_run(colony_bin, tmp_path_factory):
    """The strip run by the CLI, once per session."""
    d = tmp_path_factory.mktemp("cli")
    cfg = d / "strip.toml"
    cfg.write_text(STRIP)
    run_cli(colony_bin, "run", cfg, "--out", d / "run", "--threads", "2")
    return d / "run"
