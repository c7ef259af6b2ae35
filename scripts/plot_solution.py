#!/usr/bin/python3
"""Plot one roeopt solution file (``roeopt solve CASE.yaml --out x.h5``).

Figures (choose with --figure):

  roe       ROE histories a*[da, dlambda, dex, dey(, dix, diy)] against the chief's
            argument of latitude in degrees, thrust arcs shaded, targets dotted
            (thesis Figs. 30, 37, 42; 33 for the rephasing limit case).
  thrust    thrust profile against the argument of latitude: on/off, alpha, beta, and the
            switching function S in its own panel (thesis Figs. 31, 38, 43; 34); with an
            eclipse, the shadow shaded (umbra darker) and the arcs clipped to sunlight.
  lvlh      trajectory in the thesis's LVLH frame (V-bar along-track, R-bar towards the
            Earth), thrust arcs in red; 3-D cases add the cross-track view
            (thesis Figs. 32, 39, 45; 35).
  edelbaum  optimal beta against the Edelbaum sign rule sign(cos(omega + M)) (Fig. 44).
  radial    radial and along-track separation against time (the rephasing limit case:
            radius difference reaching ~1 km).
  safety    passive safety: the relative orbit in the radial-normal plane, R(u) =
            -(dex cos u + dey sin u), N(u) = dix sin u - diy cos u over one revolution of
            the ROE at t = 0, at the worst instant of the transfer and at tf, each with its
            closest point to the chief marked (src/solve/passive_safety.hpp), and the
            closed-form minimum R-N distance along the transfer in its own panel.

Examples:
  scripts/plot_solution.py results/case-b.h5 --figure thrust -o case-b-thrust.png
  scripts/plot_solution.py x.h5 --figure lvlh -o x-lvlh.png --title "Case B, 12.7"
"""

import argparse
import math
import sys

import numpy as np

import roeopt_plot_common as common
from roeopt_plot_common import plt, BURN_COLOUR, COAST_COLOUR


def default_title(sol, what, title):
    base = title if title else sol.path
    return "%s: %s\n%s, Δv = %.4f m/s, propellant = %.2f g\n%s" % (
        base, what, sol.thrust_text(), sol.delta_v, sol.propellant * 1e3, sol.model_text())


def plot_roe(sol, args):
    k = 6 if sol.is_3d() else 4
    rows = 3 if k == 6 else 2
    fig, axes = plt.subplots(rows, 2, figsize=(10, 2.6 * rows + 0.9), sharex=True)
    axes = axes.reshape(-1)
    for j in range(k):
        ax = axes[j]
        common.shade_burns(ax, sol, label=(j == 0))
        ax.plot(sol.u_deg, sol.roe[:, j], color=COAST_COLOUR, lw=1.6, label="roeopt")
        ax.axhline(sol.xf[j], color="0.35", ls="--", lw=1.0, label="target $X_f$")
        ax.set_ylabel(common.ROE_LABELS[j] + " [m]")
        common.u_axis(ax, sol)
        if j >= k - 2:
            ax.set_xlabel("chief argument of latitude u − u₀ [deg]")
    axes[0].legend(loc="best", framealpha=0.9)
    fig.suptitle(default_title(sol, "relative orbital elements", args.title))
    fig.tight_layout()
    return fig


