#!/usr/bin/python3
"""Friction, like for like against LAMMPS `pair granular` (the Debian package lammps, one core).

The scene of bench/dem.cpp's dem_step/2D/packing_lammps/friction: a periodic 2D square packing of
spheres (R = 1 mm, rho = 7800 kg/m^3, E = 0.2 GPa, nu = 0.3) at spacing 2R (1 - 0.0025), pressed
0.5 % of R into its neighbours (2 contacts per particle), random velocities up to 1e-4 m/s;
Hertz normal contact with Mindlin tangential springs and Coulomb friction mu = 0.5, no dashpots;
velocity Verlet (LAMMPS nve/sphere + enforce2d); skin 0.2 R, neighbour check every step; the same
time step (mrfluid's recommended step, 0.1 of its critical step with the tangential spring); 2000
steps after 20 warm-up steps. LAMMPS: `pair_coeff * * hertz/material 2e8 0 0.3 tangential mindlin
NULL 0 0.5`. Each of N = 1024 and 10000 is timed `--repetitions` times, alternating the two
codes, and the medians of particle-steps per second are compared (the ratio is mrfluid / LAMMPS).

  bench/lammps_friction.py [--bench build/bench/mrfluid_bench_dem] [--repetitions 3]
"""
import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile

LAMMPS_INPUT = """units si
dimension 2
boundary p p p
atom_style sphere
comm_modify vel yes
variable a equal 2e-3*(1-0.0025)
lattice sq ${{a}}
region box block 0 {side} 0 {side} -0.5 0.5
create_box 1 box
create_atoms 1 box
set type 1 diameter 2e-3
variable m equal 7800*4.0/3.0*PI*1e-9
set type 1 mass ${{m}}
variable vx atom 1e-4*(2*random(0,1,12345)-1)
variable vy atom 1e-4*(2*random(0,1,54321)-1)
velocity all set v_vx v_vy 0
pair_style granular
pair_coeff * * hertz/material 2e8 0.0 0.3 tangential mindlin NULL 0.0 0.5
neighbor 2e-4 bin
neigh_modify delay 0 every 1 check yes
fix 1 all nve/sphere
fix 2 all enforce2d
timestep {dt}
thermo 0
run 20
run 2000
"""


def mrfluid_run(bench, n):
    out = subprocess.run([bench, f"--benchmark_filter=packing_lammps/friction/N:{n}/", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    b = json.loads(out)["benchmarks"][0]
    return b["particles_per_s"], b["dt_s"], b["contacts_per_particle"]


def lammps_run(side, dt, work):
    path = os.path.join(work, f"in.packing{side}")
    with open(path, "w") as f:
        f.write(LAMMPS_INPUT.format(side=side, dt=repr(dt)))
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")
    log = subprocess.run(["lmp", "-in", path, "-log", "none", "-screen", "none", "-echo", "none"], check=False,
                         capture_output=True, text=True, env=env, cwd=work)
    text = log.stdout + log.stderr
    # -screen none silences the run; rerun to the screen if the loop time is missing
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", text)
    if not loops:
        log = subprocess.run(["lmp", "-in", path, "-log", "none"], check=True, capture_output=True, text=True,
                             env=env, cwd=work)
        loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", log.stdout)
    seconds, steps, atoms = loops[-1]
    return int(atoms) * int(steps) / float(seconds)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/bench/mrfluid_bench_dem")
    ap.add_argument("--repetitions", type=int, default=3)
    a = ap.parse_args()
    if shutil.which("lmp") is None:
        sys.exit("lammps_friction: lmp not found (apt-get install lammps)")
    if not os.path.exists(a.bench):
        sys.exit(f"lammps_friction: {a.bench} not found (cmake --build build --target mrfluid_bench_dem)")
    print("| N | contacts / particle | mrfluid [M particle-steps/s] | LAMMPS granular [M/s] | ratio |")
    print("|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as work:
        for n, side in ((1024, 32), (10000, 100)):
            ours, theirs = [], []
            for _ in range(a.repetitions):
                rate, dt, contacts = mrfluid_run(a.bench, n)
                ours.append(rate)
                theirs.append(lammps_run(side, dt, work))
            m, l = statistics.median(ours), statistics.median(theirs)
            print(f"| {n} | {contacts:.2f} | {m / 1e6:.2f} | {l / 1e6:.2f} | {m / l:.2f} |")


if __name__ == "__main__":
    main()
