#!/usr/bin/python3
"""The thesis-style alternative to roeopt, measured: Python/scipy single shooting.

Same problem as `roeopt solve` (model.md secs. 3-4): linear ROE dynamics plus deputy
mass, minimum propellant, fixed time, bang-bang thrust along the primer p = B^T lambda
with switching function S = |p|/m - lambda_m/c, lambda_m(tf) = 1. Solved the way a
thesis script would: the state (X, m) and the costates (lambda, lambda_m) integrated
together by scipy.integrate.solve_ivp (DOP853, rtol 1e-10, atol = rtol x the size of each
component, largest step 1/32 of a period as roeopt), one call per arc, each arc ended by a
terminal event on S (the thrust switches there and the next arc starts), and a
Newton-type solver on the unknowns (lambda(0), lambda_m(0)), residual
[X(tf) - Xf, lambda_m(tf) - 1] divided by roeopt's tolerances (1e-5 m, 1e-11):

  hybr    scipy.optimize.root(method='hybr') (MINPACK's Powell hybrid method) with its
          forward-difference Jacobian and Broyden updates;
  newton  the thesis's damped Newton (eqs. 143-145: K1 = 1, K2 = 2.5, at most 5
          halvings) with a forward-difference Jacobian (eq. 142) every iteration.

Warm start exactly as the C++ benchmark (tests/bench/solve_bench.cpp): from roeopt's
converged solution of the neighbouring problem whose target dlambda is moved by 20 m
(`roeopt solve CONFIG --json --set maneuver.roe_final_m[1]=...`). The answer is checked
against roeopt's own solution of the problem (delta-v and costates); a solve that does
not converge is reported as such.

Usage (pins itself to core 0 and sets OMP_NUM_THREADS=1, like scripts/bench-solve.sh):

    /usr/bin/python3 scripts/bench_scipy_shooting.py [CONFIG.yaml ...] [--roeopt build/roeopt]
        [--repeats 9] [--method hybr,newton] [--rtol 1e-10] [--integrator DOP853]
        [--max-step-fraction 0.03125] [--fd-step 1e-6] [--no-pin]

Timed: one warm-started solve = the root finder plus one last propagation of the answer
(final mass, switch times). Not timed: the checks (roeopt's solutions, the answer
re-propagated at rtol/100). Exit 0 when every solve converged, 1 otherwise.

Caveat: solve_ivp sees an event only as a sign change of S between step ends, so an arc
shorter than the largest step can be stepped over. The default bound (187 s) is fine for
the default cases (shortest arc 209 s in case A, ~1000 s in B and C: case A is close to
the edge); case C "50.9" has a 24.5 s burn and needs
--max-step-fraction 0.002 (and then ~10x more RHS calls). roeopt brackets every root
between the closed-form extrema of |p| instead.

Default configs: case A, case B "12.7" (planar) and case C "12.7" (3D). Needs Debian's
numpy and scipy (python3-scipy); exits 77 when scipy is missing. PyYAML is used for the
config if present, otherwise a minimal parser of the few keys needed.
"""
import os
import sys

# One thread for any BLAS/OpenMP under numpy, set before numpy is imported.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

try:
    import numpy as np
    import scipy
    from scipy.integrate import solve_ivp
    from scipy.optimize import root
except ImportError:
    print("bench_scipy_shooting.py: needs Debian's python3-scipy: apt-get install python3-scipy")
    sys.exit(77)

import argparse
import json
import math
import platform
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

MU = 3.986004418e14   # m^3/s^2   (model.md sec. 1)
G0 = 9.80665          # m/s^2
R_E = 6378137.0       # m

DEFAULT_CONFIGS = ["configs/case-a-rephasing-750km.yaml", "configs/case-b-planar-12.7.yaml",
                   "configs/case-c-3d-12.7.yaml"]

