"""Operations attached to a simulation (HOOMD's ``sim.operations``): writers, loggers,
measurements and Python callbacks, each run every ``trigger`` steps while
``sim.run(steps)`` advances.

GSD frames, table rows and measurements run inside the engine's step loop (no GIL, the
same code as ``colony run``); a :class:`Callback` runs in Python between chunks of
steps. An operation belongs to at most one simulation at a time.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Iterator, List, Optional

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation


def _period(trigger: Any) -> int:
    """A trigger: an int period in steps (HOOMD's ``Periodic``), at least 1."""
    period = getattr(trigger, "period", trigger)
    if isinstance(period, bool) or not isinstance(period, int) or period < 1:
        raise ValueError(f"trigger = {trigger!r}: a period of at least 1 step")
    return period


class Operation:
    """Base of attachable operations."""

    _sim: Optional["Simulation"] = None
    _id: Optional[int] = None

    @property
    def attached(self) -> bool:
        return self._sim is not None

    def _attach(self, sim: "Simulation") -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def _finished(self, files: List[str]) -> None:
        """Called when the engine finished the operation (a measurement at its stop)."""

    def _detach(self) -> List[str]:
        sim, self._sim = self._sim, None
        if sim is None or self._id is None:
            return []
        files = [str(f) for f in sim._e.detach(self._id)]
        self._id = None
        return files


class Callback(Operation):
    """``action(sim)`` every ``trigger`` steps, after the step (state views are valid
    inside it). The run stops with the exception when it raises."""

    def __init__(self, action: Callable[["Simulation"], Any], trigger: int):
        if not callable(action):
            raise TypeError("action must be callable: action(sim)")
        self.action = action
        self.trigger = _period(trigger)

    def _attach(self, sim: "Simulation") -> None:
        self._sim = sim

    def __repr__(self) -> str:
        return f"colony.Callback({self.action!r}, trigger={self.trigger})"


class Operations:
    """The operations of a simulation, in the order they run at a step."""

    def __init__(self, sim: "Simulation"):
        self._sim = sim
        self._ops: List[Operation] = []

    def append(self, op: Operation) -> None:
        """Attaches ``op``; its files open now (so a bad path fails here)."""
        if not isinstance(op, Operation):
            raise TypeError(f"{op!r} is not a colony operation (GSD, Table, Measure, Callback)")
        if op.attached:
            raise ValueError(f"{op!r} is already attached to a simulation")
        op._attach(self._sim)
        self._ops.append(op)

    def remove(self, op: Operation) -> List[str]:
        """Detaches ``op``: flushes a writer, writes a measurement's files now.
        Returns the files it wrote."""
        self._ops.remove(op)
        return op._detach()

    def clear(self) -> None:
        for op in list(self._ops):
            self.remove(op)

    @property
    def callbacks(self) -> List[Callback]:
        return [op for op in self._ops if isinstance(op, Callback)]

    def __iter__(self) -> Iterator[Operation]:
        return iter(list(self._ops))

    def __len__(self) -> int:
        return len(self._ops)

    def __contains__(self, op: object) -> bool:
        return op in self._ops

    def __repr__(self) -> str:
        return f"colony.Operations({self._ops!r})"
