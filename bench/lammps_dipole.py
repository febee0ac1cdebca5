#!/usr/bin/python3
"""Fixed dipoles, full time step, like for like against LAMMPS (the Debian package lammps, one core).

The scene (issue 4's): N = 1000 spheres (R = 1.5 um, rho = 7000 kg/m^3) in a periodic cube at 20 %
volume fraction (L = 27.6 R), started from a jittered 10 x 10 x 10 cubic lattice (each coordinate
moved by up to 0.99 of half the gap, so no two spheres overlap) with random velocities up to
v0 = 0.01 m/s per component. Fixed point dipoles m = C_p H0 on every sphere (mu_f = mu_0, mu_p =
2000 mu_f, H0 = 1.33e4 A/m along z: m = 5.63e-13 A m^2), cut off sharply at r_c = 4 R; Hertz normal
contact without damping or friction (E = 1.2e7 Pa, iron's 200 GPa softened as the scene planner
softens it for fixed dipoles, nu = 0.29); velocity Verlet; mrfluid's recommended step (0.1 of its
critical step, 3.77e-8 s) for both; 20 warm-up steps, then `--steps` timed. The moments never turn:
mrfluid's fixed_dipole sets them to C_p H0 every step, LAMMPS integrates with `fix nve`, which moves
the atoms but not their moments (checked at the end of every run).

mrfluid runs the full step a user pays for, coupled_stepper without a fluid lattice
(bench/peers/dipole_packing.cpp: contacts, magnetism, integration, the contact list with skin 0.2 R
and the magnetic list with skin R/4, each rebuilt when a sphere has moved half its skin). LAMMPS:
`atom_style hybrid sphere dipole`, `pair_style hybrid/overlay lj/cut/dipole/cut 1e-3R 4R
gran/hertz/history Kn 0 0 0 0 0` with LJ off (epsilon 0, and a cutoff no pair reaches), `neighbor
R/4 bin`, `neigh_modify delay 0 every 1 check yes`, `fix nve`. The force laws are made the same:
lj/cut/dipole/cut's pair energy is qqrd2e (p_i.p_j / r^3 - 3 (p_i.r)(p_j.r) / r^5) with qqrd2e =
8.9876e9 in units si (this LAMMPS's src/update.cpp; the two-sphere check below confirms it), the
magnetic one has mu_f / (4 pi) in its place, so LAMMPS gets the moments p = m sqrt(mu_f / (4 pi
qqrd2e)); gran/hertz/history's normal force is Kn delta sqrt(delta R_eff), mrfluid's (4/3) E*
sqrt(R*) delta^(3/2), so Kn = (4/3) E* with E* = E / (2 (1 - nu^2)); no damping, Kt = 0, xmu = 0.

First a two-sphere check: one step from rest of a pair at 3 R (magnetic only) and of a pair pressed
0.02 R together (contact and magnetic), both along a tilted line; the velocities the two codes give
must agree to round-off (printed: |dv_mrfluid - dv_LAMMPS| / |dv|). Then both codes run the scene
from the same state file (written here), alternating, `--repetitions` times; medians of
particle-steps per second are compared (ratio = mrfluid / LAMMPS), and the final states: the largest
position difference / R (minimum image) and velocity difference / v_scale, the largest speed of
mrfluid's final state. The spheres collide, undamped, so the dynamics is chaotic and any difference
grows about tenfold every 350 steps: the agreement after the timed run is set beside mrfluid's against
itself from a start one ulp away (the yardstick of round-off growth), and an untimed run of
`--check-steps` shows the two codes' agreement before it has grown. Pairs per particle (each pair
once): magnetic pairs within r_c at the start and at the end of mrfluid's run, contacts averaged over
the timed steps. LAMMPS' own breakdown of its timed run is printed too.

Beside it, alternating with the two: mrfluid's mutual model (Gauss-Seidel) on the same scene and
step, and the cost of its full step against the fixed model's (LAMMPS has no mutual dipoles).

  bench/lammps_dipole.py [--peer build/bench/mrfluid_peer_dipole_packing] [--repetitions 3] [--steps 4000]
                         [--check-steps 1000]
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

R, RHO, PHI, SIDE, V0 = 1.5e-6, 7000.0, 0.2, 10, 0.01
E, NU = 1.2e7, 0.29
MU_F = 4e-7 * math.pi
QQRD2E = 8.9876e9  # LAMMPS units si (src/update.cpp of 29 Sep 2021, Debian's 20220106)
RC, SKIN, WARMUP = 4 * R, 0.25 * R, 20
LJ_CUT = 1e-3 * R  # LJ is off (epsilon 0); a cutoff no pair reaches skips its arithmetic too
MASS = RHO * 4.0 / 3.0 * math.pi * R * R * R  # as the peer computes it
KN = 4.0 / 3.0 * E / (2 * (1 - NU * NU))
SPACING = R * (4.0 / 3.0 * math.pi / PHI) ** (1.0 / 3.0)

LAMMPS_INPUT = """units si
boundary p p p
atom_style hybrid sphere dipole
comm_modify vel yes
read_data {data}
set type 1 mass {mass!r}
pair_style hybrid/overlay lj/cut/dipole/cut {lj_cut!r} {rc!r} gran/hertz/history {kn!r} 0.0 0.0 0.0 0.0 0
pair_coeff * * lj/cut/dipole/cut 0.0 {sigma!r}
pair_coeff * * gran/hertz/history
neighbor {skin!r} bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve
timestep {dt!r}
thermo 0
run {warmup}
run {steps}
write_dump all custom {final} id x y z vx vy vz mux muy muz modify sort id format float %.17g
"""


def write_csv(rows, path):
    with open(path, "w") as f:
        for p in rows:
            f.write(",".join(repr(v) for v in p) + "\n")


def write_data(rows, L, moment, path):
    """The LAMMPS data file of the state: hybrid sphere dipole, moments along z scaled to LAMMPS' units."""
    p = moment * math.sqrt(MU_F / (4 * math.pi) / QQRD2E)
    with open(path, "w") as f:
        f.write(f"dipole packing\n\n{len(rows)} atoms\n1 atom types\n\n" +
                "".join(f"0 {L!r} {a}lo {a}hi\n" for a in "xyz") +
                "\nAtoms # hybrid\n\n")
        for i, (x, y, z, *_) in enumerate(rows, 1):  # id type x y z diameter density q mux muy muz
            f.write(f"{i} 1 {x!r} {y!r} {z!r} {2 * R!r} {RHO!r} 0 0 0 {p!r}\n")
        f.write("\nVelocities\n\n")
        for i, (*_, vx, vy, vz) in enumerate(rows, 1):
            f.write(f"{i} {vx!r} {vy!r} {vz!r} 0 0 0\n")
    return p


