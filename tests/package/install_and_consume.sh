#!/usr/bin/env bash
# The install + find_package(v2v) check (issue 26): install the build tree into a fresh
# prefix, configure and build tests/package/consumer/ against that prefix alone, and run it
# on a shipped coded message; its decode must equal what the installed `v2v inspect` decodes.
#
# usage: install_and_consume.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
message=$src/tests/package/data/codec_joint_message.v2vb

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/v2v lib/cmake/v2v/v2vConfig.cmake include/v2v/runtime/validation.h \
         include/v2v/compression/learned/learned_codec.h share/v2v/models/codec_joint/model.pt \
         share/v2v/idl/v2v_messages.idl share/v2v/dds/cyclonedds.xml; do
  [ -e "$prefix/$f" ] || { echo "not installed: $f" >&2; exit 1; }
done
# No installed CMake file may point back into the source or build tree.
if grep -rlF -e "$src" -e "$build" "$prefix/lib/cmake/v2v"; then
  echo "installed CMake files name the source or build tree" >&2
  exit 1
fi

generator=()
command -v ninja > /dev/null && generator=(-G Ninja)
cmake -S "$src/tests/package/consumer" -B "$work/consumer" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j2 > "$work/build.log" 2>&1 || { cat "$work/build.log"; exit 1; }

# Run both from an unrelated directory: nothing may rely on the working directory.
cd "$work"
consumer_out=$("$work/consumer/receive_and_decode" "$message")
echo "$consumer_out"
# The installed binary finds weights under its own prefix (not the configured one, not this
# tree): a model that exists only there, named the way every default weights path is.
cp -r "$prefix/share/v2v/models/codec_joint" "$prefix/share/v2v/models/codec_only_installed"
inspect_out=$(env -u V2V_MODELS_DIR "$prefix/bin/v2v" inspect "$message" --codec-weights deploy/models/codec_only_installed/model.pt)
ours=$(grep '^decoded crc32c' <<< "$consumer_out")
theirs=$(grep '^decoded crc32c' <<< "$inspect_out")
echo "v2v inspect: $theirs"
[ -n "$ours" ] && [ "$ours" = "$theirs" ] || { echo "the consumer's decode differs from v2v inspect's" >&2; exit 1; }
echo "install_and_consume: ok"
