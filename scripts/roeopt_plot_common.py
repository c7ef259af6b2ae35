#!/usr/bin/python3
"""Shared helpers of the roeopt plotting scripts (Debian numpy, h5py, matplotlib only).

Reads the two HDF5 layouts roeopt writes:

* a solution file (``roeopt solve CASE.yaml --out x.h5``): /trajectory/*, /switch_times_s,
  /summary/*, /problem/*, /config (resolved YAML text);
* a sweep table (``roeopt sweep FILE.yaml``): /points/<column> aligned 1-D datasets,
  /axes/<name> (Cartesian product, last axis fastest; attribute ``position``),
  /config/sweep_yaml and /config/base_yaml.
"""

import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import h5py  # noqa: E402

MU = 3.986004418e14  # m^3/s^2 (model.md sec. 1)
R_EARTH = 6378.137e3  # m
J2 = 1.08262668e-3  # src/core/constants.hpp
G0 = 9.80665  # m/s^2

ROE_LABELS = [r"$a\,\delta a$", r"$a\,\delta\lambda$", r"$a\,\delta e_x$",
              r"$a\,\delta e_y$", r"$a\,\delta i_x$", r"$a\,\delta i_y$"]
ROE_NAMES = ["da", "dlambda", "dex", "dey", "dix", "diy"]

# Colours that stay distinct in grey scale and for colour-blind readers.
BURN_COLOUR = "#d62728"  # red: thrust arcs (thesis convention)
COAST_COLOUR = "#1f3b73"  # dark blue
BURN_SHADE = "#f4c7c3"

QUANTITY_LABELS = {
    "delta_v_mps": ("Δv", "m/s", 1.0),
    "propellant_kg": ("propellant", "g", 1e3),
    "final_mass_kg": ("final mass", "kg", 1.0),
    "burn_time_s": ("burn time", "s", 1.0),
    "burn_arcs": ("burn arcs", "", 1.0),
    "min_thrust_N": ("minimum thrust", "mN", 1e3),
    "terminal_error_m": ("terminal error", "m", 1.0),
    "optimality_gap": ("optimality gap", "", 1.0),
    "iterations": ("Newton iterations", "", 1.0),
    "solve_time_s": ("solve time", "s", 1.0),
    "truth_terminal_error_m": ("truth miss (largest ROE component)", "m", 1.0),
    "truth_delta_v_change_mps": ("Δv change from the truth refinement", "mm/s", 1e3),
    "truth_refine_iterations": ("truth refinement rounds", "", 1.0),
}

# The thesis's thrust labels (configs/thesis-cases.md): shown beside a thrust only for
# its own configs (configs/case-*.yaml, rephasing-750km.yaml) at one of these levels.
THESIS_LABELS = (12.7, 25.4, 31.8, 50.9)

AXIS_LABELS = {
    "delta_a_m": r"$a\,\delta a$ (kept) [m]",
    "delta_dlambda_m": r"$\Delta\delta\lambda = D$ [m]",
    "deputy.thrust_N": "thrust [N]",
    "deputy.thrust_accel_mps2": "thrust acceleration [m/s²]",
    "deputy.mass_kg": "deputy mass [kg]",
    "deputy.isp_s": "Isp [s]",
    "maneuver.revolutions": "duration [revolutions]",
    "maneuver.duration_s": "duration [s]",
    "chief.altitude_km": "chief altitude [km]",
    "chief.semi_major_axis_km": "chief semi-major axis [km]",
}


def die(message, code=1):
    print("%s: error: %s" % (os.path.basename(sys.argv[0]), message), file=sys.stderr)
    sys.exit(code)


def style():
    """A clean default style with fonts large enough for a thesis page."""
    plt.rcParams.update({
        "figure.dpi": 110,
        "savefig.dpi": 130,
        "font.size": 10,
        "axes.titlesize": 11,
        "axes.labelsize": 10,
        "legend.fontsize": 8.5,
        "axes.grid": True,
        "grid.alpha": 0.3,
        "grid.linestyle": ":",
        "image.cmap": "viridis",
    })


def save(fig, path):
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    # Fixed metadata: the same input gives the same PNG bytes.
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    print("wrote %s" % path)


def as_text(value):
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray):
        if value.shape == ():
            return as_text(value[()])
        return as_text(value.flat[0])
    return str(value)


def scalar(f, path, default=float("nan")):
    if path not in f:
        return default
    v = f[path][()]
    if isinstance(v, np.ndarray):
        return v.reshape(-1)[0] if v.size else default
    return v


# --- a minimal reader for roeopt's resolved YAML (flat sections, scalars and flow lists) ---

