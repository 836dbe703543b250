"""The Titan IV SRMU thrust vector control engine, for studies and notebooks.

The same engine as the consoles and ``tvc run``: a :class:`Session` takes the consoles'
command language, :func:`run` runs a scenario file exactly as ``tvc run`` does, and the
telemetry comes back as NumPy arrays (the numbers of ``tvc run --csv``, bit for bit, with no
CSV in between)::

    import tvc

    s = tvc.Session(config="flight", controller="flcu")
    s.execute("step pitch 1")
    s.run(2.0)
    t = s.telemetry()
    t["pitch_deg"].max()

Errors are this package's exceptions, all :class:`TvcError`, one per kind of mistake:
:class:`ArgumentError` (an argument of the wrong kind or out of range; the message starts
with its name), :class:`ConfigError` (a file: its line and field), :class:`CommandRefused`
(the session's reason) and :class:`EngineHalted` (which state diverged). Ctrl-C stops a
run, an analysis or a dispersion with ``KeyboardInterrupt``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np

from . import _tvc
from ._tvc import (
    DEFAULT_DT,
    ArgumentError,
    CommandRefused,
    ConfigError,
    EngineHalted,
    Params,
    Scenario,
    Snapshot,
    TvcError,
    configs,
)
from .results import (
    Analysis,
    Bode,
    ControllerAnalysis,
    ControllerSpread,
    Criterion,
    Dispersion,
    LoopMargins,
    LoopSpread,
    SineSweep,
    StepCheck,
    analysis_from,
    dispersion_from,
)
from .studies import Table, campaign, sweep

__all__ = [
    "COLUMNS",
    "DEFAULT_DT",
    "KEEP",
    "Analysis",
    "ArgumentError",
    "Bode",
    "CommandRefused",
    "ConfigError",
    "ControllerAnalysis",
    "ControllerSpread",
    "Criterion",
    "Dispersion",
    "EngineHalted",
    "LoopMargins",
    "LoopSpread",
    "Params",
    "Scenario",
    "Session",
    "SineSweep",
    "Snapshot",
    "StepCheck",
    "Table",
    "Telemetry",
    "TvcError",
    "analyze",
    "campaign",
    "configs",
    "dispersion",
    "run",
    "sweep",
]

#: Seconds of telemetry a :class:`Session` keeps unless told (the newest; ``keep=None``
#: keeps all): 120,000 rows at the 1 ms logging interval, 32 MB.
KEEP = 120.0

#: The telemetry columns, in the order of ``tvc run --csv``.
COLUMNS: tuple[str, ...] = tuple(_tvc.columns())


class Telemetry(dict[str, np.ndarray]):
    """Telemetry columns by name (``t_s``, ``pitch_deg``, ...), each a 1-D float64 array.

    ``events`` and ``alarms`` are the run's event log and the alarms that rose, as
    ``(time s, text)`` pairs; ``halt`` says why the engine stopped early, or is ``None``.
    """

    def __init__(
        self,
        array: np.ndarray,
        events: Sequence[tuple[float, str]] = (),
        alarms: Sequence[tuple[float, str]] = (),
        halt: Optional[str] = None,
    ) -> None:
        super().__init__(zip(COLUMNS, array))
        self.array = array
        self.events = list(events)
        self.alarms = list(alarms)
        self.halt = halt

    @property
    def rows(self) -> int:
        """How many rows (instants) it holds."""
        return int(self.array.shape[1])

    def records(self) -> np.ndarray:
        """The rows as a NumPy structured array, one field per column."""
        dtype = np.dtype([(c, np.float64) for c in COLUMNS])
        out = np.empty(self.array.shape[1], dtype=dtype)
        for c, values in zip(COLUMNS, self.array):
            out[c] = values
        return out

    def frame(self) -> Any:
        """The rows as a pandas DataFrame (pandas must be installed)."""
        try:
            import pandas as pd  # type: ignore[import-untyped]
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Telemetry.frame() needs pandas: pip install pandas") from e
        return pd.DataFrame({c: self[c] for c in COLUMNS})

    def __repr__(self) -> str:
        n = self.rows
        span = f"{self['t_s'][0]:.3f}..{self['t_s'][-1]:.3f} s" if n else "empty"
        return f"Telemetry({n} rows, {span}, {len(self.events)} events, {len(self.alarms)} alarms)"


def run(
    scenario: Union[Scenario, str, "PathLike[str]"],
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    scheme: Optional[str] = None,
) -> Telemetry:
    """Run a scenario to its end, as ``tvc run SCENARIO --csv`` does, and return its telemetry.

    ``duration``, ``dt`` and ``scheme`` override the file's, under the rules of ``tvc run
    --duration --dt --scheme`` (:class:`ArgumentError` naming the one broken). Raises
    :class:`EngineHalted` if the engine stops early; the telemetry up to the halt is its
    ``telemetry`` attribute.
    """
    array, events, alarms, halt = _tvc.run(scenario, duration, dt, scheme)
    t = Telemetry(array, events, alarms, halt)
    if halt is not None:
        err = EngineHalted(halt)
        err.telemetry = t
        raise err
    return t


class Session:
    """An operator session, as a console opens it: the consoles' command language, the
    engine's alarms and event log, snapshots, and the whole run's telemetry.

    ``config`` is an embedded name (``flight``, ``pqm1``, ``pqm1-prime``), a parameter file
    or a :class:`Params`; ``controller`` defaults to the configuration's own (the ILCU on
    the PQM-1 stand, the FLCU elsewhere); ``supply`` is ``hpu``, ``ghu`` or
    ``ghu_accumulator``; ``dt`` and ``scheme`` follow the rule of a scenario's, so that what
    :meth:`save` writes ``tvc run`` runs. The newest ``keep`` seconds of telemetry are kept
    (``None``: all of it, which grows with the run).
    """

    def __init__(
        self,
        config: Union[str, Params, None] = None,
        controller: Optional[str] = None,
        supply: Optional[str] = None,
        dt: Optional[float] = None,
        scheme: Optional[str] = None,
        keep: Optional[float] = KEEP,
    ) -> None:
        self._native = _tvc.Session(config, controller, supply, dt, scheme, keep)

    @classmethod
    def from_scenario(
        cls, scenario: Union[Scenario, str, "PathLike[str]"], answer: bool = True, keep: Optional[float] = KEEP
    ) -> "Session":
        """A session running a scenario's events (a lesson without its model answer when
        ``answer`` is false, as a trainee's console opens it)."""
        s = cls.__new__(cls)
        s._native = _tvc.Session.from_scenario(scenario, answer, keep)
        return s

    def execute(self, line: str) -> str:
        """Carry out one command line (``step pitch 1``, ``pump a fail``, ``tm tilt 2``,
        ``controller ilcu``); returns the confirmation, raises :class:`CommandRefused`."""
        return self._native.execute(line)

    def run(self, seconds: float) -> None:
        """Run ``seconds`` of simulated time as fast as possible, releasing the GIL;
        Ctrl-C stops it at a whole step. Raises :class:`EngineHalted` if the engine stops."""
        self._native.run(seconds)

    def snapshot(self) -> Snapshot:
        """Keep the whole state now, to return to with :meth:`restore`."""
        return self._native.snapshot()

    def restore(self, snapshot: Snapshot) -> None:
        """Return exactly to a snapshot of a session of this configuration, step and scheme
        (another's raises :class:`ArgumentError`); the telemetry after it is let go."""
        self._native.restore(snapshot)

    def telemetry(self, new: bool = False) -> Telemetry:
        """The rows kept (one per logging interval, the newest ``keep`` seconds), as
        :class:`Telemetry`; with ``new``, only those logged since the last ``new`` call (a
        loop that reads as it runs copies each row once)."""
        return Telemetry(self._native.telemetry_array(new), self.events, self.alarm_history, self.halt)

    @property
    def kept_rows(self) -> tuple[int, Optional[int]]:
        """Telemetry rows kept now, and the most it keeps (``None``: no bound)."""
        return self._native.kept_rows

    def save(self, path: Union[str, "PathLike[str]"]) -> None:
        """Save the session so far as a scenario file that ``tvc run`` replays bit for bit."""
        self._native.save(path)

    @property
    def time(self) -> float:
        """Simulated time, s."""
        return self._native.time

    @property
    def dt(self) -> float:
        """Integration step, s."""
        return self._native.dt

    @property
    def config(self) -> str:
        """The configuration's name."""
        return self._native.config

    @property
    def controller(self) -> str:
        """The loop closure unit in force."""
        return self._native.controller

    @property
    def supply(self) -> str:
        """The supply in force, in words."""
        return self._native.supply

    @property
    def halt(self) -> Optional[str]:
        """Why the engine stopped, or None."""
        return self._native.halt

    @property
    def alarms(self) -> list[dict[str, Any]]:
        """The alarms now: ``kind``, ``raised`` (s), ``active``, ``acknowledged``."""
        return self._native.alarms

    @property
    def alarm_history(self) -> list[tuple[float, str]]:
        """Every alarm that rose, as (time s, alarm)."""
        return self._native.alarm_history

    @property
    def events(self) -> list[tuple[float, str]]:
        """The event log, as (time s, line)."""
        return self._native.events

    @property
    def messages(self) -> list[str]:
        """The console's message line, oldest first."""
        return self._native.messages

    def __repr__(self) -> str:
        return repr(self._native)


def analyze(config: Union[str, Params, None] = None, controller: Optional[str] = None) -> Analysis:
    """The analysis of ``tvc analyze`` (runs without the interpreter lock; Ctrl-C stops it):
    every loop's margins with its Bode data, and per controller (``ilcu``, ``flcu``,
    ``feedback_linearized``; all three by default) the linear bandwidth, the nonlinear
    bandwidths with their sine points and the Section 2.8 steps with their criteria."""
    return analysis_from(_tvc.analyze(config, controller))


def dispersion(plan: dict[str, Any]) -> Dispersion:
    """A dispersion as ``tvc analyze --dispersion``: ``plan`` has ``samples`` and optionally
    ``config`` (default flight), ``seed`` (1), ``controllers`` (all three) and ``ranges`` (a
    ranges file). Runs on every core; Ctrl-C stops it once the samples under way are done."""
    return dispersion_from(_tvc.dispersion(plan))
