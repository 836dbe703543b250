"""The engine's speed from Python against `tvc run`, on the same 60 s scenario.

    python python/benches/speed.py [TVC] [SCENARIO] [--runs N]

Runs `tvc run SCENARIO --duration 60` and `tvc.run(SCENARIO, duration=60)` alternately,
N times each, and prints the median and the best simulated seconds per wall second of each
(`tvc run`'s own figure, which times the run without the process's start; `tvc.run`'s
includes handing the arrays to NumPy) and their ratios. On a virtual machine a run that
touches fresh memory pays for its page faults (about 3 µs each here): the best runs are
those that find it mapped. Build both
in release first: `cargo build --release -p tvc-tui --bin tvc` and `pip install ./python`.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import time
from pathlib import Path

import tvc

REPO = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("tvc", nargs="?", default=str(REPO / "target" / "release" / "tvc"))
    ap.add_argument("scenario", nargs="?", default=str(REPO / "assets" / "scenarios" / "flight-pitch-step.toml"))
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    cli, py = [], []
    for _ in range(a.runs):
        out = subprocess.run([a.tvc, "run", a.scenario, "--duration", str(a.duration)], capture_output=True,
                             text=True, check=True).stdout
        cli.append(float(re.search(r"speed: ([0-9.]+)× real time", out).group(1)))
        t0 = time.perf_counter()
        t = tvc.run(a.scenario, duration=a.duration)
        py.append(a.duration / (time.perf_counter() - t0))
        assert t["t_s"][-1] == a.duration
    c, p = statistics.median(cli), statistics.median(py)
    print(f"scenario {Path(a.scenario).name}, {a.duration:g} s simulated, {a.runs} runs each")
    print(f"tvc run:  median {c:6.1f}, best {max(cli):6.1f} simulated s per wall s   ({', '.join(f'{x:.0f}' for x in cli)})")
    print(f"tvc.run:  median {p:6.1f}, best {max(py):6.1f} simulated s per wall s   ({', '.join(f'{x:.0f}' for x in py)})")
    print(f"Python / CLI: median {p / c:.3f}, best {max(py) / max(cli):.3f}")


if __name__ == "__main__":
    main()
