#!/usr/bin/python3
"""A rheology sweep of the MR shear cell (Han, Feng & Owen 2010, Sec. 6.2, Figs. 10-11): shear rates
x fields with examples/mr_shear_cell, two cases at a time, resumable, then the tables, a Bingham fit
per field and the charts.

  scripts/shear_sweep.py run    [--rates 10 20 50 100 250 500 750 1000] [--fields 0.5 1 2]
                                [--scene examples/mr_shear_cell/mr_shear_cell.json] [--jobs 2]
                                [--out out/shear_sweep] [--keep DIR] [-- extra scene keys as --key value]
  scripts/shear_sweep.py report [--out out/shear_sweep] [--markdown docs/shear_sweep.md]
                                [--charts docs/images] [--fit-from 50]
  scripts/shear_sweep.py compare --out out/shear_sweep_tabulated [--against out/shear_sweep]
                                [--label tabulated-mutual] [--against-label mutual]
                                [--markdown docs/shear_sweep_models.md] [--charts docs/images]
  scripts/shear_sweep.py contacts --out out/shear_sweep_tabulated --against out/shear_sweep
                                [--gap 0.02] [--start particles.csv]

Fields are multiples of the seed's H0 = 1.33e4 A/m. `run` skips every case with a summary.csv
(finished cases are kept; an interrupted sweep resumes; with --keep DIR the small records of every
finished case are copied to DIR too and a case found there is done, so a long sweep can go on in
another session or on another machine from the repository) and prints a line per case with the time
left. `report` writes the results (CSV and Markdown), the Bingham fit sigma = tau_y + eta_p gamma_dot
per field by least squares over the rates >= --fit-from (yield stress, plastic viscosity, R^2), and
the charts shear_sweep_stress.png (stress and apparent viscosity against shear rate, seed Fig. 11)
and shear_sweep_mason.png (sigma / (mu_f beta^2 H0^2) against Mn for every case: the collapse that
linear magnetization predicts); the charts are named after the Markdown file. `compare` sets two
sweeps of the same cases side by side (stress per case, ratio, both Bingham fits, one chart).
"""
import argparse
import concurrent.futures as cf
import csv
import math
import os
import shutil
import subprocess
import sys
import time

from mrfluid_records import read_csv

H0_SEED = 1.33e4
KEPT_FILES = ("summary.csv", "stress.csv", "plan.txt", "scene.json")  # what --keep copies per case


def case_dir(out, rate, field):
    return os.path.join(out, f"rate{rate:g}_field{field:g}")


def run(args):
    binary = os.path.abspath(args.binary)
    if not os.path.exists(binary):
        sys.exit(f"shear_sweep: {binary} not found (cmake --build build --target mr_shear_cell)")
    todo = []
    for field in args.fields:
        for rate in args.rates:
            d = case_dir(args.out, rate, field)
            if os.path.exists(os.path.join(d, "summary.csv")):
                print(f"  {os.path.basename(d)}: done before, kept")
            elif args.keep and os.path.exists(os.path.join(case_dir(args.keep, rate, field), "summary.csv")):
                print(f"  {os.path.basename(d)}: done before, kept in {args.keep}")
            else:
                todo.append((rate, field, d))
    print(f"shear sweep: {len(todo)} cases to run, {args.jobs} at a time")
    # the cores shared out: each case runs on cores / jobs threads (a threaded build would otherwise
    # start one thread per core in every case); OMP_NUM_THREADS set by the caller wins
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", str(max(1, (os.cpu_count() or 1) // max(1, args.jobs))))

    def one(case):
        rate, field, d = case
        os.makedirs(d, exist_ok=True)
        cmd = [binary, "--scene", args.scene, "--shear_rate", f"{rate:g}", "--field", f"{field * H0_SEED:g}",
               "--out", d] + args.extra
        t0 = time.time()
        with open(os.path.join(d, "log.txt"), "w") as log:
            rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        if rc == 0 and args.keep:  # the small records, for a sweep that goes on elsewhere or later
            k = case_dir(args.keep, rate, field)
            os.makedirs(k, exist_ok=True)
            for name in KEPT_FILES:
                if os.path.exists(os.path.join(d, name)):
                    shutil.copy2(os.path.join(d, name), os.path.join(k, name))
        return case, rc, time.time() - t0

    start, done, failed = time.time(), 0, 0
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for (rate, field, d), rc, wall in (f.result() for f in cf.as_completed([pool.submit(one, c) for c in todo])):
            done += 1
            failed += rc != 0
            left = (len(todo) - done) * (time.time() - start) / done
            print(f"  [{done}/{len(todo)}] rate {rate:g} 1/s, field {field:g} H0: "
                  f"{'ok' if rc == 0 else f'FAILED rc={rc}'} in {wall:.0f} s; about {left / 60:.0f} min left",
                  flush=True)
    print(f"shear sweep: {time.time() - start:.0f} s wall")
    return 1 if failed else 0


