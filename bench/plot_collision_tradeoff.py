#!/usr/bin/env python3
"""Chart of bench/collision_tradeoff.cpp: energy drift against CPU time per outer step, for
collision sub-stepping (M sub-steps) and for plain velocity Verlet with the step refined k times.

usage: plot_collision_tradeoff.py RESULTS.json OUT.png   (needs matplotlib: /usr/bin/python3)
"""
import json
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    runs = json.load(open(path))["benchmarks"]
    series = {"sub": [], "refined": []}
    for r in runs:
        if r.get("aggregate_name", "median") != "median":
            continue
        m = re.search(r"M:(\d+)/k:(\d+)", r["name"])
        if not m:
            continue
        M, k = int(m.group(1)), int(m.group(2))
        point = (r["us_per_step"], r["energy_drift"], M if k == 1 else k)
        if k == 1:
            series["sub"].append(point)
        if M == 1:
            series["refined"].append(point)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for key, label, style in (("sub", "collision sub-stepping, M sub-steps", "o-"),
                              ("refined", "plain velocity Verlet, step / k", "s--")):
        pts = sorted(series[key], key=lambda p: p[2])
        ax.plot([p[0] for p in pts], [p[1] for p in pts], style, label=label)
        for x, y, n in pts:
            ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.axhline(1e-6, color="grey", lw=0.8, ls=":")
    ax.text(ax.get_xlim()[1], 1e-6, " 1e-6", va="center", fontsize=8, color="grey")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("CPU time per outer step of 0.1 dt_cr [µs] (400 spheres)")
    ax.set_ylabel("relative energy drift over 1e4 outer steps")
    ax.set_title("Elastic Hertz gas: accuracy against cost")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
