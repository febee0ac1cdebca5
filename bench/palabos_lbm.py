#!/usr/bin/python3
"""The BGK fluid kernel, like for like against Palabos (the Debian package libplb-dev, 1.5~r1, one core).

The scene (bench/lbm.cpp's BM_library): BGK, double, a fully periodic N x N D2Q9 lattice, tau = 0.8,
no force, started at equilibrium with rho = 1, u_x = 0.05 sin(2 pi y / N), u_y = 0.05 sin(2 pi x / N);
N = 2048 (0.6 GB of populations, far beyond the last-level cache) and 512 (19-38 MB, about one
L3); with --d3q19 also D3Q19 on N^3 (the same waves, u_z = 0), N = 128 and 48 (the same two
regimes). Each case runs a few warm-up steps, then a fixed number of timed steps (each run >= 1 s
here); MLUPS = N^d steps / timed seconds. The footprints are printed: mrfluid Q doubles per node
(two lattices: twice that), Palabos one Cell per node and envelope node (88 bytes D2Q9, 168 D3Q19:
the populations, the dynamics pointer and a statistics flag).

mrfluid (bench/peers/fluid_periodic.cpp, one thread): lattice_fluid<D2Q9 or D3Q19, bgk, double,
two_lattice> and <..., aa_pattern> (--aa), the density check off (check_interval = 0) so that the
kernel alone is timed, as in BM_library. Palabos (bench/palabos/palabos_d2q9.cpp, palabos_d3q19.cpp;
one MPI rank without mpirun, Debian builds it with MPI): MultiBlockLattice2D/3D<double,
D2Q9Descriptor / D3Q19Descriptor> (one block), BGKdynamics(omega = 1 / tau),
periodicity().toggleAll(true), toggleInternalStatistics(false), lattice.collideAndStream() (its
fused in-place collide-and-swap sweep, the only fused step Palabos 1.5 has), the template code
compiled in the program with -O3 -DNDEBUG, the flags of mrfluid's portable Release build.

The two codes start from the same populations: mrfluid's initialisation sets the post-collision
populations to equilibrium, Palabos' initializeAtEquilibrium the pre-collision ones, so Palabos
first takes one collision-free step (BGK with omega = 0, exactly the identity: the equilibrium
streamed once, untimed), then both run the same steps. Without it the final fields differ by
3e-3 of the amplitude (N = 64, 10 steps). The final velocity fields of every node (17 digits, x
fastest) of the first repetition are compared: max |u_mrfluid - u_Palabos| / 0.05, which should be
round-off (the equilibria are the same second-order polynomial, evaluated in other orders, and
Palabos stores f - w). The codes alternate `--repetitions` times; medians of MLUPS are compared
(ratio = mrfluid / Palabos).

Reproduce (as root, or with sudo):
  apt-get install libplb-dev libopenmpi-dev
  cmake -S bench/palabos -B build-palabos -DCMAKE_BUILD_TYPE=Release && cmake --build build-palabos
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build --target mrfluid_peer_fluid_periodic
  bench/palabos_lbm.py --palabos build-palabos/palabos_d2q9 --peer build/bench/mrfluid_peer_fluid_periodic
                       [--repetitions 3] [--d3q19 [--palabos-3d build-palabos/palabos_d3q19]] [--scale 1]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile

AMPLITUDE = 0.05
# (lattice, N, warm-up steps, timed steps): each run >= 1 s on one core of the reference machine
CASES = {
    "D2Q9": [(2048, 5, 50), (512, 80, 800)],
    "D3Q19": [(128, 3, 30), (48, 50, 500)],
}
SCHEMES = ("two_lattice", "aa_pattern")
Q = {"D2Q9": 9, "D3Q19": 19}
PALABOS_CELL = {"D2Q9": 88, "D3Q19": 168}  # sizeof(plb::Cell<double, D>) in Debian's 1.5


def run(cmd):
    """Runs one program; returns its MLUPS."""
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        sys.exit(f"palabos_lbm: {' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    for line in done.stdout.splitlines():
        if line.startswith("MLUPS "):
            return float(line.split()[1])
    sys.exit(f"palabos_lbm: no MLUPS line from {' '.join(cmd)}: {done.stdout!r}")


def difference(path_a, path_b):
    """Largest |u_a - u_b| over every node and component (line by line), and the largest |u| of a."""
    worst = peak = 0.0
    lines = 0
    with open(path_a) as fa, open(path_b) as fb:
        for la, lb in zip(fa, fb):
            a, b = [float(v) for v in la.split()], [float(v) for v in lb.split()]
            if len(a) != len(b):
                sys.exit(f"palabos_lbm: {path_a} and {path_b} differ in shape at line {lines + 1}")
            worst = max(worst, max(abs(x - y) for x, y in zip(a, b)))
            peak = max(peak, max(abs(x) for x in a))
            lines += 1
        if fa.readline() or fb.readline():
            sys.exit(f"palabos_lbm: {path_a} and {path_b} have different node counts")
    return worst, peak, lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--palabos", default="build-palabos/palabos_d2q9", help="the Palabos D2Q9 program")
    ap.add_argument("--palabos-3d", default=None, help="the Palabos D3Q19 program (default: beside --palabos)")
    ap.add_argument("--peer", default="build/bench/mrfluid_peer_fluid_periodic")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--d3q19", action="store_true", help="the D3Q19 cases too")
    ap.add_argument("--scale", type=float, default=1.0, help="multiplies every case's steps (slower machines)")
    a = ap.parse_args()
    if a.repetitions < 1:
        sys.exit(f"palabos_lbm: --repetitions {a.repetitions}: must be >= 1")
    if a.scale <= 0:
        sys.exit(f"palabos_lbm: --scale {a.scale}: must be > 0")
    programs = {"D2Q9": a.palabos}
    if a.d3q19:
        programs["D3Q19"] = a.palabos_3d or os.path.join(os.path.dirname(a.palabos), "palabos_d3q19")
    for path, how in [(a.peer, "cmake --build build --target mrfluid_peer_fluid_periodic")] + [
            (p, "cmake -S bench/palabos -B build-palabos && cmake --build build-palabos") for p in programs.values()]:
        if not os.path.exists(path):
            sys.exit(f"palabos_lbm: {path} not found ({how}; Palabos: apt-get install libplb-dev libopenmpi-dev)")
    rows, notes = [], []
    with tempfile.TemporaryDirectory() as work:
        for lattice, palabos in programs.items():
            flags = ["--d3q19"] if lattice == "D3Q19" else []
            for n, warmup, steps in CASES[lattice]:
                warmup, steps = max(0, round(warmup * a.scale)), max(1, round(steps * a.scale))
                ours = {s: [] for s in SCHEMES}
                theirs = []
                finals = {k: os.path.join(work, f"{k}.txt") for k in ("palabos",) + SCHEMES}
                for rep in range(a.repetitions):
                    # only the first repetition's fields are compared; later ones write nothing
                    out = (lambda k: finals[k]) if rep == 0 else (lambda k: os.devnull)
                    theirs.append(run([palabos, str(n), str(warmup), str(steps), out("palabos")]))
                    for s in SCHEMES:
                        extra = ["--aa"] if s == "aa_pattern" else []
                        ours[s].append(run([a.peer, str(n), str(warmup), str(steps), out(s)] + flags + extra))
                p = statistics.median(theirs)
                d = 2 if lattice == "D2Q9" else 3
                for s in SCHEMES:
                    du, peak, nodes = difference(finals[s], finals["palabos"])
                    if nodes != n ** d:
                        sys.exit(f"palabos_lbm: {nodes} nodes in {s}'s field, expected N^d for N = {n}")
                    m = statistics.median(ours[s])
                    rows.append((lattice, n, s, m, p, m / p, du / AMPLITUDE))
                    ours_mb = Q[lattice] * 8 * n ** d * (2 if s == "two_lattice" else 1) / 1e6
                    notes.append(f"{lattice} N = {n}, {warmup} + {steps} steps, {s}: mrfluid runs "
                                 f"{min(ours[s]):.1f}-{max(ours[s]):.1f}, Palabos {min(theirs):.1f}-{max(theirs):.1f} "
                                 f"MLUPS; footprint mrfluid {ours_mb:.0f} MB, Palabos "
                                 f"{PALABOS_CELL[lattice] * (n + 2) ** d / 1e6:.0f} MB; final max |u| / 0.05 = "
                                 f"{peak / AMPLITUDE:.4f}")
    for line in notes:
        print(line)
    print("| lattice | N | mrfluid scheme | mrfluid [MLUPS] | Palabos [MLUPS] | ratio | max \\|Δu\\| / 0.05 |")
    print("|---|---:|---|---:|---:|---:|---:|")
    for lattice, n, s, m, p, ratio, du in rows:
        print(f"| {lattice} | {n} | {s} | {m:.1f} | {p:.1f} | {ratio:.2f} | {du:.2g} |")
    worst = max(r[-1] for r in rows)
    if worst > 1e-10:
        sys.exit(f"palabos_lbm: the final fields differ by {worst:.3g} of the amplitude, more than round-off")


if __name__ == "__main__":
    main()
