#!/usr/bin/python3
"""The seed's chain-formation study (Han, Feng & Owen 2010, Sec. 6.1) over area fractions, random
starts and hydrodynamics (free draining or the resolved PSM fluid), with examples/chain_formation.

  scripts/chain_study.py run    [--fractions 5 10 20 30] [--seeds 1 2 3] [--hydrodynamics free resolved]
                                [--cases resolved:10:1 ...] [--jobs 2] [--out out/chain_study]
                                [--max-time 1.0] [--cutoff 4]
                                [-- extra chain_formation options]
  scripts/chain_study.py report [--out out/chain_study] [--markdown FILE] [--charts DIR]

`run` runs every case that has no summary.csv yet (so an interrupted study resumes where it
stopped; finished cases are kept), `--jobs` at a time, and prints one line per finished case with
an estimate of the time left. `report` reads every case's summary.csv and kinetic_energy.csv, keeps the groups and
cutoff runs of the earlier report (its CSV files) that have no run folder here (so a study run
over several sessions or machines adds up), and writes: a Markdown table (mean and sample standard deviation over the starts, per fraction and
hydrodynamics, beside the seed's response times), the same as CSV, and the charts
chain_study_kinetic_energy.png (the seed's Fig. 8: 10 % and 30 %, physical time) and
chain_study_response.png (response time against area fraction, with the scatter), the cutoff
convergence (contact milestones per r_c, also as <markdown>_cutoff.csv) and per fraction with runs
at several r_c the chart chain_study_cutoff_<f>pct.png.
"""
import argparse
import concurrent.futures as cf
import csv
import math
import os
import statistics
import subprocess
import sys
import time

from mrfluid_records import read_csv

SEED_RESPONSE_MS = {5: 103.0, 10: 73.0, 20: 36.0, 30: 27.0}  # seed Sec. 6.1


def case_name(hydro, fraction, seed, cutoff, tag=""):
    name = f"{hydro}_{fraction}pct_seed{seed}"
    name = name if cutoff == 4 else f"{name}_rc{cutoff:g}"
    return f"{name}_{tag}" if tag else name


def run(args):
    binary = os.path.abspath(args.binary)
    if not os.path.exists(binary):
        sys.exit(f"chain_study: {binary} not found (build it: cmake --build build --target chain_formation)")
    cases = [(h, f, s) for h in args.hydrodynamics for f in args.fractions for s in args.seeds]
    if args.cases:  # an explicit order, e.g. resolved:10:1 resolved:30:1 free:5:2
        cases = []
        for c in args.cases:
            h, f, s = c.split(":")
            if h not in ("free", "resolved"):
                sys.exit(f"chain_study: --cases {c}: hydrodynamics must be free or resolved")
            cases.append((h, int(f), int(s)))
    todo = []
    for h, f, s in cases:
        d = os.path.join(args.out, case_name(h, f, s, args.cutoff, args.tag))
        if os.path.exists(os.path.join(d, "summary.csv")):
            print(f"  {os.path.basename(d)}: done before, kept")
        else:
            todo.append((h, f, s, d))
    print(f"chain study: {len(todo)} of {len(cases)} cases to run, {args.jobs} at a time")

    def one(case):
        h, f, s, d = case
        os.makedirs(d, exist_ok=True)
        cmd = [binary, "--fraction", str(f), "--seed", str(s), "--hydrodynamics", h, "--out", d,
               "--max-time", str(args.max_time), "--cutoff", str(args.cutoff)] + args.extra
        t0 = time.time()
        with open(os.path.join(d, "log.txt"), "w") as log:
            rc = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT)
        return case, rc, time.time() - t0

    start = time.time()
    done = 0
    failed = 0
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for (h, f, s, d), rc, wall in (fut.result() for fut in
                                       cf.as_completed([pool.submit(one, c) for c in todo])):
            done += 1
            failed += rc != 0
            left = len(todo) - done
            per_case = (time.time() - start) / done
            print(f"  [{done}/{len(todo)}] {os.path.basename(d)}: {'ok' if rc == 0 else f'FAILED rc={rc}'} "
                  f"in {wall:.0f} s; about {left * per_case / 60:.0f} min left", flush=True)
    return 1 if failed else 0


def mean_sd(values):
    if not values:
        return math.nan, math.nan
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else math.nan)


def fmt(m, sd, scale=1.0, digits=1):
    if math.isnan(m):
        return "—"
    s = f"{m * scale:.{digits}f}"
    return s if math.isnan(sd) else f"{s} ± {sd * scale:.{digits}f}"


