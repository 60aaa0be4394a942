#!/usr/bin/env bash
# Two colony builds against each other on a noisy VM: runs A and B at the same time,
# each on a core of its own with one thread (taskset), so both see the same phase of
# the host's speed, which drifts by up to 30% over minutes on shared VMs and makes
# back-to-back timings of one build against another unreliable. Swaps the cores every
# round, and prints B/A per round and the median.
#
# usage: scripts/bench/ab.sh A_BIN B_BIN [ROUNDS (default 6)] [PARTICLES (default 20000)]
# Needs 2 idle cores. Both run `colony bench --threads 1 --steps 300 --repeat 3`.
set -euo pipefail
a=$1
b=$2
rounds=${3:-6}
n=${4:-20000}
for bin in "$a" "$b"; do
    [ -x "$bin" ] || { echo "ab.sh: $bin is not an executable" >&2; exit 2; }
done
command -v taskset >/dev/null || { echo "ab.sh: needs taskset (util-linux)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bench() { taskset -c "$1" "$2" bench --particles "$n" --threads 1 --steps 300 --repeat 3 2>/dev/null | tail -1 | cut -d, -f5; }
echo "# B/A of particle-steps/s at $n particles, A = $a, B = $b"
ratios=()
for r in $(seq "$rounds"); do
    ca=$(( r % 2 )); cb=$(( 1 - ca ))
    bench "$ca" "$a" > "$tmp/a" &
    bench "$cb" "$b" > "$tmp/b" &
    wait
    ra=$(cat "$tmp/a"); rb=$(cat "$tmp/b")
    q=$(python3 -c "print(f'{$rb / $ra:.3f}')")
    ratios+=("$q")
    echo "round $r: A $ra (core $ca), B $rb (core $cb), B/A $q"
done
python3 -c "import statistics,sys; print('median B/A', statistics.median(map(float, sys.argv[1:])))" "${ratios[@]}"
