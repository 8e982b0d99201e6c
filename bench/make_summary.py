#!/usr/bin/env python3
"""Assembles build/bench/bench/summary.json from one run's outputs:

  gbench.json         starcal_bench (Google Benchmark, medians of repetitions)
  gbench_fitter.json  starcal_bench_fitter (the 30x30 campaign), if present
  callgrind.json      run_callgrind.py (instructions per star, exact)
  accuracy.json       starcal_bench --starcal_out_dir (validation 3 sigma)

Every *_ns figure is ns per star (the benchmark's time / its "stars"
counter). Ratios are taken between figures of the same run.

usage: make_summary.py --dir DIR --out DIR/summary.json
"""
import argparse
import json
import os
import platform
import subprocess

# FLOPs per star, counted from flight/corrector.hpp (float/double path), one
# add, sub or mul = 1, an FMA-able a*b+c = 2, sqrt = 1, divide = 1.
FLOPS = {
    "eq7_polynomial": 40,   # xn, yn (2+2), x2, y2 (2), four partial sums (8+6+8+6), dpx, dpy (3+3)
    "eq8_cell_term": 16,    # s, u (2+2), dcx, dcy (6+6)
    "sum_and_apply": 4,     # x + (dpx + dcx), likewise y
    "eq10_star_vector": 12, # ex, ey (2), ex^2+ey^2+f^2 (5, f*f included), sqrt (1), 1/. (1), three products (3)
    "grid_lookup": 4,       # bin index: two (x - lo) * inv_bin
    "split_edge_test": 4,   # a*x + b*y + c on the bin's split edge (computed for every star in the frame)
    "walk_lookup_per_step": 28,  # flight::detail::locate_cell: four edge tests, 7 each
    "walk_guess": 8,        # affine index guess, 4 per axis
}
FLOPS_CORRECTION = FLOPS["eq7_polynomial"] + FLOPS["eq8_cell_term"] + FLOPS["sum_and_apply"] + FLOPS["eq10_star_vector"]


def medians(path):
    if not os.path.exists(path):
        return {}, {}
    with open(path) as f:
        data = json.load(f)
    out = {}
    for b in data.get("benchmarks", []):
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        name = b.get("run_name", b["name"])
        unit = b.get("time_unit", "ns")
        scale = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]
        # CPU time of the process: on a shared, loaded machine wall time also
        # counts the time other processes held the core.
        out[name] = dict(b, real_ns=b["cpu_time"] * scale, wall_ns=b["real_time"] * scale)
    return out, data.get("context", {})


def per_star(b, name):
    r = b.get(name)
    if r is None:
        return None
    return round(r["real_ns"] / r.get("stars", 1.0), 3)


