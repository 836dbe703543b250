"""`tvc.run` against `tvc run --csv`: the same engine, the same rows, bit for bit."""

from __future__ import annotations

import csv
import subprocess

import numpy as np
import pytest

import tvc

from conftest import SCENARIOS


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    # float() reads the recorder's shortest round-trip digits back to the same double.
    return header, np.array([[float(x) for x in r] for r in body]).T


def bits(a):
    return np.ascontiguousarray(a).view(np.uint64)


def test_every_shipped_scenario_is_found():
    assert len(SCENARIOS) >= 10


@pytest.mark.parametrize("scenario", SCENARIOS, ids=lambda p: p.stem)
def test_arrays_equal_the_csv_of_tvc_run_bit_for_bit(scenario, tvc_exe, tmp_path):
    out = tmp_path / "run.csv"
    cli = subprocess.run([tvc_exe, "run", scenario, "--csv", out], capture_output=True, text=True, timeout=300)
    assert out.exists(), cli.stderr
    header, expected = read_csv(out)
    assert tuple(header) == tvc.COLUMNS
    try:
        got = tvc.run(scenario)
    except tvc.EngineHalted as e:  # a scenario that halts: both stop at the same row
        got = e.telemetry
    assert got.array.shape == expected.shape
    for i, name in enumerate(tvc.COLUMNS):
        same = bits(got[name]) == bits(expected[i])
        assert same.all(), f"{name}: first difference at row {np.argmin(same)}"


def test_the_timing_overrides_follow_tvc_run(tvc_exe, tmp_path):
    scenario = next(p for p in SCENARIOS if p.stem == "flight-pitch-step")
    out = tmp_path / "run.csv"
    subprocess.run([tvc_exe, "run", scenario, "--duration", "1.5", "--dt", "1e-4", "--csv", out], check=True,
                   capture_output=True)
    _, expected = read_csv(out)
    got = tvc.run(tvc.Scenario.load(str(scenario)), duration=1.5, dt=1e-4)
    assert got["t_s"][-1] == 1.5
    assert (bits(got.array) == bits(expected)).all()


def test_a_bad_override_names_the_argument():
    # An argument, not a file: ArgumentError, led by the argument's name (the rule is the
    # one `tvc run --dt` applies).
    scenario = next(p for p in SCENARIOS if p.stem == "flight-pitch-step")
    with pytest.raises(tvc.ArgumentError, match="^dt: 0.01 s is outside"):
        tvc.run(scenario, dt=0.01)


def test_telemetry_as_records_and_frame():
    t = tvc.run(next(p for p in SCENARIOS if p.stem == "flight-pitch-step"), duration=0.5)
    r = t.records()
    assert r.dtype.names == tvc.COLUMNS
    assert (r["pitch_deg"] == t["pitch_deg"]).all()
    assert t.rows == len(r) == 501
    import pandas as pd
    f = t.frame()
    assert isinstance(f, pd.DataFrame) and list(f.columns) == list(tvc.COLUMNS)
