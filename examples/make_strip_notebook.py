"""Writes examples/strip.ipynb (the cells below) and, with --execute, runs it in place
with nbclient, keeping its outputs and saving its figures to examples/figures/."""

import sys
from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).resolve().parent

cells = [
    ("md", """# A growing strip from Python

Runs a short non-motile strip (ε* = 2, G* = 22, the first release's defaults as in
`docs/figures/strip-G22-eps2.toml`, shortened to 0.3 t·k_a), measures its pressure and
velocity profiles in the front frame, draws them over the continuum theory of the bulk
numbers in `docs/figures/bulk-G22-eps2.json`, and looks at the last snapshot. About 10 s."""),
    ("code", """import json, tempfile
from pathlib import Path
import numpy as np
import matplotlib.pyplot as plt
import colony

repo = Path.cwd().resolve()
while not (repo / "docs" / "figures").exists():
    repo = repo.parent
figs = repo / "examples" / "figures"
figs.mkdir(exist_ok=True)
print("colony", colony.__version__)"""),
    ("code", """config = {
    "run": {"duration": 0.3, "seed": 2},
    "model": {"preset": "v0.1", "units": "reduced", "G": 22.0, "epsilon": 2.0, "v0": 0.0},
    "geometry": {"kind": "strip", "Ly": 15.0},
    "init": {"kind": "band", "width": 10.0, "density": 0.6},
    "output": {"trajectory_every": 1000, "timeseries_every": 1000},
    "measure": {"every": 100, "bin_width": 1.0, "stress_assignment": "bond", "window": [0.15, 0.3]},
}
sim = colony.Simulation.from_dict(config)
out = Path(tempfile.mkdtemp()) / "strip"
summary = sim.run(out=out)   # progress=True shows a tqdm bar
print(summary["status"], sim.step, "steps,", sim.cells, "cells,", f"{summary['wall_time_s']:.1f} s")"""),
    ("code", """res = colony.analyze(out)          # the numbers of `colony analyze`
ph = res["phases"]
sp = ph["speed"]["value"]
print("phase", ph["phase"].get("phase"), f"({ph['phase']['name']})",
      f"| speed {sp['value']:.2f} ± {sp['error']:.2f} {ph['speed']['unit']}")
P, V = res["front_P_x"], res["front_v_out"]"""),
    ("code", """bulk = json.loads((repo / "docs/figures/bulk-G22-eps2.json").read_text())["theory_input"]
k_a = bulk["k_a"]
vs = ph["units"]["v_scale"]
speed = (sp["value"] / vs, sp["error"] / vs)
x0 = ph["window"]["front_mean"]["half_width"]
th = colony.theory.predict(bulk["p_h"], bulk["rho"], bulk["kappa"], bulk["gamma"], k_a,
                           speed=speed, x0=x0, depth=x0)
t = th["table"]
fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
# Front profiles are binned by distance from the front; the theory's u = x − x0 = −distance.
ax[0].errorbar(-P["bin_centre"], P["value"], P["error"], fmt="o", ms=3, label="measured")
ax[0].plot(t["x_minus_x0"], t["p_x"], "--", label=f"theory ({th['phase']['phase']})")
ax[0].set(xlabel="x − x0 (σ)", ylabel="P_x (ε/σ²)")
ax[1].errorbar(-V["bin_centre"], V["value"], V["error"], fmt="o", ms=3, label="measured")
ax[1].plot(t["x_minus_x0"], t["v"], ":", label="theory")  # tables: σ·k_a
ax[1].set(xlabel="x − x0 (σ)", ylabel="v (σ·k_a)")
for a in ax:
    a.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, frameon=False)  # above the data
fig.tight_layout()
fig.savefig(figs / "strip-profiles.png", dpi=100)
plt.show()"""),
    ("code", """snap = sim.snapshot()
fig, ax = plt.subplots(figsize=(6, 3))
age = sim.step - snap.cells_birth_step[snap.cell_index]
sc = ax.scatter(snap.position[:, 0], snap.position[:, 1], c=age, s=12, cmap="viridis")
ax.set_aspect("equal"); ax.set(xlabel="x (σ)", ylabel="y (σ)")
fig.colorbar(sc, label="cell age (steps)")
fig.tight_layout()
fig.savefig(figs / "strip-snapshot.png", dpi=100)
plt.show()
try:
    import freud
    box, pts = snap.to_freud()
    rdf = freud.density.RDF(bins=50, r_max=4.0).compute(system=(box, pts))
    print("g(r) peak at r =", rdf.bin_centers[np.argmax(rdf.rdf)])
except ImportError:
    print("freud-analysis is not installed: no g(r)")"""),
    ("md", """The growth as a movie: `colony.movie` is `colony movie` (one frame per trajectory frame,
an MP4 when ffmpeg is installed, else a GIF), here coloured by the local pressure; it needs
the `colony` command line (on the PATH, or in `COLONY_BIN`)."""),
    ("code", """import os
if "COLONY_BIN" not in os.environ and (repo / "target/release/colony").exists():
    os.environ["COLONY_BIN"] = str(repo / "target/release/colony")   # a build in this checkout
# Every third frame, small, to keep this notebook light (stride=1 gives every frame).
m = colony.movie(out, out=Path(tempfile.mkdtemp()) / "strip.gif", color="pressure",
                 size=(480, 440), stride=3)
print(m.frames, "frames of the trajectory's", colony.n_frames(out / "trajectory.gsd"))
m"""),
]

nb = nbf.v4.new_notebook()
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nb.cells = [nbf.v4.new_markdown_cell(s) if k == "md" else nbf.v4.new_code_cell(s) for k, s in cells]
path = HERE / "strip.ipynb"
if "--execute" in sys.argv:
    from nbclient import NotebookClient

    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(HERE)}}).execute()
nbf.write(nb, path)
print("wrote", path)
