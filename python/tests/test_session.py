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
            s.run(86_400)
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
    assert isinstance(a, tvc.Analysis)
    loop = a.loop("ILCU position loop")
    report = subprocess.run([tvc_exe, "analyze", "--controller", "ilcu"], capture_output=True, text=True,
                            check=True, timeout=300).stdout
    row = next(l for l in report.splitlines() if l.startswith("| ILCU position loop |")).split("|")
    gm, gm_hz, pm, pm_hz = (float(row[i]) for i in (3, 4, 5, 6))
    assert (round(loop.gain_margin_db, 2), round(loop.phase_crossover_hz, 2)) == (gm, gm_hz)
    assert (round(loop.phase_margin_deg, 1), round(loop.gain_crossover_hz, 2)) == (pm, pm_hz)
    # The thesis' targets (Sec 3.3), which the tuned gain meets within the report's rounding.
    assert (loop.target_gain_margin_db, loop.target_phase_margin_deg) == (7.0, 60.0)
    bode = loop.bode
    assert bode.hz.shape == bode.db.shape == bode.deg.shape == (800,)
    # At the gain crossover the open loop's magnitude is 0 dB, at the phase crossover the
    # phase is -180 deg less the gain margin's sign.
    assert np.interp(loop.gain_crossover_hz, bode.hz, bode.db) == pytest.approx(0.0, abs=0.05)
    assert np.interp(loop.phase_crossover_hz, bode.hz, bode.db) == pytest.approx(-gm, abs=0.05)
    ilcu = a.controllers["ilcu"]
    bw = next(l for l in report.splitlines() if l.startswith("| ilcu |")).split("|")
    assert ilcu.linear_stable and ilcu.linear_bandwidth_hz is not None
    assert round(ilcu.linear_bandwidth_hz, 2) == float(bw[2])
    assert [round(s.bandwidth_hz, 2) for s in ilcu.nonlinear] == [float(bw[4]), float(bw[5])]
    assert [st.command_deg for st in ilcu.steps] == [0.3, 1.0, 4.5, 6.0]
    assert all(isinstance(c, tvc.Criterion) and c.unit is not None for st in ilcu.steps for c in st.criteria)


def test_dispersion_draws_reproducibly():
    plan = {"samples": 3, "seed": 7, "controllers": ["flcu"]}
    a, b = tvc.dispersion(plan), tvc.dispersion(plan)
    assert isinstance(a, tvc.Dispersion)
    assert a.parameters and all(v.shape == (3,) for v in a.factors.values())
    for k in a.factors:
        assert np.array_equal(a.factors[k], b.factors[k])
    flcu = a.controllers["flcu"]
    assert 0.0 <= flcu.all_criteria_pass_rate <= 1.0
    assert set(flcu.loops) == {"FLCU inner pressure loop", "FLCU outer position loop"}
    assert all(l.gain_margin_db.shape == l.phase_margin_deg.shape == (3,) for l in flcu.loops.values())
    assert flcu.linear_bandwidth_hz.shape == (3,) and set(flcu.pass_rates) == {0.3, 1.0, 4.5, 6.0}
    with pytest.raises(tvc.ArgumentError, match="^plan: unknown key"):
        tvc.dispersion({"samples": 1, "sampels": 2})


def test_analyze_and_dispersion_report_the_same_loops():
    # The feedback-linearized controller's loop at the current, from both routes, with the
    # nominal plant's margins in both (the dispersion's sample 0 is not the nominal, so its
    # names are compared; the analysis test above holds the ILCU's figures).
    a = tvc.analyze("flight", "feedback_linearized")
    d = tvc.dispersion({"samples": 1, "seed": 3, "controllers": ["feedback_linearized"]})
    assert [l.name for l in a.loops] == list(d.controllers["feedback_linearized"].loops)
    flp = a.loop("feedback-linearized loop at the current")
    assert flp.target_gain_margin_db is None and flp.phase_margin_deg > 0


def test_every_wrong_argument_is_an_argument_error_that_names_it():
    cases = [
        (lambda: tvc.Session(controller="pid"), "controller"),
        (lambda: tvc.Session(supply="mains"), "supply"),
        (lambda: tvc.Session(dt=5e-4), "dt"),
        (lambda: tvc.Session(dt=0.0), "dt"),
        (lambda: tvc.Session(scheme="euler"), "scheme"),
        (lambda: tvc.Session(keep=-1.0), "keep"),
        (lambda: tvc.Session(config=42), "config"),  # type: ignore[arg-type]
        (lambda: tvc.Session().run(-1.0), "seconds"),
        (lambda: tvc.run(42), "scenario"),  # type: ignore[arg-type]
        (lambda: tvc.run(tvc_root() / "assets/scenarios/flight-pitch-step.toml", dt=5e-4), "dt"),
        (lambda: tvc.run(tvc_root() / "assets/scenarios/flight-pitch-step.toml", scheme="euler"), "scheme"),
        (lambda: tvc.analyze("flight", "pid"), "controller"),
        (lambda: tvc.analyze("flight", "open_loop"), "controller"),
        (lambda: tvc.dispersion({"sample": 5}), "plan"),
        (lambda: tvc.dispersion({"samples": "many"}), 'plan["samples"]'),
        (lambda: tvc.dispersion({"samples": 0}), 'plan["samples"]'),
        (lambda: tvc.dispersion({"samples": 1, "controllers": ["pid"]}), "controller"),
    ]
    for call, argument in cases:
        with pytest.raises(tvc.ArgumentError) as e:
            call()
        assert str(e.value).startswith(f"{argument}: "), (argument, str(e.value))
        assert isinstance(e.value, tvc.TvcError)