def bingham_fit(rates, stresses):
    """Least-squares sigma = tau_y + eta_p gamma_dot: (tau_y, eta_p, R^2)."""
    n = len(rates)
    mx, my = sum(rates) / n, sum(stresses) / n
    sxx = sum((x - mx) ** 2 for x in rates)
    sxy = sum((x - mx) * (y - my) for x, y in zip(rates, stresses))
    eta_p = sxy / sxx
    tau_y = my - eta_p * mx
    ss_res = sum((y - tau_y - eta_p * x) ** 2 for x, y in zip(rates, stresses))
    ss_tot = sum((y - my) ** 2 for y in stresses)
    return tau_y, eta_p, 1 - ss_res / ss_tot if ss_tot > 0 else math.nan


def f(r, k):
    return float(r[k])


STEADY_TOLERANCE = 0.05  # the sweeps' steady_tolerance (mr_shear_cell's default)


def holds(r):
    """Steady, and the plateau still holds: no block since off it by more than twice the tolerance
    (observe/plateau.hpp, holds()). Records written before holds() existed say steady = 1 for a
    plateau that drifted later; the spread they record tells."""
    return r.get("steady") == "1" and f(r, "plateau_spread") <= 2 * STEADY_TOLERANCE


def stress(r):
    """A case's stress: the plateau when one holds, else the mean over the averaged range."""
    return f(r, "plateau_stress_Pa") if holds(r) else f(r, "mean_stress_Pa")


def late_mean(r, strain_from):
    """A case's plate stress averaged over its stress.csv rows from `strain_from` on (the rows are
    means over equal strain intervals, so their plain mean is the time average)."""
    rows = read_csv(os.path.join(r["case_dir"], "stress.csv"))
    late = [float(x["sigma_total_Pa"]) for x in rows if float(x["strain"]) > strain_from]
    if not late:
        sys.exit(f"shear_sweep: {r['case_dir']}: no stress sample beyond strain {strain_from:g}")
    return sum(late) / len(late)


def read_cases(out):
    """Every finished case's summary row under `out`, by field then shear rate."""
    rows = []
    for name in sorted(os.listdir(out)) if os.path.isdir(out) else []:
        p = os.path.join(out, name, "summary.csv")
        if os.path.exists(p):
            rows.append(dict(read_csv(p)[0], case_dir=os.path.join(out, name)))
    if not rows:
        sys.exit(f"shear_sweep: no summary.csv under {out}")
    rows.sort(key=lambda r: (f(r, "field_A_m"), f(r, "shear_rate_1_s")))
    return rows


