#!/usr/bin/env python3
"""The folder-level include graph of include/mrfluid, and a check that it has no cycle.

Every header under include/mrfluid/<folder>/ (sub-folders included: dem/contact counts as dem)
is one node <folder>; a header directly in include/mrfluid/ (mrfluid.hpp, config.hpp, ...) is a
node of its own. An edge a -> b means some header of a includes a header of b
(#include "mrfluid/..." or <mrfluid/...>). Prints the graph, one line per folder, then every
cycle (strongly connected component) and exits 1 when there is one.

Edges listed in the allow-list (scripts/layout-allow.txt by default, lines "a -> b", '#' starts a
comment) are printed but left out of the cycle check: they are known and scheduled to go.

    scripts/check-layout.py [--allow FILE] [--root include/mrfluid]
"""
import argparse
import pathlib
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]mrfluid/([^">]+)[">]')


def node_of(rel: str) -> str:
    parts = rel.split("/")
    return parts[0] if len(parts) > 1 else rel


def read_graph(root: pathlib.Path):
    edges = {}  # (a, b) -> list of "file -> target"
    nodes = set()
    for f in sorted(root.rglob("*.hpp")):
        rel = f.relative_to(root).as_posix()
        a = node_of(rel)
        nodes.add(a)
        for line in f.read_text(encoding="utf-8").splitlines():
            m = INCLUDE.match(line)
            if not m:
                continue
            b = node_of(m.group(1))
            nodes.add(b)
            if a != b:
                edges.setdefault((a, b), []).append(f"{rel} -> {m.group(1)}")
    return nodes, edges


def read_allow(path: pathlib.Path):
    allowed = set()
    if not path.exists():
        return allowed
    for raw in path.read_text(encoding="utf-8").splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        a, sep, b = line.partition("->")
        if not sep:
            sys.exit(f"check-layout: {path}: not 'a -> b': {raw!r}")
        allowed.add((a.strip(), b.strip()))
    return allowed


def cycles(nodes, edges):
    """Strongly connected components with more than one node (Tarjan)."""
    succ = {n: sorted(b for (a, b) in edges if a == n) for n in nodes}
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in succ[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for n in sorted(nodes):
        if n not in index:
            visit(n)
    return out


def main() -> int:
    here = pathlib.Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=str(here.parent / "include" / "mrfluid"))
    ap.add_argument("--allow", default=str(here / "layout-allow.txt"))
    args = ap.parse_args()
    nodes, edges = read_graph(pathlib.Path(args.root))
    allowed = read_allow(pathlib.Path(args.allow))

    print("folder-level include graph of include/mrfluid (a -> what a includes):")
    width = max(len(n) for n in nodes)
    for a in sorted(nodes):
        targets = [b for (x, b) in sorted(edges) if x == a]
        shown = [f"{b} (allowed)" if (a, b) in allowed else b for b in targets]
        print(f"  {a:<{width}} -> {', '.join(shown) if shown else '(nothing)'}")

    for e in sorted(allowed):
        if e in edges:
            print(f"allowed edge {e[0]} -> {e[1]}: " + "; ".join(edges[e]))
        else:
            print(f"note: allowed edge {e[0]} -> {e[1]} is gone: remove it from {args.allow}")

    checked = {e: v for e, v in edges.items() if e not in allowed}
    found = cycles(nodes, checked)
    if not found:
        print("no folder-level cycle")
        return 0
    for comp in found:
        print("cycle among: " + ", ".join(comp))
        for (a, b), why in sorted(checked.items()):
            if a in comp and b in comp:
                print(f"  {a} -> {b}: " + "; ".join(why))
    return 1


if __name__ == "__main__":
    sys.exit(main())