def plot_thrust(sol, args):
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.2), sharex=True,
                             gridspec_kw={"height_ratios": [0.8, 1.2, 1.2, 1.2]})
    u = sol.u_deg
    on = sol.on
    # On/off from the exact switch times (the samples only approximate the edges).
    ax = axes[0]
    cur = 1.0 if (sol.on.size and sol.on[0]) else 0.0
    xs, ys = [0.0], [cur]
    for e in sol.switch_u_deg():
        xs += [e, e]
        ys += [cur, 1.0 - cur]
        cur = 1.0 - cur
    xs.append(math.degrees(sol.n * sol.tf))
    ys.append(cur)
    if sol.shadow.size:
        # With an eclipse the thrust is on where S > 0 and thrust is available: the clipped
        # arcs of /summary/burns_s.
        xs, ys = [0.0], [0.0]
        for t0, t1 in sol.burns:
            e0, e1 = math.degrees(sol.n * t0), math.degrees(sol.n * t1)
            xs += [e0, e0, e1, e1]
            ys += [0.0, 1.0, 1.0, 0.0]
        xs.append(math.degrees(sol.n * sol.tf))
        ys.append(0.0)
    ax.fill_between(xs, ys, step=None, color=BURN_COLOUR, alpha=0.35, lw=0)
    ax.plot(xs, ys, color=BURN_COLOUR, lw=1.5)
    ax.set_ylim(-0.15, 1.25)
    ax.set_yticks([0, 1])
    ax.set_yticklabels(["off", "on"])
    ax.set_ylabel("thrust")

    def broken(values):
        """Degrees with NaN inserted where the angle wraps at +-180 deg (no false vertical jumps)."""
        d = np.degrees(values).astype(float)
        wrap = np.abs(np.diff(d)) > 180.0
        return np.insert(d, np.nonzero(wrap)[0] + 1, np.nan), np.insert(u, np.nonzero(wrap)[0] + 1, np.nan), \
            np.insert(on, np.nonzero(wrap)[0] + 1, True)

    for ax, values, name in ((axes[1], sol.alpha, r"$\alpha$ [deg]"), (axes[2], sol.beta, r"$\beta$ [deg]")):
        common.shade_burns(ax, sol, label=False)
        d, uu, oo = broken(values)
        d_on = d.copy()
        d_on[~oo] = np.nan
        ax.plot(uu, d, color="0.55", lw=0.9, ls=":", label="primer direction (coast)")
        ax.plot(uu, d_on, color=BURN_COLOUR, lw=1.8, label="thrust direction (burn)")
        ax.set_ylabel(name)
        ax.set_ylim(-195, 195)
        ax.set_yticks([-180, -90, 0, 90, 180])
    axes[1].legend(loc="upper right", framealpha=0.9, ncol=2)
    if not sol.is_3d():
        axes[2].text(0.01, 0.9, "planar case: β = 0", transform=axes[2].transAxes, va="top",
                     bbox=dict(fc="white", ec="0.7", alpha=0.9))
    ax = axes[3]
    common.shade_burns(ax, sol, label=True)
    scale = 1e3
    ax.plot(u, sol.S * scale, color=COAST_COLOUR, lw=1.5, label="S(t)")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_ylabel("switching function S\n[10⁻³ s/m]")
    ax.set_xlabel("chief argument of latitude u − u₀ [deg]")
    ax.legend(loc="best", framealpha=0.9)
    ax.text(0.01, 0.05, "S > 0: thrust on,  S < 0: coast", transform=ax.transAxes, fontsize=8.5,
            bbox=dict(fc="white", ec="0.7", alpha=0.9))
    for a in axes:
        common.u_axis(a, sol)
        # The Earth's shadow: penumbra light grey, umbra darker (no thrust there).
        for k, (t0, t1) in enumerate(sol.shadow):
            a.axvspan(math.degrees(sol.n * t0), math.degrees(sol.n * t1), color="0.88", lw=0, zorder=0,
                      label="shadow" if (a is axes[0] and k == 0) else None)
        for k, (t0, t1) in enumerate(sol.umbra):
            a.axvspan(math.degrees(sol.n * t0), math.degrees(sol.n * t1), color="0.7", lw=0, zorder=0,
                      label="umbra" if (a is axes[0] and k == 0) else None)
    if sol.shadow.size:
        axes[0].legend(loc="upper right", framealpha=0.9, ncol=2, fontsize=8)
    fig.suptitle(default_title(sol, "thrust profile", args.title))
    fig.tight_layout()
    return fig


def segments(sol, x, y):
    """Yield (x, y, burning) pieces split at the thrust switches."""
    for i0, i1, burn in runs(sol.on):
        lo = max(i0 - 1, 0)  # overlap one sample so the pieces join
        yield x[lo:i1 + 1], y[lo:i1 + 1], burn


def runs(flags):
    i = 0
    n = len(flags)
    while i < n:
        j = i
        while j + 1 < n and flags[j + 1] == flags[i]:
            j += 1
        yield i, j, bool(flags[i])
        i = j + 1


def draw_track(ax, sol, x, y):
    burn_label = coast_label = True
    for xs, ys, burn in segments(sol, x, y):
        if burn:
            ax.plot(xs, ys, color=BURN_COLOUR, lw=2.2, label="thrust arc" if burn_label else None, zorder=3)
            burn_label = False
        else:
            ax.plot(xs, ys, color=COAST_COLOUR, lw=1.2, label="coast" if coast_label else None, zorder=2)
            coast_label = False
    ax.plot(x[0], y[0], "o", color="k", ms=7, mfc="white", mew=1.6, label="start", zorder=4)
    ax.plot(x[-1], y[-1], "s", color="k", ms=7, label="end", zorder=4)
    span_x = max(np.ptp(x), 1.0)
    span_y = max(np.ptp(y), 1.0)
    if (x.min() - 0.25 * span_x <= 0 <= x.max() + 0.25 * span_x
            and y.min() - 0.25 * span_y <= 0 <= y.max() + 0.25 * span_y):
        ax.plot(0, 0, "+", color="k", ms=12, mew=2, label="chief (origin)", zorder=4)


