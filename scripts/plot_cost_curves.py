#!/usr/bin/python3
"""Cost curves of a roeopt sweep table: a quantity against one axis, one curve per value
of another (thesis 5.1.2: propellant against D = Δδλ, one curve per δa).

Converged points only; infeasible ends are marked at the reach limit (last feasible point),
failed points with a cross. For the (delta_dlambda_m, delta_a_m) rephasing sweeps the
free-drift point D_free = -(3/2) n tf da of each curve is marked.

Examples:
  scripts/plot_cost_curves.py results/rephasing-map.h5 -o curves.png
  scripts/plot_cost_curves.py map.h5 -o curves.png --values 0,50,100,200 --quantity delta_v_mps
  scripts/plot_cost_curves.py t.h5 -o c.png --x deputy.thrust_N --curves deputy.mass_kg
"""

import argparse
import sys

import numpy as np

import roeopt_plot_common as common
from roeopt_plot_common import plt


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("table", help="sweep table HDF5 from `roeopt sweep`")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--x", default="delta_dlambda_m", help="horizontal axis (default delta_dlambda_m)")
    p.add_argument("--curves", default="delta_a_m", help="one curve per value of this axis (default delta_a_m)")
    p.add_argument("--values", default="", help="comma-separated curve-axis values (nearest grid value; "
                   "default: up to --max-curves evenly spread values)")
    p.add_argument("--max-curves", type=int, default=5, help="curves when --values is not given (default 5)")
    p.add_argument("--slice", action="append", default=[], metavar="AXIS=VALUE", help="fix another axis")
    p.add_argument("--quantity", default="propellant_kg", help="column to plot (default propellant_kg)")
    p.add_argument("--title", default="", help="title (default: the file name)")
    args = p.parse_args(argv)

    common.style()
    sweep = common.Sweep(args.table)
    names = sweep.axis_names()
    for a in (args.x, args.curves):
        if a not in names:
            common.die("no axis '%s' in %s (axes: %s)" % (a, args.table, ", ".join(names)))
    if args.x == args.curves:
        common.die("--x and --curves must differ")
    slices = common.parse_slices(args.slice)
    index, chosen = sweep.select({args.x, args.curves}, slices)
    xv = sweep.axis(args.x)[1]
    cv = sweep.axis(args.curves)[1]
    order = [n for n in names if n in (args.x, args.curves)]

    def plane(column):
        g = sweep.grid(column)[index]
        return g if order == [args.curves, args.x] else g.T  # [curve, x]

    status = plane("status")
    q = plane(args.quantity)
    label, scale = common.quantity_label(args.quantity, sweep.units.get(args.quantity, ""))
    if args.values:
        picks = []
        for text in args.values.split(","):
            v = float(text)
            picks.append(int(np.argmin(np.abs(cv - v))))
    else:
        k = min(args.max_curves, len(cv))
        picks = sorted(set(int(round(i)) for i in np.linspace(0, len(cv) - 1, k)))
    problem = sweep.problem_at(chosen)
    drift = (args.x == "delta_dlambda_m" and args.curves == "delta_a_m"
             and problem["n"] == problem["n"] and problem["tf"] == problem["tf"])
    k_drift = -1.5 * problem["n"] * problem["tf"] if drift else None

    fig, ax = plt.subplots(figsize=(10, 6))
    cmap = plt.get_cmap("viridis")
    markers = ["o", "s", "^", "D", "v", "P", "X", "*"]
    n_failed = 0
    for j, i in enumerate(picks):
        colour = cmap(0.9 * j / max(1, len(picks) - 1))
        ok = status[i] == 0
        y = np.where(ok, q[i] * scale, np.nan)
        unit = sweep.axis(args.curves)[2]
        name = "%s = %s%s" % ("aδa" if args.curves == "delta_a_m" else args.curves, common.fmt_value(cv[i]),
                              (" " + unit) if unit and unit != "1" else "")
        ax.plot(xv, y, "-", color=colour, lw=1.8, marker=markers[j % len(markers)], ms=3.5,
                markevery=max(1, len(xv) // 20), label=name)
        failed = status[i] == 2
        if failed.any():
            n_failed += np.count_nonzero(failed)
            # A failed point sits on the interpolated curve.
            interp = np.interp(xv[failed], xv[ok], q[i][ok] * scale) if ok.any() else np.zeros(np.count_nonzero(failed))
            ax.plot(xv[failed], interp, "x", color="#e8000b", ms=7, mew=2, zorder=5)
        if ok.any():
            idx = np.nonzero(ok)[0]
            for e in (idx[0], idx[-1]):
                beyond = [e - 1, e + 1]
                if any(0 <= b < len(xv) and status[i][b] == 1 for b in beyond):
                    ax.plot(xv[e], q[i][e] * scale, "|", color="k", ms=14, mew=2, zorder=5)
        if drift:
            d = k_drift * cv[i]
            if xv.min() <= d <= xv.max():
                ax.plot(d, 0, "o", color=colour, mec="k", ms=8, zorder=6)
    from matplotlib.lines import Line2D
    extra = [Line2D([], [], ls="none", marker="|", color="k", ms=14, mew=2, label="reach limit (next point infeasible)")]
    if drift:
        extra.append(Line2D([], [], ls="none", marker="o", color="0.7", mec="k", ms=8,
                            label=r"free drift $D = -\frac{3}{2} n t_f\, a\delta a$ (no thrust)"))
    if n_failed:
        extra.append(Line2D([], [], ls="none", marker="x", color="#e8000b", ms=7, mew=2,
                            label="failed point (status 2): %d" % n_failed))
    handles, labels = ax.get_legend_handles_labels()
    ax.legend(handles=handles + extra, loc="upper center", framealpha=0.95, ncol=2)
    ax.set_xlabel(common.axis_label(args.x, sweep.axis(args.x)[2]))
    ax.set_ylabel(label)
    ax.set_xlim(xv.min(), xv.max())
    top = np.nanmax(np.where(status[picks] == 0, q[picks] * scale, np.nan)) if (status[picks] == 0).any() else 1.0
    ax.set_ylim(bottom=-0.02 * top, top=top * 1.45)  # headroom for the legend
    sl = ", ".join("%s = %s" % (k, common.fmt_value(v)) for k, v in sorted(chosen.items()))
    thrust = problem["thrust_N"]
    ttext = "thrust %.1f mN" % (thrust * 1e3) if thrust == thrust and "deputy.thrust_N" not in chosen else ""
    sub = "; ".join(t for t in (ttext, sl) if t)
    ax.set_title("%s: %s against %s%s" % (args.title or args.table, label.split(" [")[0],
                                          common.axis_label(args.x).split(" [")[0], ("\n" + sub) if sub else ""))
    fig.tight_layout()
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
