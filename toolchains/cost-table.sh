#!/bin/sh
# Instructions per star and per table load on the emulated Cortex-M7 and
# Cortex-M3, next to the code size and stack of the same entry points, as a
# Markdown table for the README.
#
# Usage: toolchains/cost-table.sh [BUILD_ROOT]   (default: <repo>/build)
#
# Reads, for the presets cortex-m7 and cortex-m3:
#   BUILD_ROOT/<preset>/target-cost.json   written by the ctest
#       firmware.cost_probe (tests/firmware/cost_probe.cpp under
#       qemu-system-arm -icount shift=0; see tests/firmware/target-cost.cmake);
#   BUILD_ROOT/<preset>/tests/firmware/size-probe.manifest   the size probe
#       (as toolchains/size-table.sh): .text and worst-case stack of
#       starcal_probe_correct_<scalar> and starcal_probe_load_<scalar>.
# So: `cmake --workflow --preset cortex-m7`, the same for cortex-m3, then this.
# If README.md has the markers <!-- target-cost:begin --> and
# <!-- target-cost:end -->, the table replaces what is between them;
# otherwise it is printed. A copy is written to BUILD_ROOT/target-cost.md.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
root=${1:-$repo/build}
readme=$repo/README.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# value of "group": { ... "kind": V ... } in target-cost.json (our own layout: one key per line)
json_get() {
  awk -v g="\"$2\"" -v k="\"$3\"" '
    index($0, g ":") { in_g = 1; next }
    in_g && /}/ { in_g = 0 }
    in_g && index($0, k ":") { v = $0; sub(/^[^:]*:[ ]*/, "", v); sub(/,[ ]*$/, "", v); print v; exit }' "$1"
}

{
  echo "| target | scalar | instructions per star | load + activate + verify, 10 × 10 table (instructions) | correct: .text / stack (bytes) | load: .text / stack (bytes) |"
  echo "|---|---|---:|---:|---:|---:|"
} > "$tmp/table"
: > "$tmp/ratios"
for preset in cortex-m7 cortex-m3; do
  j=$root/$preset/target-cost.json
  if [ ! -f "$j" ]; then
    echo "| $preset | - | (not measured: run \`cmake --workflow --preset $preset\`) | | | |" >> "$tmp/table"
    continue
  fi
  : > "$tmp/res"
  m=$root/$preset/tests/firmware/size-probe.manifest
  if [ -f "$m" ]; then
    nm=$(sed -n 's/^nm=//p' "$m"); obj=$(sed -n 's/^object=//p' "$m"); entries=$(sed -n 's/^entries=//p' "$m")
    ci=$(echo "$obj" | sed 's/\.[^./]*$/.ci/')
    if [ -f "$obj" ] && [ -f "$ci" ]; then
      "$nm" -S --defined-only "$obj" > "$tmp/nm"
      awk -f "$here/callgraph-stack.awk" -v entries="$entries" "$tmp/nm" "$ci" > "$tmp/res"
    fi
  fi
  size_of() {  # entry -> ".text / stack" or "-"
    awk -v e="$1" '$2 == e { s = $4; if ($11 != "") s = s " (" $11 ")"; print $6 " / " s; f = 1 } END { if (!f) print "-" }' "$tmp/res"
  }
  for kind in f64 f32 fixed; do
    ps=$(json_get "$j" instructions_per_star "$kind"); ld=$(json_get "$j" load_instructions "$kind")
    [ "$ps" = "null" ] && ps="not built"
    [ "$ld" = "null" ] && ld="not built"
    ld=$(echo "$ld" | awk '/^[0-9.]+$/ { printf "%.0f", $1; next } { print }')
    echo "| $preset | $kind | $ps | $ld | $(size_of starcal_probe_correct_$kind) | $(size_of starcal_probe_load_$kind) |" >> "$tmp/table"
  done
  f32=$(json_get "$j" instructions_per_star f32); fixed=$(json_get "$j" instructions_per_star fixed)
  echo "$preset $f32 $fixed" | awk '$2 ~ /^[0-9.]+$/ && $3 ~ /^[0-9.]+$/ { printf "%s: fixed / f32 per star = %.2f. ", $1, $3 / $2 }' >> "$tmp/ratios"
done
{
  echo ""
  echo "$(cat "$tmp/ratios")Instructions are counted by \`qemu-system-arm -icount shift=0\`"
  echo "and SysTick (one tick per 40 instructions) in \`tests/firmware/cost_probe.cpp\`, less the same"
  echo "loop around an empty call; one \`correct_star()\` call per star over the golden centroids."
  echo "They are instructions, not cycles (no wait states or dual issue modelled), of the preset's Release build (\`-O3\`);"
  echo ".text and stack are those of the size table above (\`-Os\`)."
  echo "\"-\": that entry point is not in the target's size probe. Table produced by \`sh toolchains/cost-table.sh\`."
} >> "$tmp/table"

mkdir -p "$root"
cp "$tmp/table" "$root/target-cost.md"
. "$here/readme-section.sh"
replace_readme_section target-cost "$tmp/table" "$readme" "cost-table (copy in $root/target-cost.md)"
