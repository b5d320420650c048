#!/usr/bin/env bash
# Installs the Debian 12 packages Talon needs; with --test also those the test command needs
# (pytest, Chromium for the viewer test), with --fuzz those of scripts/fuzz.sh.
# Idempotent: packages already present are skipped, and apt-get is not touched at all when
# nothing is missing. Runs as root (or through sudo).
set -euo pipefail

packages=(
  build-essential cmake ccache pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev libspdlog-dev nlohmann-json3-dev
  liblbfgspp-dev libmujoco-dev libosmesa6-dev
  libtorch-dev libhdf5-dev libopenblas0-pthread libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-matplotlib python3-pil python3-dev pybind11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)
# `install-deps.sh --fuzz` (scripts/fuzz.sh) adds clang 16 with libFuzzer (and llvm-16 for the
# symbolizer) for the harnesses in fuzz/; the test command does not need them.
# The viewer's three.js bundle is built with npm (web/): Debian's nodejs and npm unless a
# Node.js with npm is already installed (e.g. from NodeSource, whose nodejs bundles npm).
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
for flag in "$@"; do
  case "$flag" in
    --test) packages+=(python3-pytest chromium) ;;
    --fuzz) packages+=(clang-16 libclang-rt-16-dev libfuzzer-16-dev llvm-16) ;;
    *) echo "usage: install-deps.sh [--test] [--fuzz]" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo_cmd=(sudo); else
    echo "install-deps: need root to install: ${missing[*]}" >&2
    exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
