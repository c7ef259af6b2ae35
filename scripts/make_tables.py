#!/usr/bin/python3
"""Write results/thesis/tables.md: the thesis's Tables 4-7 and the 5.1.1 reference, side by
side with roeopt's values (columns: thesis, roeopt, difference, note).

Reads the JSON outputs that scripts/regenerate-thesis.sh writes into DATA_DIR:

  <config>.json          `roeopt solve configs/<config>.yaml --json` for every shipped case
                         (case-a-rephasing-750km, case-b-planar-{12.7,25.4,31.8,literal-12.7mN},
                         case-c-3d-{12.7,25.4,50.9,literal-12.7mN})
  impulsive-b.json       `roeopt impulsive configs/case-b-planar-12.7.yaml --json --isp-s 300`
  impulsive-b-schema1.json   the same with --arg-latitudes-rad 0,8.855,12.557 (Schema 1 times)
  impulsive-c.json       `roeopt impulsive configs/case-c-3d-12.7.yaml --json --isp-s 300`
  case-a-limit.json      (optional) the rephasing limit case, da = 100 m, D = 9200 m

A missing file gives "not run" cells, never a crash. The output has no timestamps or
timings: the same inputs give the same bytes.

With --readme FILE it also writes the figure captions (what each PNG shows and which
thesis figure it corresponds to) for the PNGs present next to FILE.

Example:
  scripts/make_tables.py results/thesis/data -o results/thesis/tables.md \\
      --readme results/thesis/README.md
"""

import argparse
import json
import math
import os
import sys

MU = 3.986004418e14

# Thesis values (configs/thesis-cases.md).
THESIS_TABLE4 = [  # Schema 1: u [rad], |dv| [m/s], alpha [deg]
    (0.0, 0.1675, -170.93),
    (8.855, 0.0085, -8.13),
    (12.557, 0.1324, -8.86),
]
THESIS_TABLE4_TOTAL = 0.3083
THESIS_TABLE5 = [  # (config, label, dv, propellant)
    ("case-b-planar-12.7", "12.7", 0.4663, 0.0218),
    ("case-b-planar-25.4", "25.4", 0.3952, 0.0185),
    ("case-b-planar-31.8", "31.8", 0.3771, 0.0176),
]
THESIS_SCHEMA1 = (0.3084, 0.0367)  # Table 5 row (Isp 300 s)
THESIS_TABLE6 = [("Schema 2 (4 impulses)", 0.4029, 0.0479), ("Schema 3", 0.3246, 0.0386),
                 ("Schema 4", 0.3243, 0.0386)]
THESIS_TABLE7 = [
    ("case-c-3d-12.7", "12.7", 0.4884, 0.0228),
    ("case-c-3d-25.4", "25.4", 0.4162, 0.0195),
    ("case-c-3d-50.9", "50.9", 0.3693, 0.0173),
]
THESIS_511_FINAL_MASS = 349.990

NOTE_LABEL = ("thrust label = acceleration in μ/a² units × 10⁶, not newtons: "
              "\"%s\" → %.2e m/s² → %.1f mN at %.0f kg")
NOTE_509 = ("the thesis's solution did not converge (it misses the target by ~16 m in δλ); "
            "roeopt converges (terminal error %s) and is cheaper")
NOTE_LITERAL = ("the label taken as newtons: %.1f mN on 350 kg cannot reach the target in two "
                "revolutions; minimum thrust %.2f mN")


def load(data_dir, name):
    path = os.path.join(data_dir, name + ".json")
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def num(v, digits=4):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "—"
    return "%.*f" % (digits, v)


def diff(thesis, ours, digits=4):
    if thesis is None or ours is None:
        return "—"
    d = ours - thesis
    if abs(d) < 0.5 * 10 ** (-digits):
        d = 0.0
    r = 100.0 * (ours - thesis) / abs(thesis) if thesis != 0 else 0.0
    rel = "" if thesis == 0 else (" (0.00%)" if abs(r) < 0.005 else " (%+.2f%%)" % r)
    return "%+.*f%s" % (digits, d, rel)