def parse_config(text):
    """Return {"section.key": value} for the two-level YAML roeopt writes and reads.

    Values are floats, lists of floats or strings. Comments are dropped. This is not a
    general YAML parser: it reads roeopt configs, whose layout is fixed (model.md).
    """
    out = {}
    section = None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        key, sep, value = line.strip().partition(":")
        if not sep:
            continue
        value = value.strip()
        if indent == 0:
            section = key
            if value:
                out[key] = _value(value)
            continue
        if section is None:
            continue
        out[section + "." + key] = _value(value)
    return out


def _value(text):
    text = text.strip()
    if text.startswith("[") and text.endswith("]"):
        items = [t.strip() for t in text[1:-1].split(",") if t.strip()]
        return [_value(t) for t in items]
    try:
        return float(text)
    except ValueError:
        return text.strip("'\"")


def derived_problem(config, overrides=None):
    """Chief mean motion n [rad/s], duration tf [s], mass [kg] and thrust [N] of a config.

    overrides: {"section.key": value} applied first (sweep axes sliced at a value).
    """
    c = dict(config)
    if overrides:
        for k, v in overrides.items():
            for a, b in (("chief.semi_major_axis_km", "chief.altitude_km"),
                         ("deputy.thrust_N", "deputy.thrust_accel_mps2"),
                         ("maneuver.revolutions", "maneuver.duration_s")):
                if k == a:
                    c.pop(b, None)
                elif k == b:
                    c.pop(a, None)
            c[k] = v
    if "chief.semi_major_axis_km" in c:
        a = float(c["chief.semi_major_axis_km"]) * 1e3
    elif "chief.altitude_km" in c:
        a = R_EARTH + float(c["chief.altitude_km"]) * 1e3
    else:
        a = float("nan")
    n = math.sqrt(MU / a ** 3) if a == a else float("nan")
    if "maneuver.revolutions" in c:
        tf = float(c["maneuver.revolutions"]) * 2 * math.pi / n
    else:
        tf = float(c.get("maneuver.duration_s", float("nan")))
    mass = float(c.get("deputy.mass_kg", float("nan")))
    if "deputy.thrust_N" in c:
        thrust = float(c["deputy.thrust_N"])
    elif "deputy.thrust_accel_mps2" in c:
        thrust = float(c["deputy.thrust_accel_mps2"]) * mass
    else:
        thrust = float("nan")
    # The free drift's rate d(dlambda)/dt per unit da: the (dlambda, da) entry of the
    # planner's A (model.md sec. 10): -3/2 n, and for model: j2 also -7 kappa P with
    # kappa = 3/4 J2 (R_E/a)^2 n and P = 3 cos^2 i - 1.
    drift_rate = -1.5 * n
    if str(c.get("model", "keplerian")) == "j2":
        cos_i = math.cos(math.radians(float(c.get("chief.inclination_deg", 0.0))))
        kappa = 0.75 * J2 * (R_EARTH / a) ** 2 * n
        drift_rate -= 7 * kappa * (3 * cos_i ** 2 - 1)
    return {"a_m": a, "n": n, "tf": tf, "mass_kg": mass, "thrust_N": thrust, "drift_rate": drift_rate,
            "model": str(c.get("model", "keplerian"))}


def model_and_chief(config):
    """ "keplerian planner; chief a = 7121 km, e = 0.001, i = 80°" from a parsed config."""
    c = config
    if "chief.semi_major_axis_km" in c:
        a_km = float(c["chief.semi_major_axis_km"])
    elif "chief.altitude_km" in c:
        a_km = R_EARTH / 1e3 + float(c["chief.altitude_km"])
    else:
        return "%s planner" % c.get("model", "keplerian")
    return "%s planner; chief a = %.6g km, e = %.3g, i = %.4g°" % (
        c.get("model", "keplerian"), a_km, float(c.get("chief.eccentricity", 0.0)),
        float(c.get("chief.inclination_deg", 0.0)))


def is_thesis_config(source):
    name = os.path.basename(source or "")
    return (name.startswith("case-") or name == "rephasing-750km.yaml") and name.endswith(".yaml")


def thrust_label(thrust_N, mass_kg, a_m):
    """The thesis's thrust label: acceleration in units of mu/a^2, times 1e6."""
    return thrust_N / mass_kg / (MU / a_m ** 2) * 1e6


def open_h5(path):
    """An HDF5 file opened for reading, or a clear error naming it."""
    try:
        return h5py.File(path, "r")
    except (OSError, IOError) as e:
        die("cannot open %s: %s" % (path, e))


# --- solution files ---

