#!/usr/bin/env bash
# Do two threads pay on the paper's small systems? Times `colony bench` (bulk tissue) at
# 400 to 200 000 particles and a 2000-particle strip (`colony run`, growing, no output
# but the last frame; its summary's particle-steps/s) on 1 and on 2 threads, alternating the thread counts, and prints
# the speed-up of 2 threads over 1 for each. Run it on an otherwise idle machine.
#
#   scripts/bench/threads.sh [--quick]      (COLONY=path/to/colony to pick a binary)
set -euo pipefail
colony=${COLONY:-colony}
sizes=(400 1000 2000 5000 20000 200000)
steps=400
strip_steps=10000
rounds=2
# The strip is one run per round (no --repeat), so it gets more rounds: load on a shared
# VM only ever slows a run, and the best of four comes nearer the undisturbed speed.
strip_rounds=4
if [[ ${1:-} == --quick ]]; then
    sizes=(400 2000)
    steps=100
    strip_steps=1000
    rounds=1
    strip_rounds=1
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "# $("$colony" --version), $(nproc) logical CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "# bulk tissue (colony bench, fastest of 3 per round, $rounds rounds alternating 1 and 2 threads)"
echo "case,particles,threads,particle_steps_per_s"
best() { sort -t, -k2 -g | tail -1 | cut -d, -f2; }
declare -A ps
for n in "${sizes[@]}"; do
    s=$steps
    ((n >= 100000)) && s=$((steps / 4))
    for ((r = 0; r < rounds; r++)); do
        for t in 1 2; do
            v=$("$colony" bench --particles "$n" --threads "$t" --steps "$s" --repeat 3 2>/dev/null |
                grep -v '^#' | tail -1 | awk -F, '{print $1 "," $5}')
            echo "bulk,${v%%,*},$t,${v#*,}"
            ps[bulk-$n-$t]="${ps[bulk-$n-$t]:-}${v#*,}"$'\n'
        done
    done
done

# A strip of about 1000 cells (2000 particles): 15σ across, a band 133σ long at 0.5 cells/σ².
cat > "$work/strip.toml" <<TOML
[geometry]
kind = "strip"
Ly = 15.0
[init]
kind = "band"
width = 133.0
density = 0.5
[output]
trajectory_every = 0
timeseries_every = 1000
TOML
for ((r = 0; r < strip_rounds; r++)); do
    for t in 1 2; do
        rm -rf "$work/out"
        "$colony" run "$work/strip.toml" --out "$work/out" --threads "$t" --steps "$strip_steps" >/dev/null 2>&1
        # The rate, and where the time went (summary.json's phase_seconds).
        read -r n v phases < <(python3 -c "import json; d = json.load(open('$work/out/summary.json')); print(d['particles'], f\"{d['particle_steps_per_s']:.3e}\", ', '.join(f'{k} {x:.2f} s' for k, x in d.get('phase_seconds', {}).items()))")
        echo "strip,$n,$t,$v"
        echo "#   phases: $phases"
        ps[strip-$t]="${ps[strip-$t]:-}$v"$'\n'
    done
done

echo "# speed-up of 2 threads over 1 (best round of each)"
for n in "${sizes[@]}"; do
    a=$(printf '%s' "${ps[bulk-$n-1]}" | sort -g | tail -1)
    b=$(printf '%s' "${ps[bulk-$n-2]}" | sort -g | tail -1)
    python3 -c "print(f'bulk {$n}: {$b/$a:.2f}x')"
done
a=$(printf '%s' "${ps[strip-1]}" | sort -g | tail -1)
b=$(printf '%s' "${ps[strip-2]}" | sort -g | tail -1)
python3 -c "print(f'strip 2000: {$b/$a:.2f}x')"