def label_of(case):
    """Thrust label and physical thrust of a solve JSON."""
    if not case:
        return None, None
    t = case.get("thrust_N")
    m = case.get("mass_kg", 350.0)
    return t, m


def thrust_cell(label, case):
    t, m = label_of(case)
    if t is None:
        return "\"%s\"" % label
    return "\"%s\" = %.1f mN" % (label, t * 1e3)


def accel_of_label(label):
    return float(label) * 1e-6 * MU / 7121e3 ** 2


def solve_cells(case, key):
    if case is None:
        return None, "not run"
    if case.get("status") != "converged":
        return None, case.get("status", "?")
    return case.get(key), None


def status_note(case):
    if case is None:
        return "not run"
    if case.get("status") != "converged":
        return "status %s: %s" % (case.get("status"), case.get("message", ""))
    return ""


def table(rows, header=("row", "thrust", "quantity", "thesis", "roeopt", "difference", "note")):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |")
    return "\n".join(out)


def rate_rows(cases_thesis, data_dir, first_label_row, table_name):
    rows = []
    for config, label, dv_t, prop_t in cases_thesis:
        case = load(data_dir, config)
        thrust = thrust_cell(label, case)
        t, m = label_of(case)
        if t is None:
            t, m = accel_of_label(label) * 350.0, 350.0
        note = NOTE_LABEL % (label, t / m, t * 1e3, m)
        extra = status_note(case)
        if label == "50.9" and case and case.get("status") == "converged":
            note = NOTE_509 % ("%.1e m" % case.get("terminal_error_m", float("nan"))) + "; " + note
        dv, _ = solve_cells(case, "delta_v_mps")
        prop, _ = solve_cells(case, "propellant_kg")
        rows.append(("\"%s\"" % label, thrust, "Δv [m/s]", num(dv_t), num(dv), diff(dv_t, dv),
                     extra or note))
        rows.append(("\"%s\"" % label, thrust, "propellant [kg]", num(prop_t), num(prop), diff(prop_t, prop),
                     extra or ("final mass %.4f kg" % case["final_mass_kg"] if case and case.get("final_mass_kg")
                               else "")))
    return rows


def literal_row(data_dir, config, dv_label):
    case = load(data_dir, config)
    if case is None:
        return [("literal 12.7 mN", "12.7 mN (label as newtons)", "Δv [m/s]", "(not in thesis)", "not run", "—", "")]
    tmin = case.get("min_thrust_N")
    status = case.get("status", "?")
    text = status
    note = NOTE_LITERAL % (case.get("thrust_N", 0.0127) * 1e3, (tmin or float("nan")) * 1e3)
    return [("literal 12.7 mN", "%.1f mN (label as newtons)" % (case.get("thrust_N", 0.0127) * 1e3),
             "status", "(thesis lists %s as feasible)" % dv_label, text, "—", note),
            ("literal 12.7 mN", "", "minimum thrust [mN]", "—", num((tmin or float("nan")) * 1e3, 2), "—",
             "exact reach limit (model.md sec. 6)")]


def impulse_summary(imp):
    if not imp or not imp.get("impulses"):
        return "—"
    parts = ["u = %.3f rad: %.4f m/s" % (i["arg_latitude_rad"], i["dv_mps"]) for i in imp["impulses"]]
    return "; ".join(parts)


