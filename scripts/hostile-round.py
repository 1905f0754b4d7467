#!/usr/bin/env python3
"""A round of hostile inputs against the release binary (issue 29's
classes, with values of its own), and the count handled well.

usage: scripts/hostile-round.py [--only SUBSTRING] [--list]
       HOSTILE_BIN=path/to/compliance-display scripts/hostile-round.py

Each case runs the binary (target/release/compliance-display; gui cases
under xvfb-run) in a fresh folder and is handled well when:

- it ends within its time limit (no hang), without a panic (no exit status
  101 or 134, no "panicked" on stderr) and without a raw control character
  on stderr;
- its expectation holds: refused (non-zero exit, every needle on stderr),
  flagged (exit 3, an invalid run), warned (a needle on stderr), or ok;
- no `.partial-compliance-display-*` file is left anywhere in the folder
  and every input file is unchanged.

Prints one line per case that is not handled well and the count by class.
Exit status 1 when any case is not handled well.
"""
import hashlib
import os
import pathlib
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
# HOSTILE_BIN: another build to hold to the same cases (e.g. the base branch's).
BIN = pathlib.Path(os.environ.get("HOSTILE_BIN", ROOT / "target" / "release" / "compliance-display"))
FIG7 = (ROOT / "assets" / "scenarios" / "fig7.toml").read_text()
EXPLORE = (ROOT / "assets" / "scenarios" / "explore.toml").read_text()


def variant(base, changes=None, add="", drop=()):
    """`base` with `section.key = value` lines replaced (or added to their
    section), `drop`ped keys removed and `add` appended."""
    changes = dict(changes or {})
    out, section = [], ""
    lines = base.splitlines()
    seen = set()
    for line in lines:
        t = line.strip()
        m = re.match(r"^\[+([^\]]+)\]+$", t)
        if m:
            # Keys of the section just ended that it did not have.
            for k, v in changes.items():
                sec, _, key = k.rpartition(".")
                if sec == section and k not in seen:
                    out.append(f"{key} = {v}")
                    seen.add(k)
            section = m.group(1).strip()
            out.append(line)
            continue
        m = re.match(r"^([A-Za-z_]+)\s*=", t)
        if m:
            full = f"{section}.{m.group(1)}" if section else m.group(1)
            if full in drop:
                continue
            if full in changes and full not in seen:
                out.append(f"{m.group(1)} = {changes[full]}")
                seen.add(full)
                continue
        out.append(line)
    for k, v in changes.items():
        if k not in seen:
            sec, _, key = k.rpartition(".")
            if sec == section or not sec:
                out.append(f"{key} = {v}")
            else:
                out.append(f"[{sec}]\n{key} = {v}")
    return "\n".join(out) + "\n" + add


def short(text, seconds=10.0):
    """A shorter run of `text` (10 s, settling 1 s)."""
    return variant(text, {"duration_s": seconds, "experiment.settle_s": 1.0})


CASES = []


def case(cls, name, args, expect, needles=(), files=None, setup=None, timeout=60,
         gui=False, env=None, signal_after=None, stdout=None, stderr=None):
    CASES.append(dict(cls=cls, name=name, args=args, expect=expect, needles=needles,
                      files=files or {}, setup=setup, timeout=timeout, gui=gui,
                      env=env or {}, signal_after=signal_after, stdout=stdout,
                      stderr=stderr))


def toml_case(cls, name, text, expect, needles=(), cmd="experiment", timeout=60):
    args = {"experiment": ["experiment", "s.toml", "--out", "o"],
            "stability": ["stability", "--scenario", "s.toml", "--out", "o"],
            "render": ["render", "--scenario", "s.toml", "--time", "1", "--out", "r.png"]}[cmd]
    case(cls, name, args, expect, needles, files={"s.toml": text}, timeout=timeout)


# ---------------------------------------------------------------- class 1
C1 = "1 input overwritten"
case(C1, "stability scenario named like its figure",
     ["stability", "--scenario", "o/stability.png", "--out", "o"], "refused", ["overwrite"],
     files={"o/stability.png": FIG7})
case(C1, "stability scenario reached through ./ and ..",
     ["stability", "--scenario", "o/../o/./stability.csv", "--out", "o/."], "refused",
     ["overwrite"], files={"o/stability.csv": FIG7})
