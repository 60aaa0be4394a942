"""Ctrl-C in every Python entry point: a real SIGINT sent to a Python process that is
inside a long call. Each must stop early with KeyboardInterrupt and leave a state that
continues (and, for a run directory, a summary and a last frame to restart from)."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from conftest import STRIP, bulk_config

HERE = Path(__file__).resolve().parent

PRELUDE = f"""
import json, os, sys, time
from pathlib import Path
import colony
STRIP = {STRIP!r}
def ready():
    print("READY", time.time(), flush=True)
def report(**kw):
    print("RESULT " + json.dumps(kw), flush=True)
"""


def interrupt(body, tmp_path, delay=0.4, timeout=60):
    """Runs ``body`` in a fresh Python; SIGINT ``delay`` s after it prints READY.
    Returns (the child's RESULT dict, seconds from the signal to the child catching it)."""
    script = PRELUDE + textwrap.dedent(body)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    p = subprocess.Popen(
        [sys.executable, "-c", script], cwd=tmp_path, env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        line = p.stdout.readline()
        assert line.startswith("READY"), line + p.stderr.read()
        time.sleep(delay)
        t_sig = time.time()
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=timeout)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 0, err
    res = [json.loads(l[7:]) for l in out.splitlines() if l.startswith("RESULT ")]
    assert res, out + err
    r = res[-1]
    lag = r["caught"] - t_sig
    print(f"[stopped {lag * 1000:.0f} ms after SIGINT]", end=" ")  # shown with pytest -s
    return r, lag


def test_sigint_stops_a_plain_run(tmp_path):
    r, lag = interrupt("""
        sim = colony.Simulation.from_toml(STRIP)
        try:
            ready()  # inside: a signal that lands early is still caught
            sim.run(10**7)
        except KeyboardInterrupt:
            caught = time.time()
        n = sim.step
        sim.run(10)  # continues from the consistent state
        report(caught=caught, step=n, after=sim.step)
    """, tmp_path)
    assert 0 < r["step"] < 10**7 and r["after"] == r["step"] + 10
    assert lag < 0.5, f"stopped {lag:.2f} s after SIGINT"


def test_sigint_stops_a_run_into_a_directory_and_it_restarts(tmp_path):
    """The call the example notebook makes: run(out=...)."""
    r, lag = interrupt("""
        sim = colony.Simulation.from_dict({"run": {"steps": 10**6, "dt": 1e-3, "seed": 7},
            "geometry": {"kind": "strip", "Ly": 15.0}, "init": {"kind": "band", "width": 10.0},
            "output": {"trajectory_every": 5000}})
        try:
            ready()  # inside: a signal that lands early is still caught
            sim.run(out="run")
        except KeyboardInterrupt as e:
            caught = time.time()
            summary = e.summary
        n = sim.step
        on_disk = json.loads(Path("run/summary.json").read_text())
        last = colony.read_frame("run/trajectory.gsd", -1).step
        again = colony.Simulation.from_gsd("run")  # as colony run --restart run
        more = sim.run(50, out="run")  # appends to the same directory
        report(caught=caught, step=n, status=on_disk["status"], final=on_disk["final_step"],
               exc_status=summary["status"], last_frame=last, restarted=again.step,
               more=more["final_step"], more_status=more["status"])
    """, tmp_path)
    assert 0 < r["step"] < 10**6
    assert r["status"] == r["exc_status"] == "interrupted" and r["final"] == r["step"]
    # The directory keeps its periodic frames: a restart continues from the last one.
    assert r["last_frame"] == r["restarted"] == r["step"] // 5000 * 5000
    assert r["more"] == r["step"] + 50 and r["more_status"] == "completed"
    assert lag < 0.5, f"stopped {lag:.2f} s after SIGINT"


def test_sigint_stops_a_run_with_operations(tmp_path):
    r, lag = interrupt("""
        sim = colony.Simulation.from_toml(STRIP)
        sim.operations += colony.write.GSD(trigger=50, filename="t.gsd")
        sim.operations += colony.write.Table(trigger=10, filename="t.csv")
        sim.operations += colony.measure.Measure("m", stop=10**7)
        seen = []
        sim.operations += colony.Callback(lambda s: seen.append(s.step), trigger=1000)
        try:
            ready()  # inside: a signal that lands early is still caught
            sim.run(10**7, check_every=10**6)  # one long engine call
        except KeyboardInterrupt:
            caught = time.time()
        n = sim.step
        sim.run(5)
        frames = colony.n_frames("t.gsd")
        rows = Path("t.csv").read_text().splitlines()
        report(caught=caught, step=n, after=sim.step, frames=frames,
               last_row=int(rows[-1].split(",")[0]))
    """, tmp_path)
    assert 0 < r["step"] < 10**7 and r["after"] == r["step"] + 5
    assert r["frames"] == r["after"] // 50 + 1
    assert r["last_row"] == r["after"] // 10 * 10
    assert lag < 0.5, f"stopped {lag:.2f} s after SIGINT"


BULK = bulk_config(400.0)


def test_sigint_stops_bulk(tmp_path):
    r, lag = interrupt(f"""
        t0 = time.time()
        try:
            ready()  # inside: a signal that lands early is still caught
            colony.bulk.measure({BULK!r}, out="bulk")
            done = True
        except KeyboardInterrupt:
            caught = time.time()
            done = False
        report(caught=caught, done=done, written=Path("bulk/bulk.json").exists())
    """, tmp_path, delay=0.8)
    assert not r["done"] and not r["written"]
    # Within one block of the run (0.7 s on a loaded 2-core machine); the whole
    # measurement would take many minutes.
    assert lag < 3.0, f"stopped {lag:.2f} s after SIGINT"


def test_sigint_stops_analyze(tmp_path):
    r, lag = interrupt("""
        # 600 frames: about 1 s of analysis on a fast machine, several on a loaded one.
        sim = colony.Simulation.from_dict({"run": {"steps": 1200, "seed": 1},
            "geometry": {"kind": "bulk", "Lx": 40.0, "Ly": 40.0}, "init": {"kind": "fill"},
            "output": {"trajectory_every": 2}, "measure": {"every": 2}})
        sim.run(out="run", plots=False)
        t = time.time()
        colony.analyze("run", "a1")
        full = time.time() - t
        t0 = time.time()
        try:
            ready()  # inside: a signal that lands early is still caught
            colony.analyze("run", "a2")
        except KeyboardInterrupt:
            caught = time.time()
        report(caught=caught, full=full, inside=caught - t0,
               written=Path("a2").exists() and any(Path("a2").iterdir()))
    """, tmp_path, delay=0.2)
    print(f"[analysis {r['full']:.2f} s]", end=" ")
    assert r["full"] > 0.6, f"the analysis took {r['full']:.2f} s: too short to test"
    assert r["inside"] < 0.8 * r["full"] and not r["written"]
    assert lag < 0.5, f"stopped {lag:.2f} s after SIGINT"