def scene_state(seed=4):
    """The jittered lattice with random velocities: rows of x, y, z, vx, vy, vz, and the box length."""
    rng = random.Random(seed)
    jitter = 0.5 * (SPACING - 2 * R) * 0.99
    rows = []
    for k in range(SIDE ** 3):
        cell = (k % SIDE, k // SIDE % SIDE, k // SIDE ** 2)
        x = [SPACING * (c + 0.5) + rng.uniform(-jitter, jitter) for c in cell]
        rows.append(x + [V0 * rng.uniform(-1, 1) for _ in range(3)])
    return rows, SIDE * SPACING


def mrfluid_run(peer, csv, L, dt, warmup, steps, work, *flags):
    final = os.path.join(work, "final_mrfluid.csv")
    out = subprocess.run([peer, csv, repr(L), repr(dt), str(warmup), str(steps), final, *flags], check=True,
                         capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1")).stdout
    vals = {}
    for line in out.splitlines():
        if line.strip():
            key, *v = line.split()
            vals[key] = float(v[0]) if len(v) == 1 else [float(x) for x in v]
    rows = [list(map(float, line.split(","))) for line in open(final) if line.strip()]
    return vals, rows


def lammps_run(data, dt, warmup, steps, p, work):
    final = os.path.join(work, "final_lammps.txt")
    path = os.path.join(work, "in.dipole")
    with open(path, "w") as f:
        f.write(LAMMPS_INPUT.format(data=data, mass=MASS, lj_cut=LJ_CUT, rc=RC, kn=KN, sigma=2 * R, skin=SKIN, dt=dt,
                                    warmup=warmup, steps=steps, final=final))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    log = subprocess.run(["lmp", "-in", path, "-log", "none"], check=True, capture_output=True, text=True, env=env,
                         cwd=work).stdout
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", log)
    seconds, nsteps, atoms = loops[-1]
    builds = re.findall(r"Neighbor list builds = (\d+)", log)[-1]
    last = log[log.rfind("Loop time of"):]  # the timed run's breakdown: Pair, Neigh, Comm, Modify, ...
    shares = {name: float(share) for name, share in
              re.findall(r"^(\w+)\s+\|[^|\n]*\|[^|\n]*\|[^|\n]*\|[^|\n]*\|\s*([0-9.]+)\s*$", last, re.M)}
    rows = []
    with open(final) as f:
        lines = f.read().splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    for line in lines[start:]:
        _, x, y, z, vx, vy, vz, mx, my, mz = map(float, line.split())
        if (mx, my, mz) != (0.0, 0.0, p):
            sys.exit(f"lammps_dipole: LAMMPS turned a moment to ({mx}, {my}, {mz}) (expected (0, 0, {p!r}))")
        rows.append([x, y, z, vx, vy, vz])
    rate = int(atoms) * int(nsteps) / float(seconds) if float(seconds) > 0 else 0.0
    return rate, rows, int(builds), shares


def difference(a, b, L, v_scale):
    """Largest |dx| / R (minimum image) and |dv| / v_scale between two final states."""
    dx = dv = 0.0
    for p, q in zip(a, b):
        d = [(p[k] - q[k]) - L * round((p[k] - q[k]) / L) for k in range(3)]
        dx = max(dx, math.sqrt(sum(c * c for c in d)) / R)
        dv = max(dv, math.sqrt(sum((p[k] - q[k]) ** 2 for k in range(3, 6))) / v_scale)
    return dx, dv


def two_sphere_check(peer, work):
    """One step from rest of two spheres along a tilted line: the velocity change in both codes."""
    L, dt = 20 * R, 1e-8
    e = [math.sin(0.6), 0.3, math.cos(0.6)]
    n = math.sqrt(sum(c * c for c in e))
    worst = []
    for gap in (3 * R, 2 * R - 0.02 * R):  # magnetic only; contact and magnetic
        a = [0.4 * L] * 3
        b = [a[k] + gap * e[k] / n for k in range(3)]
        rows = [a + [0.0] * 3, b + [0.0] * 3]
        csv, data = os.path.join(work, "two.csv"), os.path.join(work, "two.data")
        write_csv(rows, csv)
        vals, mine = mrfluid_run(peer, csv, L, dt, 0, 1, work)
        p = write_data(rows, L, vals["moment"], data)
        _, theirs, _, _ = lammps_run(data, dt, 0, 1, p, work)
        dv = max(math.sqrt(sum((u[k] - w[k]) ** 2 for k in range(3, 6))) for u, w in zip(mine, theirs))
        worst.append(dv / max(math.sqrt(sum(u[k] ** 2 for k in range(3, 6))) for u in mine))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--peer", default="build/bench/mrfluid_peer_dipole_packing")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--check-steps", type=int, default=1000, help="steps of the untimed agreement run")
    a = ap.parse_args()
    if shutil.which("lmp") is None:
        sys.exit("lammps_dipole: lmp not found (apt-get install lammps)")
    if not os.path.exists(a.peer):
        sys.exit(f"lammps_dipole: {a.peer} not found (cmake --build build --target mrfluid_peer_dipole_packing)")
    with tempfile.TemporaryDirectory() as work:
        magnetic, contact = two_sphere_check(a.peer, work)
        print(f"two-sphere check, one step from rest, |dv_mrfluid - dv_LAMMPS| / |dv|: at 3 R {magnetic:.2g}, "
              f"pressed 0.02 R {contact:.2g}")
        if max(magnetic, contact) > 1e-10:
            sys.exit("lammps_dipole: the two codes' forces differ (moment scaling, force law or contact law)")
        rows, L = scene_state()
        csv, data = os.path.join(work, "state.csv"), os.path.join(work, "state.data")
        write_csv(rows, csv)
        ours, theirs, mutual, p = [], [], [], None
        for _ in range(a.repetitions):
            vals, mine = mrfluid_run(a.peer, csv, L, 0.0, WARMUP, a.steps, work)
            ours.append(vals["particle_steps_per_s"])
            if p is None:
                p = write_data(rows, L, vals["moment"], data)
            rate, peer_rows, builds, shares = lammps_run(data, vals["dt"], WARMUP, a.steps, p, work)
            theirs.append(rate)
            # mrfluid's mutual model on the same scene and step (no LAMMPS counterpart)
            mutual.append(mrfluid_run(a.peer, csv, L, vals["dt"], WARMUP, a.steps, work, "--mutual")[0])
        m, l = statistics.median(ours), statistics.median(theirs)
        mu = statistics.median(v["particle_steps_per_s"] for v in mutual)
        v_scale = max(math.sqrt(sum(c * c for c in r[3:])) for r in mine)
        dx, dv = difference(mine, peer_rows, L, v_scale)
        # The yardstick of round-off growth: mrfluid against itself from a start one ulp away.
        nudged = os.path.join(work, "nudged.csv")
        write_csv([[math.nextafter(c, math.inf) for c in r[:3]] + r[3:] for r in rows], nudged)
        _, own = mrfluid_run(a.peer, nudged, L, 0.0, WARMUP, a.steps, work)
        sx, sv = difference(mine, own, L, v_scale)
        # The agreement of a shorter run, before the differences have grown.
        short, short_mine = mrfluid_run(a.peer, csv, L, 0.0, WARMUP, a.check_steps, work)
        _, short_peer, _, _ = lammps_run(data, short["dt"], WARMUP, a.check_steps, p, work)
        cx, cv = difference(short_mine, short_peer, L, v_scale)
        print(f"runs [M/s]: mrfluid {min(ours) / 1e6:.2f}-{max(ours) / 1e6:.2f}, LAMMPS {min(theirs) / 1e6:.2f}-"
              f"{max(theirs) / 1e6:.2f}; dt {vals['dt']:.4g} s, {WARMUP} + {a.steps} steps; rebuilds in the timed "
              f"steps: mrfluid contacts {vals['contact_rebuilds']:.0f}, magnetism {vals['magnetic_rebuilds']:.0f}, "
              f"LAMMPS {builds}")
        print("LAMMPS time: " + ", ".join(f"{k} {v:.0f} %" for k, v in shares.items()))
        print(f"final states after {WARMUP} + {a.check_steps} steps (untimed run): max |dx| / R {cx:.2g}, "
              f"|dv| / v_scale {cv:.2g}; v_scale {v_scale:.3g} m/s")
        print("| N | magnetic pairs / particle, start, end | contacts / particle | mrfluid [M particle-steps/s] "
              "| LAMMPS [M/s] | ratio | final states: max \\|Δx\\| / R, \\|Δv\\| / v_scale "
              "| the same, mrfluid from a start 1 ulp away |")
        print("|---:|---:|---:|---:|---:|---:|---|---|")
        start, end = vals["magnetic_pairs_per_particle"]
        print(f"| {len(rows)} | {start:.2f}, {end:.2f} | {vals['contacts_per_particle']:.3f} "
              f"| {m / 1e6:.2f} | {l / 1e6:.2f} | {m / l:.2f} | {dx:.2g}, {dv:.2g} | {sx:.2g}, {sv:.2g} |")
        print(f"mutual dipoles (Gauss-Seidel, warm start, tolerance 1e-6), the same scene and step: "
              f"{mu / 1e6:.2f} M particle-steps/s (runs {min(v['particle_steps_per_s'] for v in mutual) / 1e6:.2f}-"
              f"{max(v['particle_steps_per_s'] for v in mutual) / 1e6:.2f}); the mutual full step costs "
              f"{m / mu:.2f} x the fixed one")


if __name__ == "__main__":
    main()