case(C1, "experiment scenario named like its CSV",
     ["experiment", "o/hx.csv", "--out", "o"], "refused", ["overwrite"],
     files={"o/hx.csv": variant(FIG7, {"name": '"hx"'})})
case(C1, "experiment scenario named like its figure",
     ["experiment", "o/hy.png", "--out", "o/"], "refused", ["overwrite"],
     files={"o/hy.png": variant(FIG7, {"name": '"hy"'})})
case(C1, "render over its scenario", ["render", "--scenario", "sc.png", "--time", "1",
     "--out", "./sc.png"], "refused", ["overwrite"], files={"sc.png": FIG7})
case(C1, "render over its replay", ["render", "--replay", "log.png", "--scenario", "fig7",
     "--time", "1", "--out", "log.png"], "refused", ["overwrite"], files={"log.png": "t_s\n"})
case(C1, "record over its scenario", ["record", "--scenario", "s2.gif", "--out", "s2.gif",
     "--duration", "0.2"], "refused", ["overwrite"], files={"s2.gif": EXPLORE})
case(C1, "record over one of its frames (folder exists)",
     ["record", "--out", "clip/frame_00003.png", "--frames", "clip", "--duration", "0.2"],
     "refused", ["frame"], files={"clip/keep.txt": "x"})
case(C1, "record over one of its frames (new folder, via ..)",
     ["record", "--out", "new/../new/frame_00000.png", "--frames", "new", "--duration",
      "0.2"], "refused", ["frame"])
case(C1, "gui screenshot over its scenario",
     ["gui", "--frames", "3", "--scenario", "g.png", "--screenshot", "./g.png"], "refused",
     ["overwrite"], files={"g.png": FIG7})
case(C1, "gui record and screenshot one file",
     ["gui", "--frames", "3", "--record", "v.png", "--screenshot", "./v.png"], "refused",
     ["--record", "--screenshot"])
case(C1, "gui record over its compare log",
     ["gui", "--frames", "3", "--compare", "cmp.gif", "--record", "cmp.gif"], "refused",
     ["overwrite"], files={"cmp.gif": "t_s\n"})


def symlinked_scenario(d):
    (d / "o").mkdir(exist_ok=True)
    (d / "o" / "stability.csv").write_text(FIG7)
    os.symlink(d / "o" / "stability.csv", d / "link.toml")


case(C1, "stability scenario a symlink to its CSV",
     ["stability", "--scenario", "link.toml", "--out", "o"], "refused", ["overwrite"],
     setup=symlinked_scenario)

# ---------------------------------------------------------------- class 2
C2 = "2 unbounded read"
for dev in ["/dev/urandom", "/dev/null", "/dev/zero"]:
    case(C2, f"experiment {dev}", ["experiment", dev, "--out", "o"], "refused",
         ["not a regular file"], timeout=20)


def fifo(name):
    def make(d):
        os.mkfifo(d / name)
    return make


case(C2, "experiment a FIFO", ["experiment", "p.toml", "--out", "o"], "refused",
     ["FIFO"], setup=fifo("p.toml"), timeout=20)


def link_to(name, target):
    def make(d):
        os.symlink(target, d / name)
    return make


case(C2, "experiment a symlink to /dev/urandom", ["experiment", "u.toml", "--out", "o"],
     "refused", ["not a regular file"], setup=link_to("u.toml", "/dev/urandom"), timeout=20)
case(C2, "experiment a folder named .toml", ["experiment", "dir.toml", "--out", "o"],
     "refused", ["folder"], setup=lambda d: (d / "dir.toml").mkdir(), timeout=20)
case(C2, "experiment 3 MiB of comments", ["experiment", "big.toml", "--out", "o"],
     "refused", ["bytes"], files={"big.toml": "# " + "x" * (3 << 20) + "\n" + FIG7}, timeout=30)
case(C2, "render --replay /dev/urandom", ["render", "--replay", "/dev/urandom",
     "--scenario", "fig7", "--time", "1", "--out", "r.png"], "refused",
     ["not a regular file"], timeout=20)
case(C2, "render --replay a FIFO", ["render", "--replay", "f.csv", "--scenario", "fig7",
     "--time", "1", "--out", "r.png"], "refused", ["FIFO"], setup=fifo("f.csv"), timeout=20)
