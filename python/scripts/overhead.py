"""Overhead of a run from Python against the same run by the CLI (same config, same
threads): wall time of the whole call/process and the run loop's own wall_time_s.

    python python/scripts/overhead.py [CONFIG] [--steps N] [--repeat R]
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import colony

REPO = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser()
ap.add_argument("config", nargs="?", default=str(REPO / "crates/colony/configs/strip.toml"))
ap.add_argument("--steps", type=int, default=20000)
ap.add_argument("--repeat", type=int, default=3)
ap.add_argument("--bin", default=str(REPO / "target/release/colony"))
a = ap.parse_args()

text = Path(a.config).read_text()
rows = {"cli": [], "python (out=)": [], "python (no outputs)": []}
with tempfile.TemporaryDirectory() as tmp:
    for r in range(a.repeat):
        d = Path(tmp) / f"cli{r}"
        t = time.perf_counter()
        subprocess.run([a.bin, "run", a.config, "--steps", str(a.steps), "--out", str(d)],
                       check=True, capture_output=True)
        rows["cli"].append((time.perf_counter() - t,
                            json.loads((d / "summary.json").read_text())["wall_time_s"]))
        t = time.perf_counter()
        sim = colony.Simulation.from_toml(text)
        s = sim.run(a.steps, out=Path(tmp) / f"py{r}")
        rows["python (out=)"].append((time.perf_counter() - t, s["wall_time_s"]))
        t = time.perf_counter()
        sim = colony.Simulation.from_toml(text)
        sim.run(a.steps)
        dt = time.perf_counter() - t
        rows["python (no outputs)"].append((dt, dt))
base = min(w for w, _ in rows["cli"])
base_loop = min(l for _, l in rows["cli"])
print(f"{a.steps} steps of {a.config}, best of {a.repeat}")
for k, v in rows.items():
    w, l = min(x for x, _ in v), min(y for _, y in v)
    print(f"{k:22s} total {w:7.3f} s ({100 * (w / base - 1):+5.1f}%)   run loop {l:7.3f} s ({100 * (l / base_loop - 1):+5.1f}%)")
