#!/bin/sh
# Regenerates the firmware golden data (tests/firmware/golden/*.h) with the
# host tools: `starcal simulate` (paper sensor, fixed seed) -> `starcal fit`
# (one table per scalar kind) -> `starcal export-c` (the table as a C array)
# (the f32 table also as header + source in a named section, placed_f32.*)
# -> `starcal apply` (the flight runtime on the host, per kind) on a fixed set
# of centroids -> C headers of golden centroids, vectors and statuses.
# The S-curve set: the same tables with a known pixel-phase correction added
# as an S-curve block (format version 2) by golden_scurve.cpp, compiled here
# with the host compiler (${CXX:-c++}) against common/ alone. The thermal
# sets: the same tables with a fixed temperature model added as a thermal
# block by golden_thermal.cpp, applied at 31.5, 65 and 90 °C.
#
# Usage: make-golden.sh STARCAL OUT_DIR [--check COMMITTED_DIR]
#   STARCAL        path of the built `starcal`
#   OUT_DIR        where to write the headers (created)
#   --check DIR    then compare every generated header with DIR's copy and
#                  fail (exit 1) naming the ones that differ (the ctest
#                  firmware.golden_up_to_date runs this against the committed copy)
# To refresh the committed copy:  make-golden.sh build/default/ground/starcal tests/firmware/golden
set -eu
starcal=$1; out=$2; shift 2
check=""
if [ "${1:-}" = "--check" ]; then check=$2; fi
mkdir -p "$out"
# scratch (campaign, tables, apply outputs): GOLDEN_WORK if set (kept), else a temporary folder
if [ -n "${GOLDEN_WORK:-}" ]; then w=$GOLDEN_WORK; mkdir -p "$w"; else w=$(mktemp -d); trap 'rm -rf "$w"' EXIT; fi

# 1. campaign + validation set of the paper-like sensor (deterministic seed)
"$starcal" simulate --out "$w/sim" >"$w/simulate.log"
campaign=$w/sim/campaign.csv
validation=$w/sim/validation.csv

# 2. the query centroids: an 8x8 grid over the whole detector (the rim lies
#    outside the node mesh: extrapolated), the first 24 validation points
#    (inside the mesh, off the nodes), and 4 points off the detector.
{
  echo "# starcal firmware golden centroids (tests/firmware/make-golden.sh)"
  echo "x_px,y_px"
  awk 'BEGIN { for (j = 0; j < 8; j++) for (i = 0; i < 8; i++)
                 printf "%.4f,%.4f\n", 1.375 + i * 145.625, 2.625 + j * 145.5 }'
  awk -F, '
    /^#/ || NF < 2 { next }
    !hdr { for (k = 1; k <= NF; k++) { if ($k == "x_px") cx = k; if ($k == "y_px") cy = k }; hdr = 1; next }
    n < 24 { print $cx "," $cy; n++ }' "$validation"
  echo "-0.75,500.5"
  echo "1024.25,10"
  echo "300.5,-3"
  echo "600.25,1100"
} > "$w/points.csv"

gen="tests/firmware/make-golden.sh"
here=$(cd "$(dirname "$0")" && pwd)
"${CXX:-c++}" -std=c++17 -O1 -I"$here/../../common/include" "$here/golden_scurve.cpp" -o "$w/golden_scurve"
"${CXX:-c++}" -std=c++17 -O1 -I"$here/../../common/include" "$here/golden_thermal.cpp" -o "$w/golden_thermal"
for kind in f64 f32 fixed; do
  "$starcal" fit "$campaign" --validation "$validation" --table "$w/table_$kind.bin" \
    --report "$w/report_$kind.json" --scalar "$kind" >"$w/fit_$kind.log"
  "$w/golden_scurve" "$w/table_$kind.bin" "$w/table_scurve_$kind.bin"
  "$w/golden_thermal" "$w/table_$kind.bin" "$w/table_thermal_$kind.bin"
  if [ "$kind" = f32 ]; then
    # the header + source form, placed in a named section (c_api.table_section)
    "$starcal" export-c "$w/table_$kind.bin" --out "$out/placed_f32.h" --source "$out/placed_f32.c" \
      --symbol starcal_placed_table_f32 --section .starcal_tables --align 64
  fi