case(C2, "record --replay /dev/zero", ["record", "--replay", "/dev/zero", "--scenario",
     "fig7", "--out", "r.gif"], "refused", ["not a regular file"], timeout=20)
case(C2, "gui --replay a symlink to /dev/zero", ["gui", "--frames", "3", "--replay",
     "z.csv", "--scenario", "fig7"], "refused", ["not a regular file"], setup=link_to("z.csv", "/dev/zero"),
     timeout=20)
case(C2, "replay 2 MiB without a line break", ["render", "--replay", "one.csv",
     "--scenario", "fig7", "--time", "1", "--out", "r.png"], "refused", ["line 1"],
     files={"one.csv": "\0" * (2 << 20)}, timeout=30)


def settings(text=None, link=None):
    def make(d):
        cfg = d / "cfg" / "compliance-display"
        cfg.mkdir(parents=True)
        if link:
            os.symlink(link, cfg / "settings.toml")
        else:
            (cfg / "settings.toml").write_text(text)
        if text and "fifo" in text:
            os.mkfifo(d / "last.fifo")
    return make


SETTINGS = """version = {v}
last_scenario = "{last}"
output_folder = "shots"
[camera]
yaw_rad = 0.5
pitch_rad = 0.4
distance_m = 0.3
fov_y_rad = 0.8
target_m = [0.0, 0.0, 0.05]
[layout]
setup_width_pt = {w}
readouts_width_pt = 260.0
plots_height_pt = 180.0
render_scale = {scale}
hud_numbers = true
"""


def settings_version():
    src = (ROOT / "src" / "app" / "settings.rs").read_text()
    m = re.search(r"const VERSION: u32 = (\d+);", src)
    return int(m.group(1)) if m else 1


V = settings_version()
GUI_ENV = lambda d: {"XDG_CONFIG_HOME": str(d / "cfg")}
case(C2, "settings.toml a symlink to /dev/urandom", ["gui"], "warned",
     ["ignoring settings file", "not a regular file"], setup=settings(link="/dev/urandom"),
     gui=True, env="cfg", signal_after=(signal.SIGTERM, 12), timeout=40)
case(C2, "last_scenario a FIFO", ["gui"], "warned", ["last scenario", "FIFO"],
     setup=settings(SETTINGS.format(v=V, last="last.fifo", w=300.0, scale=0.75)),
     gui=True, env="cfg", signal_after=(signal.SIGTERM, 12), timeout=40)
case(C2, "last_scenario missing", ["gui"], "warned", ["last scenario"],
     setup=settings(SETTINGS.format(v=V, last="gone/away.toml", w=300.0, scale=0.75)),
     gui=True, env="cfg", signal_after=(signal.SIGTERM, 12), timeout=40)
case(C2, "layout out of range", ["gui"], "warned", ["panel sizes", "render_scale"],
     setup=settings(SETTINGS.format(v=V, last="fig7", w=9e9, scale=7.5)),
     gui=True, env="cfg", signal_after=(signal.SIGTERM, 12), timeout=40)

# ---------------------------------------------------------------- class 3
C3 = "3 run length"
toml_case(C3, "5e4 s at 0.2 ms", variant(FIG7, {"duration_s": "5e4",
          "control.sample_period_ms": 0.2}), "refused", ["duration_s", "ticks"])
toml_case(C3, "2e4 s at 1 ms", variant(FIG7, {"duration_s": "2e4",
          "control.sample_period_ms": 1.0, "control.plant_substeps": 1}), "refused",
          ["ticks"])
toml_case(C3, "0.07 s at 10 ms", variant(FIG7, {"duration_s": 0.07,
          "experiment.settle_s": 0.0}), "refused", ["duration_s", "ticks"])
toml_case(C3, "1e-250 s", variant(FIG7, {"duration_s": "1e-250",
          "experiment.settle_s": 0.0}), "refused", ["duration_s", "1e-250"])
toml_case(C3, "stability of 0.05 s", variant(FIG7, {"duration_s": 0.05,
          "experiment.settle_s": 0.0}), "refused", ["ticks"], cmd="stability")
