#!/usr/bin/env bash
# Beat F of choreo's madmom-compatible mode against the madmom beats folder, per song and on average.
#   scripts/madmom_parity.sh MODELS_DIR [SONG.mp3 ...]   (default: every song in ../shared/data/choreonet/music)
# Each MP3 is decoded to 44.1 kHz 16-bit WAV with sox first, as the reference beats were (a plain sox
# decoding starts 51 ms after choreo's gapless MP3 decoding; on WAV both timelines are the same).
# Needs a built ./build/choreo. Writes nothing into the repository (work files in a temp folder).
set -euo pipefail
cd "$(dirname "$0")/.."
models=${1:?usage: scripts/madmom_parity.sh MODELS_DIR [SONG.mp3 ...]}
shift
data=../shared/data/choreonet
[ -d "$data/beats_madmom" ] || { echo "madmom_parity.sh: $data/beats_madmom: missing" >&2; exit 1; }
songs=("$@")
[ ${#songs[@]} -gt 0 ] || songs=($(ls "$data"/music/*/*.mp3))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
n=0
sum=0
min=1
same_all=0
ref_all=0
for mp3 in "${songs[@]}"; do
  type=$(basename "$(dirname "$mp3")")
  id=$(basename "$mp3" .mp3)
  ref="$data/beats_madmom/${type}_${id}.beats"
  sox "$mp3" -r 44100 -b 16 "$work/song.wav"
  start=$(date +%s.%N)
  ./build/choreo beats "$work/song.wav" --activations madmom --madmom-models "$models" -o "$work/est.beats"
  secs=$(echo "$(date +%s.%N) - $start" | bc)
  f=$(./build/choreo eval-beats --ref "$ref" --est "$work/est.beats" | awk '/^F-measure/ {print $2}')
  # beats at the same 10 ms frame as madmom's, pairing the i-th beat of each
  same=$(paste "$ref" "$work/est.beats" | awk 'NF == 2 && ($1 - $2 < 0.0005 && $2 - $1 < 0.0005) {n++} END {print n + 0}')
  printf '%s_%s\tF %s\t%d beats, madmom %d, %d at the same frame\t%.1f s\n' "$type" "$id" "$f" \
    "$(wc -l < "$work/est.beats")" "$(wc -l < "$ref")" "$same" "$secs"
  n=$((n + 1))
  same_all=$((same_all + same))
  ref_all=$((ref_all + $(wc -l < "$ref")))
  sum=$(echo "$sum + $f" | bc -l)
  min=$(echo "if ($f < $min) $f else $min" | bc -l)
done
printf 'songs %d\tmean F %.4f\tmin F %.4f\t%d of madmom'"'"'s %d beats at the same frame\n' "$n" \
  "$(echo "$sum / $n" | bc -l)" "$min" "$same_all" "$ref_all"
