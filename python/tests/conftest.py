"""Shared fixtures: the CLI binary the Python results are compared with."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Path of the release `compliance-display` binary (COMPLIANCE_DISPLAY_BIN
    overrides); built by scripts/test.sh before pytest runs."""
    path = pathlib.Path(os.environ.get("COMPLIANCE_DISPLAY_BIN", ROOT / "target" / "release" / "compliance-display"))
    assert path.exists(), f"{path} is missing: run `cargo build --release` first"
    return path


def run_cli(cli, *args, cwd=None):
    """Runs the CLI, failing the test with its output when it fails."""
    p = subprocess.run([str(cli), *args], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == 0, f"{args} exited {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p.stdout


def require(present, what):
    """A tool or module the test command installs (ffmpeg, dask) is missing:
    the test fails, unless ALLOW_MISSING_TOOLS=1 says to skip it (a skip
    must not pass CI silently)."""
    if present:
        return
    if os.environ.get("ALLOW_MISSING_TOOLS") == "1":
        pytest.skip(f"{what} is not installed (ALLOW_MISSING_TOOLS=1)")
    pytest.fail(f"{what} is not installed; the test command installs it (ALLOW_MISSING_TOOLS=1 skips)")


def gpu_or_skip(err):
    """A missing adapter fails the test unless ALLOW_NO_GPU=1 (as the Rust GPU tests)."""
    if os.environ.get("ALLOW_NO_GPU") == "1":
        pytest.skip(f"no GPU adapter: {err}")
    raise err
