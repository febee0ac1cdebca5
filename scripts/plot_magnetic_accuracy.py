#!/usr/bin/env python3
"""Speed against accuracy of the magnetic models (docs/two_sphere.md).

One command, from the repository root, after configuring a Release build directory:

    python3 scripts/plot_magnetic_accuracy.py build-bench

It builds mrfluid_bench_tabulated in that directory, runs it once with --accuracy (two-body
force error against the exact two-sphere solver over the gap, many-body error on short chains
against the exact collinear solver) and once as a benchmark (cost per particle per step), and
writes

    docs/images/magnetic_accuracy.png   force error against gap, mu_r = 5, 100, 2000
    docs/images/magnetic_cost.png       error against cost per particle-step
    BUILD_DIR/magnetic_data/*.csv|json   the numbers behind both charts (not committed)

Options: --no-build (use the binary as it is), --out DIR (default docs/images).
"""
import argparse
import csv
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODELS = [
    ("fixed", "fixed dipole", "tab:red", "o"),
    ("mutual", "mutual dipole (Gauss-Seidel)", "tab:orange", "s"),
    ("tabulated", "tabulated (fixed moments)", "tab:blue", "^"),
    ("tabulated_mutual", "tabulated + mutual moments", "tab:green", "D"),
]
BENCH_NAME = {"fixed": "fixed", "mutual": "mutual_gs", "tabulated": "tabulated", "tabulated_mutual": "tabulated_mutual"}


def read_csv(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build_dir")
    ap.add_argument("--no-build", action="store_true")
    ap.add_argument("--out", default=os.path.join("docs", "images"))
    args = ap.parse_args()

    exe = os.path.join(args.build_dir, "bench", "mrfluid_bench_tabulated")
    if not args.no_build:
        subprocess.run(["cmake", "--build", args.build_dir, "--target", "mrfluid_bench_tabulated", "-j2"], check=True)
    if not os.path.exists(exe):
        sys.exit(f"{exe} not found (configure {args.build_dir} with -DCMAKE_BUILD_TYPE=Release first)")
    data = os.path.join(args.build_dir, "magnetic_data")
    os.makedirs(data, exist_ok=True)
    acc_csv = os.path.join(data, "pair_accuracy.csv")
    subprocess.run([exe, f"--accuracy={acc_csv}"], check=True)
    chain_csv = acc_csv + ".chains.csv"
    bench_json = os.path.join(data, "bench.json")
    subprocess.run([exe, "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true",
                    f"--benchmark_out={bench_json}", "--benchmark_out_format=json"], check=True)

    pair = read_csv(acc_csv)
    chains = read_csv(chain_csv)
    with open(bench_json) as f:
        bench = json.load(f)["benchmarks"]

    # ---- chart 1: two-body force error against gap -------------------------------------------
    mus = sorted({r["mu_r"] for r in pair})
    fig, axes = plt.subplots(1, len(mus), figsize=(4.6 * len(mus), 4.2), sharey=True)
    for ax, mu in zip(axes, mus):
        rows = [r for r in pair if r["mu_r"] == mu]
        gap = [r["gap_over_a"] for r in rows]
        for key, label, color, _ in MODELS:
            err = [max(r["err_" + key], 1e-12) for r in rows]
            ax.loglog(gap, err, color=color, label=label, lw=1.6,
                      ls="--" if key == "tabulated_mutual" else "-")
        ax.axvline(2.0, color="grey", lw=0.8, ls=":")
        ax.text(2.1, 2e-9, "table cutoff\nr_t = 4a", fontsize=7, color="grey")
        ax.set_title(f"mu_r = {mu:g}")
        ax.set_xlabel("gap (d - 2a) / a")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("max over field angle |F - F_exact| / max |F_exact|")
    axes[0].set_ylim(1e-9, 3)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Two-sphere force error of the magnetic models (exact: multipole solution)")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "magnetic_accuracy.png"), dpi=110)

    # ---- chart 2: error against cost ----------------------------------------------------------
    def cost_ns(model, dim, phi):
        for b in bench:
            if b.get("aggregate_name") != "median":
                continue
            if b["run_name"].startswith(f"magnetic/{dim}/{BENCH_NAME[model]}/") and f"phi_pct:{phi}" in b["run_name"]:
                return 1e9 / b["particles_per_s"]
        return float("nan")

    def pair_err(model, mu):
        rows = [r for r in pair if r["mu_r"] == mu and r["gap_over_a"] <= 2.0]
        return max(r["err_" + model] for r in rows)

    def chain_err(model, mu, gap, n=3):
        rows = [r for r in chains if r["mu_r"] == mu and r["gap_over_a"] == gap and r["spheres"] == n]
        return max(r["err_" + model] for r in rows)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), sharey=True)
    for ax, phi in zip(axes, (10, 30)):
        for key, label, color, marker in MODELS:
            c = cost_ns(key, "2D", phi)
            ax.scatter([c], [max(pair_err(key, 2000.0), 1e-8)], color=color, marker=marker, s=60,
                       label=f"{label}: isolated pair")
            ax.scatter([c], [chain_err(key, 2000.0, 0.1)], color=color, marker=marker, s=60,
                       facecolors="none", label=f"{label}: 3-chain, gap 0.1a")
            ax.scatter([c], [chain_err(key, 2000.0, 0.01)], color=color, marker="x", s=50,
                       label=f"{label}: 3-chain, gap 0.01a")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost [ns per particle per step], 2D, N = 2000, one core")
        ax.set_title(f"mu_r = 2000, area fraction {phi} %")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("largest force error (relative)")
    axes[1].legend(fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.suptitle("Speed against accuracy: filled = isolated pair (max over gap 1e-3a..2a and field angle), "
                 "open/x = 3-sphere chain", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "magnetic_cost.png"), dpi=110, bbox_inches="tight")

    # ---- the numbers quoted in docs/two_sphere.md -------------------------------------------
    print("cost [ns per particle-step], median of 3:")
    for dim in ("2D", "3D"):
        for phi in (10, 30):
            print(f"  {dim} {phi:2d} %: " + ", ".join(f"{k} {cost_ns(k, dim, phi):.1f}" for k, *_ in MODELS))
    print("isolated pair, largest error for gap <= 2a:")
    for mu in mus:
        print(f"  mu_r {mu:g}: " + ", ".join(f"{k} {pair_err(k, mu):.3g}" for k, *_ in MODELS)
              + f"; table interpolation {max(r['err_table_interp'] for r in pair if r['mu_r'] == mu):.2g}")
    print(f"wrote {os.path.join(args.out, 'magnetic_accuracy.png')} and {os.path.join(args.out, 'magnetic_cost.png')}")


if __name__ == "__main__":
    main()