def plot_lvlh(sol, args):
    vbar = sol.hill[:, 1]
    rbar = -sol.hill[:, 0]  # R-bar towards the Earth: the radial (away from the Earth) sign flipped
    hbar = sol.hill[:, 2]
    three_d = sol.is_3d()
    if three_d:
        fig, axes = plt.subplots(2, 1, figsize=(9, 8.6))
    else:
        fig, ax = plt.subplots(figsize=(9, 5.4))
        axes = [ax]
    ax = axes[0]
    draw_track(ax, sol, vbar, rbar)
    ax.set_xlabel("V-bar: along-track $r_T$ [m]")
    ax.set_ylabel("R-bar: towards the Earth $-r_R$ [m]")
    ax.legend(loc="best", framealpha=0.9)
    convention = ("LVLH centred on the chief: V-bar = along-track (velocity direction), "
                  "R-bar = towards the Earth (= −radial $r_R$),\n"
                  "as in the thesis's LVLH figures; the chief is at the origin")
    if three_d:
        ax = axes[1]
        draw_track(ax, sol, vbar, hbar)
        ax.set_xlabel("V-bar: along-track $r_T$ [m]")
        ax.set_ylabel("cross-track $r_N$ [m]\n(along the orbit normal)")
        convention += "; cross-track = along the chief's orbit normal"
    fig.suptitle(default_title(sol, "trajectory in LVLH", args.title))
    fig.text(0.5, 0.01, convention, ha="center", va="bottom", fontsize=8.5, color="0.2")
    fig.tight_layout(rect=(0, 0.055 if three_d else 0.075, 1, 1))
    return fig


def plot_radial(sol, args):
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.4), sharex=True)
    for ax, col, name in ((axes[0], 0, "radial $r_R$ (away from the Earth) [m]"),
                          (axes[1], 1, "along-track $r_T$ [m]")):
        common.shade_burns(ax, sol, label=(col == 0))
        ax.plot(sol.u_deg, sol.hill[:, col], color=COAST_COLOUR, lw=1.6, label="deputy − chief")
        ax.set_ylabel(name)
        common.u_axis(ax, sol)
    r = sol.hill[:, 0]
    k = int(np.argmax(np.abs(r)))
    axes[0].annotate("max |r_R| = %.0f m" % abs(r[k]), xy=(sol.u_deg[k], r[k]),
                     xytext=(0.55, 0.15), textcoords="axes fraction",
                     arrowprops=dict(arrowstyle="->", color="0.3"),
                     bbox=dict(fc="white", ec="0.7", alpha=0.95))
    axes[0].legend(loc="best", framealpha=0.9)
    axes[1].set_xlabel("chief argument of latitude u − u₀ [deg]")
    fig.suptitle(default_title(sol, "radial and along-track separation", args.title))
    fig.tight_layout()
    return fig


def plot_edelbaum(sol, args):
    if not sol.is_3d():
        common.die("--figure edelbaum needs a 3-D solution (cross-track elements); %s is planar" % sol.path)
    u = sol.u_deg
    theta = sol.u  # omega + M of the chief = its argument of latitude (model.md sec. 1)
    dix = float(sol.xf[4] - sol.x0[4])
    sign_target = 1.0 if dix >= 0 else -1.0
    rule = 90.0 * np.sign(np.cos(theta)) * sign_target
    beta = np.degrees(sol.beta)
    on = sol.on
    beta_on = beta.copy()
    beta_on[~on] = np.nan
    agree = np.sign(beta[on]) == np.sign(rule[on])
    share = 100.0 * np.count_nonzero(agree) / max(1, np.count_nonzero(on))
    fig, axes = plt.subplots(2, 1, figsize=(9, 6.6), sharex=True, gridspec_kw={"height_ratios": [2.2, 1]})
    ax = axes[0]
    common.shade_burns(ax, sol, label=True)
    ax.plot(u, rule, color="0.25", lw=1.4, ls="--",
            label=r"Edelbaum rule: $\beta = 90°\,\mathrm{sign}(\cos(\omega+M))\,\mathrm{sign}(\Delta\delta i_x)$")
    ax.plot(u, beta, color="0.6", lw=0.9, ls=":", label=r"optimal $\beta$ (primer, coast)")
    ax.plot(u, beta_on, color=BURN_COLOUR, lw=2.0, label=r"optimal $\beta$ (burn)")
    ax.set_ylabel(r"$\beta$ [deg]")
    ax.set_ylim(-128, 185)
    ax.set_yticks([-90, -45, 0, 45, 90])
    ax.legend(loc="upper right", framealpha=0.92, fontsize=8)
    ax.text(0.01, 0.04, "sign of β matches the rule on %.1f%% of the burn time samples" % share,
            transform=ax.transAxes, fontsize=8.5, bbox=dict(fc="white", ec="0.7", alpha=0.95))
    ax = axes[1]
    ax.plot(u, np.cos(theta), color=COAST_COLOUR, lw=1.4)
    ax.axhline(0, color="k", lw=0.7)
    ax.set_ylabel(r"$\cos(\omega+M)$")
    ax.set_xlabel("chief argument of latitude u − u₀ [deg]")
    for a in axes:
        common.u_axis(a, sol)
    fig.suptitle(default_title(sol, "out-of-plane angle against the Edelbaum sign rule", args.title))
    fig.tight_layout()
    return fig


