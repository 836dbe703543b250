"""The training records' xAPI statements, valid against the xAPI 1.0.3 statement schema
kept beside this test (xapi/statement.schema.json), for the runs of two lessons; and the
schema refusing what xAPI refuses."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import jsonschema

from conftest import REPO

SCHEMA = json.loads((Path(__file__).parent / "xapi" / "statement.schema.json").read_text())


def statements(tvc_exe: Path, store: Path) -> list[dict]:
    out = subprocess.run(
        [str(tvc_exe), "records", "--records", str(store), "export", "--xapi"],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def test_statements_are_valid_xapi(tvc_exe: Path, tmp_path: Path) -> None:
    store = tmp_path / "records.sqlite"
    lessons = REPO / "assets" / "scenarios"
    for lesson in ["lesson-both-pumps-fail.toml", "lesson-lvdt-hard-over.toml"]:
        subprocess.run(
            [str(tvc_exe), "run", str(lessons / lesson), "--trainee", "ada", "--records", str(store)],
            check=True,
            capture_output=True,
        )
    got = statements(tvc_exe, store)
    assert [s["verb"]["display"]["en-US"] for s in got] == ["initialized", "passed", "terminated"] * 2
    jsonschema.Draft7Validator.check_schema(SCHEMA)
    validator = jsonschema.Draft7Validator(SCHEMA)
    for s in got:
        errors = [f"{'/'.join(map(str, e.path))}: {e.message}" for e in validator.iter_errors(s)]
        assert not errors, errors
    # Both runs started in the same second: find the pump lesson's statement by its lesson.
    passed = next(
        s
        for s in got
        if s["verb"]["display"]["en-US"] == "passed" and s["object"]["definition"]["name"]["en-US"] == "Both pumps fail"
    )
    assert passed["result"]["success"] is True
    assert passed["result"]["score"] == {"scaled": 1.0, "raw": 2, "min": 0, "max": 2}
    ext = passed["result"]["extensions"]
    criteria = ext["https://tvc-console.example.invalid/xapi/extensions/criteria"]
    assert criteria[0]["tolerance"] == 3.0 and abs(criteria[0]["figure"] - 1.5) < 1e-3


def test_the_schema_refuses_what_xapi_refuses(tvc_exe: Path, tmp_path: Path) -> None:
    """The schema is not a formality: a statement with two identifiers, a bad duration, a
    scaled score above 1 or a property xAPI does not define is refused."""
    store = tmp_path / "records.sqlite"
    lesson = REPO / "assets" / "scenarios" / "lesson-both-pumps-fail.toml"
    subprocess.run(
        [str(tvc_exe), "run", str(lesson), "--trainee", "ada", "--records", str(store)], check=True, capture_output=True
    )
    good = statements(tvc_exe, store)[1]
    validator = jsonschema.Draft7Validator(SCHEMA)
    assert validator.is_valid(good)
    bad = [
        {**good, "actor": {**good["actor"], "mbox": "mailto:ada@example.invalid"}},
        {**good, "result": {**good["result"], "duration": "83.2 s"}},
        {**good, "result": {**good["result"], "score": {"scaled": 1.5}}},
        {**good, "grade": "PASSED"},
        {**good, "id": "not-a-uuid"},
    ]
    for b in bad:
        assert not validator.is_valid(b), b
