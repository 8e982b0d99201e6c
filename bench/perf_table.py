#!/usr/bin/env python3
"""summary.json -> the README's performance table (markdown).

Prints the table; and, unless --no-readme, writes it into README.md and
docs/performance.md between <!-- perf-table:begin --> and
<!-- perf-table:end -->, and the performance targets (summary["targets"]) into
docs/performance.md between <!-- perf-targets:begin --> and
<!-- perf-targets:end -->, where the markers exist.

usage: perf_table.py build/bench/bench/summary.json [--readme README.md] [--doc docs/performance.md] [--no-readme]
"""
import argparse
import json
import os
import sys

BEGIN, END = "<!-- perf-table:begin -->", "<!-- perf-table:end -->"


def fmt(v, digits=2):
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.{digits}f}" if v < 100 else f"{v:.0f}"
    return str(v)


def table(s):
    call = s["starcal_call_ns"]
    ref = call.get("f64")
    rows = []

    def row(what, ns, inst=None, acc=None):
        r = None if ns is None or not ref else ns / ref
        rows.append(f"| {what} | {fmt(ns)} | {fmt(r)}× | {fmt(inst, 0)} | {acc or '—'} |")

    def acc_of(key):
        a = s.get("accuracy", {}).get(key)
        return None if not a else f"{a['x_3sigma_arcsec']:.2f} / {a['y_3sigma_arcsec']:.2f}"

    ips = s.get("instructions_per_star", {})
    ipb = s.get("instructions_per_star_batch", {})
    out = ["| per star | ns | × starcal f64 call | instructions | validation 3σ x / y (″) |", "|---|---:|---:|---:|---:|"]
    names = {"f64": "double", "f32": "float", "fixed": "fixed point"}
    for k in ("f64", "f32", "fixed"):
        row(f"starcal, one star per call, {names[k]}", call.get(k), ips.get(k), acc_of(f"starcal_{k}"))
    for k in ("f64", "f32", "fixed"):
        row(f"starcal, dependent chain (latency), {names[k]}", s["starcal_latency_ns"].get(k))
    ipa = s.get("instructions_per_star_batch_aos", {})
    for k in ("f64", "f32", "fixed"):
        row(f"starcal, `correct_frame` of 1024 (SoA, vectorised), {names[k]}", s["starcal_batch_ns"].get(k), ipb.get(k))
    for k in ("f64", "f32", "fixed"):
        row(f"starcal, `correct_batch` of 1024 (scalar loop), {names[k]}", s.get("starcal_batch_aos_ns", {}).get(k), ipa.get(k))
    for coef in ("k5", "k14"):
        n = coef[1:]
        acc_key = f"opencv_{coef}"
        row(f"`cv::undistortPoints` {n}-coef., 1024 per call, double", s["opencv_batch_ns"][coef].get("f64"), None, acc_of(acc_key))
        row(f"`cv::undistortPoints` {n}-coef., 1024 per call, float", s["opencv_batch_ns"][coef].get("f32"))
        row(f"`cv::undistortPoints` {n}-coef., one per call", s["opencv_call_ns"][coef].get("f64"))
    row("naive eqs. 7–10 (`std::pow`, linear cell search), double", s["naive_ns"].get("f64"), None, acc_of("naive"))
    row("BP neural network (the paper's Table 1), double", s["neural_net_ns"].get("f64"), None, acc_of("neural_net"))
    fl = s.get("flops_per_star", {})
    fb = s.get("floor_batch_ns", {})
    pk = s.get("peak_gflop_per_s", {})
    out += rows
    out.append("")
    lf = s.get("lookup_floor_batch_ns", {}).get("f32")
    out.append(f"FLOPs per star: {fl.get('f32')} (batch floor {fmt(fb.get('f32'), 3)} ns float, {fmt(fb.get('f64'), 3)} ns double "
               f"at a measured peak of {fmt(pk.get('f32'))} / {fmt(pk.get('f64'))} GFLOP/s). "
               f"Lookup floor (the frame's gathered table loads alone, bench/lookup_floor.cpp): {fmt(lf, 3)} ns float. "
               f"Instructions per star without FMA (x86-64): "
               + ", ".join(f"{names[k]} {fmt(s.get('instructions_per_star_no_fma', {}).get(k), 0)}" for k in ("f64", "f32", "fixed"))
               + ". Table load + verify: " + ", ".join(f"{names[k]} {fmt(s['load_verify_us'].get(k))} µs" for k in ("f64", "f32", "fixed")) + ".")
    fit = {k: v for k, v in s.get("fitter", {}).items() if k != "note"}
    if fit:
        out.append("Fitter, 30 × 30 campaign (bench/bench_fitter.cpp): " + ", ".join(f"`{k}` {v['median_ms']:.0f} ms" for k, v in fit.items()) + ".")
    out.append("Ratios are within one run (medians); instruction counts are callgrind's (exact). See docs/performance.md.")
    return "\n".join(out) + "\n"


def targets(s):
    out = ["| target | measured | required | met |", "|---|---:|---:|---|"]
    for t in s.get("targets", []):
        v = t["value"]
        shown = ("yes" if v else "no") if isinstance(v, bool) else fmt(v)
        met = "—" if t["met"] is None else ("yes" if t["met"] else "**no**")
        out.append(f"| {t['target']} | {shown} | {t['required']} | {met} |")
    m = s.get("machine", {})
    ctx = m.get("gbench_context", {})
    out.append("")
    out.append(f"Run: {ctx.get('date', '?')}, {m.get('cpu', '?')}, {ctx.get('num_cpus', '?')} cores at "
               f"{ctx.get('mhz_per_cpu', '?')} MHz, load average {', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}.")
    return "\n".join(out) + "\n"


def splice(path, begin, end, md):
    if not os.path.exists(path):
        return
    with open(path) as f:
        text = f.read()
    b, e = text.find(begin), text.find(end)
    if b < 0 or e < b:
        return
    new = text[: b + len(begin)] + "\n" + md + text[e:]
    if new != text:
        with open(path, "w") as f:
            f.write(new)
        sys.stderr.write(f"perf_table: updated {os.path.normpath(path)}\n")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("summary")
    ap.add_argument("--readme", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "README.md"))
    ap.add_argument("--doc", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "performance.md"))
    ap.add_argument("--no-readme", action="store_true")
    args = ap.parse_args()
    with open(args.summary) as f:
        s = json.load(f)
    md = table(s)
    sys.stdout.write(md)
    tg = targets(s)
    sys.stdout.write("\n" + tg)
    if args.no_readme:
        return
    splice(args.readme, BEGIN, END, md)
    splice(args.doc, BEGIN, END, md)
    splice(args.doc, "<!-- perf-targets:begin -->", "<!-- perf-targets:end -->", tg)


if __name__ == "__main__":
    main()
