#!/usr/bin/env bash
# README command two: install what is missing, build, and run the whole test suite in tiers:
#   release  every suite on the Release build (unit + integration: real processes, DDS, training)
#   asan     the unit tier again under ASan + UBSan (build-asan/)
#   tsan     the threaded unit suites under ThreadSanitizer (build-tsan/)
#   fuzz     every libFuzzer target for FUZZ_SECONDS (default 60) under ASan + UBSan (build-fuzz/)
# V2V_TIERS="release asan" runs a subset. Each tier prints its own ctest summary line.
set -euo pipefail
cd "$(dirname "$0")/.."
tiers="${V2V_TIERS:-release asan tsan fuzz}"
bash deploy/install.sh
for tier in $tiers; do
  start=$(date +%s)
  echo "== tier $tier"
  case "$tier" in
    release)
      bash deploy/build.sh
      ctest --test-dir build -j2 --output-on-failure --timeout 900
      ;;
    asan | tsan) bash deploy/sanitizers/run_tier.sh "$tier" ;;
    fuzz) bash deploy/sanitizers/run_tier.sh fuzz "${FUZZ_SECONDS:-60}" ;;
    *) echo "unknown tier $tier (release, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
  echo "== tier $tier passed in $(( $(date +%s) - start )) s"
done
