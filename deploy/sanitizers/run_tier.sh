#!/usr/bin/env bash
# One sanitizer tier of the test suite, in its own build directory (the Release build in
# build/ is untouched):
#   asan  ASan + UBSan build of the unit tier (every suite labelled `unit`: the torch-free
#         core, compression, sim, metrics, runtime-logic and in-process transport tests)
#   tsan  ThreadSanitizer build of the threaded unit suites: the transport (both DDS vendors'
#         listener threads), the fusion window, link model and rate limiter
#   fuzz  every libFuzzer target for SECONDS (default 60) under ASan + UBSan (deploy/fuzz.sh)
# Usage: bash deploy/sanitizers/run_tier.sh asan|tsan|fuzz [SECONDS]
# The DDS libraries and libtorch are Debian's, not instrumented: tsan.supp and lsan.supp
# name what is theirs; libtorch is kept out of both tiers (its OpenMP pool is invisible to
# TSan), so the torch-backed suites run in the Release tier only.
set -euo pipefail
cd "$(dirname "$0")/../.."
tier="${1:-}"
unit_targets=(core_test compression_test sim_test metrics_test rate_plot_inputs_test runtime_logic_test transport_test ros2_sensor_input_test vehicle_node_test mcap_test fleet_progress_test)
threaded_targets=(runtime_logic_test transport_test vehicle_node_test)
configure() {  # DIR FLAGS...
  local dir=$1; shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "$@" >"$dir.configure.log" 2>&1 ||
    { cat "$dir.configure.log" >&2; exit 1; }
}
case "$tier" in
  asan)
    # Debian's Fast DDS 2.9 frees its statistics readers through the base type
    # (RTPSReader::~RTPSReader on a StatisticsReaderImpl): a new/delete size mismatch inside
    # the vendor library on every reader deletion, not in our code. Every other check stays on.
    export ASAN_OPTIONS="new_delete_type_mismatch=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
    configure build-asan -DV2V_SANITIZE=ON
    ninja -C build-asan -j2 "${unit_targets[@]}"
    ctest --test-dir build-asan -L unit -j2 --output-on-failure --timeout 900
    ;;
  tsan)
    configure build-tsan -DV2V_TSAN=ON
    ninja -C build-tsan -j2 "${threaded_targets[@]}"
    # ThreeMegabyteFramesGetThroughAtTenHertz is a throughput check (3 MB frames at 10 Hz):
    # under TSan's 5-15x slowdown it measures the sanitizer, not the code; Release runs it.
    ctest --test-dir build-tsan -L unit -j2 --output-on-failure --timeout 900 -E ThreeMegabyteFramesGetThroughAtTenHertz
    ;;
  fuzz)
    bash deploy/fuzz.sh "${2:-60}"
    ;;
  *)
    echo "usage: $0 asan|tsan|fuzz [SECONDS]" >&2
    exit 2
    ;;
esac
