#!/usr/bin/env python3
"""Rewrite the published numbers from what the commands print.

The experiment rows of README.md and docs/RESULTS.md ("| `experiment ...")
get each number replaced by what `experiment` prints now, with the decimals
the row already shows; docs/RESULTS.md's three `identify --family` tables are
replaced by the printed ones. tests/readme.rs checks the same correspondence;
this script only saves doing it by hand after a change that moves them.

Usage: python3 scripts/regen-results.py [BINARY]   (default
target/release/compliance-display). Prints each changed row; prose that
quotes the numbers is not touched (grep for the old values).
"""
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BIN = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/release/compliance-display")
NUM = re.compile(r"\d+(?:\.\d+)?")
# Exit statuses a row's command may end with: 0 and 4 (an axis not rendered:
# the numbers still describe the run).
ACCEPTED = (0, 4)


def printed(args):
    with tempfile.TemporaryDirectory() as d:
        o = subprocess.run([BIN, "experiment", *args, "--out", d], capture_output=True, text=True, cwd=ROOT)
    if o.returncode not in ACCEPTED:
        sys.exit(f"{args}: exit {o.returncode}\n{o.stdout}{o.stderr}")
    values = []
    for prefix in ("stiffness RMS error", "force estimate RMS", "K_"):
        line = next(l for l in o.stdout.splitlines() if l.startswith(prefix))
        values += [float(x) for x in NUM.findall(line[len(prefix):])]
    return values[:4] + values[4:6]


def rewrite_cell(cell, values, skip_3d):
    out, used = [], 0
    pos = 0
    for m in NUM.finditer(cell):
        text = m.group(0)
        if skip_3d and text == "3" and cell[m.end():m.end() + 2] == "-D":
            continue
        decimals = len(text.split(".")[1]) if "." in text else 0
        out.append(cell[pos:m.start()])
        out.append(f"{values[used]:.{decimals}f}")
        used += 1
        pos = m.end()
    out.append(cell[pos:])
    return "".join(out), used


def experiment_rows(path, cache):
    text = path.read_text()
    lines = text.split("\n")
    for i, row in enumerate(lines):
        if not row.startswith("| `experiment "):
            continue
        cells = row.split("|")
        command = cells[1].strip().strip("`")
        if command not in cache:
            cache[command] = printed(command.split()[1:])
        v = cache[command]
        c2, n2 = rewrite_cell(cells[2], v[0:2], False)
        c3, n3 = rewrite_cell(cells[3], v[2:4], True)
        c4, n4 = rewrite_cell(cells[4], v[4:6], False)
        assert (n2, n3, n4) == (2, 2, 2), row
        cells[2], cells[3], cells[4] = c2, c3, c4
        new = "|".join(cells)
        if new != row:
            print(f"{path.name}: {row}\n{' ' * len(path.name)}  {new}")
            lines[i] = new
    path.write_text("\n".join(lines))


def table(lines, header):
    start = next((i for i, l in enumerate(lines) if l.startswith(header)), None)
    if start is None:
        return None, None
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return start, end


def family_tables(path):
    o = subprocess.run([BIN, "identify", "--family"], capture_output=True, text=True, cwd=ROOT)
    if o.returncode != 0:
        sys.exit(f"identify --family: exit {o.returncode}\n{o.stdout}{o.stderr}")
    out = [l.rstrip() for l in o.stdout.splitlines()]
    lines = path.read_text().split("\n")
    for header in ("| variant | mass m", "| variant | friction law",
                   "| variant | force estimate RMS, identified (true model): Eq. 5"):
        ps, pe = table(out, header)
        ds, de = table(lines, header)
        if ps is None or ds is None:
            sys.exit(f"{header}: table missing ({'printed' if ps is None else path.name})")
        if lines[ds:de] != out[ps:pe]:
            print(f"{path.name}: table '{header}' replaced ({de - ds} -> {pe - ps} rows)")
            lines[ds:de] = out[ps:pe]
    path.write_text("\n".join(lines))


if __name__ == "__main__":
    cache = {}
    for name in ("README.md", "docs/RESULTS.md"):
        experiment_rows(ROOT / name, cache)
    family_tables(ROOT / "docs/RESULTS.md")