def section_table4(data_dir):
    s1 = load(data_dir, "impulsive-b-schema1")
    opt = load(data_dir, "impulsive-b")
    lines = ["## Table 4: case B, impulsive Schema 1 (thesis 5.2.1)", "",
             "The thesis's three impulses at u = 0, 8.855 and 12.557 rad, evaluated by "
             "`roeopt impulsive --arg-latitudes-rad 0,8.855,12.557` (fixed times, optimal vectors).", ""]
    rows = []
    imps = s1.get("impulses", []) if s1 else []
    for k, (u, dv_t, alpha_t) in enumerate(THESIS_TABLE4):
        ours = imps[k] if k < len(imps) else None
        rows.append(("impulse %d" % (k + 1), "u = %.3f rad" % u, "|Δv| [m/s]", num(dv_t),
                     num(ours["dv_mps"] if ours else None), diff(dv_t, ours["dv_mps"] if ours else None), ""))
        rows.append(("impulse %d" % (k + 1), "u = %.3f rad" % u, "α [deg]", num(alpha_t, 2),
                     num(ours["alpha_deg"] if ours else None, 2),
                     diff(alpha_t, ours["alpha_deg"] if ours else None, 2), ""))
    total = s1.get("delta_v_mps") if s1 else None
    rows.append(("total", "Schema 1", "Δv [m/s]", num(THESIS_TABLE4_TOTAL), num(total),
                 diff(THESIS_TABLE4_TOTAL, total), status_note(s1) or ""))
    if opt:
        note = "true impulsive optimum (primer bound |Mᵀν| ≤ 1, dual bound %s m/s): %s" % (
            num(opt.get("dual_bound_mps"), 5), impulse_summary(opt))
        rows.append(("optimum", "free times", "Δv [m/s]", num(THESIS_TABLE4_TOTAL), num(opt.get("delta_v_mps")),
                     diff(THESIS_TABLE4_TOTAL, opt.get("delta_v_mps")), note))
        # Compared only with an optimum that is one (a failed free-time solve is not).
        if s1 and s1.get("delta_v_mps") and opt.get("delta_v_mps") and opt.get("status") == "converged":
            rows.append(("Schema 1 vs optimum", "", "excess [%]", "—",
                         "%.3f" % (100 * (s1["delta_v_mps"] / opt["delta_v_mps"] - 1)), "—",
                         "the thesis's Schema 1 is near-optimal but not the optimum"))
    lines.append(table(rows, header=("row", "position", "quantity", "thesis", "roeopt", "difference", "note")))
    return "\n".join(lines)


def section_table5(data_dir):
    s1 = load(data_dir, "impulsive-b-schema1")
    opt = load(data_dir, "impulsive-b")
    lines = ["## Table 5: case B, planar rendezvous (thesis 5.2.1)", "",
             "Electric: Isp 762.6568 s, 350 kg, two revolutions. Impulsive propellant at Isp 300 s.", ""]
    rows = [("Schema 1", "impulsive", "Δv [m/s]", num(THESIS_SCHEMA1[0]), num(s1.get("delta_v_mps") if s1 else None),
             diff(THESIS_SCHEMA1[0], s1.get("delta_v_mps") if s1 else None), "thesis times, optimal vectors"),
            ("Schema 1", "impulsive", "propellant [kg]", num(THESIS_SCHEMA1[1]),
             num(s1.get("propellant_kg") if s1 else None),
             diff(THESIS_SCHEMA1[1], s1.get("propellant_kg") if s1 else None), "Isp 300 s"),
            ("impulsive optimum", "impulsive", "Δv [m/s]", num(THESIS_SCHEMA1[0]),
             num(opt.get("delta_v_mps") if opt else None),
             diff(THESIS_SCHEMA1[0], opt.get("delta_v_mps") if opt else None),
             "global minimum over impulse times: the lower bound of every impulsive scheme"),
            ("impulsive optimum", "impulsive", "propellant [kg]", num(THESIS_SCHEMA1[1]),
             num(opt.get("propellant_kg") if opt else None),
             diff(THESIS_SCHEMA1[1], opt.get("propellant_kg") if opt else None), "Isp 300 s")]
    rows += rate_rows(THESIS_TABLE5, data_dir, 0, "5")
    rows += literal_row(data_dir, "case-b-planar-literal-12.7mN", "\"12.7\"")
    lines.append(table(rows))
    return "\n".join(lines)


