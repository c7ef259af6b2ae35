#!/usr/bin/python3
"""Compare the answers of two roeopt builds on the shipped thesis cases, field by field.

Usage: scripts/compare_answers.py OLD_ROEOPT NEW_ROEOPT [--tolerance 1e-9]

Runs `roeopt solve --json` on every configs/case-*.yaml and `roeopt impulsive --json`
on cases B and C with both executables, and prints the relative difference of each
answer field (delta-v, propellant, final mass, burn time, minimum thrust, dual bound,
lambda_m0, impulsive delta-v) and the largest switch-time difference. Exits 1 if a
field differs by more than the tolerance (1e-9 relative: "answers
unchanged") or a status or switch count differs. Used to check that a change of the
numerics (e.g. the semi-analytic shooting core) leaves the thesis values alone.
"""
import argparse, glob, json, os, subprocess, sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOLVE_FIELDS = ["delta_v_mps", "propellant_kg", "final_mass_kg", "burn_time_s", "min_thrust_N",
                "dual_bound_mps", "lambda_m0"]


def run(exe, args):
    out = subprocess.run([exe] + args, capture_output=True, text=True, cwd=REPO)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tolerance", type=float, default=1e-9)
    a = ap.parse_args()
    worst, bad = 0.0, []

    def compare(name, field, x, y):
        nonlocal worst
        if x is None or y is None:
            if (x is None) != (y is None):
                bad.append(f"{name} {field}: {x} vs {y}")
            return
        rel = abs(x - y) / max(abs(x), 1e-300)
        worst = max(worst, rel)
        print(f"{name:36s} {field:18s} {x:.15g} {y:.15g} rel {rel:.1e}")
        if rel > a.tolerance:
            bad.append(f"{name} {field}: relative difference {rel:.2e}")

    for cfg in sorted(glob.glob(os.path.join(REPO, "configs", "case-*.yaml"))):
        name = os.path.basename(cfg)
        x, y = run(a.old, ["solve", cfg, "--json"]), run(a.new, ["solve", cfg, "--json"])
        if x["status"] != y["status"]:
            bad.append(f"{name}: status {x['status']} vs {y['status']}")
        for f in SOLVE_FIELDS:
            compare(name, f, x.get(f), y.get(f))
        sx, sy = x.get("switch_times_s") or [], y.get("switch_times_s") or []
        if len(sx) != len(sy):
            bad.append(f"{name}: {len(sx)} vs {len(sy)} switches")
        diff = max([abs(p - q) for p, q in zip(sx, sy)] or [0.0])
        print(f"{name:36s} {'switch times':18s} {len(sx)} switches, largest difference {diff:.1e} s")
    for cfg in ["configs/case-b-planar-12.7.yaml", "configs/case-c-3d-12.7.yaml"]:
        args = ["impulsive", cfg, "--json", "--isp-s", "300"]
        x, y = run(a.old, args), run(a.new, args)
        compare("impulsive " + os.path.basename(cfg), "delta_v_mps", x.get("delta_v_mps"), y.get("delta_v_mps"))
    print(f"largest relative difference: {worst:.1e} (tolerance {a.tolerance:g})")
    for b in bad:
        print("DIFFERS:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
