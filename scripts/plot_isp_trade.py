#!/usr/bin/python3
"""The optimal specific impulse (thesis sec. 3.3.1, Figure 19) from eq. 91, with a case's
exact optimum beside it.

Left: thesis eq. 91, m_u/m0 = e^(-dV/c) - K (c/dV)^2 (1 - e^(-dV/c)) (payload, solid) and
m_s/m0 = K (c/dV)^2 (1 - e^(-dV/c)) (generator, dashed) against c/dV for several
K = alpha dV^2 / (2 eta_e dt), each optimum marked. Right (with --isp-trade-json, the
output of `roeopt isp-trade CASE --json`): the case's payload fraction against Isp from
the fuel-optimal solves at the case's fixed power, and eq. 91 at the K of the exact
optimum's delta-v and burn time (its power sized to each c, eq. 88); both optima and the
feasibility edge marked.

Example:
  scripts/plot_isp_trade.py -o fig19.png --isp-trade-json isp-trade-b.json --k 0.01,0.05,0.1,0.2,0.4
"""

import argparse
import json
import math

import numpy as np

import roeopt_plot_common as common
from roeopt_plot_common import plt


def payload_fraction(x, k):
    """Eq. 91 at x = c/dV."""
    spent = -np.expm1(-1.0 / x)
    return 1.0 - spent - k * x * x * spent


def generator_fraction(x, k):
    return k * x * x * (-np.expm1(-1.0 / x))


def optimum(k, lo=1e-2, hi=1e6):
    """The maximiser of eq. 91 over x: a log scan, then golden section (independent of the C++)."""
    xs = np.exp(np.linspace(math.log(lo), math.log(hi), 4001))
    i = int(np.argmax(payload_fraction(xs, k)))
    a, b = math.log(xs[max(i - 1, 0)]), math.log(xs[min(i + 1, len(xs) - 1)])
    g = (math.sqrt(5) - 1) / 2
    while b - a > 1e-12:
        c, d = b - g * (b - a), a + g * (b - a)
        if payload_fraction(math.exp(c), k) >= payload_fraction(math.exp(d), k):
            b = d
        else:
            a = c
    return math.exp(0.5 * (a + b))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--k", default="0.01,0.05,0.1,0.2,0.4", help="K values of the left panel, comma separated")
    p.add_argument("--isp-trade-json", default=None, help="`roeopt isp-trade CASE --json` output (right panel)")
    p.add_argument("--title", default="Optimal specific impulse (thesis 3.3.1, eq. 91)")
    args = p.parse_args(argv)
    ks = [float(v) for v in args.k.split(",") if v]
    if not ks or any(not k > 0 for k in ks):
        common.die("--k must be positive numbers")

    common.style()
    panels = 2 if args.isp_trade_json else 1
    fig, axes = plt.subplots(1, panels, figsize=(5.6 * panels, 4.3), squeeze=False)
    ax = axes[0][0]
    x = np.exp(np.linspace(math.log(0.1), math.log(20), 600))
    colours = plt.cm.viridis(np.linspace(0, 0.85, len(ks)))
    for k, colour in zip(ks, colours):
        ax.plot(x, payload_fraction(x, k), color=colour, label="K = %g" % k)
        ax.plot(x, generator_fraction(x, k), color=colour, ls="--", lw=1)
        xo = optimum(k)
        ax.plot([xo], [payload_fraction(xo, k)], "o", color=colour, ms=5)
    ax.plot([], [], "k-", label="$m_u/m_0$ (payload)")
    ax.plot([], [], "k--", lw=1, label="$m_s/m_0$ (generator)")
    ax.plot([], [], "ko", ms=5, label="optimum $(c/\\Delta V)_{opt}$")
    ax.set_xscale("log")
    ax.set_ylim(0, 1)
    ax.set_xlabel("$c/\\Delta V$")
    ax.set_ylabel("mass fraction")
    ax.set_title("Eq. 91: $K = \\alpha\\,\\Delta V^2 / (2\\,\\eta_e\\,\\Delta t)$")
    ax.legend(loc="upper left", fontsize=7.5)

    if args.isp_trade_json:
        with open(args.isp_trade_json) as fh:
            r = json.load(fh)
        m0 = r["mass_kg"]
        cf = r["closed_form"]
        opt = r["optimum"]
        curve = [c for c in r["curve"] if c["status"] == "converged"]
        isp = np.array([c["isp_s"] for c in curve])
        exact = np.array([c["payload_kg"] for c in curve]) / m0
        ax = axes[0][1]
        ax.plot(isp, exact, ".-", color=common.BURN_COLOUR, ms=4,
                label="exact: fuel-optimal solves at %g W" % r["power_W"])
        grid = np.exp(np.linspace(math.log(min(isp.min(), cf["isp_s"]) / 1.5), math.log(isp.max() * 1.2), 400))
        closed = payload_fraction(grid * common.G0 / cf["delta_v_mps"], cf["k"])
        ax.plot(grid, closed, color=common.COAST_COLOUR, lw=1.2,
                label="eq. 91 at the optimum's ΔV, Δt (K = %.3g)" % cf["k"])
        ax.plot([opt["isp_s"]], [opt["payload_kg"] / m0], "*", color=common.BURN_COLOUR, ms=12,
                label="exact optimum %.1f s" % opt["isp_s"])
        ax.plot([cf["isp_s"]], [cf["payload_kg"] / m0], "D", color=common.COAST_COLOUR, ms=6,
                label="eq. 91 optimum %.1f s" % cf["isp_s"])
        edge = r["feasibility_edge_isp_s"]
        ax.axvline(edge, color="0.3", ls=":", lw=1)
        ax.text(edge, 0.02, " feasibility edge\n %.0f s" % edge, transform=ax.get_xaxis_transform(), fontsize=7.5)
        ax.set_xscale("log")
        ax.set_xlabel("Isp [s]")
        ax.set_ylabel("$m_u/m_0$")
        ax.set_title("Case B at P = %g W, η_e = %g, α = %g kg/W" % (r["power_W"], r["efficiency"],
                                                                    r["specific_mass_kg_per_W"]))
        low = min(exact.min(), closed.min())
        ax.set_ylim(low - 0.45 * (closed.max() - low), closed.max() + 0.05 * (closed.max() - low))
        ax.legend(loc="lower left", fontsize=7.5)
    fig.suptitle(args.title)
    fig.tight_layout()
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
