"""`record` writes what the CLI's `record` writes, and nothing on an error."""

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
from PIL import Image

import compliance_display as cd

from conftest import gpu_or_skip, require, run_cli

SIZE = (320, 180)
FPS = 10
DURATION_S = 0.8  # 8 frames


def recorded(*args, **kw):
    try:
        return cd.record(*args, **kw)
    except RuntimeError as e:
        if "GPU adapter" in str(e):
            gpu_or_skip(e)
        raise


def frames_of(path):
    """Every frame of an animated GIF or APNG as (h, w, 4) uint8, composited
    (Pillow applies each frame's disposal, blending and transparency)."""
    im = Image.open(path)
    out = []
    for k in range(im.n_frames):
        im.seek(k)
        out.append(np.asarray(im.convert("RGBA")))
    return out


def listing(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("ext", ["gif", "png"])
def test_record_equals_the_cli_record(cli, tmp_path, ext):
    mine, theirs = tmp_path / f"py.{ext}", tmp_path / f"cli.{ext}"
    result = recorded(cd.Scenario.load("fig7"), mine, DURATION_S, fps=FPS, size=SIZE)
    run_cli(cli, "record", "--scenario", "fig7", "--duration", str(DURATION_S), "--fps", str(FPS),
            "--size", f"{SIZE[0]}x{SIZE[1]}", "--out", str(theirs))
    assert result == {"path": str(mine), "format": {"gif": "gif", "png": "apng"}[ext], "frames": 8,
                      "bytes": mine.stat().st_size, "fps": FPS, "size": SIZE, "duration_s": 0.8}
    a, b = frames_of(mine), frames_of(theirs)
    assert len(a) == len(b) == 8
    for k, (x, y) in enumerate(zip(a, b)):
        assert x.shape == (SIZE[1], SIZE[0], 4)
        assert np.array_equal(x, y), f"frame {k}: {np.count_nonzero((x != y).any(axis=2))} pixels differ"
    assert mine.read_bytes() == theirs.read_bytes()
    assert len(np.unique(a[-1].reshape(-1, 4), axis=0)) > 50, "a blank frame"
    assert not np.array_equal(a[0], a[-1]), "the recording does not move"
    assert listing(tmp_path) == sorted([mine.name, theirs.name])


def test_apng_frame_k_is_the_render_at_k_over_fps(tmp_path):
    """Frame k shows t = k / fps, pixel for pixel (APNG is lossless)."""
    out = tmp_path / "a.png"
    recorded("fig7", out, DURATION_S, fps=FPS, size=SIZE, view="top", map=False)
    frames = frames_of(out)
    sim = cd.Simulation(cd.Scenario.load("fig7"))
    for k in (0, 3, 7):
        sim.step(round(k / FPS / sim.sample_period_s) - sim.ticks)
        expected = cd.render(sim, size=SIZE, view="top", map=False)
        assert np.array_equal(frames[k], expected), f"frame {k}"


def test_a_simulation_is_recorded_from_its_time_and_left_as_it_was(tmp_path):
    sim = cd.Simulation(cd.Scenario.load("fig8"))
    sim.step(50)  # 0.5 s
    before = sim.sample()
    out = tmp_path / "s.png"
    result = recorded(sim, out, 0.3, fps=FPS, size=SIZE)
    assert result["frames"] == 3
    assert sim.sample() == before, "record moved the simulation"
    frames = frames_of(out)
    assert np.array_equal(frames[0], cd.render(sim, size=SIZE))
    sim.step(20)  # frame 2: t = 0.5 + 2 / 10 s
    assert np.array_equal(frames[2], cd.render(sim, size=SIZE))


def test_frames_dir_holds_every_frame(tmp_path):
    out, frames = tmp_path / "r.gif", tmp_path / "frames"
    recorded("fig7", out, 0.3, fps=FPS, size=SIZE, frames_dir=frames)
    assert listing(frames) == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    first = np.asarray(Image.open(frames / "frame_00000.png").convert("RGBA"))
    assert np.array_equal(first, cd.render(cd.Simulation(cd.Scenario.load("fig7")), size=SIZE))


def test_replay_equals_the_cli_replay(cli, tmp_path):
    toml = tmp_path / "short.toml"
    toml.write_text(cd.Scenario.load("fig7").replace(experiment_settle_s=0.5, duration_s=1.0).to_toml())
    run_cli(cli, "experiment", str(toml), "--out", str(tmp_path))
    (csv,) = tmp_path.glob("*.csv")
    mine, theirs = tmp_path / "py.png", tmp_path / "cli.png"
    result = recorded(str(toml), mine, fps=FPS, size=SIZE, replay=csv)
    run_cli(cli, "record", "--replay", str(csv), "--scenario", str(toml), "--fps", str(FPS),
            "--size", f"{SIZE[0]}x{SIZE[1]}", "--out", str(theirs))
    assert result["frames"] == 11  # the log's 1.01 s
    assert mine.read_bytes() == theirs.read_bytes()
    with pytest.raises(ValueError, match="duration_s"):
        cd.record(str(toml), tmp_path / "long.gif", 5.0, replay=csv)
    assert not (tmp_path / "long.gif").exists()


def test_mp4_through_ffmpeg(tmp_path):
    require(shutil.which("ffmpeg") is not None, "ffmpeg")
    out = tmp_path / "r.mp4"
    result = recorded("fig7", out, 0.5, fps=FPS, size=(321, 181))  # odd: padded to even
    assert result["format"] == "mp4" and result["frames"] == 5
    head = out.read_bytes()[:12]
    assert head[4:8] == b"ftyp", head
    if shutil.which("ffprobe"):
        p = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                            "-show_entries", "stream=nb_read_frames,width,height", "-of", "csv=p=0",
                            str(out)], capture_output=True, text=True, check=True)
        assert p.stdout.strip() == "322,182,5", p.stdout
    assert listing(tmp_path) == ["r.mp4"]


