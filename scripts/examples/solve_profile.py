#!/usr/bin/python3
"""One solve and its thrust profile: throttle and switching function against time.

    PYTHONPATH=build/python /usr/bin/python3 scripts/examples/solve_profile.py -o profile.png [CONFIG]

Solves configs/case-b-planar-25.4.yaml (milliseconds) with roeopt.solve; the result's
trajectory arrays are numpy arrays.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
try:
    import roeopt
except ImportError:  # not on PYTHONPATH: the module as the README's build command leaves it
    sys.path.insert(0, os.path.join(HERE, "..", "..", "build", "python"))
    import roeopt


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", nargs="?", default=os.path.join(HERE, "..", "..", "configs",
                                                                  "case-b-planar-25.4.yaml"))
    parser.add_argument("-o", "--output", default="solve_profile.png")
    args = parser.parse_args()

    r = roeopt.solve(args.config)
    print(f"{r.status}: delta-v {r.delta_v_mps:.6f} m/s, {r.burn_arcs} burns, switches at "
          + ", ".join(f"{t:.1f}" for t in r.switch_times_s) + " s")
    hours = r.t_s / 3600
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    top.fill_between(hours, 0, r.thrust_N * r.thrust_on, step="post", alpha=0.5)
    top.set_ylabel("thrust [N]")
    top.set_title(f"{os.path.basename(args.config)}: delta-v {r.delta_v_mps:.4f} m/s")
    bottom.plot(hours, r.switching_function)
    bottom.axhline(0, color="k", lw=0.5)
    for t in r.switch_times_s:
        bottom.axvline(t / 3600, color="r", lw=0.5)
    bottom.set_ylabel("switching function S")
    bottom.set_xlabel("time [h]")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print(args.output)


if __name__ == "__main__":
    main()
