#!/usr/bin/python3
"""Thrust trade from a sweep: delta-v and propellant against thrust, with the impulsive limit.

    PYTHONPATH=build/python /usr/bin/python3 scripts/examples/thrust_trade.py -o trade.png

Runs sweeps/thrust-trade-2d.yaml (case B over 61 thrust levels, about a second) through
roeopt.sweep, and roeopt.impulsive for the impulsive optimum of the same transfer.
"""
import argparse
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import roeopt
except ImportError:  # not on PYTHONPATH: the module as the README's build command leaves it
    sys.path.insert(0, os.path.join(HERE, "..", "..", "build", "python"))
    import roeopt
ROOT = os.path.join(HERE, "..", "..")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="thrust_trade.png")
    parser.add_argument("--sweep", default=os.path.join(ROOT, "sweeps", "thrust-trade-2d.yaml"))
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as scratch:
        table = roeopt.sweep(args.sweep, out=os.path.join(scratch, "trade.h5"))
        with roeopt.open_table(table) as ds:
            thrust = ds["deputy.thrust_N"]
            converged = ds.status == 0
            impulsive = roeopt.impulsive(os.path.join(ROOT, "configs", "case-b-planar-25.4.yaml"))
            fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
            top.semilogx(thrust[converged], ds.delta_v_mps[converged], "o-", ms=3, label="low thrust")
            top.axhline(impulsive.delta_v_mps, color="k", ls="--", label="impulsive optimum")
            top.axvline(float(ds.min_thrust_N.median()), color="r", ls=":", label="minimum thrust")
            top.set_ylabel("delta-v [m/s]")
            top.legend()
            bottom.semilogx(thrust[converged], 1e3 * ds.propellant_kg[converged], "o-", ms=3)
            bottom.set_ylabel("propellant [g]")
            bottom.set_xlabel("thrust [N]")
            fig.tight_layout()
            fig.savefig(args.output, dpi=110)
    print(args.output)


if __name__ == "__main__":
    main()
