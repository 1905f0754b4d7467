#!/usr/bin/env python3
"""Prints the module import graph of the binary (src/) and of each library
crate (crates/*/src), their cycles, and the crates' layering.

usage: scripts/import-graph.py [--check]

The binary, crates/record and crates/python must have no import cycles (the
sim and render crates' graphs are printed for information). A module is a
file under a crate's src/ (`src/app/gpu.rs` is `app::gpu`, a
`mod.rs` is its folder). An edge A -> B is a `crate::B` or `super::B` path in
A's text (outside comments).

The layering (docs/ARCHITECTURE.md) is read from each crate's Cargo.toml:
which workspace crates it may depend on (sim <- render <- record <-
{binary, python}), and the crates it must not use (no GPU, window, encoder
or Python crate in the sim crate; no command line, window or `anyhow` in the
record crate).

With --check it exits 1 when there is a cycle or a layering violation (the
house rules of docs/ARCHITECTURE.md).
"""
import pathlib
import re
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
# Crates held to "no import cycles between modules" (the others' graphs are
# printed, with their cycles, for information).
ACYCLIC = {"src", "crates/record", "crates/python", "crates/render"}

# Workspace crates each crate may depend on ([dependencies], any target).
ALLOWED = {
    "compliance-sim": set(),
    "compliance-render": {"compliance-sim"},
    "compliance-record": {"compliance-sim", "compliance-render"},
    "compliance-python": {"compliance-sim", "compliance-render", "compliance-record"},
    "compliance-display": {"compliance-sim", "compliance-render", "compliance-record"},
}
GPU_AND_UI = {"wgpu", "naga", "winit", "egui", "egui-wgpu", "egui-winit", "egui_plot", "softbuffer"}
# Crates that must not appear in a crate's [dependencies].
FORBIDDEN = {
    "compliance-sim": GPU_AND_UI | {"image", "gif", "png", "color_quant", "pyo3", "numpy", "plotters"},
    "compliance-render": {"winit", "egui", "egui-wgpu", "egui-winit", "softbuffer", "pyo3", "numpy", "clap"},
    "compliance-record": {"winit", "egui", "egui-wgpu", "egui-winit", "softbuffer", "pyo3", "numpy", "clap",
                          "anyhow", "indicatif", "ctrlc"},
}


def module_graph(src, entry):
    """{module: set of modules it uses} of the crate whose root file is `entry`."""
    mods = {}
    for f in src.rglob("*.rs"):
        parts = list(f.relative_to(src).with_suffix("").parts)
        if parts[-1] == "mod":
            parts = parts[:-1]
        if parts == [entry]:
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
        text = "\n".join(line.split("//")[0] for line in f.read_text().splitlines())
        here = m.split("::") if m else []
        for path in re.findall(r"\b((?:crate|super)(?:::(?:super|\w+))+)", text):
            segs = path.split("::")
            if segs[0] == "crate":
                base, rest = [], segs[1:]
            else:
                # each `super` goes up one module (a file module's `super` is its folder's)
                n_super = 0
                for s in segs:
                    if s != "super":
                        break
                    n_super += 1
                base = here[: len(here) - n_super]
                rest = segs[n_super:]
            target = resolve(base + rest)
            # an edge into a parent module counts only when it names an item of it
            if target and target != m and not m.startswith(target):
                edges[m].add(target)
    return edges


def cycles_of(edges):
    cycles, state, stack = [], {}, []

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
    return cycles


def layering_problems():
    """Each crate's dependencies against ALLOWED and FORBIDDEN."""
    problems = []
    manifests = [ROOT / "Cargo.toml"] + sorted(ROOT.glob("crates/*/Cargo.toml"))
    seen = set()
    for manifest in manifests:
        data = tomllib.loads(manifest.read_text())
        name = data["package"]["name"]
        seen.add(name)
        deps = set(data.get("dependencies", {}))
        for target in data.get("target", {}).values():
            deps |= set(target.get("dependencies", {}))
        if name not in ALLOWED:
            problems.append(f"{manifest.relative_to(ROOT)}: crate {name} has no place in the layering")
            continue
        for d in sorted(d for d in deps if d.startswith("compliance-") and d not in ALLOWED[name]):
            problems.append(f"{manifest.relative_to(ROOT)}: {name} must not depend on {d}")
        for d in sorted(deps & FORBIDDEN.get(name, set())):
            problems.append(f"{manifest.relative_to(ROOT)}: {name} must not depend on {d}")
    for name in sorted(set(ALLOWED) - seen):
        problems.append(f"crate {name} is in the layering but has no Cargo.toml")
    return problems


def main():
    crates = [("src", ROOT / "src", "main")]
    crates += [(f"crates/{d.parent.name}", d, "lib") for d in sorted(ROOT.glob("crates/*/src")) if (d / "lib.rs").exists()]
    failed = False
    for label, src, entry in crates:
        edges = module_graph(src, entry)
        print(f"# {label}")
        for m in sorted(edges):
            if edges[m]:
                print(f"{m or entry} -> {', '.join(sorted(edges[m]))}")
        cycles = cycles_of(edges)
        if cycles:
            failed |= label in ACYCLIC
            print("cycles:" if label in ACYCLIC else "cycles (not checked):")
            for c in cycles:
                print("  " + " -> ".join(c))
        else:
            print("no cycles")
        print()
    problems = layering_problems()
    print("# crate layering")
    for p in problems:
        print("  " + p)
    print("layering ok" if not problems else f"{len(problems)} layering problem(s)")
    failed |= bool(problems)
    if "--check" in sys.argv and failed:
        sys.exit(1)


main()
