#!/usr/bin/env bash
# Builds the libFuzzer + ASan + UBSan targets of tests/fuzz (one per parser, clang) in build-fuzz
# and runs each from a small synthetic seed corpus, one target at a time.
#
#   bash scripts/fuzz.sh                  # FUZZ_SECONDS (default 60) split between all targets
#   bash scripts/fuzz.sh --minutes 10     # each target for 10 minutes
#   bash scripts/fuzz.sh --only bvh       # one target (repeatable; with either of the above)
#   bash scripts/fuzz.sh --list           # the target names
#   FUZZ_BUILD=build-asan bash scripts/fuzz.sh --prebuilt   # run targets an existing build holds
#                                         # (CI's sanitizer build, configured with CHOREO_FUZZ=ON)
#
# FUZZ_OPT (-O0 or -O1) overrides the build's optimisation: -O0 for the brief run, -O1 for
# --minutes (switching rebuilds).
#
# The build, the corpora (kept between runs) and any crash reproducers live in FUZZ_BUILD
# (default build-fuzz in this checkout, so two checkouts never share a CMake cache). Prints per target the inputs executed; exits non-zero if
# any target finds a crash, leak, hang or sanitizer report (the reproducer's path is printed).
set -euo pipefail
cd "$(dirname "$0")/.."

ALL="c3d bvh safetensors checkpoint stage1_weights stage2_weights motion_pack choreography intervals_cau \
intervals_corpus times cau_list audio feature_cache"
BUILD="${FUZZ_BUILD:-$PWD/build-fuzz}"
MINUTES=""
PREBUILT=""
ONLY=()
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MINUTES="${2:?--minutes needs a number}"; shift 2 ;;
    --only) ONLY+=("${2:?--only needs a target name}"); shift 2 ;;
    --list) echo "$ALL"; exit 0 ;;
    --prebuilt) PREBUILT=1; shift ;;
    *) echo "fuzz.sh: unknown argument '$1' (use --minutes N, --only NAME, --prebuilt, --list)" >&2; exit 2 ;;
  esac
done
if [ -n "$MINUTES" ] && ! [[ "$MINUTES" =~ ^[0-9]+$ && "$MINUTES" -ge 1 ]]; then
  echo "fuzz.sh: --minutes wants a whole number >= 1, not '$MINUTES'" >&2
  exit 2
fi
TARGETS="${ONLY[*]:-$ALL}"
for t in $TARGETS; do
  [[ " $ALL " == *" $t "* ]] || { echo "fuzz.sh: no fuzz target '$t' (targets: $ALL)" >&2; exit 2; }
done
set -- $TARGETS
# A brief run spends more of its time building than fuzzing: -O0 builds in about half the time.
# A long run builds -O1, several times the executions per second. FUZZ_OPT overrides either.
if [ -n "$MINUTES" ]; then
  PER=$(( MINUTES * 60 ))
  OPT="${FUZZ_OPT:--O1}"
else
  PER=$(( ${FUZZ_SECONDS:-60} / $# ))
  [ "$PER" -ge 1 ] || PER=1
  OPT="${FUZZ_OPT:--O0}"
fi

bins=(fuzz_seeds)
for t in $TARGETS; do bins+=("fuzz_$t"); done
if [ -n "$PREBUILT" ]; then
  [ -n "${FUZZ_BUILD:-}" ] || { echo "fuzz.sh: --prebuilt needs FUZZ_BUILD, the build that holds the targets" >&2; exit 2; }
  for b in "${bins[@]}"; do
    [ -x "$BUILD/tests/fuzz/$b" ] || { echo "fuzz.sh: $BUILD/tests/fuzz/$b is not built" >&2; exit 2; }
  done
else
  launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  cmake -S . -B "$BUILD" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCHOREO_FUZZ=ON -DCHOREO_FUZZ_OPT="$OPT" -DCHOREO_OPENMP=OFF "${launcher[@]}" >/dev/null
  cmake --build "$BUILD" -j2 --target "${bins[@]}"
fi

mkdir -p "$BUILD/crashes"
rm -rf "$BUILD/seeds"
"$BUILD/tests/fuzz/fuzz_seeds" "$BUILD/seeds"
failed=()
summary=()
for t in $TARGETS; do
  mkdir -p "$BUILD/corpus/$t" "$BUILD/seeds/$t"
  log="$BUILD/fuzz_$t.log"
  echo "== fuzz_$t for ${PER}s"
  rc=0
  start=$SECONDS
  ASAN_OPTIONS=detect_leaks=1 "$BUILD/tests/fuzz/fuzz_$t" "$BUILD/corpus/$t" "$BUILD/seeds/$t" \
    -max_total_time="$PER" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$BUILD/crashes/$t-" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  took=$(( SECONDS - start ))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  if [ "$rc" -ne 0 ]; then
    tail -n 40 "$log"
    artifact=$(sed -n 's/.*Test unit written to //p' "$log" | tail -n 1)
    echo "fuzz_$t: FAILED (exit $rc) after ${runs:-?} runs in ${took}s; reproducer: ${artifact:-none written}; log: $log"
    failed+=("$t")
    summary+=("$(printf '%-18s %6ss %12s runs  CRASH %s' "$t" "$took" "${runs:-?}" "${artifact:-}")")
  else
    echo "fuzz_$t: ${runs:-?} runs in ${took}s, no crash"
    summary+=("$(printf '%-18s %6ss %12s runs  ok' "$t" "$took" "${runs:-?}")")
  fi
done
echo "== fuzz summary (build and crashes in $BUILD)"
printf '%s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: ${#failed[@]} target(s) failed: ${failed[*]} (reproducers in $BUILD/crashes)"
  exit 1
fi
echo "fuzz: no crashes"
