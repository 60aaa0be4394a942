#!/usr/bin/env bash
# On a machine with a GPU (Vulkan driver installed): the GPU validation at 3x the
# linear size of the CI's, `colony bench --backend gpu` at 2e4, 2e5 and 2e6 particles,
# the CPU backend on all cores at the same sizes, and a colony grown from one cell to
# 1e5 cells on the GPU, with its time. Under 8 minutes on one H100 (each part has its
# own time limit). Binaries come from scripts/gpu/prepare.sh (target/gpu-check/).
set -uo pipefail
cd "$(dirname "$0")/../.."
bin=${COLONY_GPU_CHECK:-target/gpu-check}
out=${OUT:-gpu-check-out}
# Knobs for a smoke test on a machine without a GPU (lavapipe is ~1000x slower).
particles=${PARTICLES:-20000,200000,2000000}
scale=${SCALE:-3}
grow_cells=${GROW_CELLS:-100000}
mkdir -p "$out"
log() { echo "== $*" | tee -a "$out/check.log"; }
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

log "machine: $(nproc) cores; $(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader 2>/dev/null || echo 'no nvidia-smi')"
log "vulkan: $(ls /usr/share/vulkan/icd.d/ /etc/vulkan/icd.d/ 2>/dev/null | tr '\n' ' ')"

log "validation (COLONY_GPU_SCALE=$scale)"
for t in "$bin"/test-kernels "$bin"/test-events "$bin"/test-run "$bin"/test-statistics; do
  [ -x "$t" ] || { log "missing $t"; continue; }
  COLONY_REQUIRE_GPU=1 COLONY_GPU_SCALE=$scale timeout 150 "$t" --test-threads 1 --nocapture 2>&1 | tail -25 | tee -a "$out/check.log"
done

log "bench: GPU backend"
timeout 120 "$bin/colony" bench --backend gpu --particles "$particles" --threads 1 \
  --steps 300 --warmup 50 2>&1 | tee "$out/bench-gpu.csv"
log "bench: CPU backend, $(nproc) threads"
timeout 120 "$bin/colony" bench --particles "$particles" --threads "$(nproc)" \
  --steps 40 --warmup 10 2>&1 | tee "$out/bench-cpu.csv"

log "a colony from one cell to $grow_cells cells on the GPU (fast-turnover parameters)"
cat > "$out/grow.toml" <<TOML
[run]
steps = 400000
seed = 1
max_cells = $grow_cells
backend = "gpu"
[init]
kind = "single"
[model]
units = "simulation"
G = 30.0
epsilon = 2.0
k_a = 0.1
gamma_c = 5.0
gamma_t = 5.0
gamma_b = 1.0
[output]
trajectory_every = 0
timeseries_every = 2000
TOML
rm -rf "$out/grow"
timeout 200 "$bin/colony" run "$out/grow.toml" --out "$out/grow" 2>&1 | tail -3 | tee -a "$out/check.log"
grep -E '"(status|cells|final_step|wall_time_s|particle_steps_per_s)"' "$out/grow/summary.json" | tee -a "$out/check.log"
log "done"
