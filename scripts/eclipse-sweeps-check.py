#!/usr/bin/python3
"""Every shipped sweep (sweeps/*.yaml) with the Earth's shadow on.

Each sweep's base config is copied with its chief made sun-synchronous at the base's own
semi-major axis and eccentricity (cos i = -rho / (1.5 J2 (R_E/p)^2 n), rho = 360 deg a
year), at --raan-deg and --epoch, and `eclipse: {model: --model}`; the sweep then runs on
that base (its axes unchanged: an axis that sets the chief's inclination or RAAN still
wins). Prints each sweep's counts (converged, infeasible, failed), user CPU and wall
time, and each failed point's axis values and message; exits 1 if any point of any sweep
is `failed` (or a sweep could not run), 0 otherwise.

With --reduce K each axis (each zip block) keeps K of its values, evenly spaced and both
ends included: the fast check ctest runs (label eclipse_sweeps).

Usage: scripts/eclipse-sweeps-check.py [--build DIR] [--threads N] [--reduce K]
           [--epoch UTC] [--raan-deg DEG ...] [--model conical|cylindrical] [--only NAME ...]
Defaults: build, 1 thread (or $THREADS), the full grids, 2027-03-20T12:00:00Z (the March
equinox), RAAN 0 (the Sun near the orbit plane: the longest shadow, ~35 % of a
revolution), conical. RAAN 150 puts t = 0 and tf in the umbra (a third of the transfer
in the shadow).
"""
import argparse
import glob
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

try:
    import yaml
except ImportError as missing:  # ctest reports exit 77 as skipped
    print(f"SKIP: {sys.executable} cannot import yaml ({missing}); apt-get install python3-yaml")
    sys.exit(77)

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# src/core/constants.hpp
MU_M3_S2 = 3.986004418e14
R_EARTH_M = 6378137.0
J2 = 1.08262668e-3
# The sun-synchronous node rate: one turn in a tropical year [rad/s].
SUN_SYNCHRONOUS_RATE = 2.0 * math.pi / (365.2422 * 86400.0)


def sun_synchronous_inclination_deg(a_m, e):
    """The inclination whose J2 node rate -1.5 n J2 (R_E/p)^2 cos i is the Sun's."""
    n = math.sqrt(MU_M3_S2 / a_m**3)
    p = a_m * (1.0 - e * e)
    cos_i = -SUN_SYNCHRONOUS_RATE / (1.5 * n * J2 * (R_EARTH_M / p) ** 2)
    return math.degrees(math.acos(cos_i))


def axis_values(spec):
    """The expanded values of one axis entry (values, linspace or logspace)."""
    if "values" in spec:
        return list(spec["values"])
    if "linspace" in spec:
        s = spec["linspace"]
        num = int(s["num"])
        if num == 1:
            return [float(s["start"])]
        return [s["start"] + (s["stop"] - s["start"]) * k / (num - 1) for k in range(num)]
    s = spec["logspace"]  # start and stop are values (geomspace)
    num = int(s["num"])
    if num == 1:
        return [float(s["start"])]
    ratio = math.log(s["stop"] / s["start"])
    return [s["start"] * math.exp(ratio * k / (num - 1)) for k in range(num)]


def kept_indices(count, keep):
    """keep of range(count), evenly spaced, both ends included (all when keep <= 0)."""
    if keep <= 0 or count <= keep:
        return list(range(count))
    return sorted({round(k * (count - 1) / (keep - 1)) for k in range(keep)})


def reduced_axes(axes, keep):
    """The sweep's axes as explicit value lists, each dimension cut to `keep` values."""
    out = []
    for entry in axes:
        if "zip" in entry:
            params = [(p["name"], axis_values(p)) for p in entry["zip"]]
            idx = kept_indices(len(params[0][1]), keep)
            out.append({"zip": [{"name": name, "values": [vals[k] for k in idx]} for name, vals in params]})
        else:
            vals = axis_values(entry)
            out.append({"name": entry["name"], "values": [vals[k] for k in kept_indices(len(vals), keep)]})
    return out


def eclipse_base(base_path, epoch, raan_deg, model):
    """The base config with a sun-synchronous chief at (epoch, RAAN) and the shadow on."""
    with open(base_path) as f:
        base = yaml.safe_load(f)
    chief = base["chief"]
    e = float(chief.get("eccentricity", 0.0))
    if "semi_major_axis_km" in chief:
        a_m = 1e3 * float(chief["semi_major_axis_km"])
    else:
        a_m = R_EARTH_M + 1e3 * float(chief["altitude_km"])
    chief["inclination_deg"] = round(sun_synchronous_inclination_deg(a_m, e), 4)
    chief["raan_deg"] = raan_deg
    base["epoch"] = epoch
    base["eclipse"] = {"model": model}
    return base, chief["inclination_deg"]