case(C3, "gui --frames 9999999", ["gui", "--frames", "9999999"], "refused", ["--frames"])
case(C3, "gui --frames u64::MAX", ["gui", "--frames", "18446744073709551615"], "refused",
     ["--frames"])
case(C3, "gui --frames 0", ["gui", "--frames", "0"], "refused", ["--frames"])
case(C3, "record --duration 900", ["record", "--out", "a.gif", "--duration", "900"],
     "refused", ["--duration"])

# ---------------------------------------------------------------- class 4
C4 = "4 signals"


def stalled_ffmpeg(d):
    b = d / "bin"
    b.mkdir()
    (b / "ffmpeg").write_text("#!/bin/sh\nsleep 600\n")
    (b / "ffmpeg").chmod(0o755)


STALL_ENV = "stall"
for sig in [signal.SIGTERM, signal.SIGINT, signal.SIGHUP]:
    case(C4, f"record mp4, ffmpeg stalled, {sig.name}",
         ["record", "--scenario", "explore", "--out", "a.mp4", "--duration", "4",
          "--size", "320x180"], "signalled", setup=stalled_ffmpeg, env=STALL_ENV,
         signal_after=(sig, 6), timeout=40)
for sig, fmt in [(signal.SIGTERM, "gif"), (signal.SIGINT, "mp4"), (signal.SIGHUP, "gif"),
                 (signal.SIGTERM, "mp4")]:
    case(C4, f"gui --record {fmt}, {sig.name}",
         ["gui", "--frames", "50000", "--record", f"g.{fmt}", "--size", "640x400"],
         "signalled", gui=True, signal_after=(sig, 14), timeout=60)
case(C4, "gui --record mp4, ffmpeg stalled, SIGTERM",
     ["gui", "--frames", "50000", "--record", "s.mp4", "--size", "640x400"], "signalled",
     setup=stalled_ffmpeg, env=STALL_ENV, gui=True, signal_after=(signal.SIGTERM, 14),
     timeout=60)
case(C4, "experiment, SIGHUP", ["experiment", "s.toml", "--out", "o"], "signalled",
     files={"s.toml": variant(FIG7, {"duration_s": 3000.0})},
     signal_after=(signal.SIGHUP, 3), timeout=40)

# ---------------------------------------------------------------- class 5
C5 = "5 panic"
SHORT7 = short(FIG7)
case(C5, "experiment, stdout closed", ["experiment", "s.toml", "--out", "o"], "quiet",
     files={"s.toml": SHORT7}, stdout="closed")
case(C5, "stability, stdout closed", ["stability", "--out", "o"], "quiet", stdout="closed",
     timeout=120)
case(C5, "identify, stdout closed", ["identify", "--scenario", "s.toml"], "quiet",
     files={"s.toml": short(FIG7, 30.0)}, stdout="closed", timeout=200)
case(C5, "experiment, stdout /dev/full", ["experiment", "s.toml", "--out", "o"],
     "refused", ["cannot write the output"], files={"s.toml": SHORT7}, stdout="full")
case(C5, "render, stdout /dev/full", ["render", "--time", "1", "--size", "64x48",
     "--out", "r.png"], "refused", ["cannot write the output"], stdout="full")
case(C5, "refused scenario, stderr /dev/full", ["experiment", "s.toml", "--out", "o"],
     "failed", files={"s.toml": variant(FIG7, {"plant.mass_kg": -4.0})}, stderr="full")
case(C5, "refused scenario, stdout and stderr /dev/full", ["experiment", "/dev/null"],
     "failed", stdout="full", stderr="full")
case(C5, "render --replay /dev/zero", ["render", "--replay", "/dev/zero", "--scenario",
     "fig7", "--time", "1", "--out", "r.png"], "refused", ["not a regular file"])