done
# The thermal sets: the thermal table at a temperature inside the calibrated
# range (31.5 °C), at the end of the margin (65 °C: no flag) and beyond it
# (90 °C: clamped, flagged). golden_checks.hpp holds the same temperatures.
for set in "" scurve_ thermal_inside_ thermal_margin_ thermal_outside_; do
for kind in f64 f32 fixed; do
  name=$set$kind
  tname=$name; temp=""
  case "$set" in
    thermal_inside_) tname=thermal_$kind; temp="--temperature 31.5" ;;
    thermal_margin_) tname=thermal_$kind; temp="--temperature 65" ;;
    thermal_outside_) tname=thermal_$kind; temp="--temperature 90" ;;
  esac
  if [ "$set" = "" ] || [ "$set" = scurve_ ] || [ "$set" = thermal_inside_ ]; then
    "$starcal" export-c "$w/table_$tname.bin" --out "$out/table_$tname.h" --symbol "starcal_golden_table_$tname"
  fi
  # shellcheck disable=SC2086 # $temp is empty or one option with its value
  "$starcal" apply --table "$w/table_$tname.bin" "$w/points.csv" --out "$w/stars_$name.csv" --scalar "$kind" $temp
  # the double runtime on the same table: the reference of the float/fixed bounds
  # shellcheck disable=SC2086
  "$starcal" apply --table "$w/table_$tname.bin" "$w/points.csv" --out "$w/ref_$name.csv" --scalar f64 $temp
  # golden stars: the query centroid (from points.csv, as written), then
  # apply's x_px, y_px, vx, vy, vz, status, then the double vector (same rows).
  awk -F, -v kind="$kind" -v name="$name" -v tname="$tname" -v gen="$gen" -v pts="$w/points.csv" -v ref="$w/ref_$name.csv" '
    function cols(line, c,   f, n, k) { n = split(line, f, ","); for (k = 1; k <= n; k++) c[f[k]] = k }
    BEGIN {
      while ((getline l < pts) > 0) { if (l ~ /^#/ || l ~ /^x_px/) continue; np++; split(l, p, ","); px[np] = p[1]; py[np] = p[2] }
      while ((getline l < ref) > 0) {
        if (l ~ /^#/) continue
        if (!rh) { cols(l, rc); rh = 1; continue }
        nr++; split(l, f, ","); rvx[nr] = f[rc["vx"]]; rvy[nr] = f[rc["vy"]]; rvz[nr] = f[rc["vz"]]
      }
      printf "// Generated by %s from `starcal apply --scalar %s` (do not edit).\n", gen, kind
      printf "// Host (x86-64) results of the flight runtime on table_%s.h for the centroids below:\n", tname
      printf "// {x_px, y_px, apply x_px, apply y_px, vx, vy, vz, status, double vx, vy, vz}.\n"
      printf "#pragma once\n#include \"golden_types.h\"\n\n"
      printf "static const starcal_golden_star starcal_golden_stars_%s[] = {\n", name
    }
    /^#/ { next }
    !hdr { cols($0, col); hdr = 1; next }
    { n++; printf "  {%s, %s, %s, %s, %s, %s, %s, %s, %s, %s, %s},\n", px[n], py[n], $col["x_px"], $col["y_px"],
             $col["vx"], $col["vy"], $col["vz"], $col["status"], rvx[n], rvy[n], rvz[n] }
    END {
      printf "};\n"
      if (n != np || nr != np) { printf "make-golden: %d/%d rows from apply, %d centroids\n", n, nr, np > "/dev/stderr"; exit 1 }
    }' "$w/stars_$name.csv" > "$out/stars_$name.h"
done
done

if [ -n "$check" ]; then
  bad=0
  for f in table_f64.h table_f32.h table_fixed.h stars_f64.h stars_f32.h stars_fixed.h \
           placed_f32.h placed_f32.c \
           table_scurve_f64.h table_scurve_f32.h table_scurve_fixed.h \
           stars_scurve_f64.h stars_scurve_f32.h stars_scurve_fixed.h \
           table_thermal_f64.h table_thermal_f32.h table_thermal_fixed.h \
           stars_thermal_inside_f64.h stars_thermal_inside_f32.h stars_thermal_inside_fixed.h \
           stars_thermal_margin_f64.h stars_thermal_margin_f32.h stars_thermal_margin_fixed.h \
           stars_thermal_outside_f64.h stars_thermal_outside_f32.h stars_thermal_outside_fixed.h; do
    if ! cmp -s "$out/$f" "$check/$f"; then
      echo "golden data is stale: $check/$f differs from the regenerated $out/$f"
      bad=1
    fi
  done
  if [ $bad -ne 0 ]; then
    echo "refresh with: sh tests/firmware/make-golden.sh <build>/ground/starcal tests/firmware/golden"
    exit 1
  fi
  echo "golden data up to date ($check)"
fi
