#!/usr/bin/env python3
"""LAMMPS deck of the `colony bench` tissue, and the parsing for lammps-compare.sh.

Subcommands:
  deck DIR --particles N ...   write DIR/in.lammps, data.lmp, elj.table, growth.table
  looptime LOG                 print "atoms steps seconds procs threads" of the last run
  colony CSV                   print "particles steps seconds" of a `colony bench` table
  check LOG                    judge a --check run (temperature, bond lengths); exit 1 if bad
  summary RESULTS.csv          the comparison table (fastest repeat of each code)

The model is that of docs/model.md at the defaults of `colony bench` (preset v0.2, all in
simulation units σ = ε = m = 1). What LAMMPS cannot run is left out, so it does less
work per step than colony (see README.md beside this file):
  - the within-cell DPD (γ_c: dissipative and random force between a cell's two particles),
  - the second dissipative pass of DPD-VV (LAMMPS integrates with plain velocity Verlet),
  - the polarity's rotational diffusion (each cell keeps the direction it starts with),
  - division and apoptosis (the particle count is fixed; a cell stops growing at r_c).
Only the standard library is used, so any python3 >= 3.8 runs it.
"""

import argparse
import csv
import math
import random
import re
import sys
from pathlib import Path

# Defaults of `colony bench` in simulation units (docs/model.md, section 11).
G = 16.4  # growth force, ε/σ
EPS = 2.0  # ELJ depth
KBT = 0.1
GAMMA_T = 50.0  # between-cell DPD friction (γ_t* = 0.5)
GAMMA_B = 22.36  # substrate friction (γ_b* = 0.2236)
V0 = 0.1  # motility speed (v0* = 10 in `colony bench`)
MASS = 1.0
R_PP = 2.8  # pair cutoff (ELJ and DPD weight)
SIGMA_BAR = 0.3  # ELJ plateau width
R_M = 2.0 ** (1.0 / 6.0)  # LJ minimum
R_C = 1.27  # division length: no colony cell is longer
DT = 1e-3
SKIN = 0.3  # run.skin
JITTER = 0.05  # init.jitter

# Tables. The ELJ table is tabulated in r² with as many points as `pair_style table
# linear` uses, so LAMMPS takes the file's values as they are (no spline of the kinks).
ELJ_POINTS = 20000
ELJ_INNER = 0.5  # σ: below it the repulsion is ~1e6 ε/σ, a blow-up; LAMMPS stops there
# Growth: constant G up to r_c, then a stiff spring (a cell LAMMPS cannot divide stops
# at about r_c + G/K_CAP instead of stretching without bound).
K_CAP = 1000.0  # ε/σ²: Δt·√(2K/m) = 0.045, well inside the integrator's stability
BOND_MAX = 2.5
BOND_POINTS = 2501


def elj(r):
    """ELJ energy and force (−dV/dr) at distance r (docs/model.md, section 3)."""

    def lj(s):
        i6 = s**-6
        return 4 * EPS * (i6 * i6 - i6), 4 * EPS * (12 * i6 * i6 - 6 * i6) / s

    if r < R_M:
        return lj(r)
    if r < R_M + SIGMA_BAR:
        return -EPS, 0.0
    return lj(r - SIGMA_BAR)


def write_elj_table(path):
    lo2, hi2 = ELJ_INNER**2, R_PP**2
    with open(path, "w") as f:
        f.write(
            "# ELJ of colony (docs/model.md §3): LJ below r_m, -eps on the plateau,\n"
            f"# LJ of r - {SIGMA_BAR} beyond; eps = {EPS}, cut at R_PP = {R_PP} unshifted\n\n"
        )
        f.write(f"ELJ\nN {ELJ_POINTS} RSQ {ELJ_INNER} {R_PP}\n\n")
        for i in range(ELJ_POINTS):
            r = math.sqrt(lo2 + (hi2 - lo2) * i / (ELJ_POINTS - 1))
            if i == ELJ_POINTS - 1:
                r = R_PP  # exactly the cutoff, so LAMMPS uses the file's points as given
            e, fr = elj(r)
            f.write(f"{i + 1} {r:.16g} {e:.16g} {fr:.16g}\n")


