#!/usr/bin/env python3
"""Markdown table of mrfluid_bench_lbm results: median MLUPS and roofline_pct per case, and the
library/reference ratio on the same scheme, from Google Benchmark's JSON output.

  ./build-bench/bench/mrfluid_bench_lbm --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
      --benchmark_out=lbm.json --benchmark_out_format=json
  python3 bench/lbm_table.py lbm.json
"""
import json
import re
import sys


def main(path):
    with open(path) as f:
        data = json.load(f)
    ctx = data.get("context", {})
    rows = {}
    bandwidth = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        name = b.get("run_name", b["name"])
        if name.startswith("bandwidth_"):
            bandwidth[name.split("/")[0]] = b.get("GBps")
            continue
        m = re.match(r"(D2Q9|D3Q19)_(pull|aa)_(library|reference)<(\w+)>/([\d/]+)", name)
        if not m:
            continue
        lattice, scheme, who, real, size = m.groups()
        key = (lattice, size.replace("/", "x"), real, scheme)
        rows.setdefault(key, {})[who] = (b["MLUPS"], b["roofline_pct"])

    print(f"Bandwidth at start-up: copy {float(ctx.get('bandwidth_copy_GBps', 'nan')):.1f} GB/s, "
          f"in-place update {float(ctx.get('bandwidth_update_GBps', 'nan')):.1f} GB/s "
          f"(arrays of {ctx.get('bandwidth_array_MiB', '?')} MiB); medians over the run: "
          + ", ".join(f"{k[len('bandwidth_'):]} {v:.1f} GB/s" for k, v in sorted(bandwidth.items()) if v))
    print(f"Library revision: {ctx.get('mrfluid_revision', '?')}")
    print(f"Roofline: D2Q9 double {float(ctx.get('roofline_D2Q9_double_MLUPS', 'nan')):.0f} MLUPS, "
          f"D3Q19 double {float(ctx.get('roofline_D3Q19_double_MLUPS', 'nan')):.0f} MLUPS "
          "(float: twice these). Load average at start: " + str(ctx.get("load_avg", "?")))
    print()
    print("| lattice | grid | real | scheme | library MLUPS | library roofline_pct | reference MLUPS "
          "| reference roofline_pct | library / reference |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|")
    order = {"D2Q9": 0, "D3Q19": 1}
    schemes = {"pull": 0, "aa": 1}
    for key in sorted(rows, key=lambda k: (order[k[0]], int(k[1].split("x")[0]), k[2], schemes[k[3]])):
        lattice, size, real, scheme = key
        lib = rows[key].get("library")
        ref = rows[key].get("reference")
        cell = lambda v, fmt: (fmt % v) if v is not None else "–"
        ratio = f"{lib[0] / ref[0]:.2f}" if lib and ref else "–"
        print(f"| {lattice} | {size} | {real} | {'two-lattice pull' if scheme == 'pull' else 'AA in place'} "
              f"| {cell(lib and lib[0], '%.1f')} | {cell(lib and lib[1], '%.0f')} "
              f"| {cell(ref and ref[0], '%.1f')} | {cell(ref and ref[1], '%.0f')} | {ratio} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "lbm.json")
