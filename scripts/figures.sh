#!/usr/bin/env bash
# Every performance and timing figure of README.md and docs/*.md comes from this script.
#
#   scripts/figures.sh            full run: build, run every criterion bench under benches/, time
#                                 the CLI (5 runs each), describe the machine (CPU, cores, the GPU
#                                 adapters of `gearwear devices`), then write docs/figures.json
#                                 (the record), docs/figures.md and the marked blocks
#                                 <!-- figures:begin NAME --> ... <!-- figures:end --> in README.md
#                                 and docs/*.md. Takes about 10 minutes on a 2-core machine.
#   scripts/figures.sh --render   rewrite docs/figures.md and the blocks from docs/figures.json only.
#   scripts/figures.sh --check    what CI runs (two to three minutes): the blocks and docs/figures.md are
#                                 exactly what docs/figures.json renders to, no timing figure is typed
#                                 outside a block, and the CLI timings re-measured now (3 runs each, the two
#                                 reproduce runs once)
#                                 agree with the record by the rule in scripts/figures.py (median at
#                                 most 10x slower than recorded on any machine; minimum at most 3L x
#                                 faster on the recorded CPU model and core count, L = max(1, load
#                                 average / cores) of the recording, or the figure is stale).
#
# Environment: BENCHES="physics cpu_ensemble" runs only those benches (default: every file in
# benches/); CHECK_BENCH="physics" makes --check also re-run those benches briefly and compare
# them with the record (not in CI: compiling the benches would add minutes); SKIP_BENCH=1 reuses the criterion results already in target/criterion (their dates
# are recorded per bench); GEARWEAR_BIN=PATH times that binary instead of target/release/gearwear
# (CI passes the `cargo install`ed one); WGPU_BACKEND as for the tests (default vulkan).
# Run it on a quiet machine: the record states the load average during the run.
set -euo pipefail
cd "$(dirname "$0")/.."
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
if ! command -v python3 >/dev/null; then
  # What a fresh Debian machine lacks, installed as scripts/test.sh installs lavapipe.
  echo "installing python3 (scripts/figures.py)"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq python3 >/dev/null
fi
target_dir="${CARGO_TARGET_DIR:-target}"
mode="${1:-full}"

case "$mode" in
  --render)
    python3 scripts/figures.py render
    ;;
  --check)
    bin="${GEARWEAR_BIN:-}"
    if [ -z "$bin" ]; then
      cargo build --release -p gearwear-cli --bin gearwear
      bin="$target_dir/release/gearwear"
    fi
    since=""
    if [ -n "${CHECK_BENCH:-}" ]; then
      since="$(date +%s)"
      for b in $CHECK_BENCH; do
        echo "== cargo bench --bench $b (brief)"
        cargo bench --bench "$b" -- --noplot --warm-up-time 1 --measurement-time 2 >/dev/null
      done
    fi
    python3 scripts/figures.py check --bin "$bin" ${since:+--criterion "$target_dir/criterion" --criterion-since "$since"}
    ;;
  full)
    cargo build --release -p gearwear-cli --bin gearwear
    bin="${GEARWEAR_BIN:-$target_dir/release/gearwear}"
    since=""
    load_start=""
    load_end=""
    load_max=""
    if [ -z "${SKIP_BENCH:-}" ]; then
      benches="${BENCHES:-$(for f in benches/*.rs; do basename "$f" .rs; done)}"
      since="$(date +%s)"
      load_start="$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || true)"
      # The highest 1-minute load average during the benches, sampled every 5 s.
      loadlog="$(mktemp)"
      ( while :; do cut -d' ' -f1 /proc/loadavg 2>/dev/null || true; sleep 5; done ) >"$loadlog" &
      sampler=$!
      for b in $benches; do
        echo "== cargo bench --bench $b"
        # A bench that cannot run here (no GPU adapter) is reported and left out, not fatal.
        if ! cargo bench --bench "$b" -- --noplot 2>&1 | grep -E "^[^ ].*|time:|thrpt:" | grep -v "^Benchmarking\|^Found\|^Warning\|%"; then
          echo "   (bench $b failed; its figures are left out)"
        fi
      done
      load_end="$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || true)"
      kill "$sampler" 2>/dev/null || true
      load_max="$(sort -g "$loadlog" | tail -n 1)"
      rm -f "$loadlog"
    fi
    echo "== CLI timings"
    python3 scripts/figures.py measure --bin "$bin" --criterion "$target_dir/criterion" \
      ${since:+--since "$since"} ${load_start:+--bench-load-start "$load_start"} \
      ${load_end:+--bench-load-end "$load_end"} ${load_max:+--bench-load-max "$load_max"}
    python3 scripts/figures.py render
    ;;
  *)
    echo "usage: scripts/figures.sh [--check | --render]"
    exit 2
    ;;
esac