def section_table6(data_dir):
    opt = load(data_dir, "impulsive-c")
    lines = ["## Table 6: case C, 3-D impulsive schemes (thesis 5.2.2)", "",
             "The thesis's Schemas 2-4 are simplified schemes from the paper; roeopt's value is the "
             "true impulsive optimum of the same model (`roeopt impulsive`), the lower bound of any "
             "impulsive scheme. Its impulses: %s." % impulse_summary(opt), ""]
    rows = []
    for name, dv_t, prop_t in THESIS_TABLE6:
        dv = opt.get("delta_v_mps") if opt else None
        prop = opt.get("propellant_kg") if opt else None
        note = ("the optimum is %.2f%% below this scheme" % (100 * (1 - dv / dv_t))) if dv else "not run"
        rows.append((name, "impulsive", "Δv [m/s]", num(dv_t), num(dv), diff(dv_t, dv), note))
        rows.append((name, "impulsive", "propellant [kg]", num(prop_t), num(prop), diff(prop_t, prop), "Isp 300 s"))
    if opt:
        rows.append(("optimum", "impulsive", "dual bound [m/s]", "—", num(opt.get("dual_bound_mps"), 5), "—",
                     "equal to the Δv at the optimum (strong duality)"))
    lines.append(table(rows))
    return "\n".join(lines)


def section_table7(data_dir):
    opt = load(data_dir, "impulsive-c")
    lines = ["## Table 7: case C, 3-D rendezvous (thesis 5.2.2)", ""]
    rows = []
    for name, dv_t, prop_t in THESIS_TABLE6:
        dv = opt.get("delta_v_mps") if opt else None
        rows.append((name, "impulsive", "Δv [m/s]", num(dv_t), num(dv), diff(dv_t, dv),
                     "roeopt: the impulsive optimum (Table 6)"))
    rows += rate_rows(THESIS_TABLE7, data_dir, 0, "7")
    rows += literal_row(data_dir, "case-c-3d-literal-12.7mN", "\"12.7\"")
    lines.append(table(rows))
    return "\n".join(lines)


def section_511(data_dir):
    case = load(data_dir, "case-a-rephasing-750km")
    limit = load(data_dir, "case-a-limit")
    lines = ["## 5.1.1 reference: case A, rephasing at 750 km", "",
             "da = 100 m kept, D = 1000 m in two revolutions. The thesis does not state the thrust of "
             "5.1; 1.0e-4 m/s² (35 mN at 350 kg) is consistent with its final mass and its limit case.", ""]
    fm, _ = solve_cells(case, "final_mass_kg")
    dv, _ = solve_cells(case, "delta_v_mps")
    prop, _ = solve_cells(case, "propellant_kg")
    thrust = "%.1f mN" % (case["thrust_N"] * 1e3) if case and case.get("thrust_N") else "35.0 mN"
    rows = [("D = 1000 m", thrust, "final mass [kg]", "%.3f" % THESIS_511_FINAL_MASS, num(fm, 3),
             diff(THESIS_511_FINAL_MASS, fm, 3), status_note(case) or "the thesis quotes 3 decimals"),
            ("D = 1000 m", thrust, "Δv [m/s]", "—", num(dv), "—", ""),
            ("D = 1000 m", thrust, "propellant [kg]", "—", num(prop, 5), "—", "")]
    if limit:
        ldv, _ = solve_cells(limit, "delta_v_mps")
        lbt, _ = solve_cells(limit, "burn_time_s")
        frac = (lbt / limit["duration_s"]) if lbt and limit.get("duration_s") else None
        rows.append(("limit D = 9200 m", thrust, "Δv [m/s]", "—", num(ldv), "—",
                     status_note(limit) or "near the reach limit (thesis Figs. 33-35)"))
        rows.append(("limit D = 9200 m", thrust, "burn time [% of tf]", "almost all", num(frac * 100 if frac else None, 1),
                     "—", "thrust on almost all the time"))
        rows.append(("limit D = 9200 m", thrust, "minimum thrust [mN]", "—",
                     num((limit.get("min_thrust_N") or float("nan")) * 1e3, 2), "—", "reach limit at this target"))
    lines.append(table(rows))
    return "\n".join(lines)