def test_a_session_saves_only_what_tvc_run_runs(tmp_path):
    # The step limit is the scenario's: 200 µs on rk4-foh, 100 µs on rk4 (50 µs with the
    # proportional loop); within it, the saved session runs; a switch to a controller the
    # step is too long for is refused, so no save can hold one.
    s = tvc.Session(scheme="rk4", dt=1e-4, controller="flcu")
    with pytest.raises(tvc.CommandRefused, match="controller proportional: step"):
        s.execute("controller proportional")
    s.execute("step pitch 0.5")
    s.run(0.2)
    s.save(tmp_path / "rk4.toml")
    assert tvc.run(tmp_path / "rk4.toml").rows == 201


def test_a_snapshot_restores_only_into_its_own_configuration():
    pqm1 = tvc.Session("pqm1").snapshot()
    flight = tvc.Session()
    flight.run(0.1)
    with pytest.raises(tvc.ArgumentError, match="^snapshot: the snapshot is of pqm1, this session of flight"):
        flight.restore(pqm1)
    assert flight.config == "flight" and flight.time == pytest.approx(0.1)
    fine = tvc.Session(dt=1e-4).snapshot()
    with pytest.raises(tvc.ArgumentError, match="step and scheme"):
        tvc.Session().restore(fine)


def test_a_session_keeps_a_bounded_ring_and_hands_out_what_is_new():
    s = tvc.Session(keep=1.0)
    s.run(0.3)
    first = s.telemetry(new=True)
    # The rows logged so far: 0 to 0.299 s (the state at 0.3 s is logged by the next step).
    assert first.rows == 300 and first["t_s"][0] == 0.0
    s.run(0.2)
    second = s.telemetry(new=True)
    # Each row handed out once, in order, continuing where the last call ended.
    assert second.rows == 200 and second["t_s"][0] == pytest.approx(0.3)
    assert s.telemetry(new=True).rows == 0
    s.run(2.0)
    # The newest second only.
    assert s.kept_rows == (1000, 1000)
    t = s.telemetry()
    assert t["t_s"][0] == pytest.approx(1.5) and t["t_s"][-1] == pytest.approx(2.499)
    assert np.all(np.diff(t["t_s"]) > 0)
    # What is new but no longer kept is not handed out.
    assert s.telemetry(new=True).rows == 1000


def rss_mib() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="reads Linux's /proc")
def test_the_memory_of_a_long_session_stays_flat_once_its_ring_is_full():
    # 600 s of simulated time read every 10 s as it goes (about a second of wall time); the
    # ring holds 120 s. Past 200 s the memory may grow only by what the chart history's
    # 50 ms level adds until its twenty minutes are full (10 kB a second, 4 MB here; it
    # used to grow by every row, 237 MiB for this run).
    s = tvc.Session()
    s.execute("sine pitch 0.5 0.2")
    settled = 0.0
    for k in range(60):
        s.run(10.0)
        assert s.telemetry(new=True).rows == 10_000
        if k == 19:
            settled = rss_mib()
    grew = rss_mib() - settled
    assert grew < 10.0, f"{grew:.1f} MiB more after 400 s more"
    assert s.kept_rows == (120_000, 120_000)


def test_ctrl_c_stops_an_analysis_with_keyboard_interrupt():
    # In a fresh interpreter, during its first analysis (NumPy's API not yet reached: a
    # Ctrl-C there used to fail its import with a PanicException). A whole analysis takes
    # about a second, so it runs again and again until the signal lands in one.
    code = textwrap.dedent(
        """
        import time, tvc
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            for _ in range(100):
                tvc.analyze("flight")
            print("finished", 0, flush=True)
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - t0, flush=True)
        """
    )
    out = interrupted(code, after=0.2)
    word, seconds = out.split()
    # Stopped with the simulation under way (a sine sweep or a step, well under a second).
    assert word == "interrupted" and float(seconds) < 1.5, out


def test_the_wheel_is_one_abi3_wheel_for_every_python():
    from importlib.metadata import distribution

    wheel = distribution("tvc").read_text("WHEEL") or ""
    tags = [l.split(":", 1)[1].strip() for l in wheel.splitlines() if l.startswith("Tag:")]
    assert tags == ["cp39-abi3-manylinux_2_35_x86_64"], tags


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