# ---------------------------------------------------------------- class 6
C6 = "6 wrong result called valid"
bad_values = [
    ("operator.coupling_stiffness_n_per_mm", "3e4"),
    ("operator.coupling_stiffness_n_per_mm", "101.0"),
    ("operator.coupling_damping_n_s_per_m", "7e9"),
    ("nominal.pressure_time_constant_ms", "2e-9"),
    ("nominal.pressure_time_constant_ms", "4e8"),
    ("nominal.mass_kg", "1e-7"),
    ("nominal.mass_kg", "5e6"),
    ("nominal.pressure_gain_kpa_per_v", "1e12"),
    ("nominal.velocity_length_mm", "1e-12"),
    ("plant.mass_kg", "3e-250"),
    ("plant.bore_mm", "8e5"),
    ("plant.supply_pressure_kpa", "6e9"),
    ("plant.viscous_n_s_per_m", "4e100"),
    ("control.observer_time_constant_ms", "5e-14"),
    ("control.observer_time_constant_ms", "2e7"),
    ("control.force_time_constant_ms", "1e-30"),
    ("stiffness.z_n_per_mm", "6e9"),
    ("stiffness.x_n_per_mm", "2e3"),
    ("stiffness.rotational_n_m_per_rad", "9e12"),
    ("operator.ramp_s", "500.0"),
]
for key, value in bad_values:
    toml_case(C6, f"{key} = {value}", variant(FIG7, {key: value}), "refused",
              [key, "plausible"])
toml_case(C6, "poles beyond Nyquist", variant(FIG7, {"control.reference_poles_rad_per_s":
          "[30.0, 30.0, 5e5]"}), "refused", ["reference_poles_rad_per_s[2]"])
toml_case(C6, "bump amplitude 3e9", FIG7.replace("amplitude_n_per_mm = 1.0",
          "amplitude_n_per_mm = 3e9"), "refused", ["amplitude_n_per_mm"])
toml_case(C6, "bump amplitude -8e4", FIG7.replace("amplitude_n_per_mm = 1.0",
          "amplitude_n_per_mm = -8e4"), "refused", ["stiffness", "positive definite"])
toml_case(C6, "bump amplitude -0.45 (K_z 0.05 at the peak)", FIG7.replace(
          "amplitude_n_per_mm = 1.0", "amplitude_n_per_mm = -0.45"), "ok")
arrays = [
    ("control.reference_poles_rad_per_s", "[30.0, 30.0, 30.0, 30.0, 30.0]", "5 values"),
    ("operator.centre_mm", "[0.0, 0.0, 0.0, 9.0]", "4 values"),
    ("operator.press_force_n", "[0.0, 0.0, -2.0, 1.0, 1.0]", "5 values"),
    ("operator.press_torque_n_m", "[0.0, 0.0, 0.0, 0.01]", "4 values"),
]
for key, value, needle in arrays:
    toml_case(C6, f"{key} too long", variant(FIG7, {key: value}), "refused", [key, needle])
MATRIX = "[" + ", ".join(["[" + ", ".join(["100.0" if r == c else "0.0" for c in range(6)])
                          + "]" for r in range(6)]) + "]"
MATRIX_5 = MATRIX.rsplit(", [", 1)[0] + "]"
MATRIX_7 = MATRIX.replace("0.0]", "0.0, 0.0]")
NO_DIAG = ("stiffness.x_n_per_mm", "stiffness.y_n_per_mm", "stiffness.z_n_per_mm",
           "stiffness.rotational_n_m_per_rad")
toml_case(C6, "matrix_si with 5 rows", variant(FIG7, {"stiffness.matrix_si": MATRIX_5},
          drop=NO_DIAG), "refused", ["matrix_si", "length 5"])
toml_case(C6, "matrix_si rows of 7", variant(FIG7, {"stiffness.matrix_si": MATRIX_7},
          drop=NO_DIAG), "refused", ["matrix_si[", "7 values"])
toml_case(C6, "matrix_si with x_n_per_mm = 0.25", variant(FIG7, {"stiffness.matrix_si":
          MATRIX, "stiffness.x_n_per_mm": 0.25}, drop=NO_DIAG[1:]), "refused",
          ["stiffness.x_n_per_mm", "matrix_si"])
toml_case(C6, "matrix_si with rotational = 75", variant(FIG7, {"stiffness.matrix_si":
          MATRIX, "stiffness.rotational_n_m_per_rad": 75.0}, drop=NO_DIAG[:3]), "refused",
          ["rotational_n_m_per_rad", "matrix_si"])
toml_case(C6, "matrix_si with the default diagonal keys (a fully written file)",
          variant(FIG7, {"stiffness.matrix_si": MATRIX}), "ok")
