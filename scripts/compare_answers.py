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
With --operations-grid, also 448 more: the seven cases under each limit alone over its range
and under minimum burns and coasts together (the list in the code).

With --checks, also each solve's verification figures (the `checks` object), of these and
of configs/eclipse-*.yaml and case B's shadow at RAAN 0..180 deg (steps of 5) and both
thrusts: whether each verdict (terminal_ok, ..., all_ok) is the same, and the largest
change of each figure (terminal errors, switch residual and shift, primer angles) beside
its largest value in each build.
Used to check that a change of the verification leaves its verdicts alone and moves its
figures within their tolerances.

With --sweeps, also the tables (/points) of sweeps/eclipse-raan.yaml, eclipse-raan-off.yaml
and thrust-trade-2d.yaml run on one thread by each build: status, message, iterations,
switch_count and every text column must be identical; for each numeric column the largest
relative difference is printed, and delta_v_mps must not differ at all (solve_time_s is
skipped).
"""
import argparse, glob, json, os, subprocess, sys, tempfile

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
    ap.add_argument("--operations-grid", action="store_true",
                    help="also the seven thesis cases under a wider grid of operations limits")
    ap.add_argument("--checks", action="store_true", help="also the verification figures of each solve")
    ap.add_argument("--sweeps", action="store_true", help="also the tables of three shipped sweeps")
    a = ap.parse_args()
    worst, bad = 0.0, []
    check_changes = {}  # figure -> [largest change, largest value]

    def compare_checks(name, x, y):
        cx, cy = x.get("checks") or {}, y.get("checks") or {}
        for key in sorted(set(cx) | set(cy)):
            u, v = cx.get(key), cy.get(key)
            if isinstance(u, bool) or isinstance(v, bool):
                if u != v:
                    bad.append(f"{name} checks.{key}: {u} vs {v}")
            elif isinstance(u, (int, float)) and isinstance(v, (int, float)):
                if u != u or v != v:  # NaN: a figure not measured
                    if (u != u) != (v != v):
                        bad.append(f"{name} checks.{key}: {u} vs {v}")
                    continue
                entry = check_changes.setdefault(key, [0.0, 0.0, 0.0])
                entry[0] = max(entry[0], abs(u - v))
                entry[1] = max(entry[1], abs(u))
                entry[2] = max(entry[2], abs(v))

    def compare_shadowed(name, args):
        """A shadowed solve by both builds: its status, delta-v and checks; the two answers."""
        x, y = run(a.old, args), run(a.new, args)
        if x["status"] != y["status"]:
            bad.append(f"{name}: status {x['status']} vs {y['status']}")
        compare(name, "delta_v_mps", x.get("delta_v_mps"), y.get("delta_v_mps"))
        compare_checks(name, x, y)
        return x, y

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
        if a.checks:
            compare_checks(name, x, y)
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
    cases = ["case-b-planar-12.7", "case-b-planar-25.4", "case-b-planar-31.8", "case-c-3d-12.7",
             "case-c-3d-25.4", "case-c-3d-50.9", "case-a-rephasing-750km"]
    limits = []  # each a list of --set assignments
    if a.operations:
        limits += [[x] for x in ["operations.min_burn_s=300", "operations.min_coast_s=3300",
                                 "operations.max_burn_s=1000",
                                 "operations.duty_cycle={window_s: 5880, max_on_s: 2400}",
                                 "operations.duty_cycle={window_s: 3000, max_on_s: 600}"]]
    if a.operations_grid:
        # Every limit alone over its range, and minimum burns and coasts together: 64
        # settings a case, 448 solves a build. The coasts of 2400-4800 s merge burns, where
        # the second pass's homotopies run.
        coasts = sorted(set([600, 1200, 1800] + list(range(2400, 4801, 150))))
        limits += [[f"operations.min_coast_s={c}"] for c in coasts]
        limits += [[f"operations.min_burn_s={b}"] for b in [60, 150] + list(range(100, 1501, 100))]
        limits += [[f"operations.max_burn_s={b}"] for b in (300, 500, 700, 1500, 2000)]
        limits += [[f"operations.duty_cycle={{window_s: {w}, max_on_s: {o}}}"]
                   for w, o in [(5880, o) for o in range(600, 3601, 300)] + [(2000, 600)]]
        limits += [["operations.min_burn_s=" + str(b), "operations.min_coast_s=" + str(c)]
                   for b, c in ((60, 600), (150, 1800), (300, 3000), (600, 2400), (200, 2000), (200, 2800),
                                (200, 3500), (500, 2000), (500, 2800), (500, 3500))]
    # The constrained solves' outcomes, old against new: a change of the search is judged
    # by what it gains and loses (a converged plan is a valid plan: a cheaper one is better).
    outcomes = {"both converged, same delta-v": 0, "both converged, new cheaper": 0,
                "both converged, new dearer": 0, "converged in new only": 0, "converged in old only": 0,
                "neither converged": 0}
    if limits:
        for case in cases:
            for sets in limits:
                args = ["solve", os.path.join("configs", case + ".yaml")]
                for x in sets:
                    args += ["--set", x]
                args.append("--json")
                limit = " ".join(sets)
                x, y = run(a.old, args), run(a.new, args)
                name = f"{case} {limit.replace('operations.', '')}"
                if x["status"] != y["status"]:
                    bad.append(f"{name}: status {x['status']} vs {y['status']}")
                cx, cy = x["status"] == "converged", y["status"] == "converged"
                if cx and cy:
                    dx, dy = x["delta_v_mps"], y["delta_v_mps"]
                    key = ("same delta-v" if abs(dx - dy) <= a.tolerance * abs(dx)
                           else "new cheaper" if dy < dx else "new dearer")
                    outcomes["both converged, " + key] += 1
                else:
                    outcomes["converged in new only" if cy else "converged in old only" if cx
                             else "neither converged"] += 1
                compare(name, "delta_v_mps", x.get("delta_v_mps"), y.get("delta_v_mps"))
                compare(name, "penalty_mps", (x.get("operations") or {}).get("penalty_mps"),
                        (y.get("operations") or {}).get("penalty_mps"))
                if len(x.get("switch_times_s") or []) != len(y.get("switch_times_s") or []):
                    bad.append(f"{name}: switch counts differ")
    if a.checks:
        for cfg in sorted(glob.glob(os.path.join(REPO, "configs", "eclipse-*.yaml"))):
            name = os.path.basename(cfg)
            x, y = compare_shadowed(name, ["solve", cfg, "--json"])
            for key in ("independent_terminal_error_m", "independent_switch_shift_s"):
                print(f"{name:36s} {key:30s} {x['checks'].get(key)} -> {y['checks'].get(key)}")
        # The points of sweeps/eclipse-raan.yaml, solved one by one (its table has no checks).
        cfg = os.path.join(REPO, "configs", "eclipse-case-b-98deg.yaml")
        for thrust in (0.035, 0.070):
            for raan in range(0, 181, 5):
                name = f"eclipse-case-b RAAN {raan} T {thrust}"
                args = ["solve", cfg, "--set", f"chief.raan_deg={raan}", "--set", f"deputy.thrust_N={thrust}", "--json"]
                compare_shadowed(name, args)
        for key, (change, largest_old, largest_new) in sorted(check_changes.items()):
            print(f"checks.{key:34s} largest change {change:.2e} (largest value {largest_old:.2e} -> {largest_new:.2e})")
    if a.sweeps:
        import h5py
        import numpy as np
        with tempfile.TemporaryDirectory() as scratch:
            for sweep in ("eclipse-raan", "eclipse-raan-off", "thrust-trade-2d"):
                tables = []
                for label, exe in (("old", a.old), ("new", a.new)):
                    out = os.path.join(scratch, f"{sweep}-{label}.h5")
                    subprocess.run([exe, "sweep", os.path.join("sweeps", sweep + ".yaml"), "--threads", "1", "--out",
                                    out, "--force", "--progress", "none"], cwd=REPO, check=True, capture_output=True)
                    with h5py.File(out, "r") as f:
                        tables.append({k: f["points"][k][()] for k in f["points"]})
                old, new = tables
                for column in sorted(set(old) | set(new)):
                    if column == "solve_time_s":
                        continue
                    if column not in old or column not in new:
                        bad.append(f"{sweep}: column {column} in one table only")
                        continue
                    u, v = old[column], new[column]
                    if u.dtype.kind in "biu" or u.dtype.kind in "OSU" or column in ("status", "message"):
                        same = u.shape == v.shape and bool(np.all(u == v))
                        if not same:
                            bad.append(f"{sweep}: column {column} differs")
                        print(f"{sweep:22s} {column:30s} {'identical' if same else 'DIFFERS'}")
                        continue
                    both = np.isfinite(u) & np.isfinite(v)
                    if not np.array_equal(np.isfinite(u), np.isfinite(v)):
                        bad.append(f"{sweep}: column {column} finite in one table only")
                    scale = np.maximum(np.abs(u[both]), 1e-300)
                    rel = float(np.max(np.abs(u[both] - v[both]) / scale)) if both.any() else 0.0
                    print(f"{sweep:22s} {column:30s} largest relative difference {rel:.1e}")
                    if column == "delta_v_mps" and rel != 0:
                        bad.append(f"{sweep}: delta_v_mps differs (relative {rel:.1e})")
    if limits:
        print("constrained solves: " + ", ".join(f"{k} {v}" for k, v in outcomes.items()))
    print(f"largest relative difference: {worst:.1e} (tolerance {a.tolerance:g})")
    for b in bad:
        print("DIFFERS:", b, file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
