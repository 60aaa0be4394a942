#!/usr/bin/env bash
# What the storage order of the cells costs. A colony grown by division holds its cells
# in birth order, scattered over the (spatially sorted) particle arrays; `colony bench`
# starts from a lattice whose cells are already in spatial order and cannot show it.
# This writes a bulk tissue of N particles, shuffles the order of its cells in the GSD
# file (python `gsd`; particles and physics untouched), and runs builds A and B from
# that frame at the same time, each on a core of its own with one thread, cores
# swapped every round (as ab.sh). Prints particle-steps/s and B/A per round, and
# whether the two time series agree to the byte.
#
# usage: scripts/bench/cell-order.sh A_BIN B_BIN [ROUNDS (default 2)] [PARTICLES (default 200000)]
set -euo pipefail
a=$1
b=$2
rounds=${3:-2}
n=${4:-200000}
steps=300
for bin in "$a" "$b"; do
    [ -x "$bin" ] || { echo "cell-order.sh: $bin is not an executable" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Bulk tissue at 0.6 cells/σ² (as colony bench), a square box holding n/2 cells.
l=$(python3 -c "print(f'{($n / 2 / 0.6) ** 0.5:.4f}')")
cat > "$tmp/make.toml" <<TOML
[run]
steps = 1
[geometry]
kind = "bulk"
Lx = $l
Ly = $l
[init]
kind = "fill"
density = 0.6
[output]
trajectory_every = 1
timeseries_every = 1
TOML
"$a" run "$tmp/make.toml" --out "$tmp/make" --threads 2 >/dev/null 2>&1
python3 - "$tmp/make/trajectory.gsd" "$tmp/shuffled.gsd" <<'PY'
import sys
import gsd.fl
import numpy as np

src, dst = sys.argv[1:]
with gsd.fl.open(src, "r") as f:
    last = f.nframes - 1
    names = f.find_matching_chunk_names("")
    chunks = {k: f.read_chunk(last, k) for k in names if f.chunk_exists(last, k)}
    app, schema, version = f.application, f.schema, f.schema_version
perm = np.random.default_rng(1).permutation(len(chunks["log/cells/id"]))
for k in list(chunks):
    if k.startswith("log/cells/"):
        chunks[k] = np.ascontiguousarray(chunks[k][perm])
with gsd.fl.open(dst, "x", application=app, schema=schema, schema_version=version) as f:
    for k, v in chunks.items():
        f.write_chunk(k, v)
    f.end_frame()
PY
cat > "$tmp/run.toml" <<TOML
[run]
steps = $steps
[geometry]
kind = "bulk"
Lx = $l
Ly = $l
[init]
kind = "frame"
file = "$tmp/shuffled.gsd"
[output]
trajectory_every = 0
timeseries_every = 100
TOML
rate() { python3 -c "import json; print(f\"{json.load(open('$1/summary.json'))['particle_steps_per_s']:.3e}\")"; }
echo "# B/A of particle-steps/s, bulk tissue of $n particles with its cells shuffled, $steps steps, A = $a, B = $b"
for r in $(seq "$rounds"); do
    ca=$((r % 2)); cb=$((1 - ca))
    rm -rf "$tmp/a" "$tmp/b"
    taskset -c "$ca" "$a" run "$tmp/run.toml" --out "$tmp/a" --threads 1 >/dev/null 2>&1 &
    taskset -c "$cb" "$b" run "$tmp/run.toml" --out "$tmp/b" --threads 1 >/dev/null 2>&1 &
    wait
    ra=$(rate "$tmp/a"); rb=$(rate "$tmp/b")
    same=$(cmp -s "$tmp/a/timeseries.csv" "$tmp/b/timeseries.csv" && echo "time series identical" || echo "time series differ")
    echo "round $r: A $ra (core $ca), B $rb (core $cb), B/A $(python3 -c "print(f'{$rb / $ra:.3f}')"), $same"
done