HOLD = FIG7.replace('kind = "reciprocate"', 'kind = "hold"')
toml_case(C6, "hold with amplitude and period", HOLD, "refused", ["hold"])
toml_case(C6, "amplitude 34 mm, beyond half the stroke", short(variant(FIG7, {
          "operator.motion.amplitude_mm": 34.0, "operator.motion.period_s": 5.0})), "warned",
          ["half the legs' stroke"])
toml_case(C6, "hold with a period only", re.sub(r"axis = \"y\"\namplitude_mm = 13.2\n", "",
          HOLD), "refused", ["operator.motion.period_s", "hold"])
toml_case(C6, "period of 3 ticks", variant(FIG7, {"operator.motion.period_s": 0.03}),
          "refused", ["period_s", "alias"])
toml_case(C6, "period 1e-200 s", variant(FIG7, {"operator.motion.period_s": "1e-200"}),
          "refused", ["period_s", "1e-200"])
RASTER = (ROOT / "assets" / "scenarios" / "explore.toml").read_text()
if "pass_s" in RASTER:
    toml_case(C6, "raster pass of 0.05 s", re.sub(r"pass_s = [0-9.e+-]+", "pass_s = 0.05",
              RASTER), "refused", ["pass_s", "alias"])
    toml_case(C6, "raster pass 2e-280 s", re.sub(r"pass_s = [0-9.e+-]+", "pass_s = 2e-280",
              RASTER), "refused", ["pass_s", "2e-280"])
toml_case(C6, "displayed_axis phi without a torque", short(variant(FIG7, {
          "experiment.displayed_axis": '"phi"'})), "warned", ["no torque"])
case(C6, "stability --coupling-n-per-mm 7e250", ["stability", "--coupling-n-per-mm",
     "7e250", "--out", "o"], "refused", ["7e250"])
case(C6, "stability --coupling-n-per-mm 250", ["stability", "--coupling-n-per-mm",
     "250", "--out", "o"], "refused", ["--coupling-n-per-mm"])
toml_case(C6, "stability, mass 4e-290", variant(FIG7, {"plant.mass_kg": "4e-290"}),
          "refused", ["plant.mass_kg"], cmd="stability")
case(C6, "render --time 150 on fig7 (100 s)", ["render", "--time", "150", "--out", "r.png"],
     "refused", ["past the end"])
case(C6, "render --time 33 on explore (20 s)", ["render", "--scenario", "explore",
     "--time", "33", "--out", "r.png"], "refused", ["past the end"])
case(C6, "COMPLIANCE_MSAA=16", ["render", "--time", "1", "--size", "64x48", "--out",
     "r.png"], "warned", ["COMPLIANCE_MSAA=16"], env={"COMPLIANCE_MSAA": "16"})
case(C6, "COMPLIANCE_MSAA=four", ["render", "--time", "1", "--size", "64x48", "--out",
     "r.png"], "warned", ["COMPLIANCE_MSAA=four"], env={"COMPLIANCE_MSAA": "four"})


def logged(edit=None, scenario="fig7", name="log.csv"):
    """A logged run of `scenario` (short), then `edit(rows)` of its rows."""
    def make(d):
        text = short((ROOT / "assets" / "scenarios" / f"{scenario}.toml").read_text(), 3.0)
        (d / "l.toml").write_text(text)
        subprocess.run([str(BIN), "experiment", "l.toml", "--out", "lo"], cwd=d,
                       capture_output=True, timeout=120)
        rows = (d / "lo" / f"{scenario}.csv").read_text().splitlines()
        if edit:
            rows = edit(rows)
        (d / name).write_text("\n".join(rows) + "\n")
    return make


def set_cell(column, value, row=40):
    def edit(rows):
        header = rows[0].split(",")
        k = header.index(column)
        cells = rows[row].split(",")
        cells[k] = value
        rows[row] = ",".join(cells)
        return rows
    return edit


case(C6, "fig8's log drawn with fig7", ["render", "--replay", "log.csv", "--scenario",
     "fig7", "--time", "1", "--out", "r.png"], "refused", ["another scenario"],
     setup=logged(scenario="fig8"), timeout=120)
case(C6, "replay pose x = 5e200 mm", ["render", "--replay", "log.csv", "--scenario",
     "fig7", "--time", "1", "--out", "r.png"], "refused", ["stroke"],
     setup=logged(set_cell("x_mm", "5e200")), timeout=120)
