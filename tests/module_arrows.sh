#!/usr/bin/env bash
# The module arrows of CMakeLists.txt, checked on the sources: runtime/ includes nothing of
# the simulator, perception, aggregation or vehicle code and no tensor library; the vehicle
# pipeline's run-time path (vehicle_pipeline.*) includes nothing of the simulator, so a node
# runs on any SensorSource. Prints each offending line.
#
# usage: module_arrows.sh SOURCE_DIR
set -uo pipefail
cd "$1"
bad=0
check() {  # check WHAT PATTERN FILES...
  local what=$1 pattern=$2
  shift 2
  if grep -nE "$pattern" "$@"; then
    echo "module arrows: $what" >&2
    bad=1
  fi
}
check "runtime/ includes a module above it or a tensor library" \
  '^#include [<"](sim|perception|aggregation|vehicle|cli|compression/learned)/|^#include [<"](torch|ATen|c10)/' \
  $(find runtime -name '*.h' -o -name '*.cc' -o -name '*.in')
check "the vehicle pipeline includes the simulator" '^#include [<"]sim/' vehicle/vehicle_pipeline.h vehicle/vehicle_pipeline.cc
[ "$bad" = 0 ] && echo "module arrows: ok"
exit "$bad"