# Convergence, as roeopt's Newton (src/solve defaults, README, "The config file": the solver: table): every ROE
# residual below 1e-5 m and |lambda_m(tf) - 1| below 1e-11; and roeopt's acceptance
# (1e-3 m, 1e-9) for calling a solution converged at all.
POS_TOL_M, LAMM_TOL = 1e-5, 1e-11
ACCEPT_POS_M, ACCEPT_LAMM = 1e-3, 1e-9


# --------------------------------------------------------------------------- config

def _scalar(text):
    text = text.strip()
    if text.startswith("[") and text.endswith("]"):
        return [_scalar(v) for v in text[1:-1].split(",") if v.strip()]
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text.strip("'\"")


def _minimal_yaml(path):
    """The two-level block mappings with scalar and flow-list values of roeopt's configs."""
    data, section = {}, None
    with open(path) as f:
        for raw in f:
            line = raw.split("#", 1)[0].rstrip()
            if not line.strip():
                continue
            key, _, value = line.strip().partition(":")
            if not line.startswith((" ", "\t")):
                section = key
                data[section] = {} if not value.strip() or value.strip() == "{}" else _scalar(value)
            else:
                data[section][key] = _scalar(value)
    return data


def load_config(path):
    try:
        import yaml
        with open(path) as f:
            return yaml.safe_load(f)
    except ImportError:
        return _minimal_yaml(path)


# --------------------------------------------------------------------------- roeopt

def roeopt_solve(roeopt, config, sets=(), guess_from=None):
    cmd = [roeopt, "solve", config, "--json"]
    for s in sets:
        cmd += ["--set", s]
    if guess_from:
        cmd += ["--guess-from", guess_from]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    try:
        out = json.loads(done.stdout)
    except json.JSONDecodeError:
        sys.exit(f"roeopt failed (exit {done.returncode}): {' '.join(cmd)}\n{done.stdout}{done.stderr}")
    return out


# --------------------------------------------------------------------------- the problem

class ShootingError(RuntimeError):
    pass


