#!/ usr / bin / python3
"""The figure of a `lotus chase` run: delta-v against time of every accepted plan, by approach.

Usage: /usr/bin/python3 plot_chase.py OUT_DIR

Reads OUT_DIR/chase_plans.csv (every solve; columns approach, hops_outside, hops_inside,
time_cap_h, status, accepted, message, dv_m_s, time_h, ...) and OUT_DIR/chase_front.csv (the
non-dominated accepted plans), written by `lotus chase` (studies/chase/chase_command.hpp), and
writes OUT_DIR/chase_front.png: the accepted plans as markers coloured by approach, the front as
a step line. Needs python3 and matplotlib only.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"vbar-behind": ("tab:blue", "o", "V-bar from behind"),
         "vbar-ahead": ("tab:orange", "s", "V-bar from ahead"),
         "rbar-below": ("tab:green", "^", "R-bar from below")}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: plot_chase.py OUT_DIR")
    out = sys.argv[1]
    plans = read(os.path.join(out, "chase_plans.csv"))
    front = read(os.path.join(out, "chase_front.csv"))
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for ap, (colour, marker, label) in STYLE.items():
        pts = [(float(r["time_h"]), float(r["dv_m_s"])) for r in plans if r["approach"] == ap and r["accepted"] == "1"]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], c=colour, marker=marker, s=22, alpha=0.6,
                       label=f"{label} (accepted plans)")
    if front:
        t = [float(r["time_h"]) for r in front]
        dv = [float(r["dv_m_s"]) for r in front]
        ax.step(t, dv, where="post", color="k", lw=1.2, label="front (propellant against time)")
        for r, x, y in zip(front, t, dv):
            ax.annotate(f'{r["hops_outside"]}+{r["hops_inside"]}', (x, y), textcoords="offset points",
                        xytext=(4, 4), fontsize=7)
    ax.set_xlabel("time from the first hold point to 1 m (h)")
    ax.set_ylabel("delta-v, sum |dv| (m/s)")
    ax.set_title("Chase hops: abort-safe (200 m sphere, 1 day) and in the 10 deg corridor", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "chase_front.png"), dpi=130)


if __name__ == "__main__":
    main()
