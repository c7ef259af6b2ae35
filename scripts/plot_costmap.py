#!/usr/bin/python3
"""Filled-contour cost map of a roeopt sweep table (``roeopt sweep FILE.yaml``).

Works for any sweep: choose the two axes to map (--x, --y) and fix every other axis
with --slice AXIS=VALUE (the nearest grid value is used). On the map:

  * filled contours of --quantity over the converged points (viridis, readable in grey);
  * the infeasible region (status 1) hatched, bounded by the minimum-thrust contour
    min_thrust_N = thrust, labelled with that thrust;
  * failed points (status 2) marked with a cross;
  * the free-drift line (the D reached without thrust from each da) when the axes are
    delta_a_m and delta_dlambda_m, in the base config's own planner model: from the
    roeopt Python module (build/python, found beside this script), which evaluates
    Phi(tf, 0) X0 with the library's model (J2 included); without the module, the
    Keplerian D_free = -(3/2) n tf da for a Keplerian base, and no line for J2.

Examples:
  scripts/plot_costmap.py results/rephasing-map.h5 -o map.png
  scripts/plot_costmap.py big.h5 -o map.png --x delta_dlambda_m --y delta_a_m \\
      --slice deputy.thrust_N=0.07 --quantity delta_v_mps
"""

import argparse
import math
import os
import sys
import tempfile

import numpy as np
from matplotlib.ticker import MaxNLocator

import roeopt_plot_common as common
from roeopt_plot_common import plt


def choose_axes(sweep, x, y):
    names = sweep.axis_names()
    multi = [n for n, v, _ in sweep.axes if len(v) > 1]
    if x is None:
        x = "delta_dlambda_m" if "delta_dlambda_m" in multi else (multi[-1] if multi else None)
    if y is None:
        rest = [n for n in multi if n != x]
        y = "delta_a_m" if "delta_a_m" in rest else (rest[0] if rest else None)
    if x is None or y is None:
        common.die("a cost map needs two axes with more than one value (axes: %s); "
                   "for one axis use scripts/plot_cost_curves.py or scripts/plot_thrust_trade.py"
                   % ", ".join("%s(%d)" % (n, len(v)) for n, v, _ in sweep.axes))
    for a in (x, y):
        if a not in names:
            common.die("no axis '%s' (axes: %s)" % (a, ", ".join(names)))
    if x == y:
        common.die("--x and --y must differ")
    return x, y


def plane(sweep, column, index, x, y):
    """2-D array [iy, ix] of a column at the selected index."""
    g = sweep.grid(column)[index]
    order = [n for n in sweep.axis_names() if n in (x, y)]
    return g if order == [y, x] else g.T


