#!/bin/sh
# Where a table load's instructions go on the emulated Cortex-M7 and
# Cortex-M3, per stage and scalar, as a Markdown table for
# docs/performance.md: the load_stages of each preset's target-cost.json
# (tests/firmware/cost_probe.cpp runs each step of the load alone on the
# golden 10 x 10 table), next to the whole load + activate + verify.
#
# Usage: toolchains/load-stages.sh [BUILD_ROOT]   (default: <repo>/build)
# So: `cmake --workflow --preset cortex-m7`, the same for cortex-m3, then this.
# If docs/performance.md has the markers <!-- load-stages:begin --> and
# <!-- load-stages:end -->, the table replaces what is between them;
# otherwise it is printed.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
root=${1:-$repo/build}
doc=$repo/docs/performance.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# "stage": {"f64": V, "f32": V, "fixed": V} -> V of kind (our own layout: one stage per line)
stage_get() {
  awk -v s="\"$2\":" -v k="\"$3\":" '
    index($0, "\"load_stages\"") { in_s = 1; next }
    in_s && index($0, s) { v = substr($0, index($0, k) + length(k)); sub(/^[ ]*/, "", v); sub(/[,}].*$/, "", v); print v; exit }' "$1"
}
load_get() {
  awk -v k="\"$2\":" '
    index($0, "\"load_instructions\"") { in_l = 1; next }
    in_l && /}/ { exit }
    in_l && index($0, k) { v = $0; sub(/^[^:]*:[ ]*/, "", v); sub(/,[ ]*$/, "", v); print v; exit }' "$1"
}
round() { echo "$1" | awk '/^[0-9.]+$/ { printf "%.0f", $1; next } { print "-" }'; }

{
  echo "| target | scalar | fields | stored geometry | plausibility | lookup grid | decoded checksum (one pass) | rest | load + activate + verify |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
} > "$tmp/table"
for preset in cortex-m7 cortex-m3; do
  j=$root/$preset/target-cost.json
  if [ ! -f "$j" ]; then
    echo "| $preset | - | (not measured: run \`cmake --workflow --preset $preset\`) | | | | | | |" >> "$tmp/table"
    continue
  fi
  for kind in f64 f32 fixed; do
    row="| $preset | $kind"
    sum=0
    for stage in fields geometry plausibility grid crc; do
      v=$(round "$(stage_get "$j" $stage $kind)")
      row="$row | $v"
      [ "$v" != "-" ] && sum=$((sum + v))
    done
    total=$(round "$(load_get "$j" $kind)")
    # the rest: activate(), the blocks, the derived geometry, the call chain;
    # the CRC counts twice in a load (at load and in verify()).
    crc=$(round "$(stage_get "$j" crc $kind)")
    if [ "$total" != "-" ] && [ "$crc" != "-" ]; then rest=$((total - sum - crc)); else rest="-"; fi
    echo "$row | $rest | $total |" >> "$tmp/table"
  done
done
{
  echo ""
  echo "Each stage is one step of \`decode_table\` run alone on the golden 10 × 10 table's bytes"
  echo "(\`tests/firmware/cost_probe.cpp\`, counted like the load: SysTick under \`qemu-system-arm -icount shift=0\`,"
  echo "one tick per 40 instructions, less an empty call). A load computes the decoded checksum once and \`verify()\` once more;"
  echo "\"rest\" is the load less the stages and that second checksum pass (activation, the optional blocks, the derived"
  echo "geometry, the calls). Table produced by \`sh toolchains/load-stages.sh\`."
} >> "$tmp/table"
. "$here/readme-section.sh"
replace_readme_section load-stages "$tmp/table" "$doc" "load-stages"
