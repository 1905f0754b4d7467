#!/usr/bin/env python3
"""Prints the module import graph of the binary (src/) and of each library
crate (crates/*/src), their cycles, and the crates' layering.

usage: scripts/import-graph.py [--check]

No crate may have an import cycle between its modules. A module is a file
under a crate's src/ (`src/app/gpu.rs` is `app::gpu`, a `mod.rs` is its
folder). An edge A -> B is a path in A's text (outside comments) that names
B or an item B defines: `crate::`, `super::`, `self::` and child-module
paths, the items of `a::{B, c::D}` groups each, and re-exported names
(`pub use`) followed to the module that defines them.

Each crate listed in ROOMS is held to its rooms: top-level folders in a
fixed order, each using only the ones before it (the sim crate: device,
world, control, scenario, run, study; the render crate: foundations, scene,
pipelines, overlay, then targets, renderer, gpu; the binary: output, cli,
then commands and app side by side, then serve, the browser shell over
both); FORBIDDEN_EDGES are edges no module
may take (the controller never uses the true plant, the true fingertip or
what is injected).

The layering (docs/ARCHITECTURE.md) is read from each crate's Cargo.toml:
which workspace crates it may depend on (sim <- render <- record <-
{binary, python}), and the crates it must not use (no GPU, window, encoder
or Python crate in the sim crate; no command line, window or `anyhow` in the
record crate).

With --check it exits 1 when there is a cycle, a room or a layering
violation (the house rules of docs/ARCHITECTURE.md).
"""
import pathlib
import re
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
# Every crate is held to "no import cycles between modules" (files).

# The rooms (top-level folders or files) of each crate, lowest first: a module
# may use its own room and the rooms before it, never a later one (nor a
# room of the same rank). A module outside every room (the crate root, a
# top-level file not listed) is free.
ROOMS = {
    "crates/sim": [["device"], ["world"], ["control"], ["scenario"], ["run"], ["study"]],
    "crates/render": [["colormap", "error", "shaders"], ["scene"], ["pipelines"], ["overlay"],
                      ["targets"], ["renderer"], ["gpu"]],
    "src": [["output"], ["cli"], ["commands", "app"], ["serve"]],
}
# Edges no module may take even where the rooms allow them: the controller
# never reaches the true plant, the true fingertip or what is injected.
FORBIDDEN_EDGES = {
    "crates/sim": [("control", "device::plant"), ("control", "world::operator"), ("control", "world::injection")],
}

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


def strip_comments(text):
    """The text without `//` comments (doc comments included)."""
    return "\n".join(line.split("//")[0] for line in text.splitlines())


def inline_modules(text):
    """[(name, start, end)] of the inline `mod name { .. }` blocks of a file."""
    out = []
    for m in re.finditer(r"\bmod\s+(\w+)\s*\{", text):
        depth, i = 0, m.end() - 1
        while i < len(text):
            if text[i] == "{":
                depth += 1
            elif text[i] == "}":
                depth -= 1
                if depth == 0:
                    break
            i += 1
        out.append((m.group(1), m.start(), i))
    return out