class Solution:
    def __init__(self, path):
        self.path = path
        with open_h5(path) as f:
            if "trajectory/t_s" not in f:
                status = as_text(f["summary/status"][()]) if "summary/status" in f else "unknown"
                die("%s has no /trajectory (status %s): nothing to plot" % (path, status))
            g = f["trajectory"]
            self.t = g["t_s"][()]
            self.u = g["arg_latitude_rad"][()]
            self.roe = g["roe_m"][()]
            self.mass = g["mass_kg"][()]
            self.on = g["thrust_on"][()].astype(bool)
            self.alpha = g["alpha_rad"][()]
            self.beta = g["beta_rad"][()]
            self.S = g["switching_function"][()]
            self.hill = g["hill_m"][()]
            self.switch_times = f["switch_times_s"][()] if "switch_times_s" in f else np.array([])
            self.status = as_text(f["summary/status"][()])
            self.delta_v = float(scalar(f, "summary/delta_v_mps"))
            self.propellant = float(scalar(f, "summary/propellant_kg"))
            self.n = float(scalar(f, "problem/mean_motion_rad_s"))
            self.theta0 = float(scalar(f, "problem/theta0_rad", 0.0))
            self.a = float(scalar(f, "problem/semi_major_axis_m"))
            self.thrust = float(scalar(f, "problem/thrust_N"))
            self.mass0 = float(scalar(f, "problem/mass_kg"))
            self.tf = float(scalar(f, "problem/duration_s"))
            self.dim = int(scalar(f, "problem/dimension", 6))
            self.x0 = f["problem/roe_initial_m"][()] if "problem/roe_initial_m" in f else self.roe[0]
            self.xf = f["problem/roe_final_m"][()] if "problem/roe_final_m" in f else self.roe[-1]
            self.config_text = as_text(f["config"][()]) if "config" in f else ""
            # The Earth's shadow along the chief's orbit (README, "Eclipses"): passages and
            # umbrae [[t_in, t_out], ...] in s, empty without an eclipse; and the thrust arcs
            # clipped to where thrust is available (/summary/burns_s).
            def intervals(name):
                if name not in f:
                    return np.zeros((0, 2))
                return np.asarray(f[name][()], dtype=float).reshape(-1, 2)
            self.shadow = intervals("eclipse/intervals_s")
            self.umbra = intervals("eclipse/umbra_s")
            self.burns = intervals("summary/burns_s")
            self.config_source = as_text(f.attrs.get("config_source", ""))
        # The chief's argument of latitude from its start, in degrees (thesis figures: 0..720).
        self.u_deg = np.degrees(self.u - self.theta0)

    def burn_arcs(self):
        """[(i0, i1)] index ranges (inclusive) of consecutive thrust-on samples."""
        arcs = []
        on = self.on
        i = 0
        while i < on.size:
            if on[i]:
                j = i
                while j + 1 < on.size and on[j + 1]:
                    j += 1
                arcs.append((i, j))
                i = j + 1
            else:
                i += 1
        return arcs

    def switch_u_deg(self):
        return np.degrees(self.n * np.asarray(self.switch_times, dtype=float))

    def burn_intervals_deg(self):
        """Burn intervals in degrees of argument of latitude, from the exact switch times."""
        sw = list(self.switch_u_deg())
        end = math.degrees(self.n * self.tf) if self.tf == self.tf else self.u_deg[-1]
        on = bool(self.on[0]) if self.on.size else False
        edges = [0.0] + sw + [end]
        out = []
        for k in range(len(edges) - 1):
            if on:
                out.append((edges[k], edges[k + 1]))
            on = not on
        return out

    def thrust_text(self):
        """The thrust, with the thesis's label only for a thesis config at a thesis level."""
        label = round(thrust_label(self.thrust, self.mass0, self.a), 1)
        if is_thesis_config(self.config_source) and label in THESIS_LABELS:
            return "T = %.1f mN (thesis label \"%.1f\")" % (self.thrust * 1e3, label)
        return "T = %.1f mN" % (self.thrust * 1e3)

    def model_text(self):
        return model_and_chief(parse_config(self.config_text))

    def is_3d(self):
        return self.dim == 6 and (np.any(np.abs(self.roe[:, 4:]) > 1e-9))


def shade_burns(ax, sol, label=True):
    first = True
    for a, b in sol.burn_intervals_deg():
        ax.axvspan(a, b, color=BURN_SHADE, alpha=0.55, lw=0,
                   label="thrust on" if (first and label) else None, zorder=0)
        first = False


def u_axis(ax, sol):
    end = math.degrees(sol.n * sol.tf) if sol.tf == sol.tf else float(sol.u_deg[-1])
    ax.set_xlim(0, end)
    step = 90 if end <= 1080 else 180
    ax.set_xticks(np.arange(0, end + 1e-9, step))