def section_331(data_dir):
    """Thesis 3.3.1: eq. 91's optimum against the exact one (roeopt isp-trade), or None."""
    r = load(data_dir, "isp-trade-b")
    if r is None:
        return None
    o, cf = r["optimum"], r["closed_form"]

    def sig(v, digits=6):
        return "—" if v is None else "%.*g" % (digits, v)

    lines = ["## Thesis 3.3.1: optimal specific impulse, closed form against exact", "",
             "Case B's transfer (`configs/power-case-b.yaml`) at P = %g W, η_e = %g, α = %g kg/W "
             "(generator %s kg), m0 = %g kg: `roeopt isp-trade` (exact: fuel-optimal solves at this power, "
             "T = 2 η_e P / c) against eq. 91 at the exact optimum's ΔV and burn time Δt."
             % (r["power_W"], r["efficiency"], r["specific_mass_kg_per_W"], sig(o["generator_mass_kg"]),
                r["mass_kg"]), ""]
    rows = [
        ("optimum Isp [s]", sig(o["isp_s"], 6), sig(cf["isp_s"], 6)),
        ("c/ΔV", sig(o["isp_s"] * 9.80665 / o["delta_v_mps"], 6), sig(cf["c_over_dv"], 6)),
        ("thrust [mN]", sig(1e3 * o["thrust_N"], 5), "(power sized to c: eq. 88)"),
        ("propellant [g]", sig(1e3 * o["propellant_kg"], 5), "—"),
        ("payload m_u [kg]", sig(o["payload_kg"], 9), sig(cf["payload_kg"], 9)),
        ("ΔV [m/s], Δt [s]", "%s, %s" % (sig(o["delta_v_mps"], 6), sig(o["burn_time_s"], 6)), "the same (inputs)"),
        ("K = α ΔV² / (2 η_e Δt)", "—", sig(cf["k"], 4)),
        ("Δt_min (payload > 0) [s]", "—", sig(cf["min_duration_s"], 4)),
        ("feasibility edge Isp [s]", sig(r["feasibility_edge_isp_s"], 6), "—"),
    ]
    lines.append("| quantity | exact (isp-trade) | eq. 91 |")
    lines.append("|---|---|---|")
    for row in rows:
        lines.append("| %s | %s | %s |" % row)
    lines += ["", "Eq. 91 optimum − exact optimum: %s s in Isp, %s kg in payload. Eq. 91 fixes ΔV and Δt and "
              "sizes the power to each c (m_s = α m_p c² / (2 η_e Δt)), so it trades generator mass against "
              "propellant; at a fixed power the generator is fixed, the thrust falls as the Isp rises, the "
              "burns lengthen and ΔV grows towards the reach limit, so the exact optimum sits just below the "
              "feasibility edge. At the exact optimum's c the two agree (the payload there is eq. 91's)."
              % (sig(cf["isp_difference_s"], 6), sig(cf["payload_difference_kg"], 6))]
    return "\n".join(lines)


HEADER = """# Thesis chapter 5, regenerated by roeopt

Generated by `scripts/regenerate-thesis.sh` (through `scripts/make_tables.py`) from the shipped
configs in `configs/` and sweeps in `sweeps/`. Thesis values are those of the thesis's Tables
4-7 and 5.1.1 (see `configs/thesis-cases.md`). Difference = roeopt − thesis
(relative difference in brackets). Figures and their captions: `README.md` in this directory.

**Thrust labels.** The thesis labels its thrust levels "12.7", "25.4", "31.8" and "50.9 mN". The
labels are the thrust acceleration in units of μ/a² (7.8606 m/s² at a = 7121 km) times 10⁶, not
newtons: "12.7" = 1.0e-4 m/s² = 35.0 mN at 350 kg, "25.4" = 70.0 mN, "31.8" = 87.5 mN,
"50.9" = 140.0 mN. Taken literally, 12.7 mN cannot do the transfers (rows "literal 12.7 mN").

**The "50.9" case.** The thesis says its 3-D "50.9" solution did not converge exactly (final error
~16 m in δλ). roeopt's converged solution reaches the target and is cheaper.

**Schemas against the optimum.** The thesis's impulsive Schemas are fixed impulse schemes; the
true minimum-Δv impulsive transfer of the same model (roeopt impulsive) is a lower bound for all
of them.
"""


