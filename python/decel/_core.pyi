"""Type stubs of the compiled core (crates/decel-py)."""

from typing import Any

import numpy as np



__version__: str

class CaseError(ValueError):
    issues: list[tuple[str, str]]

class InternalError(RuntimeError): ...

class StabilityError(RuntimeError): ...

class Case:
    @staticmethod
    def from_toml(text: str) -> Case: ...
    @staticmethod
    def from_dict(obj: dict[str, Any]) -> Case: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def units(self) -> str: ...

class Progress:
    def __init__(self) -> None: ...
    @property
    def time(self) -> float: ...

class Rows:
    """A run's output rows: each row's state; the columns are computed when asked for."""
    def __len__(self) -> int: ...
    def columns(self) -> tuple[list[str], np.ndarray, str | None]:
        """(names, values: a row per column, SI, angles in radians; None or the message of an
        evaluation that failed, the columns stopping there)."""

def simulate(case: Case, progress: Progress | None = None, history: bool = True) -> dict[str, Any]:
    """{"rows": Rows, "summary": {...},
    "events": [(t, kind, detail in the case's units, template, [(name, SI value, dimension)])],
    "decelerators": [(name, column prefix)]} (prefix "" for one decelerator, else "NAME.")."""

def time_derivative(case: Case, evaluations: int) -> float: ...
def columns(case: Case | None = None, several: bool = False) -> list[tuple[str, str, str]]:
    """(name, dimension, description) of each history column: of `case`, or of a
    one-decelerator case (`several`: and `tension_total`)."""
def dimensions() -> dict[str, dict[str, tuple[float, str]]]: ...
def schema() -> str: ...
def stability(case: Case, altitude: float | None = None, planar: bool | None = None) -> dict[str, Any]:
    """{"trim": {...}, "modes": [{name, real, imag, frequency, ...}], "planar", "wall_seconds"} (SI, radians)"""
def render(template: str, values: list[tuple[str, float, str]], units: str) -> str: ...

