#!/usr/bin/python3
"""The figure of a `lotus pareto` run: propellant against time of flight of the transfer leg.

Usage: /usr/bin/python3 plot_pareto.py OUT_DIR

Reads OUT_DIR/summary.json (the laws, the bounds) and, for each law in it, OUT_DIR/front_<law>.csv
(the non-dominated legs) and OUT_DIR/eps_<law>.csv (the epsilon-constraint points), all written by
`lotus pareto` (studies/pareto/pareto_command.hpp), and writes OUT_DIR/pareto.png: both fronts
(propellant kg against time of flight in days) as steps, the epsilon-constraint optima as markers,
and horizontal lines for the impulsive optimum and Edelbaum's always-thrusting value, as propellant
from the leg's start mass at the thruster's Isp. When OUT_DIR/front_optimal_control.csv exists
(`lotus ocp`, direct collocation; columns tof_d, propellant_kg, dv_m_s, revolutions,
thrust_fraction, status, solve_s), its rows whose status says solved or optimal are drawn as a line
with markers, "optimal control (collocation)"; without the file the figure is the same less that
line. Needs python3 and matplotlib only.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"dag": ("tab:blue", "DAG"), "qlaw": ("tab:red", "Q-law")}


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def solved(status):
    """True for a collocation status that says the NLP was solved (solved / optimal / succeeded),
    False for anything else (not solved, infeasible, failed, iteration limit, empty)."""
    t = (status or "").strip().lower()
    if not t or any(w in t for w in ("not", "fail", "infeasib", "unsolved", "error", "limit", "exceeded")):
        return False
    return any(w in t for w in ("solved", "optimal", "succeeded", "success"))


def optimal_control_front(out):
    """(tof_d, propellant_kg) of the solved rows of OUT_DIR/front_optimal_control.csv, by tof; [] if none."""
    rows = [r for r in read_csv(os.path.join(out, "front_optimal_control.csv")) if solved(r.get("status"))]
    pts = sorted((number(r.get("tof_d")), number(r.get("propellant_kg"))) for r in rows)
    return [(t, m) for t, m in pts if math.isfinite(t) and math.isfinite(m)]


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    out = argv[1]
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    bounds = summary["bounds"]
    fig, ax = plt.subplots(figsize=(8.0, 5.5))
    tof_all = []
    for law in summary["laws"]:
        name = law["law"]
        color, label = STYLE.get(name, ("black", name))
        if name == "qlaw" and law.get("node"):
            label = "%s (%s node)" % (label, law["node"])
        front = read_csv(os.path.join(out, "front_%s.csv" % name))
        t = [number(r["tof_days"]) for r in front]
        m = [number(r["propellant_kg"]) for r in front]
        tof_all += t
        if t:
            ax.step(t, m, where="post", color=color, lw=1.0, alpha=0.6)
            ax.plot(t, m, "o", ms=3.5, color=color,
                    label="%s front: %d points, HV %.3f d kg" % (label, len(t), law["hypervolume_d_kg"]))
        eps = read_csv(os.path.join(out, "eps_%s.csv" % name))
        te = [number(r["tof_days"]) for r in eps]
        me = [number(r["propellant_kg"]) for r in eps]
        if te:
            ax.plot(te, me, "D", ms=7, mfc="none", mec=color, mew=1.5,
                    label="%s epsilon-constraint (COBYLA)" % label)
            for r in eps:
                ax.axvline(number(r["eps_days"]), color=color, lw=0.4, ls=":", alpha=0.5)
    oc = optimal_control_front(out)
    if oc:
        t = [p[0] for p in oc]
        m = [p[1] for p in oc]
        tof_all += t
        ax.plot(t, m, "-s", ms=4.5, lw=1.3, color="tab:green",
                label="optimal control (collocation): %d solved points" % len(t))
    hi = max(tof_all) if tof_all else 1.0
    lo = min(tof_all) if tof_all else 0.0
    for key, text, style in (("impulsive_optimum", "impulsive optimum", "--"), ("edelbaum", "Edelbaum", "-.")):
        kg = bounds[key + "_propellant_kg"]
        dv = bounds[key + "_dv_m_s"]
        ax.axhline(kg, color="0.3", ls=style, lw=1.2)
        ax.annotate("%s %.1f m/s = %.3f kg" % (text, dv, kg), (hi, kg), xytext=(0, 3), textcoords="offset points",
                    ha="right", va="bottom", fontsize=8, color="0.2")
    ax.set_xlim(lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
    delay = summary.get("start_delay_days", {})
    ax.set_xlabel("time of flight [days]" + (" (start delay + leg)" if delay.get("variable") or delay.get("value") else ""))
    ax.set_ylabel("propellant [kg]")
    thrust = summary.get("thrust_n", {})
    thrust_text = ("thrust %g..%g N" % tuple(thrust["range"]) if thrust.get("variable")
                   else "thrust %g N" % thrust.get("value", math.nan)) if thrust else ""
    ax.set_title("Transfer leg of %s: propellant against time of flight (%s forces)\n"
                 "NSGA-II population %d, %d generations, seed %d; x = %s; %s; from %.2f kg at Isp %.0f s"
                 % (os.path.basename(summary["scenario"]), summary["forces"], summary["population"],
                    summary["generations"], summary["seed"], ", ".join(summary.get("decision_variables", [])),
                    thrust_text, summary["start_mass_kg"], summary["isp_s"]),
                 fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    path = os.path.join(out, "pareto.png")
    fig.savefig(path, dpi=130)
    print("wrote", path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