def response_text(r):
    """mean ± sd of the steady runs, and how long the others ran without becoming steady."""
    text = fmt(r["response_ms"], r["response_sd_ms"])
    unsteady = r["starts"] - r["steady"]
    if unsteady:
        text = (text + "; " if r["steady"] else "") + f"{unsteady} not steady by {r['unsteady_until_ms']:.0f}"
    return text


CONTACT_MILESTONES = (0.5, 0.6, 0.7, 0.8, 0.9)  # contacts per particle


def contact_history(out, case):
    """(time [s], contacts) of a case's kinetic_energy.csv."""
    return [(float(r["time_s"]), int(float(r["contacts"])))
            for r in read_csv(os.path.join(out, case, "kinetic_energy.csv"))]


def milestone_times(history, particles):
    """The first time the contacts reach each CONTACT_MILESTONES x particles (nan: never)."""
    return [next((t for t, c in history if c >= m * particles), math.nan) for m in CONTACT_MILESTONES]


def hydrodynamics_of(r):
    """A case's hydrodynamics from its summary row: "resolved" or "free"."""
    return "resolved" if r.get("resolved") == "1" else "free"


def at_seed_field(r):
    """Whether a case ran at the seed's H0 and eta (the runs of the cutoff table and charts)."""
    return float(r.get("field_A_per_m", 1.33e4)) == 1.33e4 and float(r.get("viscosity_Pa_s", 0.1)) == 0.1


def save_chart(fig, path):
    import matplotlib.pyplot as plt  # report has imported it (matplotlib is optional)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


CUTOFF_FIELDS = ["hydrodynamics", "fraction", "random_seed", "cutoff_over_R"] + \
    [f"t_{m:g}N_s".replace(".", "_") for m in CONTACT_MILESTONES] + \
    ["steady", "response_time_s", "t90_contacts_s", "contacts_end", "chains", "longest"]


def cutoff_records(rows, out):
    """One record per case at the seed's H0 and eta: the contact milestones and the final structure."""
    records = []
    for r in rows:
        if not at_seed_field(r):
            continue
        hist = contact_history(out, r["case"])
        rec = dict(hydrodynamics=hydrodynamics_of(r),
                   fraction=int(float(r["fraction"])), random_seed=int(float(r.get("random_seed", 0))),
                   cutoff_over_R=float(r.get("cutoff_over_R", 4)), steady=int(float(r["steady"])),
                   response_time_s=float(r["response_time_s"]), t90_contacts_s=float(r["t90_contacts_s"]),
                   contacts_end=hist[-1][1] if hist else 0, chains=int(float(r["chains"])),
                   longest=int(float(r["longest"])))
        for key, t in zip(CUTOFF_FIELDS[4:], milestone_times(hist, float(r["particles"]))):
            rec[key] = t
        records.append(rec)
    return records


def cutoff_key(rec):
    return (rec["hydrodynamics"], int(float(rec["fraction"])), int(float(rec["random_seed"])),
            float(rec["cutoff_over_R"]))


def merge_kept(records, kept, key, what):
    """records, plus every kept record (from an earlier report's CSV) whose key none of them has: a
    study run over several sessions or machines keeps what an earlier one measured."""
    have = {key(r) for r in records}
    extra = [r for r in kept if key(r) not in have]
    if extra:
        print(f"chain study: {len(extra)} {what} kept from the earlier report (no run folder here)")
    return records + extra


def read_kept(path):
    return read_csv(path) if os.path.exists(path) else []


