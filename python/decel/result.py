"""Running a case and its results."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from . import _core
from .case import Case
from .units import convert_history, from_core, history_from_core, summary_from_core, unit_name


class SimulationError(RuntimeError):
    """A run that failed numerically. `.result` keeps what it had computed."""

    def __init__(self, message: str, result: "Result"):
        super().__init__(message)
        self.result = result


@dataclass(frozen=True)
class Event:
    """An event of a run with its numbers as data.

    `template` is the detail with `{name}` (or `{name:.N}`) placeholders for `values`,
    each `(name, SI value, dimension)` (radians for angles); :meth:`detail` writes it in a
    unit system.
    """

    t: float
    kind: str
    template: str
    values: tuple[tuple[str, float, str], ...] = ()

    def detail(self, units: str = "si") -> str:
        """The detail with its numbers in "si" or "english"."""
        return _core.render(self.template, list(self.values), units) if self.values else self.template

    def values_in(self, units: str) -> dict[str, tuple[float, str]]:
        """name -> (value, unit) in "si" or "english" (degrees for angles)."""
        return {n: (from_core(v, d, units), unit_name(d, units)) for n, v, d in self.values}


@dataclass
class Result:
    """What a run produced: the history (SI, angles in degrees), the summary and events.

    `events` is a list of `(t, kind, detail)` with the detail in the case's units;
    `event_data` holds the same events as :class:`Event` objects, numbers as data.
    The run keeps each output row's state; the history's columns are computed from them
    when `history` is first read (as RocketPy computes a flight's outputs when asked).
    """

    case: Case
    summary: dict[str, Any]
    events: list[tuple[float, str, str]] = field(default_factory=list)
    event_data: list[Event] = field(default_factory=list)
    rows: Any = field(default=None, repr=False, compare=False)
    _history: pd.DataFrame | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def history(self) -> pd.DataFrame:
        """The history: a row per output time and event, SI, angles in degrees."""
        if self._history is None:
            names, values, failed = self.rows.columns()
            if failed:
                warnings.warn(f"{self.case.name}: the history stops early: {failed}", RuntimeWarning, stacklevel=2)
            self._history = history_from_core(names, values, "si")
        return self._history

    @property
    def ok(self) -> bool:
        return self.summary.get("end_reason") != "error"

    def events_in(self, units: str) -> list[tuple[float, str, str]]:
        """The events as `(t, kind, detail)` with the details in "si" or "english"."""
        if units == self.case.units or not self.event_data:
            return list(self.events)
        return [(e.t, e.kind, e.detail(units)) for e in self.event_data]

    def error_in(self, units: str) -> str | None:
        """The failure message (None for a run that did not fail) in "si" or "english"."""
        if units == self.case.units:
            return self.summary.get("error")
        failed = [e for e in self.event_data if e.kind == "error"]
        return failed[-1].detail(units) if failed else self.summary.get("error")

    def history_in(self, units: str) -> pd.DataFrame:
        """The history in "si" or "english" (angles in degrees in both)."""
        return convert_history(self.history, "si", units)

    def __repr__(self) -> str:
        s = self.summary
        return f"Result({self.case.title!r}, end_reason={s['end_reason']!r}, rows={len(self.rows) if self._history is None else len(self._history)}, peak_tension={s['peak_tension']:.6g} N)"


def simulate(case: Case, *, raise_on_error: bool = True, progress: Any = None, history: bool = True) -> Result:
    """Run a case in the compiled core (the GIL is released while it runs).

    A run that fails numerically raises :class:`SimulationError` carrying the partial
    result, unless `raise_on_error` is False, when the result says `end_reason = "error"`.
    `progress` is an optional :class:`decel._core.Progress` to watch from another thread.
    `history=False` keeps only the last row (for studies: the summary is complete either way).
    """
    if not isinstance(case, Case):
        raise TypeError(f"simulate() takes a decel.Case, got {type(case).__name__}")
    raw = _core.simulate(case._core, progress, history)
    result = Result(
        case=case,
        rows=raw["rows"],
        summary=summary_from_core(raw["summary"], "si"),
        events=[(t, kind, detail) for t, kind, detail, _, _ in raw["events"]],
        event_data=[Event(t, kind, template, tuple(values)) for t, kind, _, template, values in raw["events"]],
    )
    if raise_on_error and not result.ok:
        raise SimulationError(f"{case.name}: the run failed {result.summary['error']}", result)
    return result