case(C6, "replay phi = 40 rad", ["render", "--replay", "log.csv", "--scenario", "fig7",
     "--time", "1", "--out", "r.png"], "refused", ["90 degrees"],
     setup=logged(set_cell("phi_rad", "40")), timeout=120)
case(C6, "replay z = -70 mm", ["render", "--replay", "log.csv", "--scenario", "fig7",
     "--time", "1", "--out", "r.png"], "refused", ["stroke"],
     setup=logged(set_cell("z_mm", "-70")), timeout=120)
case(C6, "replay k_model = -3", ["render", "--replay", "log.csv", "--scenario", "fig7",
     "--time", "1", "--out", "r.png"], "refused", ["k_model_n_per_mm"],
     setup=logged(set_cell("k_model_n_per_mm", "-3")), timeout=120)
case(C6, "replay k_model = 400", ["record", "--replay", "log.csv", "--scenario", "fig7",
     "--out", "r.gif"], "refused", ["k_model_n_per_mm"],
     setup=logged(set_cell("k_model_n_per_mm", "400")), timeout=120)

# ---------------------------------------------------------------- class 7
C7 = "7 the rest"
toml_case(C7, "mass 7e280 shown short", variant(FIG7, {"plant.mass_kg": "7e280"}),
          "refused", ["7e280"])
toml_case(C7, "stiffness -2e-300 shown short", variant(FIG7, {"stiffness.z_n_per_mm":
          "-2e-300"}), "refused", ["-2e-300"])
toml_case(C7, "escape in a key", FIG7 + '\n"\\u001b]0;pwned\\u0007x" = 1\n', "refused",
          ["\\u{1b}"])
toml_case(C7, "escape in the name", variant(FIG7, {"name": '"a\\u001b[2Jb"'}), "refused",
          ["name"])
case(C7, "escape in a path argument", ["experiment", "\x1b[31mred.toml", "--out", "o"],
     "refused", ["\\u{1b}"])
case(C7, "escape in a replay cell", ["render", "--replay", "log.csv", "--scenario", "fig7",
     "--time", "1", "--out", "r.png"], "refused", ["\\u{1b}"],
     setup=logged(set_cell("fx_true_n", "\x1b[5mboo")), timeout=120)
case(C7, "escape in --camera", ["render", "--camera", "\x1b[1m,1,1", "--out", "r.png"],
     "refused", ["camera"])
case(C7, "render --out .png", ["render", "--time", "1", "--out", ".png"], "refused",
     ["names no file"])
case(C7, "render --out dir/.PNG", ["render", "--time", "1", "--out", "o/.PNG"], "refused",
     ["names no file"], files={"o/x": ""})
case(C7, "--camera 3e200,0,200", ["render", "--camera", "3e200,0,200", "--out", "r.png"],
     "refused", ["3e200"])
case(C7, "--camera 0,0,8e45", ["render", "--camera", "0,0,8e45", "--out", "r.png"],
     "refused", ["8e45"])
case(C7, "gui --size 3000x100", ["gui", "--size", "3000x100"], "refused", ["--size"])
case(C7, "gui --size 500x3000", ["gui", "--size", "500x3000"], "refused", ["--size"])
case(C7, "stability --out /dev/full/x", ["stability", "--out", "/dev/full/x"], "refused",
     ["/dev/full"])


