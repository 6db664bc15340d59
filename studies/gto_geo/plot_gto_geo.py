"""Figure of `lotus gto-geo-front`: the Q-law and DAG fronts of gto-geo-qlaw (BENCHMARKS.md).

Usage: python3 studies/gto_geo/plot_gto_geo.py results/pareto/gto_geo
Reads front_qlaw.csv, front_dag.csv and summary.json of that folder, writes gto_geo_fronts.png.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_front(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return [float(r["tof_TU"]) for r in rows], [float(r["final_mass"]) for r in rows]


def main(folder):
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    styles = {"qlaw": ("Q-law", "tab:blue", "o", "BENCHMARKS settings"),
              "dag": ("DAG", "tab:red", "s", "unit weights, no coasting")}
    for law in summary["laws"]:
        name, colour, marker, ref_label = styles[law["law"]]
        t, m = read_front(os.path.join(folder, "front_" + law["law"] + ".csv"))
        ax.step(t, m, where="post", color=colour, lw=1.0)
        ax.plot(t, m, marker, color=colour, ms=3.5, label=f"{name} front ({len(t)} points)")
        ref = law["reference_settings"]
        if ref["converged"]:
            ax.plot(ref["tof_TU"], ref["final_mass"], marker, mfc="none", mec=colour, ms=9,
                    label=f"{name}, {ref_label}")
    p = summary["pyqlaw_reference"]
    ax.plot(p["tof_TU"], p["final_mass"], "k*", ms=11, label="pyqlaw (BENCHMARKS.md)")
    ax.set_xlabel("time of flight [TU]")
    ax.set_ylabel("final mass [m0]")
    ax.set_title("gto-geo-qlaw: final mass against time of flight "
                 f"(held control, {summary['scheme']['step_deg']:g} deg)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    out = os.path.join(folder, "gto_geo_fronts.png")
    fig.savefig(out, dpi=130)
    print(out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/pareto/gto_geo")
