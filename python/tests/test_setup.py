"""The suite's own set-up: the built binaries are looked for in cargo's target directory,
wherever CARGO_TARGET_DIR puts it (a CI that caches builds sets it), not in `target/`."""

from __future__ import annotations

import subprocess
from pathlib import Path

from conftest import REPO, target_dir


def test_target_dir_follows_cargo_target_dir(tmp_path, monkeypatch):
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path / "elsewhere"))
    assert target_dir() == tmp_path / "elsewhere"


def test_target_dir_is_the_repositorys_without_it(monkeypatch):
    monkeypatch.delenv("CARGO_TARGET_DIR", raising=False)
    assert target_dir() == REPO / "target"


def test_scripts_test_and_the_fixtures_agree_on_the_binary(tmp_path, monkeypatch):
    monkeypatch.setenv("CARGO_TARGET_DIR", str(tmp_path))
    said = subprocess.run(
        [str(REPO / "scripts" / "test"), "--where"], check=True, capture_output=True, text=True
    ).stdout
    where = dict(line.split(": ", 1) for line in said.splitlines())
    assert Path(where["target"]) == tmp_path == target_dir()
    assert Path(where["tvc"]) == tmp_path / "debug" / "tvc"
