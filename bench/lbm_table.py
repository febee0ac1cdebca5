#!/usr/bin/env python3
"""Markdown table of mrfluid_bench_lbm results: median MLUPS, roofline_pct (against the Q-stream
bandwidth of the case's own footprint and pattern), roofline1_pct (against the single-array STREAM)
and the Q-stream bandwidth per case, and the library/reference ratio on the same scheme, from
Google Benchmark's JSON output. Library cases on 2 threads are left out (the rooflines are one core's).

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
        dims = size.strip("/").split("/")
        if who == "library":  # the last argument is the thread count
            if dims[-1] != "1":
                continue
            dims = dims[:-1]
        key = (lattice, "x".join(dims), real, scheme)
        rows.setdefault(key, {})[who] = (b["MLUPS"], b["roofline_pct"], b.get("roofline1_pct"),
                                         b.get("stream_GBps"))

    print(f"Bandwidth at start-up: copy {float(ctx.get('bandwidth_copy_GBps', 'nan')):.1f} GB/s, "
          f"in-place update {float(ctx.get('bandwidth_update_GBps', 'nan')):.1f} GB/s "
          f"(arrays of {ctx.get('bandwidth_array_MiB', '?')} MiB); medians over the run: "
          + ", ".join(f"{k[len('bandwidth_'):]} {v:.1f} GB/s" for k, v in sorted(bandwidth.items()) if v))
    print(f"Library revision: {ctx.get('mrfluid_revision', '?')}")
    print(f"Single-array roofline: D2Q9 double {float(ctx.get('roofline_D2Q9_double_MLUPS', 'nan')):.0f} MLUPS, "
          f"D3Q19 double {float(ctx.get('roofline_D3Q19_double_MLUPS', 'nan')):.0f} MLUPS "
          "(float: twice these). Load average at start: " + str(ctx.get("load_avg", "?")))
    print()
    print("| lattice | grid | real | scheme | Q-stream GB/s | library MLUPS | library % of Q-stream "
          "(% of 1-array) | reference MLUPS | reference % of Q-stream | library / reference |")
    print("|---|---|---|---|---:|---:|---:|---:|---:|---:|")
    order = {"D2Q9": 0, "D3Q19": 1}
    schemes = {"pull": 0, "aa": 1}
    for key in sorted(rows, key=lambda k: (order[k[0]], int(k[1].split("x")[0]), k[2], schemes[k[3]])):
        lattice, size, real, scheme = key
        lib = rows[key].get("library")
        ref = rows[key].get("reference")
        cell = lambda v, fmt: (fmt % v) if v is not None else "–"
        ratio = f"{lib[0] / ref[0]:.2f}" if lib and ref else "–"
        stream = (lib or ref)[3]
        pct = f"{lib[1]:.0f} ({lib[2]:.0f})" if lib and lib[2] is not None else cell(lib and lib[1], '%.0f')
        print(f"| {lattice} | {size} | {real} | {'two-lattice pull' if scheme == 'pull' else 'AA in place'} "
              f"| {cell(stream, '%.1f')} | {cell(lib and lib[0], '%.1f')} | {pct} "
              f"| {cell(ref and ref[0], '%.1f')} | {cell(ref and ref[1], '%.0f')} | {ratio} |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "lbm.json")
