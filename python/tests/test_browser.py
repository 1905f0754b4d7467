"""`compliance-display serve` in a real browser: Debian's chromium, driven
headless by its chromedriver through Selenium (the test command installs
both; no browser is downloaded). Opens the page, waits for frames, drags on
the 3D view and sees /api/state's fingertip move, checks that a second
window watches the same session (and sees who drives), and saves the
screenshot (as screenshots/browser.png with UPDATE_SCREENSHOTS=1)."""

import json
import math
import os
import pathlib
import shutil
import subprocess
import tempfile
import time
import urllib.request

import pytest

from conftest import ROOT, require

CHROMEDRIVER = "/usr/bin/chromedriver"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run",
         "--window-size=1400,900", "--disable-renderer-backgrounding",
         "--disable-background-timer-throttling", "--disable-backgrounding-occluded-windows"]
SIZE = (1280, 720)


@pytest.fixture
def server(cli, tmp_path):
    errors = open(tmp_path / "serve.stderr", "w+")
    p = subprocess.Popen([str(cli), "serve", "--port", "0", "--size", f"{SIZE[0]}x{SIZE[1]}", "--fps", "20"],
                         stdout=subprocess.PIPE, stderr=errors, text=True)
    url = None
    deadline = time.time() + 120
    while time.time() < deadline:
        line = p.stdout.readline()
        if not line:
            break
        if line.startswith("serve: http://"):
            url = line.split(" ", 1)[1].strip()
            break
    if url is None:
        p.kill()
        p.wait()
        errors.seek(0)
        why = errors.read()
        if "no GPU adapter" in why and os.environ.get("ALLOW_NO_GPU") == "1":
            pytest.skip(f"no GPU adapter: {why}")
        pytest.fail(f"serve printed no URL: {why}")
    yield url
    p.terminate()
    try:
        assert p.wait(timeout=10) == 0, "serve exits 0 after SIGTERM"
    finally:
        if p.poll() is None:
            p.kill()
        errors.close()


def state(url):
    with urllib.request.urlopen(url.rstrip("/") + "/api/state", timeout=10) as r:
        return json.load(r)


@pytest.fixture
def browser():
    require(shutil.which("chromium") and os.path.exists(CHROMEDRIVER), "chromium and chromium-driver (apt)")
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        require(False, "selenium (pip)")
    profile = tempfile.mkdtemp(prefix="cd-chromium-")
    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium")
    for f in FLAGS + [f"--user-data-dir={profile}"]:
        opts.add_argument(f)
    d = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    d.set_script_timeout(30)
    yield d
    d.quit()
    shutil.rmtree(profile, ignore_errors=True)


def shown(d):
    return d.execute_script("return window.complianceDisplay || null")


def wait_frames(d, at_least, timeout=90):
    deadline = time.time() + timeout
    while time.time() < deadline:
        s = shown(d)
        if s and s["frames"] >= at_least:
            return s
        time.sleep(0.2)
    pytest.fail(f"fewer than {at_least} frames within {timeout} s: {shown(d)}")


def test_the_page_streams_the_app_takes_a_drag_and_two_windows_share_it(server, browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    d = browser
    d.get(server)
    first = wait_frames(d, 3)
    canvas = d.find_element(By.ID, "view")
    w, h = canvas.size["width"], canvas.size["height"]
    assert (w, h) == SIZE, f"shown pixel for pixel at 1400x900: {w}x{h}"
    main = d.current_window_handle
    # A second window on the same session.
    d.switch_to.new_window("window")
    d.get(server)
    wait_frames(d, 3)
    second = d.current_window_handle
    d.switch_to.window(main)

    before = state(server)
    # Press on the platform (the 3D view's centre) and drag a circle of 60 px.
    ox, oy = VIEW_OFFSET
    chain = ActionChains(d, duration=50)
    chain.move_to_element_with_offset(canvas, ox, oy).click_and_hold()
    for k in range(1, 25):
        a = k / 24 * 2 * math.pi
        chain.move_to_element_with_offset(canvas, int(ox + 60 * math.sin(a)), int(oy - 60 + 60 * math.cos(a)))
        chain.pause(0.05)
    chain.perform()
    time.sleep(0.5)
    during = state(server)
    d.switch_to.window(second)
    watcher = shown(d)
    watcher_bar = d.find_element(By.ID, "drive").text
    d.switch_to.window(main)
    ActionChains(d).release().perform()
    me = shown(d)
    moved = math.dist(before["fingertip_mm"][:2], during["fingertip_mm"][:2])
    print(f"fingertip {before['fingertip_mm']} -> {during['fingertip_mm']} ({moved:.2f} mm in x, y); "
          f"driver during the drag {during['driver']}, me {me['you']}")
    assert during["driver"] == me["you"], "the dragging window drives"
    assert moved > 1.0, f"the drag moved the fingertip: {moved:.3f} mm"
    assert me["input"] > 0, "frames reflect this window's input"
    # The watching window saw the same session: who drove, and the same clock.
    assert me["you"] in watcher["drivers"], f"the second window saw the first drive: {watcher}"
    assert watcher["you"] != me["you"]
    assert watcher_bar == f"client {me['you']} drives (you watch)", f"the page says who drives: {watcher_bar!r}"
    assert abs(watcher["t_s"] - me["t_s"]) < 5.0, f"one session, one clock: {watcher['t_s']} vs {me['t_s']}"
    time.sleep(1.0)
    # The README's picture is rewritten only on request (as the screenshot tests' references).
    keep = os.environ.get("UPDATE_SCREENSHOTS") == "1"
    out = ROOT / "screenshots" / "browser.png" if keep else tmp_path / "browser.png"
    d.save_screenshot(str(out))
    assert out.stat().st_size > 50_000, "a real screenshot"
    print(f"saved {out}; {me['frames']} frames shown, t = {me['t_s']:.1f} s")


# Where the platform is, from the canvas centre (px), at 1280x720.
VIEW_OFFSET = (0, -60)
