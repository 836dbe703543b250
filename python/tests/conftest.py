"""Shared fixtures: the repository, its shipped scenarios, and the `tvc` command line."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "assets" / "scenarios").glob("*.toml"))


def target_dir() -> Path:
    """Cargo's target directory, as `cargo metadata` names it: the repository's `target/`
    unless CARGO_TARGET_DIR (or a cargo config) puts it elsewhere."""
    out = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        cwd=REPO,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return Path(json.loads(out)["target_directory"])


@pytest.fixture(scope="session")
def tvc_exe() -> Path:
    """The `tvc` binary to compare with: $TVC_BIN, else the one `cargo test` builds
    (built here if it is not there yet)."""
    if "TVC_BIN" in os.environ:
        exe = Path(os.environ["TVC_BIN"])
        assert exe.is_file(), f"TVC_BIN={exe}: no such file"
        return exe
    subprocess.run(
        ["cargo", "build", "--quiet", "--profile", "test", "-p", "tvc-tui", "--bin", "tvc"],
        cwd=REPO,
        check=True,
    )
    return target_dir() / "debug" / "tvc"
