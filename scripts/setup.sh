#!/usr/bin/env bash
# Installs every Debian package that choreo's build, tests and benchmarks need. Idempotent: runs
# `apt-get update` only when something is missing. Run as root (or it uses sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libeigen3-dev libsndfile1-dev libkissfft-dev nlohmann-json3-dev catch2   # the design card
  libmpg123-dev                                                            # libsndfile's MP3 decoder, for its mono mixdown
  clang libclang-rt-14-dev                                                 # libFuzzer targets
  python3 python3-torch python3-numpy libopenblas0-openmp                  # golden files, PyTorch parity and comparison
  python3-matplotlib                                                       # the figures in docs/
  aubio-tools                                                              # beat-tracking speed peer
  blender                                                                  # headless BVH import check
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