class Problem:
    """State y = [X (d), m, lambda (d), lambda_m], d = 4 (planar) or 6; time in seconds."""

    def __init__(self, a, theta0, m0, thrust, c, tf, x0, xf, rtol, method, max_step_fraction, max_arcs=200):
        self.n = math.sqrt(MU / a ** 3)
        # A step longer than a coast or burn arc can step over both of its switches (S back
        # to its old sign at the step's end): solve_ivp only sees sign changes between steps.
        # Bound the step as roeopt does (solver.max_step_fraction, default 1/32 of a period).
        self.max_step = max_step_fraction * 2.0 * math.pi / self.n
        self.theta0, self.m0, self.thrust, self.c, self.tf = theta0, m0, thrust, c, tf
        self.x0, self.xf = np.asarray(x0, float), np.asarray(xf, float)
        self.d = len(x0)
        self.rtol, self.method, self.max_arcs = rtol, method, max_arcs
        self.atol = None
        self.prop_count = 0   # shooting propagations
        self.rhs_count = 0    # right-hand-side evaluations inside solve_ivp

        def on_ends(t, y, on):     # burn arc ends where S crosses zero downwards
            return self.switching(t, y)
        on_ends.terminal, on_ends.direction = True, -1.0

        def off_ends(t, y, on):    # coast arc ends where S crosses zero upwards
            return self.switching(t, y)
        off_ends.terminal, off_ends.direction = True, 1.0
        self._events = {True: on_ends, False: off_ends}

    def set_scales(self, lam0):
        """Absolute tolerances: rtol times the size of each component."""
        lx = max(np.abs(self.x0).max(), np.abs(self.xf).max(), 1.0)
        ll = max(np.abs(lam0).max(), 1e-30)
        d = self.d
        self.atol = np.concatenate([np.full(d, lx), [self.m0], np.full(d, ll), [1.0]]) * self.rtol

    def primer(self, t, y):
        d, n = self.d, self.n
        th = self.theta0 + n * t
        s, co = math.sin(th), math.cos(th)
        la, ll, lex, ley = y[d + 1], y[d + 2], y[d + 3], y[d + 4]
        pr = (-2.0 * ll + lex * s - ley * co) / n
        pt = (2.0 * la + 2.0 * lex * co + 2.0 * ley * s) / n
        pn = (y[d + 5] * co + y[d + 6] * s) / n if d == 6 else 0.0
        return pr, pt, pn, s, co

    def switching(self, t, y):
        pr, pt, pn, _, _ = self.primer(t, y)
        return math.sqrt(pr * pr + pt * pt + pn * pn) / y[self.d] - y[2 * self.d + 1] / self.c

    def rhs(self, t, y, on):
        self.rhs_count += 1
        d, n = self.d, self.n
        dy = np.zeros(2 * d + 2)
        dy[1] = -1.5 * n * y[0]                 # dX_l/dt = -(3/2) n X_a
        dy[d + 1] = 1.5 * n * y[d + 2]          # dlambda_a/dt = (3/2) n lambda_l
        if on:
            pr, pt, pn, s, co = self.primer(t, y)
            m = y[d]
            pm = math.sqrt(pr * pr + pt * pt + pn * pn)
            k = self.thrust / (m * pm)          # u = (T/m) p/|p|
            ur, ut, un = k * pr, k * pt, k * pn
            dy[0] += 2.0 * ut / n
            dy[1] += -2.0 * ur / n
            dy[2] = (s * ur + 2.0 * co * ut) / n
            dy[3] = (-co * ur + 2.0 * s * ut) / n
            if d == 6:
                dy[4] = co * un / n
                dy[5] = s * un / n
            dy[d] = -self.thrust / self.c
            dy[2 * d + 1] = self.thrust * pm / (m * m)
        return dy

    def propagate(self, z, rtol=None, atol=None):
        """Integrate from t = 0 to tf with costates z = [lambda(0), lambda_m(0)].
        Returns the final state and the switching times."""
        self.prop_count += 1
        rtol = self.rtol if rtol is None else rtol
        atol = self.atol if atol is None else atol
        y = np.concatenate([self.x0, [self.m0], np.asarray(z, float)])
        t, on, switches = 0.0, self.switching(0.0, y) > 0.0, []
        while True:
            sol = solve_ivp(self.rhs, (t, self.tf), y, method=self.method, rtol=rtol, atol=atol,
                            max_step=self.max_step, events=self._events[on], args=(on,))
            if sol.status == -1:
                raise ShootingError(sol.message)
            if sol.status == 1 and sol.t_events[0][-1] < self.tf:
                t, y = sol.t_events[0][-1], sol.y_events[0][-1]
                on = not on
                switches.append(t)
                if len(switches) > self.max_arcs:
                    raise ShootingError(f"more than {self.max_arcs} switches (chattering)")
                continue
            return sol.y[:, -1], switches

    def residual(self, z):
        """[X(tf) - Xf (m), lambda_m(tf) - 1], each divided by its tolerance (E_max <= 1: done)."""
        y, _ = self.propagate(z)
        d = self.d
        return np.concatenate([(y[:d] - self.xf) / POS_TOL_M, [(y[2 * d + 1] - 1.0) / LAMM_TOL]])

    def delta_v(self, mf):
        return self.c * math.log(self.m0 / mf)


# --------------------------------------------------------------------------- solvers

def fd_jacobian(prob, z, f0, rel_step):
    jac = np.empty((len(f0), len(z)))
    for j in range(len(z)):
        h = rel_step * max(abs(z[j]), 1e-300)
        zp = z.copy()
        zp[j] += h
        jac[:, j] = (prob.residual(zp) - f0) / h
    return jac