def run_sweep(roeopt, sweep_path, work, args, raan_deg):
    name = os.path.basename(sweep_path)
    with open(sweep_path) as f:
        sweep = yaml.safe_load(f)
    base_path = os.path.join(os.path.dirname(sweep_path), sweep["base"])
    base, inclination = eclipse_base(base_path, args.epoch, raan_deg, args.model)
    stem = os.path.splitext(name)[0]
    new_base = os.path.join(work, stem + "-base.yaml")
    with open(new_base, "w") as f:
        yaml.safe_dump(base, f, sort_keys=False)
    sweep["base"] = new_base
    sweep["axes"] = reduced_axes(sweep["axes"], args.reduce)
    sweep.pop("output", None)
    new_sweep = os.path.join(work, stem + ".yaml")
    with open(new_sweep, "w") as f:
        yaml.safe_dump(sweep, f, sort_keys=False)
    out = os.path.join(work, stem + ".h5")
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime
    started = time.monotonic()
    proc = subprocess.run([roeopt, "sweep", new_sweep, "--threads", str(args.threads), "--out", out,
                           "--progress", "none", "--force"], capture_output=True, text=True)
    wall = time.monotonic() - started
    cpu = resource.getrusage(resource.RUSAGE_CHILDREN).ru_utime - before
    summary = re.search(r"(\d+) points \(converged (\d+), infeasible (\d+), failed (\d+)\)", proc.stdout)
    if proc.returncode not in (0, 4) or not summary:  # 4: some point failed (README, exit codes)
        print(f"{name:24s} did not run (exit {proc.returncode}): {(proc.stderr or proc.stdout).strip()[-400:]}")
        return False
    points, converged, infeasible, failed = (int(g) for g in summary.groups())
    print(f"{name:24s} i {inclination:8.4f} deg  points {points:6d}  converged {converged:6d}  "
          f"infeasible {infeasible:6d}  failed {failed:4d}  cpu {cpu:8.1f} s  wall {wall:8.1f} s", flush=True)
    if failed:
        report_failures(out)
    return failed == 0


def report_failures(table):
    """Each failed row's axis values and message (needs h5py; skipped without it)."""
    try:
        import h5py
    except ImportError:
        return
    with h5py.File(table) as f:
        points = f["points"]
        status = points["status"][()]
        axes = list(f["axes"].keys())
        messages = points["message"][()]
        for row in [k for k in range(len(status)) if status[k] == 2][:20]:
            where = ", ".join(f"{a} = {points[a][row]:.6g}" for a in axes if a in points)
            text = messages[row].decode() if isinstance(messages[row], bytes) else str(messages[row])
            print(f"    failed: {where}: {text}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build", default=os.path.join(HERE, "build"))
    parser.add_argument("--threads", type=int, default=int(os.environ.get("THREADS", "1")))
    parser.add_argument("--reduce", type=int, default=0, help="values kept per axis (0: all)")
    parser.add_argument("--epoch", default="2027-03-20T12:00:00Z")
    parser.add_argument("--raan-deg", type=float, nargs="+", default=[0.0], help="one run of every sweep at each")
    parser.add_argument("--model", default="conical", choices=["conical", "cylindrical"])
    parser.add_argument("--only", nargs="*", default=[], help="sweep file names (e.g. smoke.yaml)")
    args = parser.parse_args()
    roeopt = os.path.join(args.build, "roeopt")
    if not os.access(roeopt, os.X_OK):
        print(f"FAIL: no roeopt binary at {roeopt}")
        return 1
    sweeps = sorted(glob.glob(os.path.join(HERE, "sweeps", "*.yaml")))
    if args.only:
        sweeps = [s for s in sweeps if os.path.basename(s) in args.only]
    ok = True
    for raan_deg in args.raan_deg:
        print(f"eclipse {args.model}, epoch {args.epoch}, RAAN {raan_deg} deg, sun-synchronous chief; "
              f"{args.threads} thread(s), {'full grids' if args.reduce <= 0 else f'{args.reduce} values an axis'}; "
              f"{os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}", flush=True)
        with tempfile.TemporaryDirectory(prefix="roeopt-eclipse-sweeps.") as work:
            for sweep in sweeps:
                ok = run_sweep(roeopt, sweep, work, args, raan_deg) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
