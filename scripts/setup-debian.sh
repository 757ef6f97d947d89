#!/usr/bin/env bash
# Installs what odori needs on a fresh Debian or Ubuntu machine, then returns:
#  - lavapipe (Mesa's software Vulkan), so rendering works without a GPU;
#  - Node.js and the Khronos glTF-Validator (npm), used by the model test;
#  - Rust (rustup, with rustfmt and clippy) when cargo is not already there;
#  - python3-venv, for `cargo bench --bench suite -- dtw` (it installs dtaidistance in a venv);
#  - ffmpeg (video export and its tests), Xvfb, xauth and xdotool (the window tests run headless and press keys).
# Safe to run again. Uses sudo for apt when not run as root.
set -euo pipefail
cd "$(dirname "$0")/.."
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
pkgs="mesa-vulkan-drivers libvulkan1 build-essential pkg-config curl ca-certificates python3 python3-venv ffmpeg xvfb xauth xdotool"
command -v node >/dev/null 2>&1 || pkgs="$pkgs nodejs"
command -v npm >/dev/null 2>&1 || pkgs="$pkgs npm"
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq $pkgs >/dev/null
if ! command -v cargo >/dev/null 2>&1 && [ ! -x "$HOME/.cargo/bin/cargo" ]; then
  curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal -c rustfmt,clippy
fi
export PATH="$HOME/.cargo/bin:$PATH"
if command -v rustup >/dev/null 2>&1; then rustup component add rustfmt clippy >/dev/null 2>&1 || true; fi
npm ci --prefix tools/gltf-validator --no-audit --no-fund --loglevel=error
echo "odori: set-up done (cargo $(cargo --version | cut -d' ' -f2), node $(node --version))"
