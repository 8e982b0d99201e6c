#!/bin/sh
# Code size and worst-case stack of the flight runtime's correction path, per
# cross target, as a Markdown table for the README.
#
# Usage: toolchains/size-table.sh [BUILD_ROOT]   (default: <repo>/build)
#        toolchains/size-table.sh --check PRESET [BUILD_ROOT]
#
# The first form is the generator: it measures every built preset and
# rewrites the README's table. The second (the CTest test size.table of each
# cross build) measures PRESET only, writes nothing into the source tree, and
# fails when the README's rows for that target differ from the measurement.
#
# Reads BUILD_ROOT/<preset>/tests/firmware/size-probe.manifest for the presets
# cortex-m7, cortex-m3, ppc-be and aarch64 (written at configure time by
# tests/firmware/CMakeLists.txt; each names the probe object size_probe.cpp,
# compiled -Os with -fstack-usage -fcallgraph-info=su, its nm, and the extern
# "C" entry points that wrap the runtime). For each entry point:
#   .text  = sum of `nm -S` sizes of the object's functions reachable from the
#            entry in GCC's call graph (the runtime code the entry pulls in;
#            most of it is inlined into the entry itself);
#   stack  = worst case over call chains of the frames GCC reports (.su
#            figures, summed along the .ci call graph);
#   lib    = functions outside the object that the chain calls (libgcc soft
#            float, libm sqrt): their own code and stack are not included.
# If README.md has the markers <!-- size-table:begin --> and
# <!-- size-table:end -->, the table replaces what is between them; otherwise
# it is printed and written to BUILD_ROOT/size-table.md.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(dirname "$here")
check=""
presets="cortex-m7 cortex-m3 ppc-be aarch64"
if [ "${1:-}" = "--check" ]; then
  check=${2:?usage: size-table.sh --check PRESET [BUILD_ROOT]}
  presets=$check
  shift 2
fi
root=${1:-$repo/build}
readme=$repo/README.md
out=$root/size-table.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

{
  echo "| target | scalar | entry point | .text (bytes) | worst-case stack (bytes) | library calls not counted |"
  echo "|---|---|---|---:|---:|---|"
} > "$tmp/table"
rows=0
for preset in $presets; do
  m=$root/$preset/tests/firmware/size-probe.manifest
  if [ ! -f "$m" ]; then
    echo "| $preset | - | (not built: run \`cmake --workflow --preset $preset\`) | | | |" >> "$tmp/table"
    continue
  fi
  # manifest: KEY=VALUE lines (target, nm, object, ci, entries, flags)
  target=$(sed -n 's/^target=//p' "$m"); nm=$(sed -n 's/^nm=//p' "$m")
  obj=$(sed -n 's/^object=//p' "$m"); entries=$(sed -n 's/^entries=//p' "$m")
  ci=$(echo "$obj" | sed 's/\.[^./]*$/.ci/')
  if [ ! -f "$obj" ] || [ ! -f "$ci" ]; then
    echo "| $target | - | (probe object not built) | | | |" >> "$tmp/table"
    continue
  fi
  "$nm" -S --defined-only "$obj" > "$tmp/nm"
  awk -f "$here/callgraph-stack.awk" -v entries="$entries" "$tmp/nm" "$ci" > "$tmp/res"
  while read -r _ name _ stack _ code _ funcs _ ext flags; do
    # entry names: starcal_probe_<what>_<scalar>
    what=$(echo "$name" | sed 's/^starcal_probe_//; s/_[^_]*$//')
    scalar=$(echo "$name" | sed 's/^.*_//')
    [ -n "${flags:-}" ] && stack="$stack ($flags)"
    # libgcc soft-float helpers (__aeabi_f*/d*, __*sf*/__*df*) are summarised as a count
    nsoft=$(echo "$ext" | tr ',' '\n' | grep -cE '^__aeabi_[fdil]2[fdi]|^__aeabi_[fd](add|sub|mul|div|cmp|rsub)' || true)
    libs=$(echo "$ext" | tr ',' '\n' | grep -vE '^__aeabi_[fdil]2[fdi]|^__aeabi_[fd](add|sub|mul|div|cmp|rsub)' | grep -v '^-$' | sort | tr '\n' ' ' | sed 's/ $//; s/ /, /g')
    if [ "$nsoft" -gt 0 ]; then libs="${libs:+$libs, }$nsoft soft-float helpers"; fi
    [ -z "$libs" ] && libs="-"
    echo "| $target | $scalar | $what | $code | $stack | $libs |" >> "$tmp/table"
    rows=$((rows + 1))
  done < "$tmp/res"
done
{
  echo ""
  echo "Measured by \`toolchains/size-table.sh\` on the probe object \`tests/firmware/size_probe.cpp\`"
  echo "(GCC 12, \`-Os\`, \`-ffunction-sections\`; stack from \`-fstack-usage\` summed along \`-fcallgraph-info\`)."
} >> "$tmp/table"

mkdir -p "$root"
if [ -n "$check" ]; then
  # The measured rows of this preset's target against the README's rows for it.
  label=$(sed -n 's/^target=//p' "$root/$check/tests/firmware/size-probe.manifest" 2>/dev/null || true)
  if [ -z "$label" ] || [ "$rows" -eq 0 ]; then
    echo "size-table: nothing measured for $check under $root" >&2
    exit 1
  fi
  grep -F "| $label | " "$tmp/table" > "$tmp/measured" || true
  awk '/<!-- size-table:begin -->/ { on = 1; next } /<!-- size-table:end -->/ { on = 0 } on' "$readme" |
    grep -F "| $label | " > "$tmp/committed" || true
  if cmp -s "$tmp/measured" "$tmp/committed"; then
    echo "size-table: README.md's $label rows are current ($rows rows)"
    exit 0
  fi
  echo "size-table: README.md's $label rows differ from the measurement (- README, + measured):" >&2
  diff "$tmp/committed" "$tmp/measured" >&2 || true
  echo "size-table: regenerate them with: sh toolchains/size-table.sh (after building the cross presets)" >&2
  exit 1
fi
cp "$tmp/table" "$out"
. "$here/readme-section.sh"
replace_readme_section size-table "$tmp/table" "$readme" "size-table ($rows rows, copy in $out)"