def report(args):
    rows = read_cases(args.out)
    os.makedirs(os.path.dirname(os.path.abspath(args.markdown)), exist_ok=True)
    with open(os.path.splitext(args.markdown)[0] + ".csv", "w", newline="") as out:
        w = csv.writer(out)
        w.writerow(["field_A_m", "shear_rate_1_s", "mason_number", "stress_Pa", "steady", "steady_from_strain",
                    "apparent_viscosity_Pa_s", "stress_over_magnetic_stress", "steps", "wall_s"])
        for r in rows:
            s = stress(r)
            w.writerow([r["field_A_m"], r["shear_rate_1_s"], r["mason_number"], s, int(holds(r)),
                        r["steady_from_strain"], s / f(r, "shear_rate_1_s"),
                        s * f(r, "stress_over_magnetic_stress") / f(r, "mean_stress_Pa"), r["steps"], r["wall_s"]])
    fields = sorted({f(r, "field_A_m") for r in rows})
    fits = {}
    with open(args.markdown, "w") as md:
        md.write("# The shear sweep: every case\n\n<!-- written by scripts/shear_sweep.py report -->\n"
                 "Discussion in [rheology.md](rheology.md).\n\n")
        md.write("| H₀ [A/m] | γ̇ [1/s] | Mn | σ [Pa] | steady from strain | σ / ηγ̇ | σ / (μ_f β² H₀²) | steps | wall [s] |\n")
        md.write("|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            s = stress(r)
            ratio_m = f(r, "stress_over_magnetic_stress") * s / f(r, "mean_stress_Pa")
            steady = f"{f(r, 'steady_from_strain'):.2g}" if holds(r) else "not steady"
            md.write(f"| {f(r, 'field_A_m'):.4g} | {f(r, 'shear_rate_1_s'):g} | {f(r, 'mason_number'):.3g} | {s:.4g} "
                     f"| {steady} | {s / f(r, 'eta_gamma_dot_Pa'):.3g} | {ratio_m:.4g} | {f(r, 'steps'):.3g} "
                     f"| {f(r, 'wall_s'):.0f} |\n")
        md.write(f"\nBingham fit σ = τ_y + η_p γ̇ per field, least squares over γ̇ ≥ {args.fit_from:g} s⁻¹:\n\n")
        md.write("| H₀ [A/m] | τ_y [Pa] | η_p [Pa s] | R² | points |\n|---|---|---|---|---|\n")
        for H in fields:
            pts = [(f(r, "shear_rate_1_s"), stress(r)) for r in rows
                   if f(r, "field_A_m") == H and f(r, "shear_rate_1_s") >= args.fit_from]
            if len(pts) >= 2:
                fits[H] = bingham_fit([p[0] for p in pts], [p[1] for p in pts])
                md.write(f"| {H:.4g} | {fits[H][0]:.4g} | {fits[H][1]:.4g} | {fits[H][2]:.4f} | {len(pts)} |\n")
        md.write(f"\nTotal: {len(rows)} cases, {sum(f(r, 'wall_s') for r in rows):.0f} s of wall time summed over "
                 "the cases.\n")
    print(f"shear sweep: {len(rows)} cases; wrote {args.markdown}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("shear sweep: matplotlib not found (Debian python3-matplotlib); charts skipped")
        return 0
    os.makedirs(args.charts, exist_ok=True)
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for H in fields:
        rs = [r for r in rows if f(r, "field_A_m") == H]
        g = [f(r, "shear_rate_1_s") for r in rs]
        s = [stress(r) for r in rs]
        line, = a.plot(g, s, "o-", label=f"H₀ = {H:.3g} A/m")
        if H in fits:
            ty, ep, _ = fits[H]
            a.plot([0, max(g)], [ty, ty + ep * max(g)], ":", color=line.get_color())
        b.loglog(g, [x / y for x, y in zip(s, g)], "o-", color=line.get_color(), label=f"H₀ = {H:.3g} A/m")
    eta = float(rows[0]["eta_gamma_dot_Pa"]) / float(rows[0]["shear_rate_1_s"])
    b.axhline(eta, color="grey", ls=":", label="carrier η")
    a.set_xlabel("shear rate [1/s]")
    a.set_ylabel("plate shear stress [Pa]")
    a.set_title("stress (dotted: Bingham fit)", fontsize=9)
    a.legend(fontsize=8)
    b.set_xlabel("shear rate [1/s]")
    b.set_ylabel("apparent viscosity σ/γ̇ [Pa s]")
    b.legend(fontsize=8)
    fig.tight_layout()
    stem = os.path.splitext(os.path.basename(args.markdown))[0]  # shear_sweep -> shear_sweep_stress.png
    fig.savefig(os.path.join(args.charts, f"{stem}_stress.png"), dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 4))
    for H in fields:
        rs = [r for r in rows if f(r, "field_A_m") == H]
        ax.loglog([f(r, "mason_number") for r in rs],
                  [f(r, "stress_over_magnetic_stress") * stress(r) / f(r, "mean_stress_Pa") for r in rs], "o",
                  label=f"H₀ = {H:.3g} A/m")
    ax.set_xlabel("Mason number Mn = ηγ̇ / (2 μ_f β² H₀²)")
    ax.set_ylabel("σ / (μ_f β² H₀²)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.charts, f"{stem}_mason.png"), dpi=120)
    plt.close(fig)
    print(f"shear sweep: charts in {args.charts}")
    return 0


def compare(args):
    """Case by case, the stress of sweep --out against sweep --against (the same rates and fields,
    e.g. the tabulated exact near field against mutual dipoles), and both Bingham fits per field."""
    a, b = read_cases(args.out), read_cases(args.against)
    key = lambda r: (f(r, "field_A_m"), f(r, "shear_rate_1_s"))
    base = {key(r): r for r in b}
    pairs = [(r, base[key(r)]) for r in a if key(r) in base]
    if not pairs:
        sys.exit("shear_sweep compare: no case in both sweeps")
    with open(args.markdown, "w") as md:
        md.write(f"# {args.label} against {args.against_label}: the shear sweep case by case\n\n"
                 "<!-- written by scripts/shear_sweep.py compare -->\nDiscussion in [rheology.md](rheology.md).\n\n")
        late = args.late_from is not None
        if late:
            md.write(f"The last three columns: the mean over strain {args.late_from:g} to the end, the "
                     "stress history's tail (stress.csv), for both and their ratio.\n\n")
        md.write(f"| H₀ [A/m] | γ̇ [1/s] | Mn | σ, {args.against_label} [Pa] | σ, {args.label} [Pa] | ratio | "
                 f"steps, {args.label} | wall [s] |" + (" tail, against [Pa] | tail [Pa] | ratio |" if late else "")
                 + "\n|---|---|---|---|---|---|---|---|" + ("---|---|---|" if late else "") + "\n")
        for r, q in pairs:
            md.write(f"| {f(r, 'field_A_m'):.4g} | {f(r, 'shear_rate_1_s'):g} | {f(r, 'mason_number'):.3g} "
                     f"| {stress(q):.4g} | {stress(r):.4g} | {stress(r) / stress(q):.3f} | {f(r, 'steps'):.3g} "
                     f"| {f(r, 'wall_s'):.0f} |")
            if late:
                ta, tb = late_mean(q, args.late_from), late_mean(r, args.late_from)
                md.write(f" {ta:.4g} | {tb:.4g} | {tb / ta:.3f} |")
            md.write("\n")
        md.write(f"\nBingham fit σ = τ_y + η_p γ̇ per field over γ̇ ≥ {args.fit_from:g} s⁻¹ (the cases in both):\n\n"
                 f"| H₀ [A/m] | τ_y, {args.against_label} [Pa] | τ_y, {args.label} [Pa] | η_p, {args.against_label} "
                 f"[Pa s] | η_p, {args.label} [Pa s] | R², {args.against_label} / {args.label} |\n"
                 "|---|---|---|---|---|---|\n")
        for H in sorted({f(r, "field_A_m") for r, _ in pairs}):
            pts = [(f(r, "shear_rate_1_s"), stress(r), stress(q)) for r, q in pairs
                   if f(r, "field_A_m") == H and f(r, "shear_rate_1_s") >= args.fit_from]
            if len(pts) < 2:
                continue
            fa = bingham_fit([p[0] for p in pts], [p[1] for p in pts])
            fb = bingham_fit([p[0] for p in pts], [p[2] for p in pts])
            md.write(f"| {H:.4g} | {fb[0]:.4g} | {fa[0]:.4g} | {fb[1]:.4g} | {fa[1]:.4g} | {fb[2]:.3f} / {fa[2]:.3f} |\n")
        md.write(f"\nWall time: {sum(f(r, 'wall_s') for r, _ in pairs):.0f} s ({args.label}), "
                 f"{sum(f(q, 'wall_s') for _, q in pairs):.0f} s ({args.against_label}), summed over these cases.\n")
    print(f"shear sweep compare: {len(pairs)} cases; wrote {args.markdown}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("shear sweep: matplotlib not found (Debian python3-matplotlib); chart skipped")
        return 0
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    for H in sorted({f(r, "field_A_m") for r, _ in pairs}):
        ps = [(r, q) for r, q in pairs if f(r, "field_A_m") == H]
        g = [f(r, "shear_rate_1_s") for r, _ in ps]
        line, = ax.plot(g, [stress(r) for r, _ in ps], "o-", label=f"{args.label}, H₀ = {H:.3g} A/m")
        ax.plot(g, [stress(q) for _, q in ps], "s--", color=line.get_color(), mfc="none",
                label=f"{args.against_label}, H₀ = {H:.3g} A/m")
    ax.set_xlabel("shear rate [1/s]")
    ax.set_ylabel("plate shear stress [Pa]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(args.charts, os.path.splitext(os.path.basename(args.markdown))[0] + ".png")
    os.makedirs(args.charts, exist_ok=True)
    fig.savefig(png, dpi=120)
    print(f"shear sweep compare: wrote {png}")
    return 0


def touching_pairs(path, box_x, gap):
    """Pairs of spheres closer than gap R (surface to surface; periodic along x) in a particle file."""
    xs = [(f(r, "x_m"), f(r, "y_m"), f(r, "radius_m")) for r in read_csv(path)]
    count = 0
    for i, (xi, yi, ri) in enumerate(xs):
        for xj, yj, rj in xs[i + 1:]:
            dx = xi - xj
            dx -= box_x * round(dx / box_x)
            count += math.hypot(dx, yi - yj) - ri - rj < gap * min(ri, rj)
    return count


def contacts(args):
    """Touching pairs at the end of every case both sweeps ran (particles_final.csv of the runs)."""
    import json
    rows, box_x = [], None
    for name in sorted(os.listdir(args.out)):
        a, b = os.path.join(args.out, name), os.path.join(args.against, name)
        if not all(os.path.exists(os.path.join(d, "particles_final.csv")) for d in (a, b)):
            continue
        with open(os.path.join(a, "scene.json")) as fs:
            scene = json.load(fs)
        box_x = scene["box_x"]
        rows.append((f"{scene['field']:g}", f"{scene['shear_rate']:g}",
                     touching_pairs(os.path.join(b, "particles_final.csv"), scene["box_x"], args.gap),
                     touching_pairs(os.path.join(a, "particles_final.csv"), scene["box_x"], args.gap)))
    print(f"| H₀ [A/m] | γ̇ [1/s] | touching pairs, {args.against_label} | touching pairs, {args.label} |")
    print("|---|---|---|---|")
    for row in sorted(rows, key=lambda r: (float(r[0]), float(r[1]))):
        print("| " + " | ".join(str(v) for v in row) + " |")
    if args.start and box_x is not None:
        print(f"\nAt the start ({args.start}): {touching_pairs(args.start, box_x, args.gap)} touching pairs.")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("--binary", default="build/examples/mr_shear_cell")
    r.add_argument("--scene", default="examples/mr_shear_cell/mr_shear_cell.json")
    r.add_argument("--rates", type=float, nargs="+", default=[10, 20, 50, 100, 250, 500, 750, 1000])
    r.add_argument("--fields", type=float, nargs="+", default=[0.5, 1, 2], help="multiples of 1.33e4 A/m")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--out", default="out/shear_sweep")
    r.add_argument("--keep", help="also copy every finished case's records (" + ", ".join(KEPT_FILES) +
                   ") here, and count a case kept here as done: a sweep that spans sessions or machines "
                   "keeps its results in the repository (report --out KEEP)")
    r.add_argument("extra", nargs="*", help="after --: scene keys as --key value")
    p = sub.add_parser("report")
    p.add_argument("--out", default="out/shear_sweep")
    p.add_argument("--markdown", default="docs/shear_sweep.md")
    p.add_argument("--charts", default="docs/images")
    p.add_argument("--fit-from", type=float, default=50)
    c = sub.add_parser("compare")
    c.add_argument("--out", required=True, help="the sweep to compare")
    c.add_argument("--against", default="out/shear_sweep", help="the sweep it is compared with")
    c.add_argument("--label", default="tabulated-mutual")
    c.add_argument("--against-label", default="mutual")
    c.add_argument("--markdown", default="docs/shear_sweep_models.md")
    c.add_argument("--charts", default="docs/images")
    c.add_argument("--fit-from", type=float, default=50)
    c.add_argument("--late-from", type=float, help="also compare the mean stress from this strain to the end")
    t = sub.add_parser("contacts", help="touching pairs at the end of the cases two sweeps share")
    t.add_argument("--out", required=True, help="a sweep's output folder (its runs, not --keep records)")
    t.add_argument("--against", required=True)
    t.add_argument("--label", default="tabulated-mutual")
    t.add_argument("--against-label", default="mutual")
    t.add_argument("--gap", type=float, default=0.02, help="touching: surface gap below gap x R")
    t.add_argument("--start", help="the start's particle file, counted too")
    args = ap.parse_args()
    return {"run": run, "report": report, "compare": compare, "contacts": contacts}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
