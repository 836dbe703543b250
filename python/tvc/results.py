"""Typed results of :func:`tvc.analyze` and :func:`tvc.dispersion`: each figure a named
field with its unit in the name (``_db``, ``_deg``, ``_hz``), each array a NumPy array.

Both report the same loops: the loop closure units' loops as ``tvc analyze`` breaks them,
and the feedback-linearized controller's loop broken at the current (the dispersion's).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

Array = npt.NDArray[np.float64]

__all__ = [
    "Analysis",
    "Bode",
    "ControllerAnalysis",
    "ControllerSpread",
    "Criterion",
    "Dispersion",
    "LoopMargins",
    "LoopSpread",
    "SineSweep",
    "StepCheck",
]


@dataclass(frozen=True)
class Bode:
    """An open loop's frequency response on 0.1–1000 Hz (800 points)."""

    hz: Array
    db: Array
    deg: Array


@dataclass(frozen=True)
class LoopMargins:
    """One loop broken where the analysis breaks it, with its margins at the tuned gain."""

    name: str
    #: Where it is broken (its input) and what is fed back, with their units.
    input: str
    output: str
    gain_margin_db: float
    phase_crossover_hz: float
    phase_margin_deg: float
    gain_crossover_hz: float
    #: The thesis' targets where it sets them (``None`` for the feedback-linearized loop).
    target_gain_margin_db: Optional[float]
    target_phase_margin_deg: Optional[float]
    bode: Bode


@dataclass(frozen=True)
class SineSweep:
    """The nonlinear model's closed-loop response to sines of one amplitude."""

    amplitude_deg: float
    bandwidth_hz: float
    hz: Array
    #: |θ/θcmd| (a ratio, not dB) and its phase at each frequency.
    gain: Array
    phase_deg: Array


@dataclass(frozen=True)
class Criterion:
    """One Section 2.8 criterion of a step: what was measured against its bound."""

    name: str
    measured: float
    bound: str
    unit: str
    passed: bool


@dataclass(frozen=True)
class StepCheck:
    """A step of the nonlinear model and the criteria that apply to it."""

    command_deg: float
    t: Array
    y: Array
    criteria: list[Criterion]


@dataclass(frozen=True)
class ControllerAnalysis:
    """One controller: its linear closed loop (``None`` where there is none to analyse) and
    its nonlinear sine sweeps and steps."""

    linear_bandwidth_hz: Optional[float]
    linear_stable: Optional[bool]
    nonlinear: list[SineSweep]
    steps: list[StepCheck]


@dataclass(frozen=True)
class Analysis:
    """What ``tvc analyze`` reports, for one configuration."""

    config: str
    loops: list[LoopMargins]
    controllers: dict[str, ControllerAnalysis]

    def loop(self, name: str) -> LoopMargins:
        """The loop of this name (``KeyError`` naming the loops there are)."""
        for loop in self.loops:
            if loop.name == name:
                return loop
        raise KeyError(f"no loop {name!r}: {', '.join(l.name for l in self.loops)}")


@dataclass(frozen=True)
class LoopSpread:
    """One loop's margins, one value per sample."""

    gain_margin_db: Array
    phase_margin_deg: Array


@dataclass(frozen=True)
class ControllerSpread:
    """One controller over the samples of a dispersion."""

    loops: dict[str, LoopSpread]
    #: One per sample (NaN where the sample has no linear closed loop).
    linear_bandwidth_hz: Array
    #: The fraction of samples (0 to 1) that pass every criterion of every step.
    all_criteria_pass_rate: float
    #: Per step (deg), per criterion: the fraction of samples that pass it.
    pass_rates: dict[float, dict[str, float]]


@dataclass(frozen=True)
class Dispersion:
    """A dispersion: the parameters drawn (their factors on the nominal) and per controller
    the outcomes."""

    config: str
    seed: int
    parameters: list[str]
    factors: dict[str, Array]
    controllers: dict[str, ControllerSpread]


def analysis_from(d: dict[str, Any]) -> Analysis:
    """The native module's dictionary as an :class:`Analysis`."""
    loops = [
        LoopMargins(
            name=l["name"],
            input=l["input"],
            output=l["output"],
            gain_margin_db=l["gain_margin_db"],
            phase_crossover_hz=l["phase_crossover_hz"],
            phase_margin_deg=l["phase_margin_deg"],
            gain_crossover_hz=l["gain_crossover_hz"],
            target_gain_margin_db=l["target_gain_margin_db"],
            target_phase_margin_deg=l["target_phase_margin_deg"],
            bode=Bode(**l["bode"]),
        )
        for l in d["loops"]
    ]
    controllers = {
        name: ControllerAnalysis(
            linear_bandwidth_hz=c["linear_bandwidth_hz"],
            linear_stable=c["linear_stable"],
            nonlinear=[SineSweep(**s) for s in c["nonlinear"]],
            steps=[
                StepCheck(s["command_deg"], s["t"], s["y"], [Criterion(**k) for k in s["criteria"]])
                for s in c["steps"]
            ],
        )
        for name, c in d["controllers"].items()
    }
    return Analysis(config=d["config"], loops=loops, controllers=controllers)


def dispersion_from(d: dict[str, Any]) -> Dispersion:
    """The native module's dictionary as a :class:`Dispersion`."""
    controllers = {
        name: ControllerSpread(
            loops={n: LoopSpread(**l) for n, l in c["loops"].items()},
            linear_bandwidth_hz=c["linear_bandwidth_hz"],
            all_criteria_pass_rate=c["all_criteria_pass_rate"],
            pass_rates={float(step): dict(rates) for step, rates in c["pass_rates"].items()},
        )
        for name, c in d["controllers"].items()
    }
    return Dispersion(
        config=d["config"],
        seed=d["seed"],
        parameters=list(d["parameters"]),
        factors=dict(d["factors"]),
        controllers=controllers,
    )