def test_mp4_without_ffmpeg_says_so_and_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path / "no-such-bin"))
    with pytest.raises(RuntimeError, match="needs ffmpeg.*apt-get install ffmpeg"):
        cd.record("fig7", tmp_path / "r.mp4", 0.3, fps=FPS, size=SIZE)
    assert listing(tmp_path) == []


@pytest.mark.parametrize("kw,error,name", [
    ({"path": "r.avi"}, ValueError, "path"),
    ({"path": "r"}, ValueError, "path"),
    ({"fps": 0}, ValueError, "fps"),
    ({"fps": 121}, ValueError, "fps"),
    ({"fps": -3}, ValueError, "fps"),
    ({"size": (0, 10)}, ValueError, "size"),
    ({"size": (4000, 4000)}, ValueError, "size"),
    ({"duration_s": 0.0}, ValueError, "duration_s"),
    ({"duration_s": float("nan")}, ValueError, "duration_s"),
    ({"duration_s": 601.0}, ValueError, "duration_s"),
    ({"view": "sideways"}, ValueError, "view"),
    ({"camera": (0.0, 100.0, 200.0)}, ValueError, "camera"),
    ({"path": "missing/r.gif"}, FileNotFoundError, "path"),
])
def test_bad_arguments_name_the_argument_and_write_nothing(tmp_path, kw, error, name):
    args = {"path": "r.gif", "duration_s": 0.3, "fps": FPS, "size": SIZE} | kw
    args["path"] = tmp_path / args["path"]
    with pytest.raises(error, match=f"^{name}: "):
        cd.record("fig7", **args)
    assert listing(tmp_path) == []


def test_bad_sources(tmp_path):
    with pytest.raises(TypeError, match="source"):
        cd.record(3, tmp_path / "r.gif", 0.3)
    with pytest.raises(TypeError, match="source"):
        cd.record(None, tmp_path / "r.gif", 0.3)
    with pytest.raises(cd.ScenarioError):
        cd.record("no-such-scenario", tmp_path / "r.gif", 0.3)
    with pytest.raises(ValueError, match="^path: .*overwrite"):
        toml = tmp_path / "s.gif"
        toml.write_text(cd.Scenario.load("fig7").to_toml())
        cd.record(str(toml), toml, 0.3)
    assert listing(tmp_path) == ["s.gif"]


def test_the_gil_is_released_while_recording(tmp_path):
    done = []
    t = threading.Thread(target=lambda: done.append(recorded("fig7", tmp_path / "r.png", 1.0, fps=FPS, size=SIZE)))
    t.start()
    spins = 0
    while t.is_alive():
        spins += 1
    t.join()
    assert done and done[0]["frames"] == 10
    assert spins > 10_000, f"the main thread ran only {spins} loops during the recording"


def test_ctrl_c_stops_and_leaves_no_file(tmp_path):
    # Python keeps SIGINT ignored when it starts with it ignored (a job
    # started in the background by a non-interactive shell, as CI may be):
    # install the handler a terminal's Python has, so Ctrl-C raises.
    script = textwrap.dedent(f"""
        import signal
        signal.signal(signal.SIGINT, signal.default_int_handler)
        import compliance_display as cd
        cd.record("explore", {str(tmp_path / "r.png")!r}, 60.0, fps=30, size=(320, 180))
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE, text=True)
    started = time.monotonic()
    while not any(n.startswith(".partial-") for n in listing(tmp_path)):
        assert p.poll() is None and time.monotonic() - started < 60, "the recording never started"
        time.sleep(0.02)
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    if "GPU adapter" in err and os.environ.get("ALLOW_NO_GPU") == "1":
        pytest.skip("no GPU adapter")
    assert p.returncode != 0 and "KeyboardInterrupt" in err, err
    assert listing(tmp_path) == []
