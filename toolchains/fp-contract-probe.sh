#!/bin/sh
# What -ffp-contract=off buys: builds tests/firmware/fp_contract_probe.cpp on the
# host (x86-64 baseline: no FMA, the reference), for Cortex-M7 (QEMU mps2-an500)
# and for AArch64 (qemu-aarch64), the last two with -ffp-contract=off and with
# -ffp-contract=fast (GCC's default for -std=gnu++17), runs each on 20000
# centroids, and prints per build how many star vectors differ from the host's
# bit for bit and the largest difference, max(|dLx|, |dLy|)/Lz in arcseconds.
# Usage (from the repository root): sh toolchains/fp-contract-probe.sh [WORK_DIR]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
w=${1:-$(mktemp -d)}
mkdir -p "$w"
w=$(cd "$w" && pwd)
inc="-I$root/flight/include -I$root/common/include -I$root/tests/firmware"
src=$root/tests/firmware/fp_contract_probe.cpp
flags="-std=gnu++17 -O2 -fno-exceptions -fno-rtti"
m7="-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb --specs=picolibcpp.specs --oslib=semihost --crt0=semihost"
m7map="-Wl,--defsym=__flash=0x0 -Wl,--defsym=__flash_size=0x400000 -Wl,--defsym=__ram=0x60000000 -Wl,--defsym=__ram_size=0x1000000 -Wl,--gc-sections"
g++ $flags -ffp-contract=off $inc "$src" -o "$w/host" && "$w/host" "$w/host.bin"
for mode in off fast; do
  arm-none-eabi-g++ $m7 $flags -ffp-contract=$mode $inc "$src" $m7map -o "$w/m7_$mode.elf"
  sh "$here/qemu-semihost.sh" mps2-an500 "$w/m7_$mode.elf" "$w/cortex-m7_$mode.bin"
  aarch64-linux-gnu-g++ $flags -ffp-contract=$mode $inc "$src" -o "$w/a64_$mode"
  qemu-aarch64 -L /usr/aarch64-linux-gnu "$w/a64_$mode" "$w/aarch64_$mode.bin"
done
python3 - "$w" <<'PY'
import struct, sys
w = sys.argv[1]
arcsec = 4.84813681109536e-06
ref = open(w + "/host.bin", "rb").read()
rec = 36
print("| target | -ffp-contract | f64 vectors differing | f64 max difference (arcsec) | f32 vectors differing | f32 max difference (arcsec) |")
print("|---|---|---:|---:|---:|---:|")
for target in ("cortex-m7", "aarch64"):
    for mode in ("off", "fast"):
        got = open("%s/%s_%s.bin" % (w, target, mode), "rb").read()
        assert len(got) == len(ref), (target, mode, len(got), len(ref))
        n = len(ref) // rec
        row = []
        for off, fmt in ((0, "<3d"), (24, "<3f")):
            size = struct.calcsize(fmt)
            differ, worst = 0, 0.0
            for k in range(n):
                a = struct.unpack(fmt, ref[k * rec + off:k * rec + off + size])
                b = struct.unpack(fmt, got[k * rec + off:k * rec + off + size])
                if a != b:
                    differ += 1
                    worst = max(worst, max(abs(a[0] - b[0]), abs(a[1] - b[1])) / a[2])
            row += ["%d of %d" % (differ, n), "%.2g" % (worst / arcsec)]
        print("| %s | %s | %s |" % (target, mode, " | ".join(row)))
PY
