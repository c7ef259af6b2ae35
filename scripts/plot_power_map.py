#!/usr/bin/python3
"""Payload over power and specific impulse (thesis sec. 3.3.1) from a roeopt sweep with
axes deputy.power_W and deputy.isp_s (each point's thrust 2 eta_e P / (g0 Isp)).

Cells of the payload m0 - m_p - alpha P (the table's payload_kg); the
infeasible region (thrust below the transfer's minimum thrust) hatched and bounded by the
feasibility edge Isp = 2 eta_e P / (g0 T_min); each power's best grid Isp marked, and,
with --isp-trade-json, the optimum `roeopt isp-trade` found at its power.

Example:
  scripts/plot_power_map.py results/power-isp-map.h5 -o map.png --isp-trade-json isp-trade-b.json
"""

import argparse
import json

import numpy as np

import roeopt_plot_common as common
from roeopt_plot_common import plt


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("table", help="sweep table HDF5 with axes deputy.power_W and deputy.isp_s")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--isp-trade-json", action="append", default=[],
                   help="`roeopt isp-trade CASE --json` output to mark (repeatable)")
    p.add_argument("--title", default="", help="title (default: the file name)")
    args = p.parse_args(argv)

    common.style()
    sweep = common.Sweep(args.table)
    names = sweep.axis_names()
    for needed in ("deputy.power_W", "deputy.isp_s"):
        if needed not in names:
            common.die("%s has no axis %s (axes: %s)" % (args.table, needed, ", ".join(names)))
    if len(names) != 2:
        common.die("expected exactly the two axes deputy.power_W and deputy.isp_s, got %s" % ", ".join(names))
    power = sweep.axis("deputy.power_W")[1]
    isp = sweep.axis("deputy.isp_s")[1]
    payload = sweep.grid("payload_kg")
    status = sweep.grid("status")
    min_thrust = sweep.grid("min_thrust_N")
    if names[0] != "deputy.power_W":  # rows: power, columns: Isp
        payload, status, min_thrust = payload.T, status.T, min_thrust.T
    efficiency = float(sweep.base.get("deputy.efficiency", float("nan")))

    fig, ax = plt.subplots(figsize=(7.2, 5.0))
    ax.grid(False)
    # Cells centred on the grid points (nearest shading): no interpolation across the edge.
    mesh = ax.pcolormesh(isp, power, np.ma.masked_invalid(payload), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="payload $m_0 - m_p - \\alpha P$ [kg]")
    infeasible = np.ma.masked_where(status != 1, np.ones_like(payload))
    ax.pcolormesh(isp, power, infeasible, shading="nearest", cmap="Greys", vmin=0, vmax=4, hatch="///")
    ax.plot([], [], "s", color="0.85", label="infeasible: thrust below the minimum")
    failed = status == 2
    if failed.any():
        ii, jj = np.nonzero(failed)
        ax.plot(isp[jj], power[ii], "rx", ms=5, label="failed points")
    # The edge: T = 2 eta P / c = T_min (the minimum thrust does not depend on the Isp).
    t_min = np.nanmedian(min_thrust)
    if np.isfinite(efficiency) and t_min > 0:
        ax.plot(2 * efficiency * power / (common.G0 * t_min), power, "k--", lw=1.5,
                label="feasibility edge (T = $T_{min}$ = %.2f mN)" % (1e3 * t_min))
    best = np.where(np.isfinite(payload), payload, -np.inf).argmax(axis=1)
    solved = np.isfinite(payload).any(axis=1)
    ax.plot(isp[best[solved]], power[solved], "o", color="#ff7f0e", ms=5, mfc="none", mew=1.5,
            label="best grid Isp per power")
    for path in args.isp_trade_json:
        with open(path) as fh:
            r = json.load(fh)
        o = r["optimum"]
        ax.plot([o["isp_s"]], [r["power_W"]], "*", color="#d62728", ms=14, mec="w",
                label="isp-trade optimum: %.1f s at %g W, %.4f kg" % (o["isp_s"], r["power_W"], o["payload_kg"]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(isp[0], isp[-1])
    ax.set_ylim(power[0], power[-1])
    ax.set_xlabel(common.axis_label("deputy.isp_s"))
    ax.set_ylabel("power P [W]")
    ax.set_title(args.title or args.table)
    ax.legend(loc="lower right", fontsize=7.5)
    fig.tight_layout()
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