def write_cutoff_convergence(f, records):
    """The r_c convergence table: for every start run at several cutoffs, the time at which the
    contacts reach fixed numbers. The aggregation converges in r_c where these times stop changing;
    the response time need not (chains keep merging sideways as far as the reach lets them)."""
    starts = {}
    for r in records:
        starts.setdefault(cutoff_key(r)[:3], []).append(r)
    multi = {k: v for k, v in starts.items() if len({float(r["cutoff_over_R"]) for r in v}) > 1}
    if not multi:
        return
    f.write("\n## Cutoff convergence\n\nThe same start at several cutoffs r_c: the time [ms] at which the "
            "number of contacts first reaches " + ", ".join(f"{m:g}" for m in CONTACT_MILESTONES) +
            " per particle (— : not within the run), beside the response time and the final structure.\n\n")
    f.write("| fraction | hydrodynamics | start | r_c / R | " +
            " | ".join(f"{m:g} N" for m in CONTACT_MILESTONES) +
            " | response time [ms] | t₉₀ [ms] | contacts at the end | chains | longest |\n")
    f.write("|---|---|---|---|" + "---|" * len(CONTACT_MILESTONES) + "---|---|---|---|---|\n")
    for (h, fr, seed), rs in sorted(multi.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2])):
        for r in sorted(rs, key=lambda r: float(r["cutoff_over_R"])):
            times = [math.nan if r[k] in ("", None) else float(r[k]) for k in CUTOFF_FIELDS[4:9]]
            resp = 1e3 * float(r["response_time_s"])
            resp = f"{resp:.1f}" if int(float(r["steady"])) == 1 else f"not steady by {resp:.0f}"
            f.write(f"| {fr} % | {h} | {seed} | {float(r['cutoff_over_R']):g} | " +
                    " | ".join("—" if math.isnan(t) else f"{1e3 * t:.3g}" for t in times) +
                    f" | {resp} | {1e3 * float(r['t90_contacts_s']):.1f} | {int(float(r['contacts_end']))} "
                    f"| {int(float(r['chains']))} | {int(float(r['longest']))} |\n")


