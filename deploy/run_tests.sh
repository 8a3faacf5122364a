#!/usr/bin/env bash
# README command two: install what is missing, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install.sh
bash deploy/build.sh
ctest --test-dir build -j2 --output-on-failure --timeout 900
