#!/usr/bin/python3
"""Case B's shadow (configs/eclipse-case-b-98deg.yaml) from two builds of roeopt, at the
chief's RAAN 0..180 deg in steps of 5 and the thesis's two thrusts: the largest
differences of the edges (eclipse intervals_s and umbra_s), the shadow fraction and the
delta-v. For checking that a change to the eclipse timeline's computation keeps its
results. Usage: scripts/compare-eclipse-builds.py BEFORE_ROEOPT AFTER_ROEOPT"""
import json
import subprocess
import sys
from pathlib import Path

config = Path(__file__).resolve().parent.parent / "configs" / "eclipse-case-b-98deg.yaml"


def solve(roeopt, raan, thrust):
    out = subprocess.run([roeopt, "solve", str(config), "--set", f"chief.raan_deg={raan}", "--set",
                          f"deputy.thrust_N={thrust}", "--json"], capture_output=True, text=True)
    return json.loads(out.stdout)


def edges(result):
    e = result["eclipse"]
    return [t for interval in e["intervals_s"] + e["umbra_s"] for t in interval]


before, after = sys.argv[1], sys.argv[2]
worst = {"edge_s": 0.0, "shadow_fraction": 0.0, "delta_v_rel": 0.0}
for thrust in (0.035, 0.070):
    for raan in range(0, 181, 5):
        b, a = solve(before, raan, thrust), solve(after, raan, thrust)
        if b["status"] != a["status"] or len(edges(b)) != len(edges(a)):
            print(f"RAAN {raan} thrust {thrust}: status {b['status']} -> {a['status']}, "
                  f"{len(edges(b))} -> {len(edges(a))} edges")
            worst["edge_s"] = float("inf")
            continue
        edge = max((abs(x - y) for x, y in zip(edges(b), edges(a))), default=0.0)
        fraction = abs(b["eclipse"]["shadow_fraction"] - a["eclipse"]["shadow_fraction"])
        dv = abs(b["delta_v_mps"] - a["delta_v_mps"]) / b["delta_v_mps"] if b["delta_v_mps"] else 0.0
        worst["edge_s"] = max(worst["edge_s"], edge)
        worst["shadow_fraction"] = max(worst["shadow_fraction"], fraction)
        worst["delta_v_rel"] = max(worst["delta_v_rel"], dv)
        print(f"RAAN {raan:3d} thrust {thrust:.3f} N: {b['status']}, {len(edges(b))} edges, edge {edge:.2e} s, "
              f"shadow fraction {fraction:.2e}, delta-v {dv:.2e} relative")
print("largest differences: " + ", ".join(f"{k} {v:.3g}" for k, v in worst.items()))
