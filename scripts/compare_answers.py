#!/usr/bin/python3
"""Compare the answers of two roeopt builds on the shipped thesis cases, field by field.

Usage: scripts/compare_answers.py OLD_ROEOPT NEW_ROEOPT [--tolerance 1e-9] [--operations]

Runs `roeopt solve --json` on every configs/case-*.yaml and `roeopt impulsive --json`
on cases B and C with both executables, and prints the relative difference of each
answer field (delta-v, propellant, final mass, burn time, minimum thrust, dual bound,
lambda_m0, impulsive delta-v) and the largest switch-time difference. Exits 1 if a
field differs by more than the tolerance (1e-9 relative: "answers
unchanged") or a status or switch count differs. Used to check that a change of the
numerics (e.g. the semi-analytic shooting core) leaves the thesis values alone.

With --operations, also the 35 pairs of scripts/bench-operations.sh (the seven thesis cases
under min_burn_s 300, min_coast_s 3300, max_burn_s 1000 and the duty cycles {5880, 2400}
and {3000, 600}): status, delta-v, penalty and switch count, from `roeopt solve --set`.
Used to check that a change of the operations search leaves every constrained answer alone.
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
    ap.add_argument("--operations", action="store_true", help="also the 35 operations pairs")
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
    if a.operations:
        cases = ["case-b-planar-12.7", "case-b-planar-25.4", "case-b-planar-31.8", "case-c-3d-12.7",
                 "case-c-3d-25.4", "case-c-3d-50.9", "case-a-rephasing-750km"]
        limits = ["operations.min_burn_s=300", "operations.min_coast_s=3300", "operations.max_burn_s=1000",
                  "operations.duty_cycle={window_s: 5880, max_on_s: 2400}",
                  "operations.duty_cycle={window_s: 3000, max_on_s: 600}"]
        for case in cases:
            for limit in limits:
                args = ["solve", os.path.join("configs", case + ".yaml"), "--set", limit, "--json"]
                x, y = run(a.old, args), run(a.new, args)
                name = f"{case} {limit.replace('operations.', '')}"
                if x["status"] != y["status"]:
                    bad.append(f"{name}: status {x['status']} vs {y['status']}")
                compare(name, "delta_v_mps", x.get("delta_v_mps"), y.get("delta_v_mps"))
                compare(name, "penalty_mps", x.get("penalty_mps"), y.get("penalty_mps"))
                if len(x.get("switch_times_s") or []) != len(y.get("switch_times_s") or []):
                    bad.append(f"{name}: switch counts differ")
    print(f"largest relative difference: {worst:.1e} (tolerance {a.tolerance:g})")
    for b in bad:
        print("DIFFERS:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
