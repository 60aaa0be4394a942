#!/usr/bin/env bash
# How much memory bandwidth a second core adds on this machine: a STREAM-like triad
# (a = b + 0.5·c) over three arrays of 2e6 and 2e7 doubles (48 MB and 480 MB, past any
# cache), on 1 and on 2 OpenMP threads, fastest of 20 passes each. The phases of a colony
# step that only stream arrays (the kicks, the drift, DPD-VV's step 5 over the cached
# per-pair q) can gain no more than this from two threads. Needs a C compiler with OpenMP.
#
#   scripts/bench/bandwidth.sh
set -euo pipefail
cc=${CC:-cc}
command -v "$cc" >/dev/null || { echo "bandwidth.sh: needs a C compiler (CC=...)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/triad.c" <<'C'
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
int main(int argc, char **argv) {
    long n = atol(argv[1]);
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    if (!a || !b || !c) return 1;
#pragma omp parallel for
    for (long i = 0; i < n; i++) { a[i] = 1; b[i] = 2; c[i] = 3; }
    double best = 1e9;
    for (int r = 0; r < 20; r++) {
        double t = omp_get_wtime();
#pragma omp parallel for
        for (long i = 0; i < n; i++) a[i] = b[i] + 0.5 * c[i];
        t = omp_get_wtime() - t;
        if (t < best) best = t;
    }
    printf("%.1f\n", 3.0 * sizeof(double) * n / best / 1e9);
    return a[n / 2] == 3.5 ? 0 : 1;
}
C
"$cc" -O2 -fopenmp -o "$tmp/triad" "$tmp/triad.c"
echo "# triad bandwidth, $(nproc) logical CPUs, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
echo "array_MB,threads,GB_per_s"
for n in 2000000 20000000; do
    one=$(OMP_NUM_THREADS=1 "$tmp/triad" "$n")
    two=$(OMP_NUM_THREADS=2 "$tmp/triad" "$n")
    mb=$((24 * n / 1000000))
    echo "$mb,1,$one"
    echo "$mb,2,$two"
    python3 -c "print(f'# {$mb} MB: 2 threads / 1 = {$two / $one:.2f}')"
done
