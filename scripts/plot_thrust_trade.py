#!/usr/bin/python3
"""Thrust trade of a roeopt sweep over thrust: Δv and propellant against thrust (log x).

Electric (continuous thrust, from the sweep table) against impulsive (the minimum-Δv
impulsive transfer of the same model from `roeopt impulsive CASE.yaml --json`, the
high-thrust asymptote of the electric Δv, drawn as a horizontal line). The minimum
thrust (the reach limit, min_thrust_N) is the left edge of the feasible range; the
infeasible side is hatched. Failed points are marked.

The thrust axis is deputy.thrust_N or deputy.thrust_accel_mps2 (times the deputy mass);
choose it with --axis, and fix any other axis with --slice AXIS=VALUE.

Examples:
  scripts/plot_thrust_trade.py results/thrust-trade-2d.h5 -o trade.png \\
      --impulsive-json data/impulsive-b.json
  scripts/plot_thrust_trade.py t.h5 -o trade.png --impulsive-dv 0.30795 --impulsive-isp-s 300 \\
      --point '"12.7" thesis,0.035,0.4663,0.0218'
"""

import argparse
import json
import math
import sys

import numpy as np
from matplotlib.ticker import FuncFormatter
from matplotlib.transforms import blended_transform_factory

import roeopt_plot_common as common
from roeopt_plot_common import plt


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("table", help="sweep table HDF5 from `roeopt sweep` with a thrust axis")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--axis", default=None, help="thrust axis (default: deputy.thrust_N or deputy.thrust_accel_mps2)")
    p.add_argument("--slice", action="append", default=[], metavar="AXIS=VALUE", help="fix another axis")
    p.add_argument("--impulsive-json", action="append", default=[], metavar="FILE[:LABEL]",
                   help="`roeopt impulsive --json` output (repeatable); its delta_v_mps and propellant_kg")
    p.add_argument("--impulsive-dv", type=float, default=None, help="impulsive Δv [m/s], instead of a JSON file")
    p.add_argument("--impulsive-propellant", type=float, default=None, help="impulsive propellant [kg]")
    p.add_argument("--impulsive-isp-s", type=float, default=300.0,
                   help="chemical Isp for the impulsive propellant when it is not given (default 300 s)")
    p.add_argument("--point", action="append", default=[], metavar="LABEL,THRUST_N,DV,PROP",
                   help="a reference point to mark (e.g. a thesis value); repeatable")
    p.add_argument("--title", default="", help="title (default: the file name)")
    args = p.parse_args(argv)

    common.style()
    sweep = common.Sweep(args.table)
    axis = args.axis
    if axis is None:
        for name in ("deputy.thrust_N", "deputy.thrust_accel_mps2"):
            if name in sweep.axis_names():
                axis = name
                break
    if axis is None:
        common.die("no thrust axis in %s (axes: %s): pass --axis" % (args.table, ", ".join(sweep.axis_names())))
    slices = common.parse_slices(args.slice)
    index, chosen = sweep.select({axis}, slices)
    problem = sweep.problem_at(chosen)
    values = sweep.axis(axis)[1]
    thrust = values * (problem["mass_kg"] if axis == "deputy.thrust_accel_mps2" else 1.0)
    status = sweep.grid("status")[index]
    dv = sweep.grid("delta_v_mps")[index]
    prop = sweep.grid("propellant_kg")[index]
    tmin_all = sweep.grid("min_thrust_N")[index]
    ok = status == 0
    tmin = float(np.nanmedian(tmin_all)) if np.isfinite(tmin_all).any() else float("nan")

    impulsive = []
    for item in args.impulsive_json:
        path, _, label = item.partition(":")
        try:
            with open(path) as fh:
                data = json.load(fh)
        except (OSError, ValueError) as e:
            common.die("cannot read %s: %s" % (path, e))
        if data.get("delta_v_mps") is None:
            common.die("%s has no delta_v_mps (status %s)" % (path, data.get("status")))
        # A failed or infeasible impulsive solve is no optimum to draw as one.
        if data.get("status") != "converged":
            common.die("%s: the impulsive solve is %s (%s): not drawn as an optimum"
                       % (path, data.get("status"), data.get("message")))
        impulsive.append((label or "impulsive optimum", float(data["delta_v_mps"]),
                          data.get("propellant_kg"), data.get("isp_s", args.impulsive_isp_s)))
    if args.impulsive_dv is not None:
        impulsive.append(("impulsive optimum", args.impulsive_dv, args.impulsive_propellant, args.impulsive_isp_s))
    m0 = problem["mass_kg"]
    impulsive = [(lab, d, pr if pr is not None else m0 * (1 - math.exp(-d / (isp * common.G0))), isp)
                 for lab, d, pr, isp in impulsive]

    fig, axes = plt.subplots(2, 1, figsize=(9, 8.2), sharex=True)
    colours = ["0.15", "#7b3294", "#008837"]
    for ax, y, ylabel, scale in ((axes[0], dv, "Δv [m/s]", 1.0), (axes[1], prop, "propellant [g]", 1e3)):
        ax.plot(thrust[ok], y[ok] * scale, "o-", color=common.COAST_COLOUR, ms=3.5, lw=1.6,
                label="electric (continuous thrust, Isp %.4g s)" % (
                    float(sweep.base.get("deputy.isp_s", float("nan")))))
        bad = status == 2
        if bad.any():
            ax.plot(thrust[bad], np.full(np.count_nonzero(bad), 0.04), "x", color="#e8000b", ms=7, mew=2,
                    transform=blended_transform_factory(ax.transData, ax.transAxes), clip_on=False,
                    label="failed point (status 2): %d" % np.count_nonzero(bad))
        for k, (lab, d, pr, isp) in enumerate(impulsive):
            val = d if scale == 1.0 else pr * scale
            txt = ("%s: Δv = %.4f m/s" % (lab, d)) if scale == 1.0 else ("%s: %.2f g at Isp %g s" % (lab, pr * 1e3, isp))
            ax.axhline(val, color=colours[k % len(colours)], ls="--", lw=1.3, label=txt)
        if tmin == tmin:
            ax.axvspan(min(thrust.min(), tmin) / 1.05, tmin, facecolor="none", edgecolor="0.45", hatch="///",
                       lw=0, label="infeasible: thrust < $T_{min}$" if ax is axes[0] else None)
            ax.axvline(tmin, color=common.BURN_COLOUR, lw=1.8,
                       label="minimum thrust $T_{min}$ = %.2f mN" % (tmin * 1e3) if ax is axes[0] else None)
        for item in args.point:
            parts = item.split(",")
            if len(parts) != 4:
                common.die("--point expects LABEL,THRUST_N,DV,PROP, got '%s'" % item)
            t, pdv, pprop = float(parts[1]), float(parts[2]), float(parts[3])
            ax.plot(t, (pdv if scale == 1.0 else pprop * scale), "D", color="#ff7f00", ms=6, mec="k", zorder=5)
            ax.annotate(parts[0], (t, (pdv if scale == 1.0 else pprop * scale)), textcoords="offset points",
                        xytext=(6, 6), fontsize=8)
        ax.set_ylabel(ylabel)
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3, ls=":")
    axes[0].legend(loc="upper right", framealpha=0.95)
    # Below the axes: inside, "center right" covered the propellant curve.
    axes[1].legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, framealpha=0.95)
    axes[1].xaxis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
    axes[1].xaxis.set_minor_formatter(FuncFormatter(
        lambda v, _: ("%g" % v) if round(v / 10 ** math.floor(math.log10(v)), 6) in (2, 3, 5) else ""))
    axes[1].set_xlabel("thrust [N] (log scale)")
    axes[1].set_xlim(min(thrust.min(), tmin if tmin == tmin else thrust.min()) / 1.05, thrust.max() * 1.05)
    sl = ", ".join("%s = %s" % (k, common.fmt_value(v)) for k, v in sorted(chosen.items()))
    counts = "converged %d, infeasible %d, failed %d" % (
        np.count_nonzero(status == 0), np.count_nonzero(status == 1), np.count_nonzero(status == 2))
    fig.suptitle("%s: thrust trade, electric and impulsive\n%s%s\n%s" % (
        args.title or args.table, (sl + "; ") if sl else "", counts, common.model_and_chief(sweep.base)))
    fig.tight_layout()
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
