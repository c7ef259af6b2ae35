#!/usr/bin/python3
"""Writes results/thesis/truth.md: the thesis cases' plans flown in real dynamics.

Reads the `roeopt solve --json` outputs that scripts/regenerate-thesis.sh writes into
DATA (names below) and prints a Markdown page: for each thesis case, the two-body and J2
truth miss of the Keplerian plan with the explanation of each miss's size, and the
refined delta-v; then case C over 2 and 15 revolutions planned with the Keplerian and
the J2 model, flown in J2 truth and refined. No timings: a rerun gives the same file.

Usage: make_truth_table.py DATA -o truth.md
"""
import argparse
import json
import os
import sys

CASES = [
    ("case-a-rephasing-750km", "A, rephasing D = 1000 m (5.1.1)"),
    ("case-b-planar-12.7", 'B planar, "12.7"'),
    ("case-b-planar-25.4", 'B planar, "25.4"'),
    ("case-b-planar-31.8", 'B planar, "31.8"'),
    ("case-c-3d-12.7", 'C 3D, "12.7"'),
    ("case-c-3d-25.4", 'C 3D, "25.4"'),
    ("case-c-3d-50.9", 'C 3D, "50.9"'),
]


def load(data, name):
    """A `roeopt solve --json` output, or None where the run was not made."""
    path = os.path.join(data, name + ".json")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def miss(result):
    if result is None:
        return None
    t = result.get("truth") or {}
    # Flown: the miss is a number (truth.ok says whether it is within truth.tolerance_m,
    # which an unrefined plan's seldom is).
    return t.get("terminal_error_m")


def fmt(value, digits=3):
    if value is None:
        return "n/a"
    if value == 0:
        return "0"
    if abs(value) >= 1e-2 and abs(value) < 1e4:
        return f"{value:.{digits}f}".rstrip("0").rstrip(".") if digits else f"{value:.0f}"
    return f"{value:.{digits}g}"


def chief_eccentricity(config_path):
    """chief.eccentricity of a shipped config (0 when absent), read without a YAML library."""
    with open(config_path) as f:
        for line in f:
            key, _, value = line.partition(":")
            if key.strip() == "eccentricity":
                return float(value.split("#")[0])
    return 0.0