def solve_newton(prob, z0, rel_step, max_iter=40, k1=1.0, k2=2.5, max_halvings=5):
    """Thesis eqs. 142-145: forward-difference Jacobian, step K1 dp, accept if
    E_max(new) < K2 E_max(old), else halve (at most 5 times)."""
    z = np.array(z0, float)
    f = prob.residual(z)
    e = np.abs(f).max()
    for it in range(max_iter + 1):
        if e <= 1.0:
            return z, True, it, "converged"
        if it == max_iter:
            break
        jac = fd_jacobian(prob, z, f, rel_step)
        dz = -np.linalg.solve(jac, f)
        step = k1
        for _ in range(max_halvings + 1):
            zn = z + step * dz
            fn = prob.residual(zn)
            en = np.abs(fn).max()
            if en < k2 * e:
                break
            step *= 0.5
        else:
            return z, False, it + 1, f"step rejected after {max_halvings} halvings (E_max {e:.3g})"
        z, f, e = zn, fn, en
    return z, False, max_iter, f"no convergence in {max_iter} iterations (E_max {e:.3g})"


def solve_hybr(prob, z0, rel_step):
    # epsfcn: MINPACK's forward-difference step is sqrt(epsfcn) |z_j|.
    sol = root(prob.residual, np.array(z0, float), method="hybr",
               options={"eps": rel_step ** 2, "xtol": 1e-12})
    # MINPACK computes its finite-difference Jacobians internally (scipy reports no count).
    return sol.x, bool(sol.success), None, sol.message


# --------------------------------------------------------------------------- one case

def build_problem(config_path, ref, args):
    cfg = load_config(os.path.join(ROOT, config_path) if not os.path.isabs(config_path) else config_path)
    chief, deputy, man = cfg["chief"], cfg["deputy"], cfg["maneuver"]
    if "semi_major_axis_km" in chief:
        a = float(chief["semi_major_axis_km"]) * 1e3
    else:
        a = R_E + float(chief["altitude_km"]) * 1e3
    theta0 = math.radians(float(chief.get("arg_perigee_deg", 0)) + float(chief.get("mean_anomaly_deg", 0)))
    c = float(deputy["isp_s"]) * G0
    # thrust, mass and duration as roeopt resolved them (thrust_accel_mps2, revolutions, ...)
    thrust, m0, tf = float(ref["thrust_N"]), float(ref["mass_kg"]), float(ref["duration_s"])
    if "revolutions" in man:
        tf_here = float(man["revolutions"]) * 2 * math.pi / math.sqrt(MU / a ** 3)
        if abs(tf_here - tf) > 1e-9 * tf:
            sys.exit(f"{config_path}: duration {tf_here} s here, {tf} s in roeopt: constants differ")
    return Problem(a, theta0, m0, thrust, c, tf, man["roe_initial_m"], man["roe_final_m"],
                   args.rtol, args.integrator, args.max_step_fraction), man["roe_final_m"]


def costates(sol_json, d):
    lam = list(sol_json["lambda0"])[:d]
    return np.array(lam + [sol_json["lambda_m0"]], float)


