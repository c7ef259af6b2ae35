#!/usr/bin/python3
"""Cost of the Earth's shadow against the chief's RAAN: Δv of two roeopt sweep tables over
chief.raan_deg and deputy.thrust_N, one with the eclipse on (sweeps/eclipse-raan.yaml) and
one without (sweeps/eclipse-raan-off.yaml), a curve per thrust; the right axis the relative
rise. Points that did not converge are marked.

Example:
  scripts/plot_eclipse_raan.py on.h5 off.h5 -o results/thesis/eclipse-raan.png
"""

import argparse

import numpy as np

import roeopt_plot_common as common
from roeopt_plot_common import plt


def columns(path):
    with common.open_h5(path) as f:
        p = f["points"]
        return (p["chief.raan_deg"][:], p["deputy.thrust_N"][:], p["delta_v_mps"][:],
                np.array([common.as_text(s) for s in p["status"][:]]) if p["status"].dtype.kind in "OSU"
                else p["status"][:])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("eclipse_table", help="sweep table with the eclipse on")
    ap.add_argument("reference_table", help="the same sweep with the eclipse off")
    ap.add_argument("-o", "--output", required=True, help="output PNG")
    ap.add_argument("--title", default="Case B, i = 98°, 2027-03-20T12:00Z: the price of the shadow")
    a = ap.parse_args(argv)
    common.style()
    raan, thrust, dv, status = columns(a.eclipse_table)
    raan0, thrust0, dv0, _ = columns(a.reference_table)
    fig, (ax, ax_rise) = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
    for t, marker in zip(sorted(set(np.round(thrust, 6))), ["o", "s", "^", "D"]):
        m = np.isclose(thrust, t)
        order = np.argsort(raan[m])
        r, d = raan[m][order], dv[m][order]
        reference = np.nanmedian(dv0[np.isclose(thrust0, t)])
        label = "%.3f N" % t
        ax.plot(r, d, marker=marker, ms=3, label=label + ", conical shadow")
        ax.axhline(reference, ls="--", lw=1, color=ax.lines[-1].get_color(), label=label + ", no shadow")
        ax_rise.plot(r, 100 * (d / reference - 1), marker=marker, ms=3, label=label)
        bad = ~np.isfinite(d)
        if bad.any():
            ax.plot(r[bad], np.full(bad.sum(), reference), "x", color="k", label="not converged")
    ax.set_ylabel("Δv [m/s]")
    ax.legend(fontsize=8)
    ax.set_title(a.title)
    ax_rise.set_ylabel("Δv rise [%]")
    ax_rise.set_xlabel("chief RAAN [deg]")
    ax_rise.legend(fontsize=8)
    common.save(fig, a.output)


if __name__ == "__main__":
    main()
