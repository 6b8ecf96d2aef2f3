#!/usr/bin/env bash
set -euo pipefail
build_dir="$1"; consumer="$2"; scratch="$3"
rm -rf "$scratch"; mkdir -p "$scratch"
cmake --install "$build_dir" --prefix "$scratch/prefix" > "$scratch/install.log"
test -f "$scratch/prefix/include/strnav/optimization/active_set_qp.h"
ls "$scratch"/prefix/lib*/cmake/strnav/strnavConfig.cmake
cmake -S "$consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$scratch/configure.log"
cmake --build "$scratch/build" -j 2 > "$scratch/build.log"
out=$("$scratch/build/consumer")
echo "$out"
grep -q "solved z = (1, -1)" <<<"$out"
nav=$("$scratch/build/navigate")
echo "$nav" | tail -3
grep -q "navigator finished" <<<"$nav"
