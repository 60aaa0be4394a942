#!/usr/bin/env bash
# Instructions per particle-step of `colony bench` (one thread, 20 000 particles), from
# valgrind's cachegrind: the difference of a 120-step and a 20-step run over 100, so the
# set-up cancels. Unlike a timing it does not depend on the machine's load, which makes
# it the measure to compare two builds of a kernel with (it counts instructions, not
# cycles: confirm a win in time with scripts/bench/ab.sh).
#
# usage: scripts/bench/instructions.sh [COLONY_BIN (default target/release/colony)] [bench args...]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=${1:-$here/../../target/release/colony}
shift || true
command -v valgrind >/dev/null || { echo "instructions.sh: needs valgrind" >&2; exit 2; }
# Prints "instructions particles" of one run.
count() {
    valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null \
        "$bin" bench --particles 20000 --threads 1 --warmup 20 --steps "$1" "${@:2}" 2>&1 \
        | awk -F'[ ,]+' '/I *refs/ {for (k = 1; k <= NF; k++) if ($k ~ /^[0-9]+$/) ir = ir $k}
                         /^[0-9]+,1,/ {n = $1} END {print ir, n}'
}
read -r lo _ < <(count 20 "$@")
read -r hi n < <(count 120 "$@")
python3 -c "print(f'{($hi - $lo) / 100 / $n:.0f} instructions per particle-step ($n particles)')"
