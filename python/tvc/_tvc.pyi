"""Type stubs of the native half of the package (``tvc._tvc``, written in Rust)."""

from os import PathLike
from typing import Any, Optional, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "ArgumentError",
    "CommandRefused",
    "ConfigError",
    "DEFAULT_DT",
    "EngineHalted",
    "Params",
    "Scenario",
    "Session",
    "Snapshot",
    "TvcError",
    "analyze",
    "campaign_case",
    "campaign_columns",
    "campaign_run",
    "campaign_size",
    "columns",
    "configs",
    "dispersion",
    "run",
    "sweep_case",
    "sweep_cases",
    "sweep_run",
    "sweep_table",
]

DEFAULT_DT: float

class TvcError(Exception):
    """Every error the engine raises."""

class ArgumentError(TvcError):
    """An argument of the wrong kind or out of range; the message starts with its name."""

class ConfigError(TvcError):
    """A parameter, scenario or plan file (or name) that is invalid."""

    file: str
    line: Optional[int]
    field: str

class CommandRefused(TvcError):
    """A command the session refused; the message says why."""

class EngineHalted(TvcError):
    """The engine stopped: a state diverged or left what the physics allows."""

    telemetry: Any

def configs() -> list[str]:
    """Names of the embedded configurations."""

def columns() -> list[str]:
    """The telemetry columns, in the CSV's order."""

@final
class Params:
    """A configuration of the TVC system."""

    @staticmethod
    def load(name_or_path: str) -> "Params":
        """An embedded configuration (``flight``, ``pqm1``, ``pqm1-prime``) or a TOML file."""
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    def to_json(self) -> str:
        """Every parameter as JSON text."""

@final
class Scenario:
    """A scenario file: configuration, timing and events."""

    @staticmethod
    def load(path: str) -> "Scenario": ...
    def with_timing(
        self, duration: Optional[float] = None, dt: Optional[float] = None, scheme: Optional[str] = None
    ) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def config(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def scheme(self) -> str: ...
    @property
    def log_interval(self) -> float: ...
    @property
    def is_lesson(self) -> bool: ...
    @property
    def events(self) -> list[tuple[float, str]]: ...

@final
class Snapshot:
    """A kept state of a session."""

    @property
    def time(self) -> float: ...

@final
class Session:
    """The core's operator session (the package's ``tvc.Session`` wraps it)."""

    def __new__(
        cls,
        config: Union[str, Params, None] = None,
        controller: Optional[str] = None,
        supply: Optional[str] = None,
        dt: Optional[float] = None,
        scheme: Optional[str] = None,
        keep: Optional[float] = ...,
    ) -> "Session": ...
    @staticmethod
    def from_scenario(
        scenario: Union[Scenario, str, "PathLike[str]"], answer: bool = True, keep: Optional[float] = ...
    ) -> "Session": ...
    def execute(self, line: str) -> str: ...
    def run(self, seconds: float) -> None: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snap: Snapshot) -> None: ...
    def telemetry_array(self, new: bool = False) -> npt.NDArray[np.float64]: ...
    @property
    def kept_rows(self) -> tuple[int, Optional[int]]: ...
    def save(self, path: Union[str, "PathLike[str]"]) -> None: ...
    @property
    def time(self) -> float: ...
    @property
    def dt(self) -> float: ...
    @property
    def controller(self) -> str: ...
    @property
    def supply(self) -> str: ...
    @property
    def config(self) -> str: ...
    @property
    def halt(self) -> Optional[str]: ...
    @property
    def alarms(self) -> list[dict[str, Any]]: ...
    @property
    def alarm_history(self) -> list[tuple[float, str]]: ...
    @property
    def events(self) -> list[tuple[float, str]]: ...
    @property
    def messages(self) -> list[str]: ...

def run(
    scenario: Union[Scenario, str, "PathLike[str]"],
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    scheme: Optional[str] = None,
) -> tuple[npt.NDArray[np.float64], list[tuple[float, str]], list[tuple[float, str]], Optional[str]]:
    """A scenario run as ``tvc run`` runs it: (columns × rows array, events, alarms, halt)."""

def analyze(config: Union[str, Params, None] = None, controller: Optional[str] = None) -> dict[str, Any]:
    """The analysis of ``tvc analyze`` as plain dictionaries (``tvc.analyze`` types them:
    :class:`tvc.Analysis`)."""

def dispersion(plan: dict[str, Any]) -> dict[str, Any]:
    """A dispersion as plain dictionaries (``tvc.dispersion`` types them: :class:`tvc.Dispersion`)."""

def campaign_columns() -> list[str]:
    """The FMEA worksheet's columns."""

def campaign_size(text: str, base: str) -> int:
    """How many cases a campaign file's text plans."""

def campaign_run(text: str, base: str, jobs: Optional[int] = None) -> list[list[str]]:
    """The whole campaign on this machine's cores: the worksheet's rows."""

def campaign_case(text: str, base: str, index: int) -> list[str]:
    """One case's worksheet row, judged against its healthy twin."""

def sweep_cases(set: list[str], random: Optional[int] = None, seed: int = 0) -> list[list[tuple[str, str]]]:
    """A sweep's cases: the grid of ``PATH=…`` fields, or a seeded random design."""

def sweep_case(path: Union[str, "PathLike[str]"], set: list[tuple[str, str]]) -> bytes:
    """One sweep case's figures, as bytes for :func:`sweep_table`."""

def sweep_table(cases: list[bytes]) -> tuple[list[str], list[list[str]]]:
    """A sweep's table from its cases' bytes: header and rows."""

def sweep_run(
    path: Union[str, "PathLike[str]"], cases: list[list[tuple[str, str]]], jobs: Optional[int] = None
) -> tuple[list[str], list[list[str]]]:
    """The whole sweep on this machine's cores: header and rows."""
