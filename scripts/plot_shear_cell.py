#!/usr/bin/python3
"""Pictures of an mr_shear_cell run: shear_cell.png with the chains at the start and at the end
(particles by speed over the fluid speed) and the plate's shear stress against strain (fluid,
contacts, total; the carrier's eta gamma_dot and the mean for reference), from the files the
example writes into its output folder.

    python3 scripts/plot_shear_cell.py OUT_DIR
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from mrfluid_records import plan_record, read_csv as read  # noqa: E402
from plot_snapshots import draw_snapshot, read_series  # noqa: E402


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    out = Path(argv[1])
    rec = plan_record(out)
    box = (rec["box_x_m"], rec["box_y_m"])
    rows = read(out / "stress.csv")
    summary = read(out / "summary.csv")[0]
    particles = read_series(out / "particles.pvd")
    fluid = dict(read_series(out / "fluid.pvd"))
    fig = plt.figure(figsize=(11, 6.5))
    grid = fig.add_gridspec(2, 2, height_ratios=[1, 1.1])
    import numpy as np
    from plot_snapshots import read_vtk
    vmax = max(float(np.percentile(np.linalg.norm(read_vtk(particles[-1][1])[0]["velocity"], axis=1), 99)), 1e-30)
    for k, (t, f) in enumerate([particles[0], particles[-1]]):
        ax = fig.add_subplot(grid[0, k])
        coll = draw_snapshot(ax, f, fluid.get(t), box, vmax)
        ax.set_title(f"strain {t * rec['shear_rate_1_s']:.2f} (t = {1e3 * t:.2f} ms)", fontsize=9)
        ax.set_xlabel("x [µm] (top plate moves to the right)", fontsize=8)
        ax.set_ylabel("y [µm] (H0 upwards)", fontsize=8)
        fig.colorbar(coll, ax=ax, shrink=0.8, label="speed [µm/s]")
    ax = fig.add_subplot(grid[1, :])
    strain = [float(r["strain"]) for r in rows]
    for key, label, style in [("sigma_total_Pa", "total", "k-"), ("sigma_fluid_Pa", "fluid", "b-"),
                              ("sigma_contacts_Pa", "contacts (frictionless plates: 0)", "r-")]:
        ax.plot(strain, [float(r[key]) for r in rows], style, lw=1, label=label)
    ax.axhline(float(summary["eta_gamma_dot_Pa"]), color="grey", ls=":", label="carrier alone, η γ̇")
    ax.axhline(float(summary["mean_stress_Pa"]), color="k", ls="--", lw=0.8, label="mean (averaged range)")
    ax.set_xlabel("strain γ̇ t")
    ax.set_ylabel("plate shear stress [Pa]")
    ax.set_title(f"γ̇ = {float(summary['shear_rate_1_s']):g} 1/s, H0 = {float(summary['field_A_m']):g} A/m, "
                 f"Mn = {float(summary['mason_number']):.3g}: mean {float(summary['mean_stress_Pa']):.3g} Pa",
                 fontsize=9)
    ax.legend(fontsize=8, ncol=5)
    fig.tight_layout()
    fig.savefig(out / "shear_cell.png", dpi=110)
    print(f"plot_shear_cell: wrote {out / 'shear_cell.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
