#!/usr/bin/env python3
"""Pictures of a chain_formation run: chains.png (final particles coloured by chain, field
upwards) and kinetic_energy.png (the kinetic-energy history), from the CSV files the example
writes into its output folder.

    python3 scripts/plot_chains.py OUT_DIR [--title TEXT]
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


from mrfluid_records import read_csv as read  # noqa: E402  (skips the plan's '#' lines)


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    out = Path(argv[1])
    title = argv[argv.index("--title") + 1] if "--title" in argv else out.name
    summary = read(out / "summary.csv")[0] if (out / "summary.csv").exists() else {}
    rows = read(out / "particles_final.csv")
    x = [float(r["x_m"]) * 1e6 for r in rows]
    y = [float(r["y_m"]) * 1e6 for r in rows]
    rad = [float(r["radius_m"]) * 1e6 for r in rows]
    lab = [int(r["chain"]) for r in rows]
    cmap = plt.get_cmap("tab20")
    fig, ax = plt.subplots(figsize=(9.5, 4.4))
    patches, colours = [], []
    for xi, yi, ri, li in zip(x, y, rad, lab):
        patches.append(Circle((xi, yi), ri))
        colours.append((0.75, 0.75, 0.75, 1.0) if li < 0 else cmap(li % 20))
    ax.add_collection(PatchCollection(patches, facecolors=colours, edgecolors="k", linewidths=0.2))
    ax.set_xlim(0, 237)
    ax.set_ylim(0, 100)
    ax.set_aspect("equal")
    ax.set_xlabel("x [µm]")
    ax.set_ylabel("y [µm]  (H0 upwards)")
    if summary:
        title += (f": t_s = {1e3 * float(summary['response_time_s']):.1f} ms, {summary['chains']} chains, "
                  f"mean length {float(summary['mean_length']):.1f}")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "chains.png", dpi=130)
    plt.close(fig)

    ke = read(out / "kinetic_energy.csv")
    t = [float(r["time_s"]) * 1e3 for r in ke]
    e = [float(r["kinetic_energy_J"]) for r in ke]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.semilogy(t, e, lw=0.8)
    if summary:
        ax.axvline(1e3 * float(summary["response_time_s"]), color="r", ls="--", lw=0.8, label="response time")
        ax.legend()
    ax.set_xlabel("t [ms]")
    ax.set_ylabel("kinetic energy [J]")
    ax.set_title(title.split(":")[0], fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "kinetic_energy.png", dpi=110)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
