"""Shared helpers of the airis Python tests."""

import os
import pathlib
import shutil
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def trace_command():
    """The Rust ``trace`` example as a command: ``$AIRIS_TRACE_BIN`` if set, else
    ``cargo run --example trace`` in the repository. With ``AIRIS_REQUIRE_TRACE=1``
    (CI) a missing toolchain fails instead of skipping."""
    binary = os.environ.get("AIRIS_TRACE_BIN")
    if binary:
        return [binary]
    if shutil.which("cargo") and (REPO / "Cargo.toml").exists():
        return ["cargo", "run", "--quiet", "--example", "trace", "--manifest-path", str(REPO / "Cargo.toml"), "--"]
    if os.environ.get("AIRIS_REQUIRE_TRACE") == "1":
        pytest.fail("AIRIS_REQUIRE_TRACE=1 but neither AIRIS_TRACE_BIN nor cargo is available")
    pytest.skip("the Rust trace example needs cargo or AIRIS_TRACE_BIN")


def run_trace(args):
    """Runs the trace example with ``args``; returns its stdout."""
    out = subprocess.run(trace_command() + list(args), check=True, capture_output=True, text=True, cwd=REPO)
    return out.stdout


def check_env(env):
    """Gymnasium's checker; its render check (which opens the ``"human"`` mode) only
    where matplotlib is installed, as that mode needs it."""
    import importlib.util

    from gymnasium.utils.env_checker import check_env as gym_check

    gym_check(env, skip_render_check=importlib.util.find_spec("matplotlib") is None)