def report(args):
    rows = []
    for name in sorted(os.listdir(args.out)):
        p = os.path.join(args.out, name, "summary.csv")
        if os.path.exists(p):
            r = read_csv(p)[0]
            r["case"] = name
            rows.append(r)
    csv_path = os.path.splitext(args.markdown)[0] + ".csv"
    cutoff_path = os.path.splitext(args.markdown)[0] + "_cutoff.csv"
    if not rows and not os.path.exists(csv_path):
        sys.exit(f"chain_study: no summary.csv under {args.out} and no earlier report {csv_path}")
    groups = {}
    for r in rows:
        key = (hydrodynamics_of(r), int(float(r["fraction"])),
               float(r.get("cutoff_over_R", 4)), float(r.get("field_A_per_m", 1.33e4)),
               float(r.get("viscosity_Pa_s", 0.1)))
        groups.setdefault(key, []).append(r)

    header = ["hydrodynamics", "fraction", "cutoff_over_R", "field_A_per_m", "viscosity_Pa_s", "starts", "steady",
              "response_ms", "response_sd_ms", "unsteady_until_ms",
              "response_over_tm", "t90_ms", "t90_sd_ms", "chains", "chains_sd", "isolated", "isolated_sd",
              "mean_length", "mean_length_sd", "longest", "longest_sd", "max_overlap_over_R", "steps", "wall_s",
              "seed_ms"]
    table = []
    for (h, f, rc, H0, eta), rs in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0], kv[0][2:])):
        col = lambda k: [float(r[k]) for r in rs if k in r and r[k] != ""]
        tm = col("magnetic_time_s")
        row = dict(hydrodynamics=h, fraction=f, cutoff_over_R=rc, field_A_per_m=H0, viscosity_Pa_s=eta, starts=len(rs),
                   steady=sum(int(float(r["steady"])) for r in rs), seed_ms=SEED_RESPONSE_MS.get(f, math.nan))
        steady_rows = [r for r in rs if int(float(r["steady"])) == 1]
        # the response time exists only for the runs that became steady; the others stopped at max_time
        m, sd = mean_sd([float(r["response_time_s"]) for r in steady_rows])
        row["response_ms"], row["response_sd_ms"] = m * 1e3, sd * 1e3
        row["unsteady_until_ms"] = max([1e3 * float(r["response_time_s"]) for r in rs if r not in steady_rows] or [0])
        for key, src, scale in [("t90", "t90_contacts_s", 1e3),
                                ("chains", "chains", 1), ("isolated", "isolated", 1),
                                ("mean_length", "mean_length", 1), ("longest", "longest", 1)]:
            m, sd = mean_sd(col(src))
            unit = "_ms" if scale != 1 else ""
            row[key + unit] = m * scale
            row[key + "_sd" + unit] = sd * scale
        row["response_over_tm"] = (statistics.fmean(float(r["response_time_s"]) / float(r["magnetic_time_s"])
                                                    for r in steady_rows) if steady_rows and tm else math.nan)
        row["max_overlap_over_R"] = max(col("max_overlap_over_R"))
        row["steps"] = statistics.fmean(col("steps"))
        row["wall_s"] = statistics.fmean(col("wall_s"))
        table.append(row)
    group_key = lambda r: (r["hydrodynamics"], int(float(r["fraction"])), float(r["cutoff_over_R"]),
                           float(r["field_A_per_m"]), float(r["viscosity_Pa_s"]))
    def typed(k, v):  # a kept CSV cell as the table holds it
        if k == "hydrodynamics":
            return v
        if k in ("fraction", "starts", "steady"):
            return int(float(v))
        return float(v) if v != "" else math.nan

    kept = [{k: typed(k, v) for k, v in r.items()} for r in read_kept(csv_path)]
    for r in table:
        for k in kept:
            if group_key(k) == group_key(r) and k["starts"] > r["starts"]:
                print(f"chain study: warning: {group_key(r)} had {k['starts']} starts in the earlier report, "
                      f"{r['starts']} here: the earlier row is replaced")
    table = sorted(merge_kept(table, kept, group_key, "groups"),
                   key=lambda r: (r["fraction"], r["hydrodynamics"], group_key(r)[2:]))
    records = merge_kept(cutoff_records(rows, args.out), read_kept(cutoff_path), cutoff_key, "cutoff runs")
    records.sort(key=lambda r: (cutoff_key(r)[1], cutoff_key(r)[0], cutoff_key(r)[2], cutoff_key(r)[3]))

    os.makedirs(os.path.dirname(os.path.abspath(args.markdown)), exist_ok=True)
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        for row in table:
            w.writerow({k: row.get(k, "") for k in header})
    with open(cutoff_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CUTOFF_FIELDS)
        w.writeheader()
        for r in records:
            w.writerow({k: "" if isinstance(r.get(k), float) and math.isnan(r[k]) else r.get(k, "")
                        for k in CUTOFF_FIELDS})
    with open(args.markdown, "w") as f:
        f.write("# The chain-formation study: every group of runs\n\n"
                "<!-- written by scripts/chain_study.py report -->\n"
                "Mean ± sample standard deviation over the random starts; discussion in "
                "[chain_formation.md](chain_formation.md).\n\n")
        f.write("| fraction | hydrodynamics | r_c / R | H₀ [A/m], η [Pa s] | starts (steady) | response time [ms] "
                "| / t_m | seed [ms] | t₉₀ contacts [ms] | chains | isolated | mean length | longest "
                "| max overlap / R | steps | wall [s] |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in table:
            f.write(f"| {r['fraction']} % | {r['hydrodynamics']} | {r['cutoff_over_R']:g} "
                    f"| {r['field_A_per_m']:.4g}, {r['viscosity_Pa_s']:g} | {r['starts']} "
                    f"({r['steady']}) | {response_text(r)} | {fmt(r['response_over_tm'], math.nan, 1, 0)} "
                    f"| {r['seed_ms']:.0f} | {fmt(r['t90_ms'], r['t90_sd_ms'])} | {fmt(r['chains'], r['chains_sd'], 1, 0)} "
                    f"| {fmt(r['isolated'], r['isolated_sd'], 1, 0)} | {fmt(r['mean_length'], r['mean_length_sd'], 1, 2)} "
                    f"| {fmt(r['longest'], r['longest_sd'], 1, 0)} | {r['max_overlap_over_R']:.4f} "
                    f"| {r['steps']:.3g} | {r['wall_s']:.0f} |\n")
        write_cutoff_convergence(f, records)
    print(f"chain study: {len(rows)} cases here; wrote {args.markdown}, {csv_path} and {cutoff_path}")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("chain study: matplotlib not found (Debian python3-matplotlib); charts skipped")
        return 0
    os.makedirs(args.charts, exist_ok=True)
    # Fig. 8 of the seed: kinetic-energy history at 10 % and 30 %, physical time (first start found);
    # drawn only when all four histories are here (else the chart of an earlier report is kept)
    fig8 = [(f, colour, h, groups.get((h, f, 4.0, 1.33e4, 0.1)))
            for f, colour in [(10, "tab:blue"), (30, "tab:red")] for h in ("free", "resolved")]
    if not all(rs for *_, rs in fig8):
        print("chain study: chain_study_kinetic_energy.png kept (its 4R histories are not all here)")
    else:
        fig, ax = plt.subplots(figsize=(7, 4))
        styles = {"free": "--", "resolved": "-"}
        for f, colour, h, rs in fig8:
            first = min(rs, key=lambda r: int(float(r.get("random_seed", 0))))
            ke = read_csv(os.path.join(args.out, first["case"], "kinetic_energy.csv"))
            t = [1e3 * float(r["time_s"]) for r in ke]
            e = [max(float(r["kinetic_energy_J"]), 1e-40) for r in ke]
            ax.semilogy(t, e, styles[h], color=colour, lw=1,
                        label=f"{f} %, {h} (start {first.get('random_seed', '?')})")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("kinetic energy of the spheres [J]")
        ax.set_title("Kinetic energy during chain formation (seed Fig. 8)")
        ax.legend(fontsize=8)
        save_chart(fig, os.path.join(args.charts, "chain_study_kinetic_energy.png"))
    # response time against area fraction, with the scatter over starts
    fig, ax = plt.subplots(figsize=(6, 4))
    for h, marker in [("free", "s"), ("resolved", "o")]:
        rs = [r for r in table if r["hydrodynamics"] == h and r["cutoff_over_R"] == 4.0
              and r["field_A_per_m"] == 1.33e4 and r["viscosity_Pa_s"] == 0.1]
        if rs:
            ax.errorbar([r["fraction"] for r in rs], [r["response_ms"] for r in rs],
                        yerr=[0 if math.isnan(r["response_sd_ms"]) else r["response_sd_ms"] for r in rs],
                        marker=marker, capsize=3, label=f"{h} (r_c = 4R)")
    ax.plot(list(SEED_RESPONSE_MS), list(SEED_RESPONSE_MS.values()), "k^:", label="seed (Han et al. 2010)")
    ax.set_xlabel("area fraction [%]")
    ax.set_ylabel("response time [ms]")
    ax.legend(fontsize=8)
    save_chart(fig, os.path.join(args.charts, "chain_study_response.png"))
    # the cutoff convergence: contacts against time at every r_c run from start 1, one chart per
    # fraction whose runs are here (chain_study_cutoff_<f>pct.png; charts of earlier reports are kept)
    start1 = lambda r, h, fr: (hydrodynamics_of(r) == h and int(float(r["fraction"])) == fr
                               and int(float(r.get("random_seed", 0))) == 1 and at_seed_field(r))
    for fr in sorted({int(float(r["fraction"])) for r in rows}):
        if len({float(r.get("cutoff_over_R", 4)) for r in rows if any(start1(r, h, fr) for h in ("free", "resolved"))}) < 2:
            continue
        panels = [h for h in ("free", "resolved") if any(start1(r, h, fr) for r in rows)]
        fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 4), sharey=True, squeeze=False)
        axes = axes[0]
        for ax, h in zip(axes, panels):
            for r in sorted((r for r in rows if start1(r, h, fr)), key=lambda r: float(r.get("cutoff_over_R", 4))):
                hist = contact_history(args.out, r["case"])
                ax.plot([1e3 * t for t, _ in hist], [c / float(r["particles"]) for _, c in hist], lw=1,
                        label=f"r_c = {float(r.get('cutoff_over_R', 4)):g} R")
            ax.set_xscale("log")
            ax.set_xlabel("time [ms]")
            ax.set_title(f"{fr} %, start 1, {h}")
            if ax.lines:
                ax.legend(fontsize=8)
        axes[0].set_ylabel("contacts per particle")
        save_chart(fig, os.path.join(args.charts, f"chain_study_cutoff_{fr}pct.png"))
    print(f"chain study: charts in {args.charts}")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the cases that are not done yet")
    r.add_argument("--binary", default="build/examples/chain_formation")
    r.add_argument("--out", default="out/chain_study")
    r.add_argument("--fractions", type=int, nargs="+", default=[5, 10, 20, 30])
    r.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    r.add_argument("--hydrodynamics", nargs="+", default=["free", "resolved"], choices=["free", "resolved"])
    r.add_argument("--cases", nargs="+", help="hydrodynamics:fraction:seed ... in this order (instead of "
                   "the product of --hydrodynamics, --fractions and --seeds)")
    r.add_argument("--jobs", type=int, default=2)
    r.add_argument("--max-time", type=float, default=1.0, help="[s] hard stop of every case")
    r.add_argument("--cutoff", type=float, default=4.0, help="magnetic cutoff r_c / R")
    r.add_argument("--tag", default="", help="appended to the case folders (e.g. for runs with extra options)")
    r.add_argument("extra", nargs="*", help="after --: passed to chain_formation")
    p = sub.add_parser("report", help="tables and charts of the finished cases")
    p.add_argument("--out", default="out/chain_study")
    p.add_argument("--markdown", default="docs/chain_study.md")
    p.add_argument("--charts", default="docs/images")
    args = ap.parse_args()
    return run(args) if args.command == "run" else report(args)


if __name__ == "__main__":
    sys.exit(main())
