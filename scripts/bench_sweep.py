#!/usr/bin/python3
"""Sweep benchmark: wall time of an N x N rephasing map (default
101 x 101, thesis 5.1.2 geometry at 750 km, 0.035 N) with 1 and 2 threads, points/s,
parallel speed-up, mean Newton iterations of warm-started and cold points, the share of
converged points whose warm starts failed and that fell back to the cold path (and how
many were saved by the retry from the plain parent), and peak memory (/usr/bin/time -v)
at two grid sizes to show that memory stays flat; with --overnight also
sweeps/overnight-map.yaml (201 x 201) on 2 threads.

Needs Debian's python3-h5py and the `time` package (/usr/bin/time).

    scripts/bench_sweep.py [--roeopt build/roeopt] [--size 101] [--small 51] [--overnight]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def run(roeopt, sweep, out, threads):
    cmd = ["/usr/bin/time", "-v", roeopt, "sweep", sweep, "--threads", str(threads),
           "--progress", "none", "--out", out]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode not in (0, 4):  # 4: table written, some points failed
        sys.exit(f"sweep failed ({done.returncode}):\n{done.stdout}\n{done.stderr}")
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", done.stderr)
    hours, minutes, seconds = wall.groups()
    wall_s = int(hours or 0) * 3600 + int(minutes) * 60 + float(seconds)
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", done.stderr).group(1))
    with h5py.File(out, "r") as f:
        p = f["points"]
        status = p["status"][()]
        warm = p["warm_start_from"][()] >= 0
        kind = p["warm_start_kind"][()] if "warm_start_kind" in p else np.zeros(len(status), dtype=np.int8)
        iterations = p["iterations"][()]
        converged = status == 0
        stats = {
            "points": len(status),
            "converged": int(converged.sum()),
            "infeasible": int((status == 1).sum()),
            "failed": int((status == 2).sum()),
            "warm_iter": float(iterations[converged & warm].mean()) if (converged & warm).any() else float("nan"),
            "cold_iter": float(iterations[converged & ~warm].mean()) if (converged & ~warm).any() else float("nan"),
            "cold_points": int((converged & ~warm).sum()),
            "fallback_pct": 100.0 * float((converged & ~warm).sum()) / max(int(converged.sum()), 1),
            "parent_points": int((converged & (kind == 2)).sum()),
        }
    return wall_s, rss_kb, stats


def write_sweep(directory, n):
    path = os.path.join(directory, f"map-{n}.yaml")
    with open(path, "w") as f:
        f.write(f"""base: {ROOT}/configs/rephasing-750km.yaml
axes:
  - name: delta_a_m
    linspace: {{start: -200, stop: 200, num: {n}}}
  - name: delta_dlambda_m
    linspace: {{start: -16000, stop: 16000, num: {n}}}
output: map-{n}.h5
""")
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--roeopt", default=os.path.join(ROOT, "build", "roeopt"))
    parser.add_argument("--size", type=int, default=101, help="grid points per axis of the main map")
    parser.add_argument("--small", type=int, default=51, help="a smaller map, for the memory comparison (0: skip)")
    parser.add_argument("--overnight", action="store_true", help="also sweeps/overnight-map.yaml on 2 threads")
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="roeopt-bench-") as tmp:
        runs = [(args.size, 1), (args.size, 2)] + ([(args.small, 2)] if args.small else [])
        for n, threads in runs:
            sweep = write_sweep(tmp, n)
            wall, rss, stats = run(args.roeopt, sweep, os.path.join(tmp, f"map-{n}-{threads}.h5"), threads)
            rows.append((n, threads, wall, rss, stats))
            print(f"  {n} x {n}, {threads} thread(s): {wall:.1f} s", file=sys.stderr)
        if args.overnight:
            sweep = os.path.join(ROOT, "sweeps", "overnight-map.yaml")
            wall, rss, stats = run(args.roeopt, sweep, os.path.join(tmp, "overnight.h5"), 2)
            rows.append((201, 2, wall, rss, stats))
            print(f"  overnight 201 x 201, 2 threads: {wall:.1f} s", file=sys.stderr)
    print(f"{'grid':>9} {'threads':>7} {'wall [s]':>9} {'points/s':>9} {'speed-up':>8} {'warm it':>8} "
          f"{'cold it':>8} {'cold pts':>8} {'cold %':>7} {'parent':>7} {'conv':>6} {'infeas':>6} {'failed':>6} "
          f"{'peak MB':>8}")
    base_wall = {n: wall for n, threads, wall, _, _ in rows if threads == 1}
    for n, threads, wall, rss, s in rows:
        speedup = base_wall[n] / wall if n in base_wall else float("nan")
        print(f"{n:>4} x {n:<3} {threads:>7} {wall:>9.2f} {s['points'] / wall:>9.1f} {speedup:>8.2f} "
              f"{s['warm_iter']:>8.2f} {s['cold_iter']:>8.2f} {s['cold_points']:>8} {s['fallback_pct']:>7.1f} "
              f"{s['parent_points']:>7} {s['converged']:>6} "
              f"{s['infeasible']:>6} {s['failed']:>6} {rss / 1024:>8.1f}")
    print("cold % = converged points whose warm starts failed (answer from the cold path); parent = converged from "
          "the plain parent after the extrapolation failed")
    print("targets: 101 x 101 in <= 5 s and 201 x 201 in <= 15 s on 2 threads, cold % <= 3, flat memory; "
          "speed-up >= 1.8, <= 3 warm iterations")


if __name__ == "__main__":
    main()
