#!/usr/bin/env bash
# colony against LAMMPS on the tissue of `colony bench`, a comparison anyone can rerun.
#
# Installs LAMMPS from its pip wheel (`pip install "lammps[mpi]==VERSION"`, ~86 MB plus
# MPICH, into a private venv under the cache dir), writes a LAMMPS deck of the model
# (scripts/bench/lammps_deck.py), and times both codes alternately (colony, LAMMPS,
# colony, LAMMPS, ...) at each size and thread count; prints particle-steps per second
# of each (the fastest repeat) and the ratio colony/LAMMPS, with the machine and both
# versions. LAMMPS runs on several threads as MPI ranks (`mpirun -np T`) when the
# wheel's MPI works, else with its OPENMP package (`-sf omp -pk omp T`).
#
# The model (docs/model.md; defaults of `colony bench`, simulation units, Δt = 1e-3):
# a periodic 2D box at 0.5 cells/σ², two particles per cell; growth force G = 16.4
# within a cell; between cells, for r < R_PP = 2.8, the extended LJ (ε = 2, plateau
# 0.3σ) and DPD (γ_t = 50, w = 1 − r/R_PP); on each particle substrate friction
# γ_b = 22.36 with its noise, k_BT = 0.1, and motility γ_b·v0·p (v0 = 0.1).
# The LAMMPS deck: ELJ as `pair_style table`, DPD as `dpd/tstat` (hybrid/overlay),
# `special_bonds lj 0 0 0` (a cell's two particles see no pair term of each other),
# growth as `bond_style table`, substrate as `fix langevin` (damp = m/γ_b), motility
# as `fix addforce` of a per-cell direction, `fix nve` (velocity Verlet), `fix
# enforce2d`. It LEAVES OUT what LAMMPS cannot run, so LAMMPS does LESS WORK per step:
#   - the within-cell DPD (friction γ_c = 100 and its noise between a cell's particles),
#   - the second dissipative pass of DPD-VV (LAMMPS: plain velocity Verlet),
#   - the polarity's rotational diffusion (a cell keeps its starting direction),
#   - division and apoptosis (the count is fixed; the growth table stops a cell at
#     r_c = 1.27σ with a stiff spring, since no colony cell is longer than r_c).
# LAMMPS's Langevin noise is uniform, colony's Gaussian.
# Both start from colony's lattice (init.kind = "fill": triangular, neighbouring sites
# paired into cells, 0.05σ jitter, Maxwell velocities), run the same untimed warm-up,
# and time the same steps: LAMMPS its "Loop time" of the timed `run`, colony the
# seconds of `colony bench --density 0.5 --particles N --threads T`.
#
# colony comes from $COLONY_BIN, else target/release/colony (`cargo build --release -p
# colony`). Run it on an idle machine: other load makes the numbers noisy.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)

sizes=20000,200000
threads=1,2
steps=300
warmup=100
repeats=3
density=0.5
lammps_version=2025.7.22.4.0
parallel=auto
cache=${COLONY_BENCH_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/colony-bench}
work=
mode=compare

