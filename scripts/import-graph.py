#!/usr/bin/env python3
"""Prints the module import graph of the app crate (src/) and its cycles.

usage: scripts/import-graph.py [--check]

A module is a file under src/ (`src/app/gpu.rs` is `app::gpu`, a `mod.rs` is
its folder). An edge A -> B is a `crate::B` or `super::B` path in A's text
(outside comments). With --check it exits 1 when there is a cycle
(the house rule of docs/ARCHITECTURE.md: no import cycles).
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "src"
mods = {}
for f in root.rglob("*.rs"):
    rel = f.relative_to(root).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "mod":
        parts = parts[:-1]
    if parts in (["main"],):
        parts = []
    mods["::".join(parts)] = f


def resolve(name_parts):
    """Longest known module prefix of a path."""
    for n in range(len(name_parts), 0, -1):
        key = "::".join(name_parts[:n])
        if key in mods:
            return key
    return None


edges = {m: set() for m in mods}
for m, f in mods.items():
    text = "\n".join(l.split("//")[0] for l in f.read_text().splitlines())
    here = m.split("::") if m else []
    is_dir = f.name == "mod.rs" or f.name == "main.rs"
    parent = here if is_dir else here[:-1]
    for path in re.findall(r"\b((?:crate|super)(?:::(?:super|\w+))+)", text):
        segs = path.split("::")
        if segs[0] == "crate":
            base, rest = [], segs[1:]
        else:
            base = list(parent)
            rest = segs
            while rest and rest[0] == "super":
                # `super` of a file module is its folder's module.
                rest = rest[1:]
                if rest is not segs[1:]:
                    pass
            # count supers: first super -> parent of this module
            n_super = 0
            for s in segs:
                if s == "super":
                    n_super += 1
                else:
                    break
            mod_path = here
            for _ in range(n_super):
                mod_path = mod_path[:-1]
            base = mod_path
            rest = segs[n_super:]
        target = resolve(base + rest)
        if target is not None and target != m and not m.startswith(target + "::") and target != "":
            # an edge into a parent module counts only when it names an item of it
            if m.startswith(target):
                continue
            edges[m].add(target)

cycles = []
state = {}
stack = []


def dfs(v):
    state[v] = 1
    stack.append(v)
    for w in sorted(edges[v]):
        if state.get(w) == 1:
            cycles.append(stack[stack.index(w):] + [w])
        elif w not in state:
            dfs(w)
    stack.pop()
    state[v] = 2


for v in sorted(edges):
    if v not in state:
        dfs(v)

for m in sorted(edges):
    if edges[m]:
        print(f"{m or 'main'} -> {', '.join(sorted(edges[m]))}")
if cycles:
    print("\ncycles:")
    for c in cycles:
        print("  " + " -> ".join(c))
else:
    print("\nno cycles")
if "--check" in sys.argv and cycles:
    sys.exit(1)