FIGURES = [
    ("case-a-roe.png", "Case A (rephasing, 750 km, da = 100 m, D = 1000 m, 35 mN): ROE histories against the "
     "chief's argument of latitude, thrust arcs shaded.", "thesis 5.1.1"),
    ("case-a-limit-roe.png", "Rephasing limit case (da = 100 m, D = 9200 m, near the reach limit): ROE histories; "
     "the thrust is on almost all the time.", "thesis Fig. 33"),
    ("case-a-limit-thrust.png", "Rephasing limit case: thrust on/off, α, β and the switching function S "
     "against the argument of latitude.", "thesis Fig. 34"),
    ("case-a-limit-lvlh.png", "Rephasing limit case: trajectory in LVLH (V-bar along-track, R-bar towards the "
     "Earth), thrust arcs in red.", "thesis Fig. 35"),
    ("case-a-limit-radial.png", "Rephasing limit case: radial and along-track separation; the radius "
     "difference reaches about 1 km.", "thesis Figs. 33-35"),
    ("case-b-12.7-roe.png", "Case B (planar rendezvous, \"12.7\" = 35 mN): ROE histories.", "thesis Fig. 30"),
    ("case-b-12.7-thrust.png", "Case B, \"12.7\": thrust on/off, α, β (zero, planar) and the switching "
     "function in its own panel, against the argument of latitude.", "thesis Fig. 31"),
    ("case-b-12.7-lvlh.png", "Case B, \"12.7\": LVLH trajectory (V-bar along-track, R-bar towards the Earth), "
     "thrust arcs in red.", "thesis Fig. 32"),
    ("case-c-12.7-roe.png", "Case C (3-D rendezvous, \"12.7\" = 35 mN): ROE histories, with the inclination "
     "vector.", "thesis Fig. 37"),
    ("case-c-12.7-thrust.png", "Case C, \"12.7\": thrust on/off, α, β and the switching function.",
     "thesis Fig. 38"),
    ("case-c-12.7-lvlh.png", "Case C, \"12.7\": LVLH trajectory, in-plane (V-bar, R-bar towards the Earth) "
     "and cross-track views, thrust arcs in red.", "thesis Fig. 39"),
    ("case-c-50.9-roe.png", "Case C, \"50.9\" = 140 mN: ROE histories (converged; the thesis's did not).",
     "thesis Fig. 42"),
    ("case-c-50.9-thrust.png", "Case C, \"50.9\": thrust on/off, α, β and the switching function.",
     "thesis Fig. 43"),
    ("case-c-50.9-edelbaum.png", "Case C, \"50.9\": optimal out-of-plane angle β against the Edelbaum sign "
     "rule β = ±90° sign(cos(ω + M)).", "thesis Fig. 44"),
    ("case-c-50.9-lvlh.png", "Case C, \"50.9\": LVLH trajectory, thrust arcs in red.", "thesis Fig. 45"),
    ("case-c-12.7-edelbaum.png", "Case C, \"12.7\": β against the Edelbaum sign rule.", "thesis Fig. 44 (lower thrust)"),
    ("rephasing-costmap.png", "Rephasing at 750 km, 35 mN: propellant over D = Δδλ and δa as filled contours; "
     "infeasible region hatched, bounded by the minimum-thrust contour; free-drift line "
     "D = −(3/2) n tf δa; failed points marked.", "thesis 5.1.2"),
    ("sso-j2-map.png", "The same map on a sun-synchronous chief (98.4°) planned with `model: j2` "
     "(sweeps/sso-j2-map.yaml): free-drift line from the J2 plant's own δλ-δa entry (−3/2 n − 7κP) tf δa; "
     "no failed points.", "—"),
    ("rephasing-cost-curves.png", "Rephasing at 750 km, 35 mN: propellant against D, one curve per δa, "
     "free-drift points and reach limits marked.", "thesis 5.1.2"),
    ("thrust-trade-2d.png", "Case B: Δv and propellant against thrust (log), electric against impulsive "
     "(optimum and Schema 1 as the high-thrust asymptote), minimum thrust as the left edge, the "
     "thesis's points marked.", "thesis Table 5"),
    ("optimal-isp.png", "Thesis Figure 19 redrawn from eq. 91 (payload m_u/m0 solid, generator m_s/m0 dashed, "
     "against c/ΔV for K = 0.01 to 0.4, optima marked); beside it case B at 300 W, η_e = 0.6, α = 0.01 kg/W: "
     "the payload of the fuel-optimal solves against Isp with its optimum, and eq. 91 at the K of that "
     "optimum's ΔV and burn time.", "thesis 3.3.1, Fig. 19"),
    ("power-isp-map.png", "Case B: payload m0 − m_p − αP over power and Isp (sweeps/power-isp-map.yaml), "
     "the infeasible region beyond the feasibility edge Isp = 2 η_e P / (g0 T_min), the best grid Isp per "
     "power and the isp-trade optimum at 300 W.", "thesis 3.3.1"),
    ("thrust-trade-3d.png", "Case C: Δv and propellant against thrust (log), electric against the impulsive "
     "optimum, minimum thrust as the left edge, the thesis's points marked.", "thesis Table 7"),
    ("eclipse-raan.png", "Case B on an i = 98° chief at 2027-03-20T12:00Z with no thrust in the Earth's "
     "conical shadow: Δv against the chief's RAAN at 35 and 70 mN, against the same transfer without the "
     "shadow (dashed), and the relative rise.", "extension (no thesis figure)"),
]


