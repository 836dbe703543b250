"""Shared fixtures: the repository, its shipped scenarios, and the `tvc` command line."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "assets" / "scenarios").glob("*.toml"))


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
    return REPO / "target" / "debug" / "tvc"
