"""The engine's speed from Python against `tvc run`, on the same 60 s scenario.

    python python/benches/speed.py [TVC] [SCENARIO] [--runs N]

Runs, in turn and N times each, `tvc run SCENARIO --duration 60` (nothing kept), the same
with `--csv` (every row written, as `tvc.run` hands every row back) and
`tvc.run(SCENARIO, duration=60)`, and prints the median and the best simulated seconds per
wall second of each (`tvc run`'s own figure, which times the run without the process's
start; `tvc.run`'s includes handing the arrays to NumPy) and their ratios. On a virtual
machine a run that touches fresh memory pays for its page faults (about 3 µs each here):
the best runs are those that find it mapped. Build both in release first: `cargo build
--release -p tvc-tui --bin tvc` and `pip install ./python`.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import tvc

REPO = Path(__file__).resolve().parents[2]
SPEED = re.compile(r"speed: ([0-9.]+)× real time")


def cli(exe: str, scenario: str, duration: float, *extra: str) -> float:
    out = subprocess.run([exe, "run", scenario, "--duration", str(duration), *extra], capture_output=True,
                         text=True, check=True).stdout
    return float(SPEED.search(out).group(1))


def python(scenario: str, duration: float) -> float:
    t0 = time.perf_counter()
    t = tvc.run(scenario, duration=duration)
    speed = duration / (time.perf_counter() - t0)
    assert t["t_s"][-1] == duration
    return speed


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("tvc", nargs="?", default=str(REPO / "target" / "release" / "tvc"))
    ap.add_argument("scenario", nargs="?", default=str(REPO / "assets" / "scenarios" / "flight-pitch-step.toml"))
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    runs: dict[str, list[float]] = {"tvc run": [], "tvc run --csv": [], "tvc.run": []}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.runs):
            runs["tvc run"].append(cli(a.tvc, a.scenario, a.duration))
            runs["tvc run --csv"].append(cli(a.tvc, a.scenario, a.duration, "--csv", str(Path(tmp) / "run.csv")))
            runs["tvc.run"].append(python(a.scenario, a.duration))
    print(f"scenario {Path(a.scenario).name}, {a.duration:g} s simulated, {a.runs} runs each")
    for name, xs in runs.items():
        print(f"{name:<14} median {statistics.median(xs):6.1f}, best {max(xs):6.1f} simulated s per wall s"
              f"   ({', '.join(f'{x:.0f}' for x in xs)})")
    p = runs["tvc.run"]
    for name in ["tvc run", "tvc run --csv"]:
        c = runs[name]
        print(f"tvc.run / {name}: median {statistics.median(p) / statistics.median(c):.3f}, "
              f"best {max(p) / max(c):.3f}")


if __name__ == "__main__":
    main()
