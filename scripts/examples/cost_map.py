#!/usr/bin/python3
"""Cost map from a sweep: delta-v over (delta_a_m, delta_dlambda_m), thesis 5.1.2 style.

    PYTHONPATH=build/python /usr/bin/python3 scripts/examples/cost_map.py -o map.png [--table T.h5]

Without --table it runs a 9 x 41 rephasing sweep of configs/rephasing-750km.yaml (a
couple of seconds) through roeopt.sweep; with one, it plots that table's /grid.
"""
import argparse
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import roeopt
except ImportError:  # not on PYTHONPATH: the module as the README's build command leaves it
    sys.path.insert(0, os.path.join(HERE, "..", "..", "build", "python"))
    import roeopt
CONFIG = os.path.join(HERE, "..", "..", "configs", "rephasing-750km.yaml")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="cost_map.png")
    parser.add_argument("--table", help="a sweep table with delta_a_m and delta_dlambda_m axes")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as scratch:
        table = args.table or roeopt.sweep(
            {"base": CONFIG,
             "axes": [{"name": "delta_a_m", "linspace": {"start": -200, "stop": 200, "num": 9}},
                      {"name": "delta_dlambda_m", "linspace": {"start": -16000, "stop": 16000, "num": 41}}]},
            out=os.path.join(scratch, "map.h5"))
        with roeopt.open_table(table) as ds:
            # NaN outside the reach (infeasible): contourf leaves it blank.
            dv = ds.delta_v_mps.where(ds.status == 0)
            fig, ax = plt.subplots(figsize=(7, 4.5))
            dv.plot.contourf(ax=ax, x="delta_dlambda_m", y="delta_a_m", levels=20,
                             cbar_kwargs={"label": "delta-v [m/s]"})
            infeasible = (ds.status == 1).values
            x, y = np.meshgrid(ds.delta_dlambda_m, ds.delta_a_m)
            ax.plot(x[infeasible], y[infeasible], "x", color="0.6", ms=3, label="infeasible")
            ax.set_xlabel("delta dlambda [m]")
            ax.set_ylabel("delta a [m]")
            ax.set_title(f"{int((ds.status == 0).sum())} converged, {int(infeasible.sum())} infeasible")
            ax.legend(loc="upper right")
            fig.tight_layout()
            fig.savefig(args.output, dpi=110)
    print(args.output)


if __name__ == "__main__":
    main()