usage() {
  cat <<EOF
Usage: scripts/bench/lammps-compare.sh [OPTIONS]

Times colony and LAMMPS alternately on the tissue of \`colony bench\` and prints
particle-steps per second of each (fastest repeat) and the ratio colony/LAMMPS.

Options:
  --sizes N,N,...      particle counts (default $sizes)
  --threads T,T,...    threads of colony = MPI ranks of LAMMPS (default $threads)
  --steps S            timed steps per measurement (default $steps)
  --warmup W           untimed steps before them, from the lattice (default $warmup)
  --repeats R          measurements of each code per size and thread count, alternating
                       colony, LAMMPS, colony, ...; the table shows the fastest (default $repeats)
  --density D          cells/σ² (default $density)
  --quick              smoke test: --sizes 2000 --steps 200 --warmup 50 --repeats 2
  --check              only check the LAMMPS deck: 2000 particles for 5000 steps; prints
                       the temperature (target k_BT = 0.1) and cell lengths, exit 1 if off
  --parallel MODE      how LAMMPS runs T > 1: mpi (mpirun -np T), omp (-sf omp -pk omp T)
                       or auto (mpi if the wheel's MPI runs, else omp; default)
  --lammps-version V   the pip version of lammps to install (default $lammps_version)
  --cache DIR          where the LAMMPS venv goes (default \$COLONY_BENCH_CACHE, else
                       \${XDG_CACHE_HOME:-~/.cache}/colony-bench; now $cache)
  --work DIR           decks, logs and results.csv (default: a new temporary dir, kept)
  -h, --help           this text

Environment: COLONY_BIN (the colony binary; default $repo/target/release/colony).
EOF
}

die() {
  echo "lammps-compare: $*" >&2
  exit 2
}

need_value() { if [ $# -lt 2 ] || [ -z "$2" ]; then die "$1 needs a value (see --help)"; fi; }

while [ $# -gt 0 ]; do
  case $1 in
  --sizes) need_value "$@"; sizes=$2; shift 2 ;;
  --threads) need_value "$@"; threads=$2; shift 2 ;;
  --steps) need_value "$@"; steps=$2; shift 2 ;;
  --warmup) need_value "$@"; warmup=$2; shift 2 ;;
  --repeats) need_value "$@"; repeats=$2; shift 2 ;;
  --density) need_value "$@"; density=$2; shift 2 ;;
  --quick) sizes=2000; steps=200; warmup=50; repeats=2; shift ;;
  --check) mode=check; shift ;;
  --parallel) need_value "$@"; parallel=$2; shift 2 ;;
  --lammps-version) need_value "$@"; lammps_version=$2; shift 2 ;;
  --cache) need_value "$@"; cache=$2; shift 2 ;;
  --work) need_value "$@"; work=$2; shift 2 ;;
  -h | --help) usage; exit 0 ;;
  *) die "unknown option '$1' (see --help)" ;;
  esac
done

is_count() { [[ $1 =~ ^[0-9]+$ ]] && [ "$1" -ge "$2" ]; }
is_count "$steps" 1 || die "--steps $steps: a whole number >= 1"
is_count "$warmup" 0 || die "--warmup $warmup: a whole number >= 0"
is_count "$repeats" 1 || die "--repeats $repeats: a whole number >= 1"
IFS=, read -r -a size_list <<<"$sizes"
IFS=, read -r -a thread_list <<<"$threads"
for n in "${size_list[@]}"; do is_count "$n" 2 || die "--sizes: '$n' is not a particle count >= 2"; done
for t in "${thread_list[@]}"; do is_count "$t" 1 || die "--threads: '$t' is not a thread count >= 1"; done
case $parallel in auto | mpi | omp) ;; *) die "--parallel $parallel: one of auto, mpi, omp" ;; esac

colony=${COLONY_BIN:-$repo/target/release/colony}
[ -x "$colony" ] || die "no colony binary at $colony: run 'cargo build --release -p colony' or set COLONY_BIN"

# LAMMPS from its wheel, once per version. The [mpi] extra brings MPICH, which the
# wheel's lmp is linked against (it does not start without it).
venv="$cache/lammps-${lammps_version:-latest}"
if [ ! -x "$venv/bin/lmp" ] || [ ! -x "$venv/bin/mpirun" ]; then
  echo "# installing LAMMPS ${lammps_version:-(latest)} from pip into $venv" >&2
  mkdir -p "$cache"
  python3 -m venv "$venv" || die "python3 -m venv failed (Debian: apt-get install python3-venv)"
  "$venv/bin/pip" install --quiet "lammps[mpi]${lammps_version:+==$lammps_version}" ||
    die "pip install lammps[mpi] failed"
fi
lmp=$venv/bin/lmp
py=$venv/bin/python
deck() { "$py" "$here/lammps_deck.py" "$@"; }

[ -n "$work" ] || work=$(mktemp -d "${TMPDIR:-/tmp}/lammps-compare.XXXXXX")
mkdir -p "$work"
work=$(cd "$work" && pwd)

# Runs the deck in directory $1 on $2 threads; the log is $1/$3.
run_lammps() {
  local dir=$1 t=$2 log=$3
  local -a cmd=("$lmp")
  if [ "$t" -gt 1 ] && [ "$parallel" = mpi ]; then
    cmd=("$venv/bin/mpirun" -np "$t" "$lmp")
  elif [ "$t" -gt 1 ]; then
    cmd=("$lmp" -sf omp -pk omp "$t")
  fi
  if ! (cd "$dir" && OMP_NUM_THREADS=$([ "$parallel" = omp ] && echo "$t" || echo 1) \
    "${cmd[@]}" -in in.lammps -log "$log" -screen none >"$log.out" 2>&1); then
    echo "lammps-compare: LAMMPS failed in $dir (${cmd[*]}):" >&2
    tail -n 15 "$dir/$log" "$dir/$log.out" >&2 || true
    exit 1
  fi
}

"$lmp" -h >"$work/lmp-help.txt" 2>&1 || die "$lmp does not start: $(tail -n 3 "$work/lmp-help.txt")"
lammps_id=$(sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - //p;T;q' "$work/lmp-help.txt")
mpi_id=$(grep -m1 '^MPI v' "$work/lmp-help.txt" | sed 's/  */ /g') || mpi_id="no MPI"

if [ "$mode" = check ]; then
  dir=$work/check
  deck deck "$dir" --particles 2000 --density "$density" --warmup 0 --steps 5000 --check-every 500 >/dev/null
  echo "# LAMMPS deck check: 2000 particles at $density cells/σ² for 5000 steps from the lattice; LAMMPS $lammps_id"
  run_lammps "$dir" 1 log.lammps
  deck check "$dir/log.lammps"
  exit $?
fi

# MPI: does the wheel's mpirun start two ranks here? (A tiny deck, a few steps.)
max_t=1
for t in "${thread_list[@]}"; do [ "$t" -gt "$max_t" ] && max_t=$t; done
if [ "$parallel" = auto ] && [ "$max_t" -gt 1 ]; then
  probe=$work/mpi-probe
  deck deck "$probe" --particles 400 --density "$density" --warmup 0 --steps 5 >/dev/null
  if (cd "$probe" && OMP_NUM_THREADS=1 timeout 120 "$venv/bin/mpirun" -np 2 "$lmp" -in in.lammps \
    -log log.lammps -screen none >mpirun.out 2>&1) && grep -q "with 2 MPI tasks" "$probe/log.lammps"; then
    parallel=mpi
  else
    parallel=omp
    echo "# the wheel's MPI does not run here (see $probe/mpirun.out): LAMMPS threads via OPENMP" >&2
  fi
fi
[ "$parallel" = auto ] && parallel=mpi # only 1 thread: no parallel runs at all

cpu=$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//')
cores=$(grep -m1 '^cpu cores' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | tr -d ' ')
sockets=$(grep '^physical id' /proc/cpuinfo 2>/dev/null | sort -u | wc -l)
echo "# colony vs LAMMPS: bulk tissue at $density cells/σ², Δt = 1e-3; $warmup untimed + $steps timed steps; fastest of $repeats, run alternately"
echo "# machine: ${cpu:-$(uname -m)}; $(nproc) logical CPUs available, ${cores:-?} cores per socket x $sockets socket(s); load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# colony: $("$colony" --version) ($colony)"
echo "# LAMMPS: $lammps_id (pip lammps ${lammps_version:-latest}; $mpi_id); T threads = $([ "$parallel" = mpi ] && echo "mpirun -np T" || echo "1 rank, -sf omp -pk omp T") (T = 1: one serial process)"
echo "# LAMMPS leaves out the within-cell DPD, DPD-VV's second dissipative pass, polarity noise, division and apoptosis: it does less work per step (scripts/bench/README.md)"
echo "# work dir: $work"

results=$work/results.csv
echo "code,size,threads,repeat,particles,steps,seconds,particle_steps_per_s" >"$results"
printf '%-7s %9s %7s %6s %9s %6s %9s %12s\n' code size threads repeat particles steps seconds p-steps/s
record() { # code size threads repeat particles steps seconds
  local rate
  rate=$(awk -v n="$5" -v s="$6" -v t="$7" 'BEGIN { printf "%.4e", n * s / t }')
  echo "$1,$2,$3,$4,$5,$6,$7,$rate" >>"$results"
  printf '%-7s %9s %7s %6s %9s %6s %9s %12s\n' "$1" "$2" "$3" "$4" "$5" "$6" "$7" "$rate"
}

for n in "${size_list[@]}"; do
  dir=$work/n$n
  deck deck "$dir" --particles "$n" --density "$density" --warmup "$warmup" --steps "$steps" >/dev/null
  for t in "${thread_list[@]}"; do
    for r in $(seq 1 "$repeats"); do
      out=$dir/colony.t$t.r$r
      "$colony" bench --density "$density" --particles "$n" --threads "$t" --steps "$steps" \
        --warmup "$warmup" --repeat 1 >"$out.csv" 2>"$out.err" ||
        { cat "$out.err" >&2; die "colony bench failed (--particles $n --threads $t)"; }
      vals=$(deck colony "$out.csv")
      read -r np ns secs <<<"$vals"
      record colony "$n" "$t" "$r" "$np" "$ns" "$secs"
      log=log.t$t.r$r.lammps
      run_lammps "$dir" "$t" "$log"
      vals=$(deck looptime "$dir/$log")
      read -r np ns secs _ _ <<<"$vals"
      record lammps "$n" "$t" "$r" "$np" "$ns" "$secs"
    done
  done
done

echo
echo "# fastest of $repeats; particle-steps per second (colony counts its particles after the timed steps: divisions and deaths change them); load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
deck summary "$results"