# --- sweep tables ---

class Sweep:
    def __init__(self, path):
        self.path = path
        with open_h5(path) as f:
            if "points" not in f or "axes" not in f:
                die("%s is not a roeopt sweep table (no /points or /axes)" % path)
            axes = []
            for name in f["axes"]:
                ds = f["axes"][name]
                pos = int(ds.attrs.get("position", len(axes)))
                axes.append((pos, name, ds[()].astype(float), as_text(ds.attrs.get("units", ""))))
            axes.sort()
            self.axes = [(name, values, units) for _, name, values, units in axes]
            self.points = {}
            for name in f["points"]:
                ds = f["points"][name]
                if ds.ndim == 1 and ds.dtype.kind in "fiu":
                    self.points[name] = ds[()]
            self.messages = [as_text(m) for m in f["points/message"][()]] if "points/message" in f else []
            self.units = {name: as_text(f["points"][name].attrs.get("units", "")) for name in f["points"]}
            self.sweep_yaml = as_text(f["config/sweep_yaml"][()]) if "config/sweep_yaml" in f else ""
            self.base_yaml = as_text(f["config/base_yaml"][()]) if "config/base_yaml" in f else ""
        self.shape = tuple(len(v) for _, v, _ in self.axes)
        self.base = parse_config(self.base_yaml)
        npts = int(np.prod(self.shape)) if self.shape else 0
        if "point_id" in self.points and len(self.points["point_id"]) != npts:
            # A shard or partial table: place rows by point id (last axis fastest).
            ids = self.points["point_id"].astype(int)
            full = {}
            for k, v in self.points.items():
                arr = np.full(npts, np.nan) if v.dtype.kind == "f" else np.full(npts, -1, dtype=float)
                arr[ids] = v
                full[k] = arr
            if "status" in full:
                full["status"][np.setdiff1d(np.arange(npts), ids)] = -1
            self.points = full

    def axis_names(self):
        return [a[0] for a in self.axes]

    def axis(self, name):
        for a in self.axes:
            if a[0] == name:
                return a
        die("no axis '%s' in %s (axes: %s)" % (name, self.path, ", ".join(self.axis_names())))

    def grid(self, column):
        if column not in self.points:
            die("no column '%s' in %s (columns: %s)" % (column, self.path, ", ".join(sorted(self.points))))
        return np.asarray(self.points[column], dtype=float).reshape(self.shape)

    def select(self, keep, slices):
        """Index tuple that keeps the axes in `keep` and fixes the others.

        slices: {axis: value}; the nearest axis value is used. An axis neither kept nor
        sliced must have a single value, else it is an error (the caller asks for --slice).
        Returns (index tuple, {axis: chosen value}).
        """
        index = []
        chosen = {}
        for name, values, _ in self.axes:
            if name in keep:
                index.append(slice(None))
            elif name in slices:
                k = int(np.argmin(np.abs(values - slices[name])))
                if not math.isclose(values[k], slices[name], rel_tol=1e-6, abs_tol=1e-12):
                    print("note: --slice %s=%g uses the nearest axis value %g" % (name, slices[name], values[k]),
                          file=sys.stderr)
                index.append(k)
                chosen[name] = values[k]
            elif len(values) == 1:
                index.append(0)
                chosen[name] = values[0]
            else:
                die("axis '%s' has %d values: choose one with --slice %s=VALUE (values %g .. %g)"
                    % (name, len(values), name, values[0], values[-1]))
        for name in slices:
            if name not in self.axis_names():
                die("--slice: no axis '%s' (axes: %s)" % (name, ", ".join(self.axis_names())))
        return tuple(index), chosen

    def problem_at(self, chosen):
        """derived_problem of the base config with sliced axis values that are config keys."""
        overrides = {k: v for k, v in chosen.items() if "." in k}
        return derived_problem(self.base, overrides)


def parse_slices(items):
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep:
            die("--slice expects AXIS=VALUE, got '%s'" % item)
        try:
            out[name.strip()] = float(value)
        except ValueError:
            die("--slice %s: '%s' is not a number" % (name, value))
    return out


def axis_label(name, units=""):
    if name in AXIS_LABELS:
        return AXIS_LABELS[name]
    return "%s [%s]" % (name, units) if units and units != "1" else name


def quantity_label(name, units=""):
    if name in QUANTITY_LABELS:
        label, unit, scale = QUANTITY_LABELS[name]
        return ("%s [%s]" % (label, unit) if unit else label), scale
    return ("%s [%s]" % (name, units) if units and units != "1" else name), 1.0


def fmt_value(v):
    return ("%.6g" % v)