def write_readme(path):
    directory = os.path.dirname(os.path.abspath(path))
    lines = ["# results/thesis: thesis chapter 5 regenerated", "",
             "Regenerate with `scripts/regenerate-thesis.sh [BUILD_DIR]`. Tables: [tables.md](tables.md).", "",
             "## Figures", "",
             "| figure | what it shows | thesis |", "|---|---|---|"]
    missing = []
    for name, caption, thesis in FIGURES:
        if os.path.exists(os.path.join(directory, name)):
            lines.append("| [%s](%s) | %s | %s |" % (name, name, caption, thesis))
        else:
            missing.append(name)
    if missing:
        lines += ["", "Not produced in this run: " + ", ".join(missing) + "."]
    lines += ["", "Conventions: argument of latitude u − u₀ in degrees from the start of the manoeuvre; "
              "ROE are a_c × [δa, δλ, δe_x, δe_y, δi_x, δi_y] in metres; the LVLH frame is the thesis's "
              "(V-bar along-track, R-bar towards the Earth = −radial), cross-track along the orbit normal; "
              "thrust on/off arcs come from the exact switching times.", ""]
    with open(path, "w") as fh:
        fh.write("\n".join(lines))
    print("wrote %s" % path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("data_dir", help="directory with the JSON outputs")
    p.add_argument("-o", "--output", required=True, help="tables.md to write")
    p.add_argument("--readme", default=None, help="also write the figure captions to this README.md")
    args = p.parse_args(argv)
    if not os.path.isdir(args.data_dir):
        print("make_tables.py: error: %s is not a directory" % args.data_dir, file=sys.stderr)
        return 1
    parts = [HEADER, section_511(args.data_dir), section_table4(args.data_dir), section_table5(args.data_dir),
             section_table6(args.data_dir), section_table7(args.data_dir)]
    power = section_331(args.data_dir)
    if power:
        parts.append(power)
    text = "\n\n".join(parts) + "\n"
    with open(args.output, "w") as fh:
        fh.write(text)
    print("wrote %s" % args.output)
    if args.readme:
        write_readme(args.readme)
    return 0


if __name__ == "__main__":
    sys.exit(main())
