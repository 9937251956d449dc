#!/usr/bin/env bash
# Build and run the GPU ensemble benchmark on this machine's GPU (e.g. an H100), offline:
# nothing is installed or downloaded (the crates must already be vendored or in ~/.cargo).
# Prints the adapters, then trajectory-steps/s (criterion "thrpt", elements = trajectory-steps)
# for the issue's workload (16384 trajectories) and for a GPU-filling ensemble (2^20).
#
#   scripts/gpu-bench.sh              # default configuration, f32 and f64, with/without Lyapunov
#   SWEEP=1 scripts/gpu-bench.sh      # also workgroup sizes, lanes and periods per dispatch
#   ADAPTER=H100 scripts/gpu-bench.sh # pick an adapter by name substring
#   SIZES=16384 scripts/gpu-bench.sh  # ensemble sizes (the 2^20 run takes minutes on lavapipe)
set -euo pipefail
cd "$(dirname "$0")/.."
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
if [ -n "${ADAPTER:-}" ]; then export GEARWEAR_ADAPTER="$ADAPTER"; fi
if [ -n "${SWEEP:-}" ]; then export GEARWEAR_BENCH_SWEEP=1; fi

cargo build --release --offline -p gearwear-cli --bin gearwear
target_dir="${CARGO_TARGET_DIR:-target}"
"$target_dir/release/gearwear" devices

for n in ${SIZES:-16384 1048576}; do
  echo "== $n trajectories x 200 periods x S = 128 =="
  GEARWEAR_BENCH_TRAJECTORIES=$n cargo bench --offline --bench gpu_ensemble -- --noplot 2>&1 |
    grep -E "^gpu_ensemble: adapter|^gpu_ensemble/|thrpt:" | sed 's/^ *//'
done
