"""`tvc.Session`: the consoles' command language from a script, refusals as exceptions,
snapshots, alarms, and runs that release the GIL and stop on Ctrl-C."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import tvc


def test_a_session_opens_as_the_console_does():
    s = tvc.Session()
    assert (s.config, s.controller, s.time) == ("flight", "flcu", 0.0)
    assert tvc.Session("pqm1").controller == "ilcu"
    assert tvc.configs() == ["flight", "pqm1", "pqm1-prime"]


def test_a_step_settles_on_its_command():
    s = tvc.Session(config="flight", controller="flcu")
    assert "step" in s.execute("step pitch 1")
    s.run(2.0)
    t = s.telemetry()
    assert t.rows == 2000 and t["t_s"][-1] == pytest.approx(1.999)
    # Section 2.8: the FLCU settles a 1 deg step to within a few thousandths.
    assert abs(t["pitch_deg"][-1] - 1.0) < 5e-3
    assert t["pitch_cmd_deg"][-1] == 1.0


def test_refusals_raise_with_the_reason():
    s = tvc.Session()
    with pytest.raises(tvc.CommandRefused, match="gimbal limit"):
        s.execute("step pitch 99")
    with pytest.raises(tvc.CommandRefused):
        s.execute("warp drive")
    assert s.messages[-1].startswith("refused")
    assert issubclass(tvc.CommandRefused, tvc.TvcError)


def test_bad_configuration_names_file_line_and_field(tmp_path):
    text = (tvc_root() / "assets" / "params" / "flight.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("time_constant = ", "time_constant = -", 1))
    with pytest.raises(tvc.ConfigError) as e:
        tvc.Params.load(str(bad))
    assert e.value.file == str(bad) and e.value.line is not None and "time_constant" in e.value.field
    assert f"{bad}:{e.value.line}" in str(e.value)
    with pytest.raises(tvc.ConfigError, match="not an embedded configuration"):
        tvc.Session(config="moon")


def test_a_bad_scenario_names_its_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nparams = "flight"\ncontroller = "flcu"\nduration = -1.0\n')
    with pytest.raises(tvc.ConfigError) as e:
        tvc.Scenario.load(str(bad))
    assert e.value.line == 4 and e.value.field == "duration"


def test_params_read_as_a_dict():
    p = tvc.Params.load("flight")
    import json

    d = json.loads(p.to_json())
    assert d["name"] == "flight" and d["servovalve"]["time_constant"] > 0


def test_snapshot_and_restore_replay_exactly():
    s = tvc.Session()
    s.execute("sine yaw 0.5 2")
    s.run(0.5)
    snap = s.snapshot()
    s.run(0.5)
    first = s.telemetry().array.copy()
    s.restore(snap)
    assert s.time == snap.time == pytest.approx(0.5)
    assert s.telemetry()["t_s"][-1] <= 0.5
    s.run(0.5)
    assert np.array_equal(s.telemetry().array, first)


def test_faults_raise_alarms_and_log_events():
    s = tvc.Session()
    s.execute("pump a fail")
    s.execute("step pitch 2")
    s.run(1.5)
    assert any("pump A failed" in line for _, line in s.events)
    assert any("pump" in a for _, a in s.alarm_history) or s.alarms
    assert all({"kind", "raised", "active", "acknowledged"} <= a.keys() for a in s.alarms)


def test_a_run_releases_the_gil():
    s = tvc.Session()
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    th = threading.Thread(target=count)
    th.start()
    t0 = time.perf_counter()
    s.run(30.0)
    t1 = time.perf_counter()
    done.set()
    th.join(5)
    # The counter kept going while the engine ran: it ticked all through the run.
    during = [t for t in ticks if t0 < t < t1]
    assert len(during) >= 5, (len(during), t1 - t0)


def interrupted(code, after):
    """What a Python process running `code` prints when it gets SIGINT `after` seconds
    past printing "ready" (bounded: it is killed after a minute)."""
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == "ready"
        time.sleep(after)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
    finally:
        p.kill()
    return out


def test_ctrl_c_stops_a_long_run_at_a_whole_step():
    code = textwrap.dedent(
        """
        import tvc
        s = tvc.Session()
        print("ready", flush=True)
        try:
            s.run(1e6)
        except KeyboardInterrupt:
            t = s.time
            print("interrupted", t, round(t / s.dt, 6) == round(t / s.dt), flush=True)
        """
    )
    out = interrupted(code, after=0.5)
    word, t, whole = out.split()
    assert word == "interrupted" and 0 < float(t) < 1e6 and whole == "True"


def test_save_replays_with_run(tmp_path):
    s = tvc.Session()
    s.execute("step pitch 1")
    s.run(0.3)
    s.execute("tm tilt 2")
    s.run(0.3)
    path = tmp_path / "saved.toml"
    s.save(path)
    replay = tvc.run(path)
    live = s.telemetry()
    n = live.rows
    assert np.array_equal(replay.array[:, :n], live.array)


def test_analyze_gives_the_figures_of_tvc_analyze(tvc_exe):
    a = tvc.analyze("flight", "ilcu")
    (loop,) = [l for l in a["loops"] if l["name"] == "ILCU position loop"]
    report = subprocess.run([tvc_exe, "analyze", "--controller", "ilcu"], capture_output=True, text=True,
                            check=True, timeout=300).stdout
    row = next(l for l in report.splitlines() if l.startswith("| ILCU position loop |")).split("|")
    gm, gm_hz, pm, pm_hz = (float(row[i]) for i in (3, 4, 5, 6))
    assert (round(loop["gain_margin_db"], 2), round(loop["phase_crossover_hz"], 2)) == (gm, gm_hz)
    assert (round(loop["phase_margin_deg"], 1), round(loop["gain_crossover_hz"], 2)) == (pm, pm_hz)
    # The thesis' targets (Sec 3.3), which the tuned gain meets within the report's rounding.
    assert (loop["target_gain_margin_db"], loop["target_phase_margin_deg"]) == (7.0, 60.0)
    bode = loop["bode"]
    assert bode["hz"].shape == bode["db"].shape == bode["deg"].shape == (800,)
    # At the gain crossover the open loop's magnitude is 0 dB, at the phase crossover the
    # phase is -180 deg less the gain margin's sign.
    assert np.interp(loop["gain_crossover_hz"], bode["hz"], bode["db"]) == pytest.approx(0.0, abs=0.05)
    assert np.interp(loop["phase_crossover_hz"], bode["hz"], bode["db"]) == pytest.approx(-gm, abs=0.05)
    ilcu = a["controllers"]["ilcu"]
    bw = next(l for l in report.splitlines() if l.startswith("| ilcu |")).split("|")
    assert ilcu["linear_stable"] and round(ilcu["linear_bandwidth_hz"], 2) == float(bw[2])
    assert [round(s["bandwidth_hz"], 2) for s in ilcu["nonlinear"]] == [float(bw[4]), float(bw[5])]
    assert [st["command_deg"] for st in ilcu["steps"]] == [0.3, 1.0, 4.5, 6.0]


def test_dispersion_draws_reproducibly():
    plan = {"samples": 3, "seed": 7, "controllers": ["flcu"]}
    a, b = tvc.dispersion(plan), tvc.dispersion(plan)
    assert a["parameters"] and all(v.shape == (3,) for v in a["factors"].values())
    for k in a["factors"]:
        assert np.array_equal(a["factors"][k], b["factors"][k])
    assert "flcu" in a["controllers"] and 0.0 <= a["controllers"]["flcu"]["all criteria passed"] <= 1.0
    with pytest.raises(KeyError, match="unknown key"):
        tvc.dispersion({"samples": 1, "sampels": 2})


def tvc_root():
    from conftest import REPO

    return REPO


def test_the_fault_study_example_runs_and_draws(tmp_path):
    from conftest import REPO

    out = tmp_path / "fault-study.png"
    example = REPO / "python" / "examples" / "fault_study.py"
    r = subprocess.run([sys.executable, example, out], capture_output=True, text=True, timeout=300,
                       env={**os.environ, "MPLBACKEND": "Agg"})
    assert r.returncode == 0, r.stderr
    lines = {l.split("  ")[0].strip(): l.split() for l in r.stdout.splitlines()[1:4]}
    healthy = float(lines["healthy"][-2])
    pump = float(lines["pump A fails at 0.5 s"][-2])
    motors = float(lines["2 tilt torque motors lost at 0.5 s"][-2])
    # A third of the servovalve's drive costs tracking; the selector valve keeps pump B's
    # pressure on the tilt actuator, so the failed pump costs little.
    assert motors > healthy * 1.05
    assert pump == pytest.approx(healthy, abs=1e-3)
    assert out.stat().st_size > 10_000 and out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_type_stubs_match_the_native_module_and_type_check(tmp_path):
    # stubtest imports the installed package and compares every name and signature of
    # tvc._tvc with its stub; mypy --strict checks the pure-Python half against it.
    stubtest = subprocess.run([sys.executable, "-m", "mypy.stubtest", "--ignore-disjoint-bases", "tvc._tvc"],
                              capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert stubtest.returncode == 0, stubtest.stdout
    strict = subprocess.run([sys.executable, "-m", "mypy", "--strict", "-p", "tvc"],
                            capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert strict.returncode == 0, strict.stdout


def test_ctrl_c_stops_a_dispersion():
    code = textwrap.dedent(
        """
        import time, tvc
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            tvc.dispersion({"samples": 5000, "seed": 1, "controllers": ["ilcu"]})
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - t0, flush=True)
        """
    )
    out = interrupted(code, after=1.0)
    word, seconds = out.split()
    # 5000 samples take minutes; stopped, it ends with the samples under way.
    assert word == "interrupted" and float(seconds) < 30
