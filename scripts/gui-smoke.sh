#!/usr/bin/env bash
# Smoke test of the desktop app in a real (virtual) window: runs 120 frames of
# the scripted drag under Xvfb, captures the final window frame to PNG and
# fails unless the PNG exists and is clearly not blank. The binary itself
# measures the image (distinct colours, luma spread) and exits non-zero on a
# blank frame; this script checks its output and the file again.
#
# Both ways of presenting are run with the lean UI painter (the default on a
# software adapter): softbuffer (the default on a software adapter such as
# lavapipe; the app also reads the window back from the X server and fails
# unless it shows exactly the captured frame) and the wgpu surface (the
# default on GPUs). egui-wgpu's painter (the default on GPUs) is run once more
# through softbuffer, with 20 frames only: on lavapipe it is slow. The two
# 120-frame runs must end in the same simulated state.
set -euo pipefail
cd "$(dirname "$0")/.."

bin=target/release/compliance-display
if [ ! -x "$bin" ]; then
  cargo build --release --locked
fi
command -v xvfb-run >/dev/null 2>&1 || { echo "gui-smoke: xvfb-run not found (apt-get install xvfb xauth)" >&2; exit 1; }

# Each run: present path, UI painter, frames.
for run in "softbuffer lean 120" "surface lean 120" "softbuffer egui-wgpu 20"; do
  read -r path painter frames <<<"$run"
  name=$path
  [ "$painter" = lean ] || name=$path-$painter
  png=target/gui-smoke-$name.png
  gif=target/gui-smoke-$name.gif
  log=target/gui-smoke-$name.log
  rm -f "$png" "$gif"
  status=0
  COMPLIANCE_PRESENT=$path COMPLIANCE_PAINTER=$painter timeout 300 xvfb-run -a -s "-screen 0 1280x800x24" \
    "$bin" gui --frames "$frames" --screenshot "$png" --record "$gif" >"$log" 2>&1 || status=$?
  cat "$log" | grep -v ' WARN ' || true

  if [ "$status" -ne 0 ]; then
    echo "gui-smoke [$name]: FAILED: the app exited with status $status" >&2
    exit 1
  fi
  if [ ! -s "$png" ]; then
    echo "gui-smoke [$name]: FAILED: $png was not written" >&2
    exit 1
  fi
  size=$(stat -c %s "$png")
  # A uniform 1280x720 PNG compresses to a few kilobytes; a real frame is far larger.
  if [ "$size" -lt 50000 ]; then
    echo "gui-smoke [$name]: FAILED: $png is only $size bytes (blank frame?)" >&2
    exit 1
  fi
  stats=$(grep -E '^screenshot: ' "$log" || true)
  colours=$(sed -nE 's/.* ([0-9]+) colours.*/\1/p' <<<"$stats")
  if [ -z "$colours" ] || [ "$colours" -lt 1000 ]; then
    echo "gui-smoke [$name]: FAILED: the frame has ${colours:-no} distinct colours" >&2
    exit 1
  fi
  grep -E '^gui: [0-9]+ frames' "$log" >/dev/null || { echo "gui-smoke [$name]: FAILED: no frame-rate line" >&2; exit 1; }
  grep -E "^gui: [0-9]+ frames .*, $painter painter\)" "$log" >/dev/null || { echo "gui-smoke [$name]: FAILED: the $painter painter did not draw" >&2; exit 1; }
  # The Record button's path: the 3D view of all frames as a GIF.
  grep -E "^gui: wrote $frames frames" "$log" >/dev/null || { echo "gui-smoke [$name]: FAILED: the recording did not finish with $frames frames" >&2; exit 1; }
  gif_size=$(stat -c %s "$gif" 2>/dev/null || echo 0)
  if [ "$gif_size" -lt 10000 ]; then
    echo "gui-smoke [$name]: FAILED: $gif is only $gif_size bytes" >&2
    exit 1
  fi
  if [ "$path" = softbuffer ]; then
    grep -E '^window: shows the captured frame' "$log" >/dev/null || { echo "gui-smoke [$name]: FAILED: the window was not checked against the frame" >&2; exit 1; }
  fi
  echo "gui-smoke [$name]: OK ($png, $size bytes, $colours colours; $gif, $gif_size bytes)"
done

# The simulation does not depend on how frames reach the window: the two
# 120-frame runs must end in the same state (the `sim:` lines: time, target,
# fingertip, forces, and the hash of the whole history).
a=$(grep -E '^sim: ' target/gui-smoke-softbuffer.log || true)
b=$(grep -E '^sim: ' target/gui-smoke-surface.log || true)
if [ -z "$a" ] || [ "$a" != "$b" ]; then
  echo "gui-smoke: FAILED: the present paths end in different states:" >&2
  echo "  softbuffer: $a" >&2
  echo "  surface:    $b" >&2
  exit 1
fi
grep -q 'history hash' <<<"$a" || { echo "gui-smoke: FAILED: no history hash" >&2; exit 1; }
echo "gui-smoke: both present paths end in the same state ($(grep -o 'history hash [0-9a-f]*' <<<"$a"))"
# ... and record the same 3D view, byte for byte.
cmp -s target/gui-smoke-softbuffer.gif target/gui-smoke-surface.gif || { echo "gui-smoke: FAILED: the two present paths recorded different 3D views" >&2; exit 1; }
echo "gui-smoke: both present paths recorded the same 3D view ($(stat -c %s target/gui-smoke-surface.gif) bytes)"
