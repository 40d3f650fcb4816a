#!/usr/bin/env bash
# The whole-program ratio (issue 17), timed from outside both programs in one run:
#   tools/perf/whole_program.sh BUILD_DIR [CLIP] [ROUNDS]
# For `fingersight bench --preload --repeat N` and tests/fs_opencv_pipeline --repeat N (the plain
# one-thread OpenCV version of the same steps): wall time of 11 passes over the preloaded clip
# minus 1 pass, so start-up, decoding and preloading cancel; per frame = that / (10 x frames).
# ROUNDS (3) alternations, the two programs' order swapped each round; medians and the spread.
# Wall time on a shared machine is noisy: run it on a quiet one and compare rounds.
set -euo pipefail
shopt -s inherit_errexit  # a program that fails inside $(...) ends the run, not a wrong time
build=${1:?usage: whole_program.sh BUILD_DIR [CLIP] [ROUNDS]}
clip=${2:-$build/clips/sample.avi}
rounds=${3:-3}
ours=$build/tools/fingersight/fingersight
ref=$build/tests/fs_opencv_pipeline
for f in "$ours" "$ref" "$clip"; do
  [ -e "$f" ] || { echo "whole_program: $f missing (build fingersight, fs_opencv_pipeline and fs_sample_clip)" >&2; exit 1; }
done

# The frame count and size, from the reference's own line.
line=$("$ref" --video "$clip" --repeat 1)
frames=$(sed -n 's/^frames processed \([0-9]*\) .*/\1/p' <<<"$line")
size=$(sed -n 's/.* frames, \([0-9]*x[0-9]*\)).*/\1/p' <<<"$line")
[ -n "$frames" ] || { echo "whole_program: no frame count from $ref: $line" >&2; exit 1; }
echo "clip: $clip, $frames frames, $size; $rounds rounds of 11 passes minus 1"

# Wall-clock nanoseconds of one run of the command given.
wall_ns() {
  local t0 t1
  t0=$(date +%s%N)
  "$@" >/dev/null
  t1=$(date +%s%N)
  echo $((t1 - t0))
}
run_ours() { "$ours" bench --video "$clip" --preload --repeat "$1" --quiet; }
run_ref() { "$ref" --video "$clip" --repeat "$1"; }
# Microseconds per frame of one program: (11 passes - 1 pass) / (10 x frames).
per_frame_us() {
  local one eleven
  one=$(wall_ns "$1" 1)
  eleven=$(wall_ns "$1" 11)
  awk -v a="$one" -v b="$eleven" -v n="$frames" 'BEGIN { printf "%.1f", (b - a) / 1000 / (10 * n) }'
}

ours_us=()
ref_us=()
for ((r = 1; r <= rounds; r++)); do
  if ((r % 2)); then
    o=$(per_frame_us run_ours); c=$(per_frame_us run_ref)
  else
    c=$(per_frame_us run_ref); o=$(per_frame_us run_ours)
  fi
  ours_us+=("$o"); ref_us+=("$c")
  echo "round $r: ours $o us/frame, OpenCV $c us/frame, ratio $(awk -v o="$o" -v c="$c" 'BEGIN { printf "%.2f", c / o }')x"
done

median() { printf '%s\n' "$@" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
range() { printf '%s\n' "$@" | sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { print lo "-" hi }'; }
mo=$(median "${ours_us[@]}")
mc=$(median "${ref_us[@]}")
echo "ours:   median $mo us/frame (rounds $(range "${ours_us[@]}"))"
echo "OpenCV: median $mc us/frame (rounds $(range "${ref_us[@]}"))"
echo "ratio of medians: $(awk -v o="$mo" -v c="$mc" 'BEGIN { printf "%.2f", c / o }')x"
