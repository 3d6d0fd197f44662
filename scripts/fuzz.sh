#!/usr/bin/env bash
# Builds the libFuzzer + ASan targets for the C3D and BVH readers in build-fuzz (clang) and runs
# each briefly from a small synthetic seed corpus. FUZZ_SECONDS (default 60) is split between the
# targets. Exits non-zero if a fuzzer finds a crash (the reproducer is left in build-fuzz/crashes).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_TOTAL="${FUZZ_SECONDS:-60}"
PER=$(( SECONDS_TOTAL / 2 ))
[ "$PER" -ge 1 ] || PER=1

cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCHOREO_FUZZ=ON -DCHOREO_OPENMP=OFF >/dev/null
cmake --build build-fuzz -j2 --target fuzz_c3d fuzz_bvh fuzz_seeds

work=build-fuzz/run
rm -rf "$work"
mkdir -p "$work/c3d" "$work/bvh" build-fuzz/crashes
build-fuzz/tests/fuzz/fuzz_seeds "$work/c3d" "$work/bvh"
for t in c3d bvh; do
  echo "== fuzz_$t for ${PER}s"
  ASAN_OPTIONS=detect_leaks=1 build-fuzz/tests/fuzz/fuzz_$t "$work/$t" -max_total_time="$PER" -max_len=65536 -timeout=10 \
    -rss_limit_mb=2048 -artifact_prefix=build-fuzz/crashes/$t- -print_final_stats=1 2>&1 | tail -n 12
done
echo "fuzz: no crashes"