def run_case(c, keep=False):
    d = pathlib.Path(tempfile.mkdtemp(prefix="hostile-"))
    try:
        for name, text in c["files"].items():
            p = d / name
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text(text)
        if c["setup"]:
            c["setup"](d)
        before = {p: digest(p) for p in d.rglob("*") if p.is_file() and not p.is_symlink()}
        env = dict(os.environ)
        env.setdefault("RUST_LOG", "warn")
        if c["env"] == "cfg":
            env["XDG_CONFIG_HOME"] = str(d / "cfg")
        elif c["env"] == STALL_ENV:
            env["PATH"] = f"{d / 'bin'}:{env['PATH']}"
        else:
            env.update(c["env"])
        args = [str(BIN)] + c["args"]
        if c["gui"]:
            args = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24"] + args
        stdout = subprocess.PIPE
        stderr = subprocess.PIPE
        if c["stdout"] == "full":
            stdout = open("/dev/full", "w")
        if c["stderr"] == "full":
            stderr = open("/dev/full", "w")
        started = time.time()
        p = subprocess.Popen(args, cwd=d, env=env, stdout=stdout, stderr=stderr,
                             stdin=subprocess.DEVNULL, start_new_session=True)
        if c["stdout"] == "closed":
            p.stdout.close()
        hung = False
        try:
            if c["signal_after"]:
                sig, after = c["signal_after"]
                try:
                    p.wait(timeout=after)
                except subprocess.TimeoutExpired:
                    target = p.pid
                    if c["gui"]:
                        # The binary under xvfb-run: signal it, not the wrapper.
                        out = subprocess.run(["pgrep", "-s", str(p.pid), "-f", str(BIN)],
                                             capture_output=True, text=True).stdout.split()
                        target = int(out[-1]) if out else p.pid
                    os.kill(target, sig)
            _, err = p.communicate(timeout=c["timeout"]) if stderr == subprocess.PIPE else (
                None, p.wait(timeout=c["timeout"]) and b"")
        except subprocess.TimeoutExpired:
            hung = True
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
            err = b""
        wall = time.time() - started
        err = (err or b"").decode("utf-8", "replace") if isinstance(err, bytes) else ""
        rc = p.returncode
        problems = []
        if hung:
            problems.append(f"hung past {c['timeout']} s")
        if rc in (101, 134, -6) or "panicked" in err:
            problems.append(f"panic (rc {rc})")
        if any(ch in err for ch in "\x1b\x07\x9b\r"):
            problems.append("raw control character on stderr")
        e = c["expect"]
        if not hung:
            if e == "refused" and (rc == 0 or not all(n in err for n in c["needles"])):
                problems.append(f"not refused with {c['needles']} (rc {rc}): {err[-300:]!r}")
            if e == "failed" and rc == 0:
                problems.append("exit 0")
            if e == "warned" and not all(n in err for n in c["needles"]):
                problems.append(f"no warning {c['needles']} (rc {rc}): {err[-300:]!r}")
            if e == "quiet" and (rc not in (0, 141) or err.strip()):
                problems.append(f"not quiet (rc {rc}): {err[-300:]!r}")
            if e == "signalled" and (rc == 0 or wall > c["signal_after"][1] + 20):
                problems.append(f"rc {rc} after {wall:.1f} s")
        left = [str(q.relative_to(d)) for q in d.rglob(".partial-compliance-display-*")]
        if left:
            problems.append(f"left {left}")
        if e == "signalled":
            made = [q.name for q in d.glob("*") if q.suffix in (".gif", ".mp4")]
            if made:
                problems.append(f"wrote {made} after the signal")
        for q, h in before.items():
            if not q.exists() or digest(q) != h:
                problems.append(f"input {q.relative_to(d)} changed")
        return problems, wall
    finally:
        if not keep:
            shutil.rmtree(d, ignore_errors=True)


def digest(p):
    try:
        return hashlib.sha256(p.read_bytes()).hexdigest()
    except OSError:
        return None


def main():
    only = None
    if "--only" in sys.argv:
        only = sys.argv[sys.argv.index("--only") + 1]
    cases = [c for c in CASES if not only or only in c["name"] or only in c["cls"]]
    if "--list" in sys.argv:
        for c in cases:
            print(f"{c['cls']:32} {c['name']}")
        print(len(cases), "cases")
        return 0
    by_class = {}
    bad = 0
    for c in cases:
        problems, wall = run_case(c)
        ok, total = by_class.get(c["cls"], (0, 0))
        by_class[c["cls"]] = (ok + (not problems), total + 1)
        if problems:
            bad += 1
            print(f"NOT WELL  [{c['cls']}] {c['name']} ({wall:.1f} s): {'; '.join(problems)}",
                  flush=True)
        else:
            print(f"ok        [{c['cls']}] {c['name']} ({wall:.1f} s)", flush=True)
    print()
    for cls in sorted(by_class):
        ok, total = by_class[cls]
        print(f"{cls:32} {ok}/{total}")
    total = sum(t for _, t in by_class.values())
    print(f"handled well: {total - bad} of {total}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