def run_case(config_path, args, tmpdir):
    ref = roeopt_solve(args.roeopt, config_path)
    name = os.path.basename(config_path)
    if ref["status"] != "converged":
        print(f"{name}: roeopt status {ref['status']}; skipped")
        return []
    prob, xf = build_problem(config_path, ref, args)
    d = prob.d
    sets = [f"maneuver.roe_final_m[1]={float(xf[1]) + 20.0!r}"]
    neighbour = roeopt_solve(args.roeopt, config_path, sets)
    if neighbour["status"] != "converged":
        print(f"{name}: roeopt did not converge on the neighbour (dlambda_f + 20 m); skipped")
        return []
    z_ref, z_warm = costates(ref, d), costates(neighbour, d)
    prob.set_scales(z_ref[:d])

    # Model check: the scipy propagation at roeopt's converged costates.
    y_ref, sw_ref = prob.propagate(z_ref)
    model_err = np.abs(y_ref[:d] - prob.xf).max()
    print(f"{name}: d = {d}, T = {prob.thrust:.4g} N, tf = {prob.tf:.1f} s; scipy propagation at roeopt's "
          f"costates: terminal error {model_err:.2e} m, lambda_m(tf)-1 = {y_ref[2 * d + 1] - 1:.1e}, "
          f"{len(sw_ref)} switches (roeopt {len(ref['switch_times_s'])}), "
          + (f"max switch-time difference {np.abs(np.array(sw_ref) - ref['switch_times_s']).max():.2e} s"
             if len(sw_ref) == len(ref["switch_times_s"]) else "SWITCH COUNT DIFFERS (an arc stepped over?)"))

    # roeopt's own warm-started solve from the same neighbour (CLI, solve_time_s as measured
    # inside the tool: excludes process start; includes roeopt's verification and certificate).
    guess_file = os.path.join(tmpdir, name + ".neighbour.json")
    with open(guess_file, "w") as f:
        json.dump(neighbour, f)
    cli_ms, cli_it = [], None
    for _ in range(args.repeats):
        w = roeopt_solve(args.roeopt, config_path, guess_from=guess_file)
        cli_ms.append(1e3 * w["solve_time_s"])
        cli_it = w["iterations"]
    cli_warm_ms = float(np.median(cli_ms))

    rows = []
    for method in args.method:
        times, result = [], None
        for _ in range(args.repeats):
            prob.prop_count = prob.rhs_count = 0
            t0 = time.perf_counter()
            try:
                if method == "hybr":
                    z, ok, iters, msg = solve_hybr(prob, z_warm, args.fd_step)
                else:
                    z, ok, iters, msg = solve_newton(prob, z_warm, args.fd_step)
                y, sw = prob.propagate(z)   # the answer: final mass, switch times
            except ShootingError as exc:
                z, ok, iters, msg, y, sw = z_warm, False, -1, f"propagation failed: {exc}", None, []
            times.append(1e3 * (time.perf_counter() - t0))
            result = (z, ok, iters, msg, y, sw, prob.prop_count, prob.rhs_count)
        z, ok, iters, msg, y, sw, props, rhs = result
        row = dict(case=name, method=method, warm_ms=float(np.median(times)), min_ms=min(times),
                   props=props, rhs=rhs, iters=iters, roeopt_dv=ref["delta_v_mps"],
                   cli_warm_ms=cli_warm_ms, cli_it=cli_it, msg=msg)
        if y is not None:
            term = np.abs(y[:d] - prob.xf).max()
            lamm = abs(y[2 * d + 1] - 1.0)
            converged = ok and term <= ACCEPT_POS_M and lamm <= ACCEPT_LAMM
            dv = prob.delta_v(y[d])
            # The same costates re-propagated 100x tighter: the terminal error of the answer
            # itself, not of the rtol-1e-10 map it was solved on.
            yt, _ = prob.propagate(z, rtol=prob.rtol * 1e-2, atol=prob.atol * 1e-2)
            row.update(status="converged" if converged else "NOT CONVERGED", dv=dv,
                       rel=(dv - ref["delta_v_mps"]) / ref["delta_v_mps"], term=term, lamm=lamm,
                       term_tight=np.abs(yt[:d] - prob.xf).max(), nswitch=len(sw),
                       dz=np.abs((z - z_ref) / np.abs(z_ref).max()).max())
        else:
            row.update(status="NOT CONVERGED", dv=float("nan"), rel=float("nan"), term=float("nan"),
                       lamm=float("nan"), term_tight=float("nan"), nswitch=0, dz=float("nan"))
        print(f"  {method:6s} {row['status']}: {msg!s}; {props} propagations, {rhs} RHS calls, "
              f"terminal error {row['term']:.2e} m ({row['term_tight']:.2e} m re-propagated at "
              f"rtol {prob.rtol * 1e-2:.0e}), |lambda_m(tf)-1| {row['lamm']:.1e}, "
              f"costates vs roeopt {row['dz']:.1e} (rel. to max|lambda|)")
        rows.append(row)
    return rows


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return model


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("configs", nargs="*", default=DEFAULT_CONFIGS)
    ap.add_argument("--roeopt", default=os.path.join(ROOT, "build", "roeopt"))
    ap.add_argument("--repeats", type=int, default=9, help="timed solves per case and method (median)")
    ap.add_argument("--method", default="hybr,newton", help="comma list of hybr, newton")
    ap.add_argument("--rtol", type=float, default=1e-10, help="solve_ivp rtol (atol = rtol x scale)")
    ap.add_argument("--integrator", default="DOP853", help="solve_ivp method (DOP853, RK45, ...)")
    ap.add_argument("--max-step-fraction", type=float, default=1.0 / 32,
                    help="largest solve_ivp step, fraction of the orbit period (roeopt's default 1/32)")
    ap.add_argument("--fd-step", type=float, default=1e-6,
                    help="relative forward-difference step of the Jacobian")
    ap.add_argument("--no-pin", action="store_true", help="do not pin to core 0")
    args = ap.parse_args()
    args.method = [m.strip() for m in args.method.split(",") if m.strip()]
    if any(m not in ("hybr", "newton") for m in args.method):
        ap.error("--method: hybr and/or newton")
    if not os.access(args.roeopt, os.X_OK):
        sys.exit(f"{args.roeopt}: not found; build roeopt first (cmake --build build), or pass --roeopt")

    pinned = "not pinned"
    if not args.no_pin and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {0})   # as `taskset -c 0`; roeopt child processes inherit it
        pinned = "pinned to core 0"
    print(f"machine: {os.cpu_count()} cores, {machine()}; {pinned}; Python {platform.python_version()}, "
          f"numpy {np.__version__}, scipy {scipy.__version__}; solve_ivp {args.integrator} rtol {args.rtol:g}, "
          f"forward-difference step {args.fd_step:g} (relative)")

    rows = []
    with tempfile.TemporaryDirectory() as tmpdir:
        for config in args.configs:
            rows += run_case(config, args, tmpdir)

    print()
    print(f"{'case':30s} {'method':>6s} {'status':>13s} {'warm_ms':>9s} {'min_ms':>8s} {'nfev':>5s} "
          f"{'iter':>4s} {'rhs':>7s} {'dv_scipy':>11s} {'dv_roeopt':>11s} {'rel_diff':>9s} {'term_m':>8s} "
          f"{'cpp_warm_ms':>11s} {'cpp_it':>6s} {'ratio':>7s}")
    for r in rows:
        print(f"{r['case']:30s} {r['method']:>6s} {r['status']:>13s} {r['warm_ms']:9.1f} {r['min_ms']:8.1f} "
              f"{r['props']:5d} {'-' if r['iters'] is None else r['iters']:>4} {r['rhs']:7d} {r['dv']:11.7f} {r['roeopt_dv']:11.7f} "
              f"{r['rel']:9.1e} {r['term']:8.1e} {r['cli_warm_ms']:11.2f} {r['cli_it']:6d} "
              f"{r['warm_ms'] / r['cli_warm_ms']:7.0f}")
    print(f"(median of {args.repeats} runs; warm = started from roeopt's solution with the target dlambda moved "
          f"by 20 m; nfev = shooting propagations incl. the\n finite-difference Jacobian and the final one; "
          f"iter = Newton iterations (newton; hybr's are internal to MINPACK); rhs = solve_ivp RHS calls;\n"
          f" cpp_warm_ms = roeopt's own solve_time_s for the same warm start via `roeopt solve --guess-from`, "
          f"median of {args.repeats}, includes its verification;\n ratio = warm_ms / cpp_warm_ms, both measured in this run)")
    return 0 if all(r["status"] == "converged" for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
