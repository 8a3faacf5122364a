#!/usr/bin/env bash
# Installs every Debian (bookworm) package v2v needs to build, test and run.
# Idempotent: packages already present are skipped by apt. Run as root.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ca-certificates
  # the fuzz tier: clang with libFuzzer and its sanitizer runtimes
  clang libclang-rt-dev
  # core / sim
  libeigen3-dev libpcl-dev libcairo2-dev
  # perception / compression / aggregation
  libtorch-dev libdraco-dev libzstd-dev
  # a tuned single-threaded BLAS behind libtorch's non-oneDNN layers (the codec's): Debian's
  # default libblas3 is the reference one, 1.8x slower per decode (docs/bench/vehicle.md)
  libopenblas0-serial
  # runtime: both DDS vendors and their IDL compilers
  cyclonedds-dev cyclonedds-tools libfastrtps-dev libfastcdr-dev fastddsgen
  # DDS Security: the fleet PKI script (deploy/security/make_fleet_pki.sh)
  openssl
  # CLI, config, tests
  libcli11-dev nlohmann-json3-dev libgtest-dev
  # CRC-32C (boost::crc_optimal); CRC-32 of MCAP recordings (zlib)
  libboost-dev zlib1g-dev
  # JSON in the bench scripts (deploy/attack_suite.sh)
  jq
  # base64 of the point clouds in MCAP recordings (libcrypto EVP_EncodeBlock)
  libssl-dev
  # JavaScript test tools from the npm registry (Foxglove's MCAP reader: tests/mcap/js/); npm
  # below (Debian's nodejs comes without it; other builds bundle it)
  nodejs
)

if [ "$(id -u)" -ne 0 ]; then
  echo "install.sh: must run as root (apt-get install)" >&2
  exit 1
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install.sh: all ${#PACKAGES[@]} packages already installed"
else
  echo "install.sh: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The npm test tools at the versions package-lock.json pins (skipped when already there).
command -v npm >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm; }
js="$(cd "$(dirname "$0")/.." && pwd)/tests/mcap/js"
if [ ! -d "$js/node_modules/@mcap/core" ] || [ "$js/package-lock.json" -nt "$js/node_modules" ]; then
  echo "install.sh: npm ci in tests/mcap/js"
  (cd "$js" && npm ci --no-audit --no-fund --loglevel=error)
fi
