#!/usr/bin/env bash
# Audio front-end speed: seconds of processing per minute of audio for the whole `choreo features`
# extraction of one song on one core (decode + resample + STFTs + SuperFlux + beat activation + DBN +
# chroma + writing the files), side by side with aubio's `aubiotrack` beat tracker on the same file
# in the same run. Reports the run with the least CPU time (user + sys) of N for each tool, and
# the seconds per minute of audio on CPU: on a shared machine wall time mostly measures the other
# jobs, CPU time much less so (it still varies by ~20 % with the load on the sibling core).
#   usage: benchmarks/audio_speed.sh [SONG] [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
SONG="${1:-../shared/data/choreonet/music/C/1.mp3}"
BUILD="${2:-build}"
RUNS="${3:-5}"
CHOREO="$BUILD/choreo"
[ -f "$SONG" ] || { echo "audio_speed: $SONG: no such file (needs ../shared/data)" >&2; exit 1; }
[ -x "$CHOREO" ] || { echo "audio_speed: $CHOREO not built (scripts/build.sh)" >&2; exit 1; }
command -v aubiotrack >/dev/null || { echo "audio_speed: aubiotrack missing (apt-get install aubio-tools)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

# Duration from choreo's own decoder (metadata of the feature file).
"$CHOREO" features "$SONG" -o "$TMP/probe" --jobs 1 --quiet
DUR=$(grep -ao '"duration":"[0-9.]*"' "$TMP"/probe/*/features.safetensors | head -1 | sed 's/.*:"\(.*\)"/\1/')

best() {  # best_of RUNS CMD... -> prints "wall cpu" (seconds, the run with the lowest CPU time)
  local n=$1; shift
  local bw=1e9 bc=0
  for ((i = 0; i < n; i++)); do
    local t
    /usr/bin/time -o "$TMP/time" -f "%e %U %S" "$@" >/dev/null 2>/dev/null
    t=$(tail -1 "$TMP/time")
    local w c
    w=$(echo "$t" | awk '{print $1}')
    c=$(echo "$t" | awk '{print $2 + $3}')
    if awk "BEGIN{exit !($c < $bc || $bc == 0)}"; then bw=$w; bc=$c; fi
  done
  echo "$bw $bc"
}

read -r CW CC < <(best "$RUNS" taskset -c 0 "$CHOREO" features "$SONG" -o "$TMP/out" --jobs 1 --quiet)
read -r AW AC < <(best "$RUNS" taskset -c 0 aubiotrack -i "$SONG")
awk -v d="$DUR" -v cw="$CW" -v cc="$CC" -v aw="$AW" -v ac="$AC" -v song="$SONG" -v runs="$RUNS" 'BEGIN{
  m = d / 60;
  printf "audio_speed: %s, %.1f s of audio, best of %d runs, pinned to one core\n", song, d, runs;
  printf "%-34s %10s %10s %18s\n", "tool", "wall s", "cpu s", "cpu s per audio min";
  printf "%-34s %10.3f %10.3f %18.3f\n", "choreo features (all features)", cw, cc, cc / m;
  printf "%-34s %10.3f %10.3f %18.3f\n", "aubiotrack (beats only)", aw, ac, ac / m;
  printf "ratio choreo/aubiotrack (cpu): %.2f\n", cc / ac;
}'
