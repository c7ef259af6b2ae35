#!/usr/bin/python3
"""The CPU time (user + sys) of one J2 cold solve in a fresh process, per config.

Runs `roeopt solve CONFIG` (stdout discarded) RUNS times for every shipped config with
`model: j2`, for case C (configs/case-c-3d-*.yaml) with `--set model=j2`, and for the
15-revolution case C of results/thesis/truth.md; beside each, the same config with
`--set model=keplerian`, and `roeopt --version` (the process's start-up floor: loading
roeopt and its shared libraries). Prints the median and the minimum over the runs, in ms,
from the children's rusage (what `perf stat -e task-clock` counts), and whether the
median is within the 10 ms budget of a J2 cold solve. Timings on a shared machine move
with its load: compare figures taken in one run of this script.

With --compare OTHER_ROEOPT, each config's runs alternate between the two executables
(the same load for both) and the line adds the other's median and the ratio.

Usage: scripts/bench_j2_cold.py [--build BUILD_DIR] [--runs N] [--compare OTHER_ROEOPT]
       (defaults: build, 20)
"""
import argparse
import glob
import os
import resource
import statistics
import subprocess
import sys

BUDGET_MS = 10.0


def cpu_ms(command):
    """User + sys CPU of one run of command, in ms (exit status 0 or 3 expected)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    code = subprocess.call(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if code not in (0, 3):
        sys.exit(f"bench_j2_cold: {' '.join(command)} exited with {code}")
    return 1e3 * ((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))


def measure(command, runs, other=None):
    """(median, min) of command's CPU; with other (another executable), runs alternate
    between the two and the result adds other's (median, min)."""
    samples, others = [], []
    for _ in range(runs):
        samples.append(cpu_ms(command))
        if other:
            others.append(cpu_ms([other] + command[1:]))
    out = (statistics.median(samples), min(samples))
    return out + ((statistics.median(others), min(others)) if other else ())


def uses_j2(path):
    with open(path) as f:
        return any(line.split("#")[0].strip() == "model: j2" for line in f)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default=os.path.join(root, "build"))
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--compare", help="another roeopt executable, timed alternately with BUILD_DIR's")
    args = parser.parse_args()
    roeopt = os.path.join(args.build, "roeopt")
    if not os.access(roeopt, os.X_OK):
        sys.exit(f"bench_j2_cold: no roeopt in {args.build} (cmake --build {args.build} --target roeopt)")
    configs = os.path.join(root, "configs")
    cases = [(os.path.relpath(p, root), []) for p in sorted(glob.glob(os.path.join(configs, "*.yaml"))) if uses_j2(p)]
    for p in sorted(glob.glob(os.path.join(configs, "case-c-3d-*.yaml"))):
        if "literal" not in p:
            cases.append((os.path.relpath(p, root), ["--set", "model=j2"]))
    # results/thesis/truth.md's 15-revolution case C (scripts/regenerate-thesis.sh).
    cases.append(("configs/case-c-3d-12.7.yaml",
                  ["--set", "model=j2", "--set", "maneuver.revolutions=15", "--set", "deputy.thrust_accel_mps2=2e-5"]))
    print(f"machine: {os.cpu_count()} cores; load average {os.getloadavg()[0]:.1f}; "
          f"{args.runs} runs each, CPU = user + sys of the process")
    other = os.path.abspath(args.compare) if args.compare else None

    def versus(m):
        return f"; other {m[2]:.2f} ms, ratio {m[0] / m[2]:.2f}" if other else ""

    floor = measure([roeopt, "--version"], args.runs, other)
    print(f"{'roeopt --version (start-up floor)':78s} median {floor[0]:6.2f} ms  min {floor[1]:6.2f} ms{versus(floor)}")
    os.chdir(root)
    for config, extra in cases:
        label = " ".join([config] + extra)
        j2 = measure([roeopt, "solve", config] + extra, args.runs, other)
        kep_extra = [a if a != "model=j2" else "model=keplerian" for a in extra]
        if "model=keplerian" not in kep_extra:
            kep_extra += ["--set", "model=keplerian"]
        kep = measure([roeopt, "solve", config] + kep_extra, args.runs)
        verdict = "within" if j2[0] <= BUDGET_MS else "OVER"
        print(f"{label:78s} median {j2[0]:6.2f} ms  min {j2[1]:6.2f} ms  ({verdict} {BUDGET_MS:g} ms; "
              f"keplerian {kep[0]:.2f} ms{versus(j2)})")


if __name__ == "__main__":
    main()