def free_drift_line(sweep, chosen):
    """(D0, k) with D_free = D0 + k da in the base config's planner model, and how it was
    found; None where it cannot be (a J2 base without the roeopt module)."""
    try:
        import roeopt
    except ImportError:
        here = os.path.dirname(os.path.abspath(__file__))
        sys.path.insert(0, os.path.join(here, "..", "build", "python"))
        try:
            import roeopt
        except ImportError:
            roeopt = None
    if roeopt is None:
        if sweep.base.get("model", "keplerian") != "keplerian":
            print("plot_costmap: no free-drift line: the roeopt module (build/python) is needed for model %s"
                  % sweep.base.get("model"), file=sys.stderr)
            return None
        problem = sweep.problem_at(chosen)
        return 0.0, -1.5 * problem["n"] * problem["tf"]
    # The sliced axes that are config keys, then da at 0 and 1: the drift is linear in X0.
    fixed = {k: v for k, v in chosen.items() if "." in k}
    with tempfile.NamedTemporaryFile("w", suffix=".yaml") as base:
        base.write(sweep.base_yaml)
        base.flush()
        at = [roeopt.free_drift(base.name, set=dict(fixed, **{"maneuver.roe_initial_m[0]": da}))
              for da in (0.0, 1.0)]
    x0_lambda = float(sweep.base.get("maneuver.roe_initial_m", [0, 0])[1]) if isinstance(
        sweep.base.get("maneuver.roe_initial_m"), list) else 0.0
    d0 = at[0][1] - x0_lambda
    return d0, at[1][1] - at[0][1]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("table", help="sweep table HDF5 from `roeopt sweep`")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--x", default=None, help="axis on the horizontal (default: delta_dlambda_m, else the last axis)")
    p.add_argument("--y", default=None, help="axis on the vertical (default: delta_a_m, else another axis)")
    p.add_argument("--slice", action="append", default=[], metavar="AXIS=VALUE",
                   help="fix another axis at this value (repeatable; nearest grid value)")
    p.add_argument("--quantity", default="propellant_kg",
                   help="column to map: propellant_kg (default), delta_v_mps, burn_time_s, min_thrust_N, ...")
    p.add_argument("--levels", type=int, default=14, help="number of filled contour levels (default 14)")
    p.add_argument("--cmap", default="viridis", help="colour map (default viridis; cividis also reads in grey)")
    p.add_argument("--title", default="", help="title (default: from the file and the slice)")
    args = p.parse_args(argv)

    common.style()
    sweep = common.Sweep(args.table)
    x, y = choose_axes(sweep, args.x, args.y)
    slices = common.parse_slices(args.slice)
    for a in (x, y):
        if a in slices:
            common.die("axis '%s' is mapped; it cannot also be sliced" % a)
    index, chosen = sweep.select({x, y}, slices)
    xv = sweep.axis(x)[1]
    yv = sweep.axis(y)[1]
    status = plane(sweep, "status", index, x, y)
    q = plane(sweep, args.quantity, index, x, y)
    label, scale = common.quantity_label(args.quantity, sweep.units.get(args.quantity, ""))
    converged = status == 0
    infeasible = status == 1
    failed = status == 2
    missing = status < 0
    if args.quantity != "min_thrust_N":
        q = np.where(converged, q, np.nan)
    q = q * scale
    X, Y = np.meshgrid(xv, yv)

    fig, ax = plt.subplots(figsize=(10, 6.4))
    handles = []
    finite = q[np.isfinite(q)]
    if finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        if hi <= lo:
            hi = lo + 1.0
        levels = MaxNLocator(nbins=args.levels).tick_values(lo, hi)
        cs = ax.contourf(X, Y, np.ma.masked_invalid(q), levels=levels, cmap=args.cmap, zorder=1)
        cbar = fig.colorbar(cs, ax=ax, pad=0.02)
        cbar.set_label(label)
        ax.contour(X, Y, np.ma.masked_invalid(q), levels=levels[1:-1:2], colors="k", linewidths=0.35,
                   alpha=0.5, zorder=2)
    else:
        ax.text(0.5, 0.5, "no converged point in this slice", transform=ax.transAxes, ha="center")

    # Infeasible region: hatched, bounded by min_thrust_N = thrust.
    problem = sweep.problem_at(chosen)
    thrust_col = None
    for name in ("deputy.thrust_N",):
        if name in sweep.points:
            thrust_col = plane(sweep, name, index, x, y)
    if thrust_col is None and "deputy.thrust_accel_mps2" in sweep.points:
        thrust_col = plane(sweep, "deputy.thrust_accel_mps2", index, x, y) * problem["mass_kg"]
    if thrust_col is None:
        thrust_col = np.full(status.shape, problem["thrust_N"])
    if infeasible.any():
        ax.contourf(X, Y, infeasible.astype(float), levels=[0.5, 1.5], colors="none", hatches=["////"],
                    zorder=3)
        ax.contour(X, Y, infeasible.astype(float), levels=[0.5], colors="none")
        from matplotlib.patches import Patch
        handles.append(Patch(facecolor="white", edgecolor="0.2", hatch="////", label="infeasible (status 1)"))
    mt = plane(sweep, "min_thrust_N", index, x, y) if "min_thrust_N" in sweep.points else None
    if mt is not None and np.isfinite(mt).any():
        ratio = mt / thrust_col
        if np.nanmin(ratio) < 1.0 < np.nanmax(ratio):
            cl = ax.contour(X, Y, ratio, levels=[1.0], colors=[common.BURN_COLOUR], linewidths=2.0, zorder=4)
            t = float(np.nanmedian(thrust_col))
            uniform = np.allclose(thrust_col, t)
            text = ("$T_{min}$ = %.1f mN" % (t * 1e3)) if uniform else "$T_{min}$ = T"
            for t_label in ax.clabel(cl, fmt={1.0: text}, fontsize=8.5, inline=True, inline_spacing=4,
                                     colors="k"):
                t_label.set_bbox(dict(fc="white", ec=common.BURN_COLOUR, alpha=0.9, pad=1.5))
                t_label.set_zorder(7)
            from matplotlib.lines import Line2D
            handles.append(Line2D([], [], color=common.BURN_COLOUR, lw=2.0,
                                  label="reach limit: minimum thrust = %s" %
                                  (("%.1f mN" % (t * 1e3)) if uniform else "the point's thrust")))
    if failed.any():
        h = ax.plot(X[failed], Y[failed], "x", color="#e8000b", ms=7, mew=2.0, zorder=6,
                    label="failed (status 2): %d" % np.count_nonzero(failed))[0]
        handles.append(h)
    if missing.any():
        h = ax.plot(X[missing], Y[missing], ".", color="0.5", ms=3, zorder=6,
                    label="not in this table (shard): %d" % np.count_nonzero(missing))[0]
        handles.append(h)

    # Free drift in the planner model: D_free = D0 + k da (Keplerian: D0 = 0, k = -(3/2) n tf).
    names = {x, y}
    line = free_drift_line(sweep, chosen) if names == {"delta_a_m", "delta_dlambda_m"} else None
    if line is not None and problem["n"] == problem["n"] and problem["tf"] == problem["tf"]:
        d0, k = line
        if x == "delta_dlambda_m":
            ys = np.linspace(yv.min(), yv.max(), 200)
            xs = d0 + k * ys
        else:
            xs = np.linspace(xv.min(), xv.max(), 200)
            ys = d0 + k * xs
        keep = (xs >= xv.min()) & (xs <= xv.max()) & (ys >= yv.min()) & (ys <= yv.max())
        revs = problem["n"] * problem["tf"] / (2 * math.pi)
        h = ax.plot(xs[keep], ys[keep], color="white", lw=3.4, zorder=5)[0]
        h2 = ax.plot(xs[keep], ys[keep], color="k", lw=1.6, ls="--", zorder=5,
                     label="free drift of the %s planner (%.3g rev: %.2f m/m%s)" % (
                         sweep.base.get("model", "keplerian"), revs, k, ", offset %.3g m" % d0 if d0 else ""))[0]
        handles.append(h2)
        del h

    ax.set_xlabel(common.axis_label(x, sweep.axis(x)[2]))
    ax.set_ylabel(common.axis_label(y, sweep.axis(y)[2]))
    ax.set_xlim(xv.min(), xv.max())
    ax.set_ylim(yv.min(), yv.max())
    ax.grid(False)
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, framealpha=0.95)
    title = args.title or "%s: %s" % (args.table, label.split(" [")[0])
    counts = "converged %d, infeasible %d, failed %d" % (
        np.count_nonzero(converged), np.count_nonzero(infeasible), np.count_nonzero(failed))
    sl = ", ".join("%s = %s" % (k, common.fmt_value(v)) for k, v in sorted(chosen.items()))
    thrust_text = ""
    if thrust_col is not None and np.allclose(thrust_col, np.nanmedian(thrust_col)):
        thrust_text = "thrust %.1f mN; " % (np.nanmedian(thrust_col) * 1e3)
    ax.set_title("%s\n%s%s%s\n%s" % (title, thrust_text, (sl + "; ") if sl else "", counts,
                                     common.model_and_chief(sweep.base)))
    fig.tight_layout()
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
