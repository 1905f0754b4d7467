#!/usr/bin/env bash
# The project's test command (README): installs what the tests need on a fresh
# Debian machine, then runs every test, including the GPU screenshot tests on
# Mesa's lavapipe and the real-window smoke test under Xvfb.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
[ -e /usr/share/vulkan/icd.d/lvp_icd.x86_64.json ] || ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 || need+=(mesa-vulkan-drivers)
ldconfig -p 2>/dev/null | grep -q 'libvulkan.so.1' || need+=(libvulkan1)
command -v xvfb-run >/dev/null 2>&1 || need+=(xvfb xauth)
# The MP4 recorder pipes frames to ffmpeg: install it so that path is tested.
command -v ffmpeg >/dev/null 2>&1 || need+=(ffmpeg)
# The browser test of `serve` (python/tests/test_browser.py): Debian's
# chromium and its chromedriver, driven by Selenium (pip, below).
command -v chromium >/dev/null 2>&1 || need+=(chromium)
[ -x /usr/bin/chromedriver ] || need+=(chromium-driver)
if [ ${#need[@]} -gt 0 ]; then
  echo "installing: ${need[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi

# Style and layering first: they fail fast. rustfmt and clippy come with
# rustup's default profile; where they are missing, try to add them.
for tool in rustfmt clippy; do
  cargo "${tool/rustfmt/fmt}" --version >/dev/null 2>&1 || rustup component add "$tool" >/dev/null 2>&1 || true
done
if cargo fmt --version >/dev/null 2>&1; then
  cargo fmt --all --check
else
  echo "WARNING: rustfmt is not installed and could not be added: formatting not checked" >&2
fi
if cargo clippy --version >/dev/null 2>&1; then
  cargo clippy --workspace --all-targets --locked -- -D warnings
else
  echo "WARNING: clippy is not installed and could not be added: lints not checked" >&2
fi
python3 scripts/import-graph.py --check >/dev/null

# GPU tests fail without an adapter unless ALLOW_NO_GPU=1; lavapipe is
# installed above, so they run here.
cargo test --release --workspace --locked
# The Python module (crates/python): a venv with its tools, the module built
# into it by maturin (reusing target/, so wgpu is not built a second time),
# then its tests (pytest), which compare with the release binary.
python3 -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check maturin numpy pytest pillow matplotlib "dask[distributed]" selenium
cargo build --release --locked --bin compliance-display
VIRTUAL_ENV="$PWD/.venv" CARGO_TARGET_DIR="$PWD/target" \
  .venv/bin/maturin develop --release --locked -q -m crates/python/Cargo.toml
.venv/bin/python -m pytest -q python/tests
# Benchmarks are not run here (timings belong in `cargo bench`), but must build.
cargo bench --workspace --no-run --locked
if [ -x scripts/gui-smoke.sh ]; then
  scripts/gui-smoke.sh
fi