def module_graph(src, entry):
    """{module: set of modules it uses} of the crate whose root file is `entry`.

    Paths followed: `crate::`, `super::`, `self::` and a bare child module's
    name (`checks::x` in the folder that declares `mod checks`). A name that a
    module re-exports (`pub use a::B;`) is followed to the module that defines
    it, so a folder's re-exports never hide an edge; an edge into an ancestor
    module counts when it names an item the ancestor itself defines."""
    mods = {}
    for f in src.rglob("*.rs"):
        parts = list(f.relative_to(src).with_suffix("").parts)
        if parts[-1] == "mod":
            parts = parts[:-1]
        if parts == [entry]:
            parts = []
        mods["::".join(parts)] = f
    texts = {m: strip_comments(f.read_text()) for m, f in mods.items()}
    children = {m: {c for c in mods if c.startswith(m + "::" if m else "") and c != m
                    and "::" not in c[len(m) + 2 if m else 0:]} for m in mods}

    def absolute(here, segs):
        """The path `segs` written in module `here`, from the crate root."""
        if segs[0] == "crate":
            return segs[1:]
        if segs[0] == "self":
            return here + segs[1:]
        n_super = 0
        for s_ in segs:
            if s_ != "super":
                break
            n_super += 1
        if n_super:
            return here[: len(here) - n_super] + segs[n_super:]
        return here + segs  # a bare child module's name

    # re-exports: {module: {name: absolute path segments}}
    exports = {m: {} for m in mods}
    use_re = re.compile(r"\bpub\s+use\s+([\w:]+)(?:::\{([^}]*)\})?\s*;")
    for m, text in texts.items():
        here = m.split("::") if m else []
        for base, group in use_re.findall(text):
            segs = base.split("::")
            items = [g.strip() for g in group.split(",")] if group else [segs.pop()]
            for item in items:
                if not item or item == "*" or "::" in item:
                    continue
                name, _, alias = item.partition(" as ")
                exports[m][(alias or name).strip()] = absolute(here, segs + [name.strip()])

    def resolve(name_parts, depth=0):
        """The module that defines what the path names (longest module prefix,
        then re-exports followed)."""
        for n in range(len(name_parts), -1, -1):
            key = "::".join(name_parts[:n])
            if key in mods:
                if n < len(name_parts) and name_parts[n] in exports[key] and depth < 16:
                    return resolve(exports[key][name_parts[n]], depth + 1)
                return key
        return None

    head = r"(?:crate|super|self|[a-z_]\w*)"
    path_re = re.compile(r"(?<![\w:])(" + head + r"(?:::\w+)*(?:::\w+(?!::\{)|(?=::\{)))")
    edges = {m: set() for m in mods}
    for m, text in texts.items():
        file_here = m.split("::") if m else []
        kids = {c.split("::")[-1] for c in children[m]}
        inline = inline_modules(text)
        for match in path_re.finditer(text):
            segs = match.group(1).split("::")
            # inside `mod tests { .. }`, `super` is the file's module
            here = file_here + [name for name, a, b in inline if a <= match.start() < b]
            if segs[0] not in ("crate", "super", "self") and (segs[0] not in kids or len(here) > len(file_here)):
                continue  # another crate's path, or a local type's
            paths = [segs]
            group = re.match(r"::\{([^{}]*)\}", text[match.end():])
            if group:  # `a::b::{C, d::E}`: each item
                paths = [segs + item.split(" as ")[0].strip().split("::")
                         for item in group.group(1).split(",") if item.strip() and item.strip() != "self"]
            for path in paths:
                target = resolve(absolute(here, path))
                # the crate root only declares and re-exports: an edge into
                # it names nothing of its own
                if target and target != m:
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


def room_problems(label, edges):
    """Module edges that go against the crate's rooms or a forbidden edge."""
    rank = {room: i for i, rooms in enumerate(ROOMS.get(label, [])) for room in rooms}
    problems = []
    for m in sorted(edges):
        for t in sorted(edges[m]):
            a, b = m.split("::")[0], t.split("::")[0]
            if a in rank and b in rank and a != b and rank[b] >= rank[a]:
                problems.append(f"{label}: {m} -> {t}: room {a} may not use room {b}")
            for src, dst in FORBIDDEN_EDGES.get(label, []):
                if (m == src or m.startswith(src + "::")) and (t == dst or t.startswith(dst + "::")):
                    problems.append(f"{label}: {m} -> {t}: {src} must never use {dst}")
    return problems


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
            failed = True
            print("cycles:")
            for c in cycles:
                print("  " + " -> ".join(c))
        else:
            print("no cycles")
        rooms = room_problems(label, edges)
        for p in rooms:
            print("  " + p)
        if label in ROOMS:
            print("rooms ok" if not rooms else f"{len(rooms)} room problem(s)")
        failed |= bool(rooms)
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
