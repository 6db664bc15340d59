#!/usr/bin/python3
"""The figure of a `lotus deorbit` run.

Usage: /usr/bin/python3 plot_deorbit.py OUT_DIR

Reads OUT_DIR/deorbit_trade.csv and OUT_DIR/deorbit_summary.json, written by `lotus deorbit`
(studies/deorbit/deorbit_command.hpp), and writes OUT_DIR/deorbit_trade.png: left, propellant
against time to re-entry (days, log scale) of every plan for the scenario's debris (re-entered
plans filled, plans still in orbit at the decay span hollow); right, the least propellant of the
plans that meet the summary's disposal rule against the debris mass, one line per debris area.
Needs python3 and matplotlib only.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOUR = {"single-burn": "tab:blue", "hohmann": "tab:orange", "dag": "tab:green", "qlaw": "tab:red"}


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_deorbit.py OUT_DIR")
    out = sys.argv[1]
    with open(os.path.join(out, "deorbit_trade.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(out, "deorbit_summary.json")) as f:
        summary = json.load(f)
    rule = int(summary["rule_years"])
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    nominal = summary.get("nominal_debris")
    for r in rows:
        if nominal and (float(r["debris_mass_kg"]) != nominal[0] or float(r["debris_area_m2"]) != nominal[1]):
            continue
        up = r["outcome"] != "re-entered"
        c = COLOUR.get(r["method"], "k")
        a1.scatter(float(r["reentry_d"]), float(r["propellant_kg"]), s=36, edgecolors=c,
                   facecolors="none" if up else c)
        a1.annotate(f'{r["method"]} {r["altitude_km"]} km', (float(r["reentry_d"]), float(r["propellant_kg"])),
                    textcoords="offset points", xytext=(4, 3), fontsize=7)
    a1.set_xscale("log")
    a1.set_xlabel("time to re-entry (d)")
    a1.set_ylabel("propellant (kg)")
    a1.set_title("the scenario's debris (hollow: still in orbit at the span)", fontsize=9)
    a1.grid(alpha=0.3)
    per = {}
    for p in summary["cheapest_per_debris"]:
        if isinstance(p["cheapest"], dict):
            per.setdefault(p["debris_area_m2"], []).append((p["debris_mass_kg"], p["cheapest"]["propellant_kg"]))
    for area, pts in sorted(per.items()):
        pts.sort()
        a2.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=f"debris area {area:g} m^2")
    a2.set_xlabel("debris mass (kg)")
    a2.set_ylabel("least propellant meeting the rule (kg)")
    a2.set_title(f"cheapest plan re-entering within {rule} years", fontsize=9)
    a2.grid(alpha=0.3)
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "deorbit_trade.png"), dpi=130)


if __name__ == "__main__":
    main()
