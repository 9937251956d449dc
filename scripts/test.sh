#!/usr/bin/env bash
# The whole gearwear test suite, on a fresh Debian machine or an existing one.
# 1. Installs what the GPU tests need and a fresh machine lacks: Mesa's software Vulkan driver
#    (lavapipe) and the Vulkan loader. The GPU tests fail loudly, never skip, without them.
# 2. Runs every test of the workspace in release mode (the numerics tests need optimisation): the
#    core library's and the CLI crate's (crates/gearwear-cli/tests run the `gearwear` binary).
#    The Python extension (crates/gearwear-py) is built by maturin and tested by pytest in
#    .ci/run, so it is left out here: `cargo test` needs no Python.
set -euo pipefail
cd "$(dirname "$0")/.."

need_pkgs=()
dpkg -s mesa-vulkan-drivers >/dev/null 2>&1 || need_pkgs+=(mesa-vulkan-drivers)
dpkg -s libvulkan1 >/dev/null 2>&1 || need_pkgs+=(libvulkan1)
if [ ${#need_pkgs[@]} -gt 0 ]; then
  echo "installing ${need_pkgs[*]} (software Vulkan for the GPU tests)"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need_pkgs[@]}" >/dev/null
fi

# Select the Vulkan adapter explicitly: a GL llvmpipe adapter also exists on such machines.
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
# Two cores: run test binaries' threads as cargo decides, but keep output readable.
cargo test --release --workspace --exclude gearwear-py "$@"
