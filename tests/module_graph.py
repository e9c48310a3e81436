#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The module dependency graph, from who includes whom (issue 15's check).

Every top-level folder with C sources is a module; a header belongs to the
folder it lives in. An `#include "h"` in module A of a header of module B is
an edge A -> B. The checks:
  * the graph has no cycle;
  * the program (app/) is the only module no other module includes, and it
    reaches every module;
  * data flows one way: the simulation modules (fileio, dynamics, terrain,
    world, gnc, net) reach none of engine, render, ui, bench, app, api;
    render reaches none of ui, engine, bench, app; engine reaches none of
    render, ui, bench, app; the embedding API reaches none of render, ui,
    bench, app.
Harnesses (tests/, fuzz/, examples/) are users of the modules, not modules.
Prints the graph; exit 1 with the offending path on a violation.

usage: module_graph.py SOURCE_DIR
"""
import os
import re
import sys

HARNESSES = {"tests", "fuzz", "examples", "scripts", "docs", "vehicles"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)

RULES = {
    # module: modules it must never reach, directly or through others
    "fileio": {"engine", "render", "ui", "bench", "app", "api"},
    "dynamics": {"engine", "render", "ui", "bench", "app", "api"},
    "terrain": {"engine", "render", "ui", "bench", "app", "api"},
    "world": {"engine", "render", "ui", "bench", "app", "api"},
    "gnc": {"engine", "render", "ui", "bench", "app", "api"},
    "net": {"engine", "render", "ui", "bench", "app", "api"},
    "render": {"ui", "engine", "bench", "app", "api"},
    "engine": {"render", "ui", "bench", "app", "api"},
    "api": {"render", "ui", "bench", "app"},
}


def modules(root):
    mods = {}
    for d in sorted(os.listdir(root)):
        p = os.path.join(root, d)
        if d.startswith(".") or d.startswith("build") or d in HARNESSES or not os.path.isdir(p):
            continue
        files = [f for f in os.listdir(p) if f.endswith((".c", ".h"))]
        if files:
            mods[d] = sorted(files)
    return mods


def graph(root, mods):
    owner = {}
    for m, files in mods.items():
        for f in files:
            if f.endswith(".h"):
                if f in owner:
                    sys.exit(f"module_graph: header {f} is in both {owner[f]}/ and {m}/")
                owner[f] = m
    edges = {m: {} for m in mods}
    for m, files in mods.items():
        for f in files:
            with open(os.path.join(root, m, f), encoding="utf-8") as fh:
                for inc in INCLUDE.findall(fh.read()):
                    h = os.path.basename(inc)
                    o = owner.get(h)
                    if o and o != m:
                        edges[m].setdefault(o, f"{m}/{f} includes {o}/{h}")
    return edges


def find_cycle(edges):
    state = {m: 0 for m in edges}  # 0 new, 1 on the stack, 2 done
    stack = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(edges[m]):
            if state[n] == 1:
                return stack[stack.index(n):] + [n]
            if state[n] == 0:
                c = visit(n)
                if c:
                    return c
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(edges):
        if state[m] == 0:
            c = visit(m)
            if c:
                return c
    return None


def path_to(edges, a, b):
    """A shortest include path a -> ... -> b, or None."""
    prev = {a: None}
    queue = [a]
    while queue:
        m = queue.pop(0)
        if m == b:
            out = []
            while m is not None:
                out.append(m)
                m = prev[m]
            return out[::-1]
        for n in sorted(edges[m]):
            if n not in prev:
                prev[n] = m
                queue.append(n)
    return None


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__.strip().splitlines()[-1])
    root = sys.argv[1]
    mods = modules(root)
    edges = graph(root, mods)
    for m in sorted(edges):
        print(f"  {m:9s} -> {' '.join(sorted(edges[m])) or '(nothing)'}")
    bad = []
    cycle = find_cycle(edges)
    if cycle:
        why = [edges[a][b] for a, b in zip(cycle, cycle[1:])]
        bad.append("cycle " + " -> ".join(cycle) + ": " + "; ".join(why))
    included = {n for m in edges for n in edges[m]}
    roots = sorted(set(edges) - included)
    if roots != ["app"]:
        bad.append(f"the modules no other module includes are {roots}, not only app")
    for m in sorted(edges):
        if m != "app" and not path_to(edges, "app", m):
            bad.append(f"app does not reach {m}")
    for m, banned in sorted(RULES.items()):
        if m not in edges:
            continue
        for b in sorted(banned):
            if b in edges:
                p = path_to(edges, m, b)
                if p:
                    why = [edges[x][y] for x, y in zip(p, p[1:])]
                    bad.append(f"{m} reaches {b} ({' -> '.join(p)}): " + "; ".join(why))
    for b in bad:
        print("module_graph: " + b)
    print(f"module_graph: {len(mods)} modules, "
          f"{sum(len(e) for e in edges.values())} edges: {'FAIL' if bad else 'ok'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
