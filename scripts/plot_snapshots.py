#!/usr/bin/python3
"""A time sequence of a chain_formation run, like the seed's Figs. 4-7 (Han, Feng & Owen 2010):
particles coloured by their speed and, for resolved runs, the fluid speed as the background field.
Reads particles.pvd (and fluid.pvd when present) with the binary VTK files the example writes
(mrfluid's raw appended encoding) and writes snapshots.png into the output folder.

    python3 scripts/plot_snapshots.py OUT_DIR [--panels 6] [--output FILE] [--dpi 110]
"""
import re
import struct
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402
from mrfluid_records import plan_record  # noqa: E402

TYPES = {"Float64": "f8", "Float32": "f4", "Int32": "i4", "Int64": "i8", "UInt64": "u8", "UInt8": "u1"}


def read_vtk(path):
    """{name: array (n, components)} of a VTK XML file with raw appended data, and the XML header."""
    raw = Path(path).read_bytes()
    start = raw.index(b"<AppendedData")
    start = raw.index(b"_", start) + 1
    head = raw[:start].decode("utf-8", "replace")
    order = "<" if 'byte_order="LittleEndian"' in head else ">"
    arrays = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="([^"]+)" NumberOfComponents="(\d+)"'
                         r' format="appended" offset="(\d+)"', head):
        typ, name, comps, off = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        (n,) = struct.unpack(order + "Q", raw[start + off:start + off + 8])
        data = np.frombuffer(raw, dtype=np.dtype(order + TYPES[typ]), count=n // np.dtype(TYPES[typ]).itemsize,
                             offset=start + off + 8)
        arrays[name] = data.reshape(-1, comps)
    return arrays, head


def read_series(pvd):
    """[(time, file)] of a ParaView .pvd collection."""
    text = Path(pvd).read_text()
    return [(float(t), Path(pvd).parent / f) for t, f in
            re.findall(r'<DataSet timestep="([^"]+)"[^>]*file="([^"]+)"', text)]


def fluid_speed(fluid_file):
    """The fluid speed [m/s] of a .vti file as an (ny, nx) array."""
    g, head = read_vtk(fluid_file)
    ext = [int(v) for v in re.search(r'WholeExtent="([^"]+)"', head).group(1).split()]
    nx, ny = ext[1] - ext[0] + 1, ext[3] - ext[2] + 1
    return np.linalg.norm(g["velocity_m_per_s"][:, :2], axis=1).reshape(ny, nx)


def draw_snapshot(ax, particle_file, fluid_file, box, vmax=None, fluid_vmax=None):
    """Particles coloured by speed over the fluid speed (grey, 0 .. fluid_vmax) on ax; returns the
    collection."""
    a, _ = read_vtk(particle_file)
    if fluid_file is not None:
        speed = fluid_speed(fluid_file)
        top = fluid_vmax or max(float(np.percentile(speed, 99.5)), 1e-30)
        ax.imshow(1e6 * speed, origin="lower", extent=(0, 1e6 * box[0], 0, 1e6 * box[1]), cmap="Greys",
                  vmin=0, vmax=1e6 * top)
    sp = np.linalg.norm(a["velocity"], axis=1)
    vmax = vmax or max(float(np.percentile(sp, 99)), 1e-30)
    x = np.mod(a["Points"][:, 0], box[0]) * 1e6
    y = np.mod(a["Points"][:, 1], box[1]) * 1e6
    r = a["radius"][:, 0] * 1e6
    coll = PatchCollection([Circle((xi, yi), ri) for xi, yi, ri in zip(x, y, r)], cmap="viridis",
                           edgecolors="k", linewidths=0.15)
    coll.set_array(np.minimum(sp, vmax) * 1e6)
    coll.set_clim(0, vmax * 1e6)
    ax.add_collection(coll)
    ax.set_xlim(0, 1e6 * box[0])
    ax.set_ylim(0, 1e6 * box[1])
    ax.set_aspect("equal")
    ax.tick_params(labelsize=7)
    return coll


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    out = Path(argv[1])
    panels = int(argv[argv.index("--panels") + 1]) if "--panels" in argv else 6
    target = Path(argv[argv.index("--output") + 1]) if "--output" in argv else out / "snapshots.png"
    particles = read_series(out / "particles.pvd")
    fluid = dict(read_series(out / "fluid.pvd")) if (out / "fluid.pvd").exists() else {}
    if not particles:
        print(f"plot_snapshots: no particle series in {out}")
        return 1
    picks = sorted(set(np.linspace(0, len(particles) - 1, min(panels, len(particles))).round().astype(int)))
    snaps = [particles[i] for i in picks]
    cols = 2
    rows = (len(snaps) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(11, 2.3 * rows + 0.6), squeeze=False, layout="constrained")
    rec = plan_record(out)
    box = (rec.get("box_x_m", 237e-6), rec.get("box_y_m", 100e-6))
    speeds = [np.linalg.norm(read_vtk(f)[0]["velocity"], axis=1) for _, f in snaps]
    vmax = max(float(np.percentile(s, 99)) for s in speeds) or 1.0
    # one grey scale for every panel, so that a quiet late field looks quiet
    fluid_vmax = max([float(np.percentile(fluid_speed(fluid[t]), 99.5)) for t, _ in snaps if t in fluid] or [0]) or None
    for ax, (t, f) in zip(axes.flat, snaps):
        coll = draw_snapshot(ax, f, fluid.get(t), box, vmax, fluid_vmax)
        ax.set_title(f"t = {1e3 * t:.1f} ms", fontsize=9)
    for ax in list(axes.flat)[len(snaps):]:
        ax.axis("off")
    fig.colorbar(coll, ax=axes, shrink=0.6, label="particle speed [µm/s]")
    fig.suptitle(f"{out.name}: particles by speed" +
                 (f"; background: fluid speed (grey, white 0 to black {1e6 * fluid_vmax:.0f} µm/s)" if fluid_vmax else ""),
                 fontsize=10)
    fig.savefig(target, dpi=int(argv[argv.index("--dpi") + 1]) if "--dpi" in argv else 110)
    print(f"plot_snapshots: wrote {target}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