def rn_ellipse(x, u):
    """R-N plane relative orbit of the ROE x (a_c * ROE, metres) at arguments of latitude u."""
    return -(x[2] * np.cos(u) + x[3] * np.sin(u)), x[4] * np.sin(u) - x[5] * np.cos(u)


def min_rn_closed_form(x):
    """The closed form of src/solve/passive_safety.cpp (D'Amico & Montenbruck 2006)."""
    de, di = np.array(x[2:4]), np.array(x[4:6])
    den = de @ de + di @ di + np.linalg.norm(de + di) * np.linalg.norm(de - di)
    return 0.0 if den <= 0 else math.sqrt(2.0) * abs(de @ di) / math.sqrt(den)


def plot_safety(sol, args):
    if not sol.is_3d():
        common.die("--figure safety needs a 3-D solution (a planar one has no normal separation); "
                   "%s is planar" % sol.path)
    with common.open_h5(sol.path) as f:
        t_worst = float(common.scalar(f, "summary/safety/path_min_time_s", float("nan")))
        d_worst = float(common.scalar(f, "summary/safety/path_min_rn_distance_m", float("nan")))
    if not math.isfinite(t_worst):
        t_worst = float(sol.t[int(np.argmin([min_rn_closed_form(x) for x in sol.roe]))])
    x_worst = np.array([np.interp(t_worst, sol.t, sol.roe[:, j]) for j in range(6)])
    u = np.linspace(0.0, 2.0 * math.pi, 2001)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.6), gridspec_kw={"width_ratios": [1.15, 1]})
    ax = axes[0]
    for x, colour, style, name in ((sol.roe[0], "0.55", ":", "t = 0"),
                                   (x_worst, BURN_COLOUR, "-", "worst, t = %.0f s" % t_worst),
                                   (sol.roe[-1], COAST_COLOUR, "-", "t = tf")):
        r, n = rn_ellipse(x, u)
        ax.plot(n, r, color=colour, ls=style, lw=1.6, label=name)
        k = int(np.argmin(np.hypot(r, n)))
        ax.plot([0, n[k]], [0, r[k]], color=colour, lw=0.9, ls="--")
        ax.plot(n[k], r[k], "o", color=colour, ms=6)
        ax.annotate("%.1f m" % min_rn_closed_form(x), xy=(n[k], r[k]), xytext=(6, 6),
                    textcoords="offset points", fontsize=8.5, color=colour)
    ax.plot(0, 0, "+", color="k", ms=12, mew=2, label="chief")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("normal $r_N$ [m]")
    ax.set_ylabel("radial $r_R$ (away from the Earth) [m]")
    ax.legend(loc="best", framealpha=0.9, fontsize=8.5)
    ax = axes[1]
    common.shade_burns(ax, sol, label=True)
    d = np.array([min_rn_closed_form(x) for x in sol.roe])
    ax.plot(sol.u_deg, d, color=COAST_COLOUR, lw=1.6, label="closed-form minimum R-N distance")
    if math.isfinite(d_worst):
        ax.plot(math.degrees(sol.n * t_worst), d_worst, "o", color=BURN_COLOUR, ms=7,
                label="worst along the transfer: %.2f m" % d_worst)
    ax.set_xlabel("chief argument of latitude u − u₀ [deg]")
    ax.set_ylabel("minimum R-N distance [m]")
    common.u_axis(ax, sol)
    ax.legend(loc="best", framealpha=0.9, fontsize=8.5)
    fig.suptitle(default_title(sol, "passive safety (R-N plane)", args.title))
    fig.tight_layout()
    return fig


FIGURES = {"roe": plot_roe, "thrust": plot_thrust, "lvlh": plot_lvlh, "edelbaum": plot_edelbaum,
           "radial": plot_radial, "safety": plot_safety}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("solution", help="solution HDF5 file from `roeopt solve CASE.yaml --out FILE`")
    p.add_argument("-o", "--output", required=True, help="output PNG")
    p.add_argument("--figure", choices=sorted(FIGURES), default="roe", help="which figure (default: roe)")
    p.add_argument("--title", default="", help="case name for the title (default: the file name)")
    args = p.parse_args(argv)
    common.style()
    sol = common.Solution(args.solution)
    fig = FIGURES[args.figure](sol, args)
    common.save(fig, args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
