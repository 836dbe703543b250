"""The plant FMU (`cargo fmu`): FMPy validates it, simulates it, and on the inputs of a
`tvc run` scenario it steps the very same states."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, SCENARIOS
from test_run import bits, read_csv

from fmpy import read_model_description, simulate_fmu  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

#: The outputs that are the plant's state at the communication point: equal bit for bit.
STATES = [
    "pitch_deg", "yaw_deg", "tilt_deg", "rock_deg", "tilt_rate_dps", "rock_rate_dps",
    "tilt_xsv_in", "rock_xsv_in", "tilt_xp_in", "rock_xp_in", "tilt_p1_psi", "tilt_p2_psi",
    "rock_p1_psi", "rock_p2_psi", "tilt_dp_psi", "rock_dp_psi", "tilt_th_inlbf", "rock_th_inlbf",
]
#: The communication step: the scenarios' logging interval, five internal steps.
H = 1e-3


@pytest.fixture(scope="session")
def fmu(tmp_path_factory) -> Path:
    """The FMU: $TVC_FMU, else built here with `cargo fmu`."""
    if "TVC_FMU" in os.environ:
        return Path(os.environ["TVC_FMU"])
    out = tmp_path_factory.mktemp("fmu") / "tvc-plant.fmu"
    subprocess.run(["cargo", "fmu", out], cwd=REPO, check=True)
    return out


def test_fmpy_validates_the_fmu(fmu):
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == "tvc_plant"
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Float64" and v.causality != "independent":
            assert v.unit, v.name
    names = {v.name: v for v in md.modelVariables}
    assert names["configuration"].causality == "structuralParameter"
    assert names["step"].causality == "parameter"


def test_every_declared_start_value_is_what_a_fresh_instance_reads(fmu, tmp_path):
    # What an importer that trusts the XML sets is what the instance starts with: each
    # variable with a start value read back through FMPy's FMI 3.0 calls.
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    md = read_model_description(str(fmu))
    unzipped = extract(str(fmu), unzipdir=str(tmp_path / "fmu"))
    instance = FMU3Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                         instanceName="starts")
    instance.instantiate()
    try:
        checked = 0
        for v in md.modelVariables:
            if v.start is None:
                continue
            ref = [v.valueReference]
            if v.type == "Float64":
                assert instance.getFloat64(ref)[0] == float(v.start), v.name
            elif v.type == "Boolean":
                assert instance.getBoolean(ref)[0] == (v.start in ("true", "1", True)), v.name
            elif v.type == "Int32":
                assert instance.getInt32(ref)[0] == int(v.start), v.name
            else:  # an enumeration, as Int64
                assert instance.getInt64(ref)[0] == int(v.start), v.name
            checked += 1
        assert checked >= 12
    finally:
        instance.freeInstance()


def held(t, values):
    """An FMPy input table holding `values` (rows at `t`) between their changes: a change
    is two rows at its time, the old value and the new, which FMPy treats as an event: it
    ends a communication step there and applies the new value from that point on."""
    times, out = [t[0]], [values[0]]
    for i in range(1, len(t)):
        if values[i] != values[i - 1]:
            times += [t[i], t[i]]
            out += [values[i - 1], values[i]]
    times.append(t[-1])
    out.append(values[-1])
    return times, out


def inputs(csv, faults):
    """The scenario's commands (from its CSV) and faults as FMPy input signals."""
    header, data = csv
    col = {n: data[i] for i, n in enumerate(header)}
    t = col["t_s"]
    signals = {}
    for name, column in [("pitch_command", "pitch_cmd_deg"), ("yaw_command", "yaw_cmd_deg")]:
        # The scenario's own numbers: the CSV's command is pitch/yaw turned into tilt/rock
        # and back, off in its last bit; the scenarios' commands have a few decimals.
        signals[name] = held(t, [float(v) for v in np.round(col[column], 9)])
    for name, changes in faults.items():
        values = [changes[0][1]]
        for ti in t[1:]:
            values.append(next(v for (tc, v) in reversed(changes) if ti >= tc - 1e-9))
        signals[name] = held(t, values)
    # One table: every signal at every time any signal changes.
    times = sorted({x for ts, _ in signals.values() for x in ts})
    dtype = [("time", np.float64)] + [
        (n, np.float64 if isinstance(signals[n][1][0], float) else (np.bool_ if isinstance(signals[n][1][0], bool) else np.int32))
        for n in signals
    ]
    rows = np.zeros(2 * len(times), dtype=dtype)
    k = 0
    for x in times:
        for after in (False, True):
            rows[k]["time"] = x
            for n, (ts, vs) in signals.items():
                # The value just before (after=False) and from (after=True) time x.
                idx = [i for i, tt in enumerate(ts) if tt < x or (after and tt == x)]
                rows[k][n] = vs[idx[-1]] if idx else vs[0]
            k += 1
    return rows


CASES = {
    # A 1° pitch step at 0.1 s and a −0.5° yaw step at 1.0 s, proportional loop.
    "flight-pitch-step": ({"controller": 2}, {}),
    # A 2° pitch square; pump A fails at 0.6 s; the rock servovalve loses a torque motor
    # at 1.4 s; the motor burn time starts at 20 s.
    "pump-failure": (
        {"controller": 2, "motor_time": 20.0},
        {"pump_a_failed": [(0.0, False), (0.6, True)], "rock_torque_motors": [(0.0, 3), (1.4, 2)]},
    ),
}


@pytest.mark.parametrize("case", list(CASES))
def test_the_fmu_steps_the_states_of_tvc_run(case, fmu, tvc_exe, tmp_path):
    scenario = next(p for p in SCENARIOS if p.stem == case)
    out = tmp_path / "run.csv"
    subprocess.run([tvc_exe, "run", scenario, "--csv", out], check=True, capture_output=True)
    header, data = read_csv(out)
    start, faults = CASES[case]
    result = simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=float(data[0][-1]),
        step_size=H,
        output_interval=H,
        start_values=start,
        input=inputs((header, data), faults),
    )
    # FMPy records a row at each input change too: keep the last at each communication point.
    on_grid = np.abs(result["time"] / H - np.round(result["time"] / H)) < 1e-6
    result = result[on_grid]
    _, last = np.unique(np.round(result["time"] / H)[::-1], return_index=True)
    result = result[::-1][last]
    assert len(result) == data.shape[1]
    assert np.allclose(result["time"], data[0], rtol=0, atol=1e-9)
    col = {n: data[i] for i, n in enumerate(header)}
    for name in STATES:
        same = bits(result[name]) == bits(col[name])
        assert same.all(), f"{name}: first difference at t = {data[0][np.argmin(same)]}"
    # The commands are those the loop closure unit acted on in the last internal step: the
    # recorded ones but at a communication point where the command changes, where they are
    # the ones before it.
    for name in ["pitch_cmd_deg", "yaw_cmd_deg", "tilt_cmd_deg", "rock_cmd_deg"]:
        rec = col[name]
        changed = np.r_[False, rec[1:] != rec[:-1]]
        expected = np.where(changed, np.r_[rec[:1], rec[:-1]], rec)
        assert np.array_equal(result[name], expected), name
    # The currents and supply readings are the last internal step's too; how far they are
    # from the recorded ones (of the step that starts at the point) is printed with -s.
    for name in ["tilt_ic_ma", "rock_ic_ma", "tilt_ps_psi", "rock_ps_psi", "tilt_qs_cis", "rock_qs_cis"]:
        print(f"{case}: {name}: largest difference {np.max(np.abs(result[name] - col[name])):.4g}")
