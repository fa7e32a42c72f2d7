#!/usr/bin/python3
"""Fixed-size vs dynamic-size table of rov_bench.

Runs rov_bench once with repetitions (JSON output), pairs every benchmark with its baseline of the same math
(name + "_DynamicSize" or "_StdVector"; "X_FixedSize" pairs with "X_DynamicSize") and prints, per pair, the
median and the p90 over the repetitions of the per-repetition mean time, and the ratio of the medians
(baseline / fixed). Times are CPU time per iteration (the machine is shared: wall time counts preemption by
other processes, CPU time does not). Each repetition's time is the mean over many iterations, so p90 here is the spread between
repetitions (noise from other processes), not a per-step tail; per-step tails are in tests/timing.

    tests/bench/ratio_table.py [--bench build/host/tests/rov_bench] [--repetitions 10] [--min-time 0.1]
                               [--filter REGEX] [--json FILE]
"""
import argparse
import json
import statistics
import subprocess
import sys

BASELINE_SUFFIXES = ("_DynamicSize", "_StdVector")


def quantile(values, q):
    v = sorted(values)
    if len(v) == 1:
        return v[0]
    pos = q * (len(v) - 1)
    lo = int(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def to_ns(value, unit):
    return value * {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/host/tests/rov_bench")
    ap.add_argument("--repetitions", type=int, default=10)
    ap.add_argument("--min-time", type=float, default=0.1, help="seconds per repetition and benchmark")
    ap.add_argument("--filter", default="", help="--benchmark_filter regex (default: every benchmark)")
    ap.add_argument("--json", help="also write the table as JSON to this file")
    a = ap.parse_args()
    if a.repetitions < 2:
        sys.exit("ratio_table.py: --repetitions must be at least 2")
    cmd = [a.bench, "--benchmark_format=json", f"--benchmark_repetitions={a.repetitions}",
           f"--benchmark_min_time={a.min_time}"]
    if a.filter:
        cmd.append(f"--benchmark_filter={a.filter}")
    try:
        out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    except FileNotFoundError:
        sys.exit(f"ratio_table.py: {a.bench} not found (cmake --build --preset host --target rov_bench)")
    except subprocess.CalledProcessError as e:
        sys.exit(f"ratio_table.py: {a.bench} failed with status {e.returncode}")
    runs = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        runs.setdefault(b["run_name"], []).append(to_ns(b["cpu_time"], b["time_unit"]))

    def stats(name):
        t = runs[name]
        return {"median_ns": statistics.median(t), "p90_ns": quantile(t, 0.9), "repetitions": len(t)}

    rows, paired = [], set()
    for name in runs:
        if name.endswith(BASELINE_SUFFIXES):
            continue
        base = name[: -len("_FixedSize")] if name.endswith("_FixedSize") else name
        for suffix in BASELINE_SUFFIXES:
            if base + suffix in runs:
                f, d = stats(name), stats(base + suffix)
                rows.append({"benchmark": name, "baseline": base + suffix, "fixed": f, "dynamic": d,
                             "ratio": d["median_ns"] / f["median_ns"]})
                paired.update((name, base + suffix))
                break
    unpaired = [n for n in runs if n not in paired]

    def fmt(ns):
        return f"{ns / 1e3:10.2f} us" if ns >= 1e4 else f"{ns:10.1f} ns"

    w = max([len(r["benchmark"]) for r in rows] + [len(n) for n in unpaired] + [10])
    print(f"{'benchmark':<{w}}  {'median':>13}  {'p90':>13}  {'baseline median':>15}  {'p90':>13}  {'ratio':>6}")
    for r in rows:
        print(f"{r['benchmark']:<{w}}  {fmt(r['fixed']['median_ns'])}  {fmt(r['fixed']['p90_ns'])}  "
              f"{fmt(r['dynamic']['median_ns']):>15}  {fmt(r['dynamic']['p90_ns'])}  {r['ratio']:5.1f}x")
    for n in unpaired:
        s = stats(n)
        print(f"{n:<{w}}  {fmt(s['median_ns'])}  {fmt(s['p90_ns'])}  {'(no baseline)':>15}")
    print(f"(CPU time per iteration; {a.repetitions} repetitions of >= {a.min_time} s; ratio = baseline median / "
          f"fixed-size median; baselines: dynamic-size Eigen, std::vector buffers)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump({"pairs": rows, "unpaired": {n: stats(n) for n in unpaired}}, fh, indent=1)


if __name__ == "__main__":
    main()