def write_growth_table(path):
    with open(path, "w") as f:
        f.write(
            f"# growth of a cell: constant force G = {G} pushing its two particles apart,\n"
            f"# up to r_c = {R_C}, then a spring K = {K_CAP} (LAMMPS cannot divide the cell)\n\n"
        )
        f.write(f"GROWTH\nN {BOND_POINTS}\n\n")
        for i in range(BOND_POINTS):
            r = BOND_MAX * i / (BOND_POINTS - 1)
            e, fr = -G * r, G
            if r > R_C:
                e += 0.5 * K_CAP * (r - R_C) ** 2
                fr -= K_CAP * (r - R_C)
            f.write(f"{i + 1} {r:.16g} {e:.16g} {fr:.16g}\n")


def fit(length, spacing):
    """colony's lattice fit (init.rs): an even number of rows or columns filling `length`."""
    n = max(math.floor(length / spacing / 2.0 + 0.5), 1) * 2
    return n, length / n


def lattice(n_particles, density, seed):
    """The initial state of `colony bench` (init.kind = "fill"): a triangular lattice at
    2·density particles/σ², neighbouring sites paired along x into cells, each site
    jittered by up to 0.05σ, Maxwell velocities at k_BT, a uniform polarity per cell.
    The same construction as colony's, with Python's random numbers."""
    area = n_particles / (2.0 * density)
    side = math.sqrt(area)
    a = math.sqrt(2.0 / (math.sqrt(3.0) * 2.0 * density))
    b = a * math.sqrt(3.0) / 2.0
    nx, ax = fit(side, a)
    ny, by = fit(side, b)
    x0 = y0 = -side / 2.0
    rng = random.Random(seed)
    vs = math.sqrt(KBT / MASS)

    def wrap(x):
        return (x + side / 2.0) % side - side / 2.0

    cells = []
    for j in range(ny):
        shift = 0.5 * ax if j % 2 == 1 else 0.0
        y = y0 + (j + 0.5) * by
        for k in range(nx // 2):
            xa = x0 + 2 * k * ax + shift + 0.25 * ax
            parts = []
            for x in (xa, xa + ax):
                px = wrap(x + JITTER * (2 * rng.random() - 1))
                py = wrap(y + JITTER * (2 * rng.random() - 1))
                parts.append((px, py, vs * rng.gauss(0, 1), vs * rng.gauss(0, 1)))
            cells.append((parts, rng.uniform(0.0, 2.0 * math.pi)))
    return side, cells


def write_data(path, side, cells):
    n = 2 * len(cells)
    h = side / 2.0
    fm = GAMMA_B * V0  # motility force on each particle (motility_force = "particle")
    atoms, vels, bonds, mot = [], [], [], []
    for c, (parts, theta) in enumerate(cells):
        for k, (x, y, vx, vy) in enumerate(parts):
            i = 2 * c + k + 1
            atoms.append(f"{i} {c + 1} 1 {x:.12g} {y:.12g} 0")
            vels.append(f"{i} {vx:.12g} {vy:.12g} 0")
            mot.append(f"{i} {fm * math.cos(theta):.12g} {fm * math.sin(theta):.12g}")
        bonds.append(f"{c + 1} 1 {2 * c + 1} {2 * c + 2}")
    with open(path, "w") as f:
        f.write(f"colony bench tissue: {len(cells)} cells on colony's lattice\n\n")
        f.write(f"{n} atoms\n{len(cells)} bonds\n1 atom types\n1 bond types\n\n")
        f.write(f"{-h:.16g} {h:.16g} xlo xhi\n{-h:.16g} {h:.16g} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write(f"Masses\n\n1 {MASS}\n\n")
        f.write("Atoms # bond\n\n" + "\n".join(atoms) + "\n\n")
        f.write("Velocities\n\n" + "\n".join(vels) + "\n\n")
        f.write("Bonds\n\n" + "\n".join(bonds) + "\n\n")
        f.write("Motility\n\n" + "\n".join(mot) + "\n")
    return n


DECK = """\
# colony bench tissue in LAMMPS (written by scripts/bench/lammps_deck.py).
# Left out, as LAMMPS cannot run them: the within-cell DPD, DPD-VV's second dissipative
# pass, the polarity's rotational diffusion, division and apoptosis.
units           lj
dimension       2
boundary        p p p
atom_style      bond
newton          on
comm_modify     vel yes                  # dpd/tstat needs the ghosts' velocities
timestep        {dt}

# Each particle's motility force γ_b v0 p(θ) of its cell, fixed for the run.
fix             mot all property/atom d_mx d_my
read_data       data.lmp fix mot NULL Motility

# The two particles of a cell see no pair term of each other, only their bond (growth).
special_bonds   lj 0.0 0.0 0.0
bond_style      table linear {bond_points}
bond_coeff      1 growth.table GROWTH   # its warning of forces "inconsistent with -dE/dr"
                                         # is rounding: E is linear in r up to r_c

# Between cells, for r < R_PP: ELJ (tabulated) + DPD dissipative and random forces,
# weight w = 1 - r/R_PP (dpd/tstat's), friction γ_t, at k_BT.
pair_style      hybrid/overlay table linear {elj_points} dpd/tstat {kbt} {kbt} {r_pp} {seed_dpd}
pair_coeff      1 1 table elj.table ELJ {r_pp}
pair_coeff      1 1 dpd/tstat {gamma_t} {r_pp}

neighbor        {skin} bin
neigh_modify    delay 0 every 1 check yes

# Substrate friction -γ_b v and its noise (damp = m/γ_b), velocity Verlet, motility, 2D.
fix             nve all nve
fix             sub all langevin {kbt} {kbt} {damp} {seed_langevin}
variable        mx atom d_mx
variable        my atom d_my
fix             push all addforce v_mx v_my 0.0
fix             2d all enforce2d
{thermo}
run             {warmup}
run             {steps}
"""

THERMO_TIMING = """\
thermo_style    custom step temp pe press
thermo          0"""

THERMO_CHECK = """\
compute         blen all bond/local dist
compute         bmax all reduce max c_blen inputs local
compute         bavg all reduce ave c_blen inputs local
thermo_style    custom step temp pe press c_bavg c_bmax
thermo_modify   norm yes
thermo          {every}"""


def cmd_deck(a):
    out = Path(a.dir)
    out.mkdir(parents=True, exist_ok=True)
    side, cells = lattice(a.particles, a.density, a.seed)
    n = write_data(out / "data.lmp", side, cells)
    write_elj_table(out / "elj.table")
    write_growth_table(out / "growth.table")
    thermo = THERMO_CHECK.format(every=a.check_every) if a.check_every else THERMO_TIMING
    (out / "in.lammps").write_text(
        DECK.format(
            dt=DT,
            bond_points=BOND_POINTS,
            elj_points=ELJ_POINTS,
            kbt=KBT,
            r_pp=R_PP,
            gamma_t=GAMMA_T,
            damp=f"{MASS / GAMMA_B:.10g}",
            skin=SKIN,
            seed_dpd=a.seed + 1000,
            seed_langevin=a.seed + 2000,
            thermo=thermo,
            warmup=a.warmup,
            steps=a.steps,
        )
    )
    print(f"{n} {side:.6f}")


LOOP = re.compile(
    r"Loop time of (\S+) on (\d+) procs?(?: \((\d+) threads?\))? for (\d+) steps with (\d+) atoms"
)


def cmd_looptime(a):
    text = Path(a.log).read_text(errors="replace")
    runs = LOOP.findall(text)
    if not runs:
        sys.exit(f"{a.log}: no 'Loop time' line (did LAMMPS stop with an error?)")
    secs, procs, _, steps, atoms = runs[-1]
    threads = 1
    m = re.findall(r"MPI tasks x (\d+) OpenMP threads", text)
    if m:
        threads = int(m[-1])
    print(f"{atoms} {steps} {secs} {procs} {threads}")


def cmd_colony(a):
    for line in Path(a.csv).read_text().splitlines():
        f = line.split(",")
        if len(f) >= 4 and f[0].isdigit():
            print(f"{f[0]} {f[2]} {f[3]}")
            return
    sys.exit(f"{a.csv}: no result line from colony bench")


def cmd_check(a):
    text = Path(a.log).read_text(errors="replace")
    if "ERROR" in text:
        err = next(line for line in text.splitlines() if "ERROR" in line)
        print(f"check: FAIL: LAMMPS stopped: {err.strip()}")
        sys.exit(1)
    rows = []
    header = None
    for line in text.splitlines():
        f = line.split()
        if f[:2] == ["Step", "Temp"]:
            header = f
            continue
        if header and len(f) == len(header):
            try:
                row = [float(x) for x in f]
                # A run repeats the last step of the one before it.
                if not rows or row[0] > rows[-1][0]:
                    rows.append(row)
            except ValueError:
                header = None
        elif header:
            header = None
    if not rows:
        print("check: FAIL: no thermo output")
        sys.exit(1)
    print(f"{'step':>8} {'k_BT':>8} {'pe/atom':>9} {'press':>9} {'<bond>':>7} {'max bond':>8}")
    for r in rows:
        print(f"{int(r[0]):8d} {r[1]:8.4f} {r[2]:9.4f} {r[3]:9.3f} {r[4]:7.4f} {r[5]:8.4f}")
    # The second half of the run, after the start from the lattice has relaxed.
    late = [r for r in rows if r[0] >= rows[-1][0] / 2]
    temp = sum(r[1] for r in late) / len(late)
    bmax = max(r[5] for r in rows)
    finite = all(math.isfinite(x) for r in rows for x in r)
    problems = []
    if not finite:
        problems.append("a value is not finite")
    if abs(temp - KBT) > a.tolerance * KBT:
        problems.append(f"mean k_BT {temp:.4f} is more than {a.tolerance:.0%} from {KBT}")
    if bmax > R_C + 0.1:
        problems.append(f"a cell is {bmax:.3f}σ long (the growth stops near {R_C}σ)")
    verdict = "OK" if not problems else "FAIL: " + "; ".join(problems)
    print(
        f"check: mean k_BT over steps {int(late[0][0])}-{int(rows[-1][0])}: {temp:.4f} "
        f"(target {KBT}; {100 * (temp / KBT - 1):+.1f}%), longest cell {bmax:.4f}σ: {verdict}"
    )
    sys.exit(0 if not problems else 1)


def cmd_summary(a):
    best = {}
    with open(a.results) as f:
        for row in csv.DictReader(f):
            key = (int(row["size"]), int(row["threads"]))
            rate = float(row["particle_steps_per_s"])
            d = best.setdefault(key, {})
            code = row["code"]
            d[code] = max(d.get(code, 0.0), rate)
            d[code + "_n"] = d.get(code + "_n", 0) + 1
    print(
        f"{'particles':>9} {'threads':>7} {'colony (p-steps/s)':>18} "
        f"{'LAMMPS (p-steps/s)':>18} {'colony/LAMMPS':>13}"
    )
    for (size, threads), d in sorted(best.items()):
        c, lmp = d.get("colony", math.nan), d.get("lammps", math.nan)
        ratio = c / lmp if lmp > 0 else math.nan
        print(f"{size:>9} {threads:>7} {c:>18.3e} {lmp:>18.3e} {ratio:>13.2f}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("deck", help="write the LAMMPS deck, data file and tables")
    d.add_argument("dir")
    d.add_argument("--particles", type=int, required=True)
    d.add_argument("--density", type=float, default=0.5, help="cells/σ² (default 0.5)")
    d.add_argument("--seed", type=int, default=1)
    d.add_argument("--warmup", type=int, default=100, help="untimed steps")
    d.add_argument("--steps", type=int, default=300, help="timed steps")
    d.add_argument(
        "--check-every", type=int, default=0, help="thermo output every K steps (check mode)"
    )
    d.set_defaults(fn=cmd_deck)
    lt = sub.add_parser("looptime")
    lt.add_argument("log")
    lt.set_defaults(fn=cmd_looptime)
    co = sub.add_parser("colony")
    co.add_argument("csv")
    co.set_defaults(fn=cmd_colony)
    ch = sub.add_parser("check")
    ch.add_argument("log")
    ch.add_argument("--tolerance", type=float, default=0.1, help="relative, default 0.1")
    ch.set_defaults(fn=cmd_check)
    su = sub.add_parser("summary")
    su.add_argument("results")
    su.set_defaults(fn=cmd_summary)
    a = p.parse_args()
    if a.cmd == "deck":
        if a.particles < 2:
            p.error(f"--particles {a.particles}: at least 2 (one cell)")
        if not 0 < a.density <= 1.2:
            p.error(f"--density {a.density}: 0 < density <= 1.2 cells/σ²")
        if a.warmup < 0 or a.steps < 1:
            p.error("--warmup >= 0 and --steps >= 1")
        side = math.sqrt(a.particles / (2 * a.density))
        if side < 2 * (R_PP + SKIN):
            n_min = math.ceil(2 * a.density * (2 * (R_PP + SKIN)) ** 2)
            p.error(f"--particles {a.particles}: the box would be {side:.2f}σ wide; give >= {n_min}")
    a.fn(a)


if __name__ == "__main__":
    main()