def explain(circular, two_body, j2, revolutions, eccentricity):
    parts = []
    if circular is not None and eccentricity > 0:
        parts.append(
            f"with a circular chief the two-body miss is {fmt(circular)} m, the linearisation's share "
            f"(second order in the ROE); the chief's e = {eccentricity:g}, which Gauss's near-circular B "
            f"neglects, brings it to {fmt(two_body)} m")
    else:
        parts.append(f"the chief is circular: the two-body miss of {fmt(two_body)} m is the linearisation's "
                     f"(second order in the ROE)")
    if j2 is None:
        parts.append("no J2 flight: the chief is equatorial, where the mean/osculating map is singular "
                     "(model.md sec. 11)")
    else:
        parts.append(f"J2, absent from the Keplerian plant, makes it {fmt(j2)} m over {revolutions:g} revolutions")
    return "; ".join(parts) + "."


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("data")
    parser.add_argument("--configs", default=os.path.join(os.path.dirname(__file__), "..", "configs"))
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    lines = []
    w = lines.append
    w("# The thesis's plans flown in real dynamics")
    w("")
    w("Each Keplerian plan (the thesis's model, model.md sec. 3) is flown in nonlinear two-body and J2")
    w("dynamics (`roeopt solve CASE --truth two-body|j2`, model.md sec. 9): chief and deputy in Cartesian")
    w("ECI, the deputy thrusting along the plan's primer in its own RTN frame on the plan's burn arcs. The")
    w("miss is the largest component of the deputy's mean ROE at tf minus the target. `--refine` re-plans")
    w("with the target shifted by minus the accumulated miss until the real manoeuvre lands within 1 cm.")
    w("Produced by `scripts/regenerate-thesis.sh` (scripts/make_truth_table.py).")
    w("")
    w("| case | planner dv [m/s] | two-body miss [m] | J2 miss [m] | refined dv, two-body [m/s] | refined dv, J2 [m/s] | rounds (2b / J2) |")
    w("|---|---|---|---|---|---|---|")
    notes = []
    for name, label in CASES:
        k2 = load(args.data, f"truth-{name}-two-body")
        kj = load(args.data, f"truth-{name}-j2")
        r2 = load(args.data, f"refined-{name}-two-body")
        rj = load(args.data, f"refined-{name}-j2")
        circ = load(args.data, f"truth-{name}-two-body-circular")
        def refined(r):
            if r is None:
                return "n/a"
            if r["status"] != "converged":
                return r["status"]
            return f'{r["delta_v_mps"]:.6f} ({r["truth"]["delta_v_change_mps"]:+.2e})'

        def rounds(r):
            return "n/a" if r is None else str(r["truth"]["refine_iterations"])

        w(f'| {label} | {k2["delta_v_mps"]:.6f} | {fmt(miss(k2))} | {fmt(miss(kj))} | {refined(r2)} | '
          f'{refined(rj)} | {rounds(r2)} / {rounds(rj)} |')
        e = chief_eccentricity(os.path.join(args.configs, name + ".yaml"))
        # Every thesis case lasts two revolutions (thesis-cases.md).
        notes.append(f"- **{label}**: " + explain(miss(circ), miss(k2), miss(kj), 2, e))
    w("")
    w("Refined dv in brackets: its change from the planner's dv. What sets each miss:")
    w("")
    lines.extend(notes)
    w("")
    w("## Case C over 2 and 15 revolutions: Keplerian against J2 planning, in J2 truth")
    w("")
    w("Case C's ROE, planned with `model: keplerian` and `model: j2` (J2 mean ROE with the mean-consistent")
    w("control matrix, model.md sec. 10), each flown in J2 truth and refined. The 15-revolution transfer")
    w("uses a thrust acceleration of 2e-5 m/s^2 (7 mN): at 35 mN its burns would last seconds.")
    w("")
    w("| revolutions | planner | planner dv [m/s] | J2-truth miss [m] | refined dv [m/s] | dv change [m/s] | rounds |")
    w("|---|---|---|---|---|---|---|")
    summary = {}
    for revs in (2, 15):
        for model in ("keplerian", "j2"):
            plan = load(args.data, f"c{revs}-{model}-truth")
            ref = load(args.data, f"c{revs}-{model}-refined")
            summary[(revs, model)] = (miss(plan), ref)
            rdv = f'{ref["delta_v_mps"]:.6f}' if ref["status"] == "converged" else ref["status"]
            w(f'| {revs} | {model} | {plan["delta_v_mps"]:.6f} | {fmt(miss(plan))} | {rdv} | '
              f'{ref["truth"]["delta_v_change_mps"]:+.3e} | {ref["truth"]["refine_iterations"]} |')
    w("")
    for revs in (2, 15):
        kep_miss, kep_ref = summary[(revs, "keplerian")]
        j2_miss, j2_ref = summary[(revs, "j2")]
        sentence = (f"Over {revs} revolutions the J2 plan misses by {fmt(j2_miss)} m without refinement, the "
                    f"Keplerian plan by {fmt(kep_miss)} m")
        if kep_ref["status"] == "converged" and j2_ref["status"] == "converged":
            diff = kep_ref["delta_v_mps"] - j2_ref["delta_v_mps"]
            sentence += (f"; refined, both land within 1 cm, the refined Keplerian plan costing {diff:+.2e} m/s "
                         f"against the refined J2 plan")
        circular = load(args.data, f"c{revs}-j2-truth-circular")
        if circular is not None:
            sentence += (f". With a circular chief the J2 plan misses by {fmt(miss(circular))} m: what is left of "
                         f"its miss is the linearisation's share (second order in the ROE), not the chief's e, "
                         f"which the J2 plant carries (model.md sec. 10)")
        w(sentence + ".")
    with open(args.output, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    sys.exit(main())
