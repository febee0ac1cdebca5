#!/usr/bin/python3
"""Friction, like for like against LAMMPS `pair granular` (the Debian package lammps, one core).

The scene: a periodic 2D square packing of spheres (R = 1 mm, rho = 7800 kg/m^3, E = 0.2 GPa,
nu = 0.3) at spacing 2R (1 - 0.0025), pressed 0.5 % of R into its neighbours (2 contacts per
particle), random velocities up to 1e-4 m/s; Hertz normal contact with Mindlin tangential springs
and Coulomb friction mu = 0.5, no dashpots; velocity Verlet (LAMMPS nve/sphere + enforce2d); skin
0.2 R, neighbour check every step; mrfluid's recommended step (0.1 of its critical step with the
tangential spring) for both; 20 warm-up steps, then `--steps` timed. LAMMPS: `pair_coeff * *
hertz/material 2e8 0 0.3 tangential mindlin NULL 0 0.5`.

Both codes start from the same state file (written here) and their final states are compared:
the largest position difference / R and velocity and contact-point spin differences / the start's
largest speed. Each of N = 1024 and 10000 is timed `--repetitions` times, the codes alternating,
and the medians of particle-steps per second are compared (ratio = mrfluid / LAMMPS).

  bench/lammps_friction.py [--peer build/bench/mrfluid_peer_friction_packing] [--repetitions 3] [--steps 2000]
"""
import argparse
import math
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

R, RHO, SPACING, V0 = 1e-3, 7800.0, 2e-3 * (1 - 0.0025), 1e-4
MASS = RHO * 4.0 / 3.0 * math.pi * R ** 3

LAMMPS_INPUT = """units si
dimension 2
boundary p p p
atom_style sphere
comm_modify vel yes
read_data {data}
set type 1 mass {mass!r}
pair_style granular
pair_coeff * * hertz/material 2e8 0.0 0.3 tangential mindlin NULL 0.0 0.5
neighbor 2e-4 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all enforce2d
timestep {dt!r}
thermo 0
run {warmup}
run {steps}
write_dump all custom {final} id x y vx vy omegaz modify sort id format float %.17g
"""


def write_state(side, work):
    rng = random.Random(side)
    pts = []
    for k in range(side * side):
        x, y = (k % side + 0.5) * SPACING, (k // side + 0.5) * SPACING
        pts.append((x, y, V0 * rng.uniform(-1, 1), V0 * rng.uniform(-1, 1)))
    L = side * SPACING
    csv = os.path.join(work, f"state{side}.csv")
    with open(csv, "w") as f:
        for p in pts:
            f.write(",".join(repr(v) for v in p) + "\n")
    data = os.path.join(work, f"state{side}.data")
    with open(data, "w") as f:
        f.write(f"friction packing\n\n{len(pts)} atoms\n1 atom types\n\n0 {L!r} xlo xhi\n0 {L!r} ylo yhi\n"
                "-1e-3 1e-3 zlo zhi\n\nAtoms # sphere\n\n")
        for i, (x, y, _, _) in enumerate(pts, 1):
            f.write(f"{i} 1 {2 * R!r} {RHO!r} {x!r} {y!r} 0\n")
        f.write("\nVelocities\n\n")
        for i, (_, _, vx, vy) in enumerate(pts, 1):
            f.write(f"{i} {vx!r} {vy!r} 0 0 0 0\n")
    return csv, data, L


def mrfluid_run(peer, csv, L, steps, work):
    final = os.path.join(work, "final_mrfluid.csv")
    out = subprocess.run([peer, csv, repr(L), "0", "20", str(steps), final], check=True, capture_output=True,
                         text=True).stdout
    vals = dict(line.split() for line in out.splitlines() if line.strip())
    rows = [list(map(float, line.split(","))) for line in open(final) if line.strip()]
    return float(vals["particle_steps_per_s"]), float(vals["dt"]), float(vals["contacts_per_particle"]), rows


def lammps_run(data, dt, steps, work):
    final = os.path.join(work, "final_lammps.txt")
    path = os.path.join(work, "in.friction")
    with open(path, "w") as f:
        f.write(LAMMPS_INPUT.format(data=data, mass=MASS, dt=dt, warmup=20, steps=steps, final=final))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    log = subprocess.run(["lmp", "-in", path, "-log", "none"], check=True, capture_output=True, text=True, env=env,
                         cwd=work)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", log.stdout)
    seconds, nsteps, atoms = loops[-1]
    rows = []
    with open(final) as f:
        lines = f.read().splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    for line in lines[start:]:
        _, x, y, vx, vy, w = line.split()
        rows.append([float(x), float(y), float(vx), float(vy), float(w)])
    return int(atoms) * int(nsteps) / float(seconds), rows


def difference(a, b, L):
    """Largest |dx| / R (minimum image), |dv| / V0 and |d omega| R / V0 between two final states."""
    dx = dv = dw = 0.0
    for p, q in zip(a, b):
        ddx = [(p[k] - q[k]) - L * round((p[k] - q[k]) / L) for k in (0, 1)]
        dx = max(dx, math.hypot(*ddx) / R)
        dv = max(dv, math.hypot(p[2] - q[2], p[3] - q[3]) / V0)
        dw = max(dw, abs(p[4] - q[4]) * R / V0)
    return dx, dv, dw


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--peer", default="build/bench/mrfluid_peer_friction_packing")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--steps", type=int, default=2000)
    a = ap.parse_args()
    if shutil.which("lmp") is None:
        sys.exit("lammps_friction: lmp not found (apt-get install lammps)")
    if not os.path.exists(a.peer):
        sys.exit(f"lammps_friction: {a.peer} not found (cmake --build build --target mrfluid_peer_friction_packing)")
    print("| N | contacts / particle | mrfluid [M particle-steps/s] | LAMMPS granular [M/s] | ratio "
          "| final states: max |Δx| / R, |Δv| / v₀, |Δω| R / v₀ |")
    print("|---:|---:|---:|---:|---:|---|")
    with tempfile.TemporaryDirectory() as work:
        for side in (32, 100):
            csv, data, L = write_state(side, work)
            ours, theirs = [], []
            for _ in range(a.repetitions):
                rate, dt, contacts, mine = mrfluid_run(a.peer, csv, L, a.steps, work)
                ours.append(rate)
                rate_l, peer_rows = lammps_run(data, dt, a.steps, work)
                theirs.append(rate_l)
            m, l = statistics.median(ours), statistics.median(theirs)
            dx, dv, dw = difference(mine, peer_rows, L)
            print(f"| {side * side} | {contacts:.2f} | {m / 1e6:.2f} | {l / 1e6:.2f} | {m / l:.2f} "
                  f"| {dx:.2g}, {dv:.2g}, {dw:.2g} |")


if __name__ == "__main__":
    main()