def ratio(a, b):
    return None if a is None or b is None or b == 0 else round(a / b, 2)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    b, ctx = medians(os.path.join(args.dir, "gbench.json"))
    fit, _ = medians(os.path.join(args.dir, "gbench_fitter.json"))
    cg = {}
    p = os.path.join(args.dir, "callgrind.json")
    if os.path.exists(p):
        with open(p) as f:
            cg = json.load(f)
    acc = {}
    p = os.path.join(args.dir, "accuracy.json")
    if os.path.exists(p):
        with open(p) as f:
            acc = json.load(f)

    S = {}
    kinds = ("f64", "f32", "fixed")
    for what in ("call", "latency"):
        S[f"starcal_{what}_ns"] = {k: per_star(b, f"starcal/{what}/{k}") for k in kinds}
    # The batch of record is flight::correct_frame (SoA, vectorised pass 1);
    # flight::correct_batch (array of CorrectedStar, the scalar loop) beside it.
    S["starcal_batch_ns"] = {k: per_star(b, f"starcal/frame/{k}") for k in kinds}
    S["starcal_batch_ns"]["note"] = "flight::correct_frame, 1024 stars into a StarFrame (SoA)"
    for k in kinds:
        r = b.get(f"starcal/frame/{k}")
        if r is not None:
            S["starcal_batch_ns"][f"exact_path_share_{k}"] = round(r.get("exact_path_share", 0.0), 4)
    S["starcal_batch_aos_ns"] = {k: per_star(b, f"starcal/batch/{k}") for k in kinds}
    S["starcal_batch_aos_ns"]["note"] = "flight::correct_batch, 1024 stars into CorrectedStar[] (scalar loop)"

    def cv(mode, k, coef):
        return per_star(b, f"opencv/{mode}/{k}/k:{coef}")

    S["opencv_batch_ns"] = {
        "f64": cv("batch", "f64", 5), "f32": cv("batch", "f32", 5), "fixed": None,
        "k5": {"f64": cv("batch", "f64", 5), "f32": cv("batch", "f32", 5)},
        "k14": {"f64": cv("batch", "f64", 14), "f32": cv("batch", "f32", 14)},
        "note": "cv::undistortPoints, 1024 points per call; f64/f32 = CV_64FC2/CV_32FC2 points, 5-coefficient model; no fixed point in OpenCV",
    }
    S["opencv_call_ns"] = {
        "f64": cv("call", "f64", 5), "f32": None, "fixed": None,
        "k5": {"f64": cv("call", "f64", 5)}, "k14": {"f64": cv("call", "f64", 14)},
        "note": "cv::undistortPoints, one point per call (stack Mat header, reused output)",
    }
    S["naive_ns"] = {"f64": per_star(b, "naive/call/f64"), "f32": None, "fixed": None,
                     "note": "eqs. 7-10 with std::pow and a linear cell search, double (bench/naive.hpp)"}
    S["neural_net_ns"] = {"f64": per_star(b, "neural_net/call/f64"), "f32": None, "fixed": None}
    S["load_verify_us"] = {k: (round(b[f"starcal/load_verify/{k}"]["real_ns"] / 1e3, 3) if f"starcal/load_verify/{k}" in b else None) for k in kinds}
    S["load_us_f64"] = round(b["starcal/load/f64"]["real_ns"] / 1e3, 3) if "starcal/load/f64" in b else None
    S["verify_us_f64"] = round(b["starcal/verify/f64"]["real_ns"] / 1e3, 3) if "starcal/verify/f64" in b else None

    # Instructions per star: call mode, x86-64-v3 (FMA) is the headline.
    drv = cg.get("drivers", {})
    S["instructions_per_star"] = {k: drv.get("v3", {}).get("call", {}).get(k) for k in kinds}
    S["instructions_per_star"]["note"] = "callgrind Ir, one star per call, -O3 -march=x86-64-v3 (FMA); (Ir(2N)-Ir(N))/N"
    S["instructions_per_star_no_fma"] = {k: drv.get("base", {}).get("call", {}).get(k) for k in kinds}
    S["instructions_per_star_batch"] = {k: drv.get("v3", {}).get("frame", {}).get(k) for k in kinds}
    S["instructions_per_star_batch"]["note"] = "correct_frame, 1024 per call, x86-64-v3 (AVX2 gathers)"
    S["instructions_per_star_batch_aos"] = {k: drv.get("v3", {}).get("batch", {}).get(k) for k in kinds}
    S["instructions_scurve_step"] = {k: drv.get("v3", {}).get("scurve_step", {}).get(k) for k in kinds}
    S["instructions_scurve_step"]["note"] = ("what an S-curve block adds per star: call mode on the same table with "
                                             "and without the block, x86-64-v3 (FMA)")

    # Peak and floor.
    peak = {}
    for k in ("f32", "f64"):
        rates = [b[n]["gflop_per_s"] for n in (f"peak/fma/{k}/512bit", f"peak/fma/{k}/256bit") if n in b]
        peak[k] = round(max(rates), 2) if rates else None
    S["peak_gflop_per_s"] = dict(peak, note="measured: 12 independent FMA chains, best of 512/256-bit vectors")
    frame_flops = FLOPS_CORRECTION + FLOPS["grid_lookup"] + FLOPS["split_edge_test"]
    S["flops_per_star"] = {"f64": frame_flops, "f32": frame_flops,
                           "fixed": None, "correction_only": FLOPS_CORRECTION, "breakdown": FLOPS,
                           "with_walk_lookup_one_step": FLOPS_CORRECTION + FLOPS["walk_guess"] + FLOPS["walk_lookup_per_step"],
                           "note": "per star, counted from flight/corrector.hpp and frame_corrector.hpp: the correction, the bin index and the split-edge test; sqrt and divide count 1 each"}
    S["floor_batch_ns"] = {k: (round(S["flops_per_star"][k] / peak[k], 3) if peak.get(k) else None) for k in ("f64", "f32")}
    S["floor_batch_ns"]["fixed"] = None
    # The loads the frame's pass 1 needs per star, through data-dependent
    # indices (vector gathers), timed alone: bench/lookup_floor.cpp.
    S["lookup_floor_batch_ns"] = {"f32": per_star(b, "floor/lookup/f32"), "f64": None, "fixed": None,
                                  "note": "bench/lookup_floor.cpp: 1 grid entry + 1 split edge + 5 coefficient pairs per star, gathered, no arithmetic"}

    S["fitter"] = {name: {"median_ms": round(r["real_ns"] / 1e6, 3)} for name, r in fit.items()}
    S["fitter"]["note"] = "bench/bench_fitter.cpp: fit of a 30x30-node campaign"
    S["accuracy"] = acc

    sb = S["starcal_batch_ns"]
    ocb = S["opencv_batch_ns"]
    ocb_fast = min(x for x in (ocb["k5"]["f64"], ocb["k14"]["f64"], ocb["k5"]["f32"], ocb["k14"]["f32"]) if x is not None) if ocb["f64"] else None
    occ_fast = min(x for x in (S["opencv_call_ns"]["k5"]["f64"], S["opencv_call_ns"]["k14"]["f64"]) if x is not None) if S["opencv_call_ns"]["f64"] else None
    call64 = S["starcal_call_ns"]["f64"]
    ratios = {
        "opencv_batch_fastest_over_starcal_batch_f32": ratio(ocb_fast, sb["f32"]),
        "opencv_batch_fastest_over_starcal_batch_aos_f32": ratio(ocb_fast, S["starcal_batch_aos_ns"]["f32"]),
        "starcal_batch_f32_over_floor": ratio(sb["f32"], S["floor_batch_ns"]["f32"]),
        "starcal_batch_f32_over_lookup_floor": ratio(sb["f32"], S["lookup_floor_batch_ns"]["f32"]),
        "lookup_floor_over_flop_floor_f32": ratio(S["lookup_floor_batch_ns"]["f32"], S["floor_batch_ns"]["f32"]),
        "opencv_batch_fastest_over_starcal_call_f64": ratio(ocb_fast, call64),
        "opencv_call_fastest_over_starcal_call_f64": ratio(occ_fast, call64),
        "naive_over_starcal_call_f64": ratio(S["naive_ns"]["f64"], call64),
        "neural_net_over_starcal_call_f64": ratio(S["neural_net_ns"]["f64"], call64),
        "fixed_over_f32_instructions": ratio(S["instructions_per_star"]["fixed"], S["instructions_per_star"]["f32"]),
    }
    S["ratios"] = ratios
    ips = S["instructions_per_star"]
    acc_ok = None
    if acc.get("starcal_f64") and acc.get("opencv_k14"):
        sc = acc["starcal_f64"]
        acc_ok = all(sc[a] < min(acc["opencv_k5"][a], acc["opencv_k14"][a]) for a in ("x_3sigma_arcsec", "y_3sigma_arcsec"))

    def t(name, value, target, ok):
        return {"target": name, "value": value, "required": target, "met": ok}

    def ge(v, x):
        return None if v is None else v >= x

    def le(v, x):
        return None if v is None else v <= x

    S["targets"] = [
        t("batch f32 vs OpenCV batch (flight::correct_frame)", ratios["opencv_batch_fastest_over_starcal_batch_f32"], ">= 25x", ge(ratios["opencv_batch_fastest_over_starcal_batch_f32"], 25)),
        t("batch f32 / FLOP floor (flight::correct_frame)", ratios["starcal_batch_f32_over_floor"], "<= 3x", le(ratios["starcal_batch_f32_over_floor"], 3)),
        t("call f64 vs OpenCV batch per point", ratios["opencv_batch_fastest_over_starcal_call_f64"], ">= 5x", ge(ratios["opencv_batch_fastest_over_starcal_call_f64"], 5)),
        t("call f64 vs OpenCV one point per call", ratios["opencv_call_fastest_over_starcal_call_f64"], ">= 30x", ge(ratios["opencv_call_fastest_over_starcal_call_f64"], 30)),
        t("instructions/star f64, FMA (x86-64-v3)", ips["f64"], "<= 150", le(ips["f64"], 150)),
        t("instructions/star f64, no FMA (x86-64)", S["instructions_per_star_no_fma"]["f64"], "<= 200", le(S["instructions_per_star_no_fma"]["f64"], 200)),
        t("fixed / f32 instructions", ratios["fixed_over_f32_instructions"], "<= 1.5x", le(ratios["fixed_over_f32_instructions"], 1.5)),
        t("more accurate than OpenCV 5 and 14 (validation 3 sigma, both axes)", acc_ok, "true", acc_ok),
    ]
    try:
        cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"], capture_output=True, text=True).stdout.strip()
    except OSError:
        cpu = platform.processor()
    S["machine"] = {"cpu": cpu, "cores": os.cpu_count(), "gbench_context": {k: ctx.get(k) for k in ("date", "host_name", "num_cpus", "mhz_per_cpu", "library_build_type", "load_avg") if k in ctx}}
    S["units"] = "ns per star (median of repetitions) unless named otherwise"
    with open(args.out, "w") as f:
        json.dump(S, f, indent=2)
        f.write("\n")
    print(json.dumps(S["targets"], indent=1))


if __name__ == "__main__":
    main()
