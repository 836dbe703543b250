"""tvc.campaign and tvc.sweep: the tables of `tvc campaign` and `tvc sweep`, cell for cell,
run here or through any concurrent.futures executor: a process pool, and a dask.distributed
LocalCluster of worker processes on 127.0.0.1."""

from __future__ import annotations

import csv
import subprocess
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pytest

import tvc

from conftest import REPO

SINE = REPO / "assets" / "scenarios" / "flight-sine-5hz.toml"
SPEC = {
    "scenario": SINE,
    "faults": ["tm rock 1", "tm rock 2", "pump a fail"],
    "pairs": True,
    "times": [0.3, 0.9],
    "controllers": ["flcu", "ilcu"],
}


def written(path: Path) -> tuple[tuple[str, ...], tuple[tuple[str, ...], ...]]:
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return tuple(rows[0]), tuple(tuple(r) for r in rows[1:])


@pytest.fixture(scope="module")
def local() -> tvc.Table:
    return tvc.campaign(SPEC)


def test_the_campaign_is_the_commands_worksheet(local: tvc.Table, tvc_exe: Path, tmp_path: Path) -> None:
    out = tmp_path / "c"
    subprocess.run(
        [str(tvc_exe), "campaign", str(SINE), "--times", "0.3,0.9", "--controllers", "flcu,ilcu",
         "--faults", "tm rock 1,tm rock 2,pump a fail", "--pairs", "--out", str(out)],
        check=True, capture_output=True,
    )
    assert (local.columns, local.rows) == written(out / "fmea.csv")
    assert len(local) == 2 * 6 * 2
    # The file the command wrote beside it runs the same campaign again.
    assert tvc.campaign(out / "campaign.toml").rows == local.rows
    assert local.column("failure mode")[0] == "tm rock 1"
    with pytest.raises(tvc.ArgumentError, match="no column 'flux'"):
        local.column("flux")


def test_a_process_pool_gives_the_same_worksheet(local: tvc.Table) -> None:
    with ProcessPoolExecutor(max_workers=2) as pool:
        assert tvc.campaign(SPEC, executor=pool) == local


def test_a_dask_cluster_on_this_machine_gives_the_same_worksheet_and_sweep(local: tvc.Table) -> None:
    from dask.distributed import Client, LocalCluster

    fields = {"events[2].amplitude": "0.2..0.8/4", "events[1].failed": ["false", "true"]}
    here = tvc.sweep(SINE, fields)
    # Worker processes, the scheduler and the workers on the loopback only, no dashboard.
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster, Client(cluster) as client:
        assert tvc.campaign(SPEC, executor=client.get_executor()) == local
        assert tvc.sweep(SINE, fields, executor=client.get_executor()) == here


def test_the_sweep_is_the_commands_table(tvc_exe: Path, tmp_path: Path) -> None:
    out = tmp_path / "s.csv"
    subprocess.run(
        [str(tvc_exe), "sweep", str(SINE), "--set", "events[2].amplitude=0.2..0.8/4",
         "--set", "events[1].failed=false,true", "--format", "csv", "--out", str(out)],
        check=True, capture_output=True,
    )
    table = tvc.sweep(SINE, ["events[2].amplitude=0.2..0.8/4", "events[1].failed=false,true"], jobs=1)
    assert (table.columns, table.rows) == written(out)
    # With pump A failed the tilt supply falls further as the amplitude grows.
    failed = [r for r in table.records() if r["events[1].failed"] == "true"]
    lowest = [float(r["tilt lowest supply (psi)"]) for r in failed]
    assert lowest == sorted(lowest, reverse=True) and lowest[-1] < lowest[0]
    # A random design is seeded: the same seed, the same cases.
    a = tvc.sweep(SINE, {"events[2].amplitude": "0.1..1/10"}, random=3, seed=5)
    assert a == tvc.sweep(SINE, {"events[2].amplitude": "0.1..1/10"}, random=3, seed=5)
    assert len(a) == 3


def test_bad_specs_are_refused_by_name() -> None:
    with pytest.raises(tvc.ArgumentError, match="names its scenario"):
        tvc.campaign({"times": [1.0]})
    with pytest.raises(tvc.ArgumentError, match="unknown keys"):
        tvc.campaign({"scenario": SINE, "times": [0.5], "fualts": ["tm rock 1"]})
    with pytest.raises(tvc.ConfigError, match="times"):
        tvc.campaign({"scenario": SINE, "times": [9.0]})
    with pytest.raises(tvc.ConfigError, match="faults"):
        tvc.campaign({"scenario": SINE, "times": [0.5], "faults": ["tm pitch 1"]})
    with pytest.raises(tvc.ArgumentError, match="set"):
        tvc.sweep(SINE, ["events[2].amplitude"])
