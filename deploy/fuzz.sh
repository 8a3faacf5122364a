#!/usr/bin/env bash
# Real libFuzzer runs of every fuzz target (clang, ASan + UBSan), each for SECONDS (default
# 600), starting from the committed seed corpora; new corpus entries land in
# build-fuzz/corpus/<target>, crashes in build-fuzz/artifacts/. Memory is capped so an
# allocation bomb is reported as a finding instead of taking the machine down.
#   bash deploy/fuzz.sh [SECONDS] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-600}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_container fuzz_rans fuzz_draco fuzz_mcap fuzz_cdr fuzz_learned)
command -v clang++ >/dev/null || { echo "clang is missing: apt-get install clang" >&2; exit 1; }
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DV2V_FUZZ=ON >/dev/null
ninja -C build-fuzz -j2 "${targets[@]}"
mkdir -p build-fuzz/artifacts
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t"
  echo "== $t for ${seconds}s"
  ./build-fuzz/fuzz/"$t" -max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
    -artifact_prefix="build-fuzz/artifacts/$t-" "build-fuzz/corpus/$t" "fuzz/corpus/$t" 2>&1 | grep -E "^(#[0-9]+ +DONE|stat::|==|SUMMARY)" || true
done
ls build-fuzz/artifacts | grep . && { echo "findings in build-fuzz/artifacts" >&2; exit 1; } || echo "no findings"
