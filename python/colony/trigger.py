"""Triggers: the steps at which an operation runs, as in HOOMD-blue's ``hoomd.trigger``.

    colony.write.GSD(trigger=colony.trigger.Periodic(1000, phase=500), filename="t.gsd")

An int ``n`` where a trigger goes means ``Periodic(n)``. A trigger is called with a step
and says whether it fires there: ``Periodic(100, phase=50)(150) is True``. The engine
evaluates the same rule inside its step loop.
"""

from __future__ import annotations

import operator
from typing import Any, Optional, Tuple

__all__ = ["Trigger", "Periodic", "After", "Before", "On", "as_trigger"]


def _step(name: str, v: Any, least: int = 0) -> int:
    if isinstance(v, bool):
        raise TypeError(f"{name} = {v!r}: an integer number of steps, not a bool")
    try:
        n = operator.index(v)
    except TypeError:
        raise TypeError(
            f"{name} = {v!r}: an integer number of steps, got {type(v).__name__}"
        ) from None
    if n < least:
        raise ValueError(f"{name} = {n}: at least {least}")
    return n


class Trigger:
    """Base of the triggers. ``trigger(step)`` says whether it fires at ``step``."""

    def __call__(self, step: int) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def next_after(self, step: int) -> Optional[int]:
        """The first step after ``step`` at which it fires (None: never again)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def _spec(self) -> Tuple[str, int, int]:
        """(kind, a, b) for the engine."""
        raise NotImplementedError  # pragma: no cover - abstract

    def __eq__(self, other: object) -> bool:
        return type(self) is type(other) and self._spec() == other._spec()  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(self._spec())


class Periodic(Trigger):
    """Fires at steps ``phase + k * period`` (k = 0, 1, ...): HOOMD's
    ``trigger.Periodic(period, phase=0)``."""

    def __init__(self, period: int, phase: int = 0):
        self.period = _step("period", period, 1)
        self.phase = _step("phase", phase, 0)

    def __call__(self, step: int) -> bool:
        return step >= self.phase and (step - self.phase) % self.period == 0

    def next_after(self, step: int) -> Optional[int]:
        if step < self.phase:
            return self.phase
        return step + self.period - (step - self.phase) % self.period

    def _spec(self) -> Tuple[str, int, int]:
        return ("periodic", self.period, self.phase)

    def __repr__(self) -> str:
        ph = f", phase={self.phase}" if self.phase else ""
        return f"colony.trigger.Periodic({self.period}{ph})"


class _AtStep(Trigger):
    """A trigger set by one ``timestep``; ``_KIND`` names it for the engine."""

    _KIND = ""

    def __init__(self, timestep: int):
        self.timestep = _step("timestep", timestep)

    def _spec(self) -> Tuple[str, int, int]:
        return (self._KIND, self.timestep, 0)

    def __repr__(self) -> str:
        return f"colony.trigger.{type(self).__name__}({self.timestep})"


class After(_AtStep):
    """Fires at every step after ``timestep`` (HOOMD's ``trigger.After``)."""

    _KIND = "after"

    def __call__(self, step: int) -> bool:
        return step > self.timestep

    def next_after(self, step: int) -> Optional[int]:
        return max(step, self.timestep) + 1


class Before(_AtStep):
    """Fires at every step before ``timestep`` (HOOMD's ``trigger.Before``)."""

    _KIND = "before"

    def __call__(self, step: int) -> bool:
        return step < self.timestep

    def next_after(self, step: int) -> Optional[int]:
        return step + 1 if step + 1 < self.timestep else None


class On(_AtStep):
    """Fires at ``timestep`` only (HOOMD's ``trigger.On``)."""

    _KIND = "on"

    def __call__(self, step: int) -> bool:
        return step == self.timestep

    def next_after(self, step: int) -> Optional[int]:
        return self.timestep if step < self.timestep else None


def as_trigger(t: Any, name: str = "trigger") -> Trigger:
    """A trigger from a Trigger or an int period (``Periodic(n)``)."""
    if isinstance(t, Trigger):
        return t
    if isinstance(t, bool) or not hasattr(t, "__index__"):
        raise TypeError(
            f"{name} = {t!r}: a colony.trigger (Periodic, After, Before, On) or an int "
            f"period in steps, got {type(t).__name__}"
        )
    n = operator.index(t)
    if n < 1:
        raise ValueError(f"{name} = {n}: a period of at least 1 step")
    return Periodic(n)
