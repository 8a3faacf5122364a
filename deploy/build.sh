#!/usr/bin/env bash
# Configures and builds v2v (Release, Ninja, 2 jobs) into ./build. Extra arguments go to CMake.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" > build-configure.log 2>&1 || {
  cat build-configure.log >&2; echo "build.sh: CMake configure failed (log above)" >&2; exit 1; }
rm -f build-configure.log
ninja -C build -j2
