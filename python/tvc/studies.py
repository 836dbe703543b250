"""Campaigns and sweeps from Python, on this machine's cores or on any executor.

``tvc.campaign`` and ``tvc.sweep`` give the tables ``tvc campaign`` and ``tvc sweep`` print,
cell for cell. Without an executor the cases run on rayon's threads in the engine; with one
(any :class:`concurrent.futures.Executor`: a process pool, ``dask.distributed``'s
``Client.get_executor()``, Ray's) each case is submitted on its own and the results are
joined in case order, so the table is the same whichever ran it::

    from dask.distributed import Client
    with Client("tcp://scheduler:8786") as client:
        table = tvc.campaign("study.toml", executor=client.get_executor())

A case carries the campaign file's text (or a sweep's scenario path and fields), so every
worker needs ``tvc`` installed and, for a sweep, the scenario's path readable.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import Executor
from dataclasses import dataclass
from os import PathLike
from typing import Any, Mapping, Optional, Sequence, Union

from . import _tvc
from ._tvc import ArgumentError

PathType = Union[str, "PathLike[str]"]


@dataclass(frozen=True)
class Table:
    """A campaign's worksheet or a sweep's table: its column names and rows of text, as the
    command writes them (numbers in the digits it prints)."""

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def __len__(self) -> int:
        return len(self.rows)

    def column(self, name: str) -> list[str]:
        """One column's cells, in row order."""
        try:
            k = self.columns.index(name)
        except ValueError:
            raise ArgumentError(f"name: no column {name!r} (the columns: {', '.join(self.columns)})") from None
        return [r[k] for r in self.rows]

    def records(self) -> list[dict[str, str]]:
        """The rows as dictionaries by column."""
        return [dict(zip(self.columns, r)) for r in self.rows]

    def frame(self) -> Any:
        """The table as a pandas DataFrame of strings (pandas must be installed)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Table.frame() needs pandas: pip install pandas") from e
        return pd.DataFrame(list(self.rows), columns=list(self.columns))


def _campaign_case(text: str, base: str, index: int) -> list[str]:
    """One case of a campaign (what an executor's worker runs: picklable by name)."""
    return _tvc.campaign_case(text, base, index)


def _sweep_case(path: str, fields: list[tuple[str, str]]) -> bytes:
    """One case of a sweep (what an executor's worker runs: picklable by name)."""
    return _tvc.sweep_case(path, fields)


def _toml(value: Any, key: str) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        if key == "times":
            return "[" + ", ".join(repr(float(v)) for v in value) + "]"
        return "[" + ", ".join(json.dumps(str(v)) for v in value) + "]"
    raise ArgumentError(f"spec: {key} must be a list (or pairs a bool), not {type(value).__name__}")


def _campaign_text(spec: Union[PathType, Mapping[str, Any]]) -> tuple[str, str]:
    """The campaign file's text and the folder a relative scenario is found from."""
    if isinstance(spec, Mapping):
        d = dict(spec)
        if "scenario" not in d:
            raise ArgumentError("spec: a campaign names its scenario (the manoeuvre): {'scenario': 'FILE.toml', ...}")
        lines = [f"scenario = {json.dumps(os.path.abspath(os.fspath(d.pop('scenario'))))}"]
        for key in ("faults", "pairs", "times", "controllers"):
            if key in d:
                lines.append(f"{key} = {_toml(d.pop(key), key)}")
        if d:
            raise ArgumentError(f"spec: unknown keys {sorted(d)} (scenario, times, faults, pairs, controllers)")
        return "\n".join(lines) + "\n", os.getcwd()
    path = os.path.abspath(os.fspath(spec))
    try:
        with open(path, encoding="utf-8") as f:
            return f.read(), os.path.dirname(path)
    except OSError as e:
        raise ArgumentError(f"spec: {path}: {e.strerror}") from None


def campaign(
    spec: Union[PathType, Mapping[str, Any]],
    *,
    executor: Optional[Executor] = None,
    jobs: Optional[int] = None,
) -> Table:
    """Run a campaign (a campaign file, or its fields: ``scenario``, ``times``, ``faults``,
    ``pairs``, ``controllers``) and return its FMEA worksheet, the rows of ``tvc campaign``'s
    ``fmea.csv``. ``jobs`` threads here, or every case submitted to ``executor``."""
    text, base = _campaign_text(spec)
    if executor is None:
        rows = _tvc.campaign_run(text, base, jobs)
    else:
        n = _tvc.campaign_size(text, base)
        futures = [executor.submit(_campaign_case, text, base, i) for i in range(n)]
        rows = [f.result() for f in futures]
    return Table(tuple(_tvc.campaign_columns()), tuple(tuple(r) for r in rows))


def _swept(fields: Union[Mapping[str, Any], Sequence[str]]) -> list[str]:
    if isinstance(fields, Mapping):
        out = []
        for path, values in fields.items():
            if isinstance(values, str):
                out.append(f"{path}={values}")
            elif isinstance(values, Sequence):
                out.append(f"{path}=" + ",".join(str(v) for v in values))
            else:
                raise ArgumentError(f"set: {path} takes 'A..B/N', 'V1,V2' or a list, not {type(values).__name__}")
        return out
    if isinstance(fields, str):
        return [fields]
    return [str(f) for f in fields]


def sweep(
    scenario: PathType,
    set: Union[Mapping[str, Any], Sequence[str]],
    *,
    random: Optional[int] = None,
    seed: int = 0,
    executor: Optional[Executor] = None,
    jobs: Optional[int] = None,
) -> Table:
    """Run a scenario over a grid of field values (``{"events[2].amplitude": "0.1..1/10",
    "controller": ["ilcu", "flcu"]}``, or ``tvc sweep``'s ``PATH=…`` strings), or a seeded
    random design of ``random`` cases, and return ``tvc sweep``'s table."""
    cases = _tvc.sweep_cases(_swept(set), random, seed)
    path = os.path.abspath(os.fspath(scenario))
    if executor is None:
        header, rows = _tvc.sweep_run(path, cases, jobs)
    else:
        futures = [executor.submit(_sweep_case, path, c) for c in cases]
        header, rows = _tvc.sweep_table([f.result() for f in futures])
    return Table(tuple(header), tuple(tuple(r) for r in rows))
