#!/usr/bin/env python3
"""Deterministic instruction counts per star, under callgrind.

For each counting driver (one per -march: x86-64-v3 = AVX2+FMA, x86-64 =
baseline SSE2, no FMA), each scalar (f64, f32, fixed) and each mode (call =
one star per call, batch = 1024-star correct_batch calls, frame = 1024-star
correct_frame calls), runs

    valgrind --tool=callgrind DRIVER MODE KIND TABLE N

with N and 2N stars and reports (Ir(2N) - Ir(N)) / N: the fixed costs
(process start, table load, reading the inputs) cancel exactly. Writes JSON.
When the tables folder also holds table_scurve_KIND.bin (the same table
with an S-curve block), the call mode runs on it too ("call_scurve") and
"scurve_step" is the difference: what the S-curve step adds per star.
"call_thermal" is the call mode with the optics of a frame
(flight::optics_at once, correct_star(table, frame, x, y) per star), and
"thermal_ratio" its ratio to "call". When the folder holds
table_sigma_KIND.bin (the same table with a star-weight block), "weighted"
runs flight::correct_star_weighted on both tables, in the same binary:
"weighted_plain" (no block), "weighted_sigma" (with it), "sigma_lookup" their
difference and "sigma_ratio" their ratio. --weighted-only counts "call" and
those alone.

usage: run_callgrind.py --out counts.json --tables DIR --driver v3=PATH --driver base=PATH [--n 8192]
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile


def total_ir(outfile):
    with open(outfile) as f:
        for line in f:
            m = re.match(r"^(summary|totals):\s+(\d+)", line)
            if m:
                return int(m.group(2))
    raise RuntimeError(f"no summary line in {outfile}")


def count(driver, mode, kind, table, n, workdir):
    out = os.path.join(workdir, f"cg.{os.path.basename(driver)}.{mode}.{kind}.{n}.out")
    # Collect only inside the timed loops (the input generation is per star
    # too, so the N/2N difference alone would not remove it).
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=" + out,
           # Anchored at the end of the signature: "*run_calls*" also matches
           # g++'s "[clone .cold]" part, and entering it toggled collection OFF
           # (the walk/rim slow path went uncounted).
           "--toggle-collect=*run_calls*long)", "--toggle-collect=*run_batches*Vec>*)",
           "--toggle-collect=*run_frames*1024ul>&)", "--toggle-collect=*run_thermal_calls*long)",
           "--toggle-collect=*run_weighted_calls*long)",
           driver, mode, kind, table, str(n)]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.stderr.write(r.stdout + r.stderr)
        raise RuntimeError("callgrind run failed: " + " ".join(cmd))
    return total_ir(out)


def count_weighted(path, name, args, work, call):
    """correct_star_weighted per star on the plain table and on the same table
    with a star-weight block (table_sigma_KIND.bin), and what the block adds."""
    out = {"weighted_plain": {}, "weighted_sigma": {}, "sigma_lookup": {}, "sigma_ratio": {}}
    for kind in ("f64", "f32", "fixed"):
        plain = os.path.join(args.tables, f"table_{kind}.bin")
        sigma = os.path.join(args.tables, f"table_sigma_{kind}.bin")
        if not os.path.exists(sigma):
            continue
        for key, table in (("weighted_plain", plain), ("weighted_sigma", sigma)):
            a = count(path, "weighted", kind, table, args.n, work)
            b = count(path, "weighted", kind, table, 2 * args.n, work)
            out[key][kind] = round((b - a) / args.n, 2)
        out["sigma_lookup"][kind] = round(out["weighted_sigma"][kind] - out["weighted_plain"][kind], 2)
        out["sigma_ratio"][kind] = round(out["weighted_sigma"][kind] / call[kind], 3)
        print(f"{name:5s} weighted {kind:5s}: {out['weighted_plain'][kind]:8.2f} without the block, "
              f"{out['weighted_sigma'][kind]:8.2f} with it ({out['sigma_ratio'][kind]:.3f}x call)", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--tables", required=True, help="folder with table_f64.bin, table_f32.bin, table_fixed.bin")
    ap.add_argument("--driver", action="append", required=True, help="NAME=PATH")
    ap.add_argument("--n", type=int, default=8192)
    ap.add_argument("--weighted-only", action="store_true", help="count call and the star-weight modes only")
    args = ap.parse_args()
    result = {"method": "callgrind Ir, (Ir(2N) - Ir(N)) / N", "n": args.n, "drivers": {}}
    with tempfile.TemporaryDirectory() as work:
        for spec in args.driver:
            name, path = spec.split("=", 1)
            per = {}
            for mode in (("call",) if args.weighted_only else ("call", "batch", "frame")):
                per[mode] = {}
                for kind in ("f64", "f32", "fixed"):
                    table = os.path.join(args.tables, f"table_{kind}.bin")
                    a = count(path, mode, kind, table, args.n, work)
                    b = count(path, mode, kind, table, 2 * args.n, work)
                    per[mode][kind] = round((b - a) / args.n, 2)
                    print(f"{name:5s} {mode:5s} {kind:5s}: {per[mode][kind]:8.2f} instructions/star", flush=True)
            per.update(count_weighted(path, name, args, work, per["call"]))
            if args.weighted_only:
                result["drivers"][name] = per
                continue
            per["call_scurve"], per["scurve_step"] = {}, {}
            for kind in ("f64", "f32", "fixed"):
                table = os.path.join(args.tables, f"table_scurve_{kind}.bin")
                if not os.path.exists(table):
                    continue
                a = count(path, "call", kind, table, args.n, work)
                b = count(path, "call", kind, table, 2 * args.n, work)
                per["call_scurve"][kind] = round((b - a) / args.n, 2)
                per["scurve_step"][kind] = round(per["call_scurve"][kind] - per["call"][kind], 2)
                print(f"{name:5s} call+S-curve {kind:5s}: {per['call_scurve'][kind]:8.2f} instructions/star"
                      f" (S-curve step {per['scurve_step'][kind]:+.2f})", flush=True)
            # The same stars, one per call, with the optics of a frame (the
            # temperature model's per-frame context): its per-star cost.
            per["call_thermal"], per["thermal_ratio"] = {}, {}
            for kind in ("f64", "f32", "fixed"):
                table = os.path.join(args.tables, f"table_{kind}.bin")
                a = count(path, "thermal", kind, table, args.n, work)
                b = count(path, "thermal", kind, table, 2 * args.n, work)
                per["call_thermal"][kind] = round((b - a) / args.n, 2)
                per["thermal_ratio"][kind] = round(per["call_thermal"][kind] / per["call"][kind], 3)
                print(f"{name:5s} call+frame optics {kind:5s}: {per['call_thermal'][kind]:8.2f} instructions/star"
                      f" ({per['thermal_ratio'][kind]:.3f}x the table's own)", flush=True)
            result["drivers"][name] = per
    with open(args.out, "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
