#!/usr/bin/env python3
"""The trade-off of the motile calibration: T1's expansion speed against how far each
searched set misses T2 (the Fig. 1e strip's speed) and T3 (the Fig. 1c colony's size and
cohesion), from the points.csv that `colony calibrate` writes.

    python3 scripts/calibration/tradeoff.py docs/calibration/motile-joint/points.csv \
        docs/calibration/motile-joint/tradeoff.png
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(src, dst):
    rows = list(csv.DictReader(open(src)))
    f = lambda r, k: float(r[k]) if r.get(k) not in (None, "") else math.nan  # noqa: E731
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.8), constrained_layout=True)
    for i, r in enumerate(rows):
        # Alternate label offsets: neighbouring points do not print over each other.
        off = (4, 3) if i % 2 == 0 else (4, -11)
        v1, p1 = f(r, "t1-speed.value"), f(r, "t1-bulk-pressure.value")
        t1 = v1 >= 0.2 and p1 <= -0.2
        # T2's miss as the factor by which its speed is off 0.6 σ·k_a.
        v2 = f(r, "t2-speed.value")
        miss2 = max(abs(v2), 1e-3) / 0.6
        cells, frac = f(r, "t3-cells.value"), f(r, "t3-largest-cluster.value")
        t3 = cells >= 500 and frac >= 0.9
        lab = f"γ_b*={float(r['model.gamma_b']):.3g}, R_ELJ={float(r['model.R_ELJ']):.3g}"
        kw = dict(s=70, marker="o" if t1 else "x", color="tab:red" if t3 else "tab:blue")
        a.scatter(v1, miss2, **kw)
        a.annotate(lab, (v1, miss2), fontsize=7, xytext=off, textcoords="offset points")
        b.scatter(v1, cells, **kw)
    a.set_yscale("log")
    a.axhline(1.5, color="k", ls="--", lw=1)
    a.set_xlabel("T1: non-motile strip speed (σ·k_a)")
    a.set_ylabel("T2 miss: Fig. 1e strip speed / 0.6 σ·k_a")
    a.set_title("T2 is met below the dashed line (factor 1.5)")
    b.axhline(500, color="k", ls="--", lw=1)
    b.set_xlabel("T1: non-motile strip speed (σ·k_a)")
    b.set_ylabel("T3: Fig. 1c colony cells at its end (≤ 6 t·k_a)")
    b.set_title("T3 needs ≥ 500 cells (dashed) in one cluster\n(the same sets: x is T1's speed, named on the left)", fontsize=10)
    for ax in (a, b):
        ax.axvline(0.2, color="grey", ls=":", lw=1)
    handles = [
        plt.Line2D([], [], ls="", marker="o", color="k", label="T1 met (speed ≥ 0.2, bulk P ≤ −0.2)"),
        plt.Line2D([], [], ls="", marker="x", color="k", label="T1 missed"),
        plt.Line2D([], [], ls="", marker="s", color="tab:red", label="T3 met"),
        plt.Line2D([], [], ls="", marker="s", color="tab:blue", label="T3 missed"),
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=9)
    fig.suptitle("Motile calibration over γ_b* × R_ELJ: no set meets T1, T2 and T3")
    fig.savefig(dst, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:3])
