"""Operations attached to a simulation (HOOMD's ``sim.operations``): writers, loggers,
measurements and Python callbacks, each run at the steps its ``trigger`` names (an int
period or a :mod:`colony.trigger`) while ``sim.run(steps)`` advances. As in HOOMD,
``sim.operations += op``, ``sim.operations.writers.append(op)``, ``.computes`` and
``.updaters`` attach them.

GSD frames, table rows and measurements run inside the engine's step loop (no GIL, the
same code as ``colony run``); a :class:`Callback` runs in Python between chunks of
steps. An operation belongs to at most one simulation at a time.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Callable, Iterable, Iterator, List, Optional, Tuple, Union

from .trigger import Trigger, as_trigger

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation


def _period(trigger: Any) -> Trigger:
    """A trigger: a colony.trigger or an int period in steps (``Periodic(n)``)."""
    return as_trigger(trigger)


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
    """``action(sim)`` at the steps ``trigger`` names (an int period or a
    :mod:`colony.trigger`), after the step (state views are valid inside it). The run
    stops with the exception when it raises. In ``sim.operations`` it counts as an
    updater (HOOMD's ``CustomUpdater``): it may change the state."""

    def __init__(self, action: Any = None, trigger: Any = None):
        # HOOMD's CustomUpdater takes (trigger, action): either order is understood, the
        # action being the callable that is not a colony.trigger.
        if isinstance(action, Trigger) or (
            not callable(action) and callable(trigger) and not isinstance(trigger, Trigger)
        ):
            action, trigger = trigger, action
        if not callable(action) or isinstance(action, Trigger):
            raise TypeError(f"action = {action!r}: a callable, action(sim)")
        if trigger is None:
            raise TypeError("Callback() needs trigger= (an int period or a colony.trigger)")
        self.action = action
        self.trigger = _period(trigger)

    def _attach(self, sim: "Simulation") -> None:
        self._sim = sim

    def __repr__(self) -> str:
        return f"colony.Callback({self.action!r}, trigger={self.trigger})"


def _kinds() -> Tuple[type, type, type]:
    from .measure import Measure
    from .write import GSD, Table

    return (GSD, Table), (Measure,), (Callback,)  # type: ignore[return-value]


class _Group:
    """The operations of one kind (HOOMD's ``operations.writers`` and the like): a list
    one appends to, removes from or adds to with ``+=``; they run in the order of
    ``sim.operations``."""

    def __init__(self, ops: "Operations", name: str, index: int):
        self._ops = ops
        self._name = name
        self._index = index

    def _classes(self) -> tuple:
        return _kinds()[self._index]

    def _check(self, op: Any) -> None:
        if not isinstance(op, self._classes()):
            names = ", ".join(c.__name__ for c in self._classes())
            raise TypeError(f"{op!r} is not one of sim.operations.{self._name} ({names})")

    def append(self, op: Operation) -> None:
        self._check(op)
        self._ops.append(op)

    def extend(self, ops: Iterable[Operation]) -> None:
        for op in ops:
            self.append(op)

    def remove(self, op: Operation) -> List[str]:
        self._check(op)
        return self._ops.remove(op)

    def clear(self) -> None:
        for op in list(self):
            self._ops.remove(op)

    def __iadd__(self, op: Union[Operation, Iterable[Operation]]) -> "_Group":
        if isinstance(op, Operation):
            self.append(op)
        else:
            self.extend(op)
        return self

    def __isub__(self, op: Operation) -> "_Group":
        self.remove(op)
        return self

    def _list(self) -> List[Operation]:
        return [op for op in self._ops if isinstance(op, self._classes())]

    def __iter__(self) -> Iterator[Operation]:
        return iter(self._list())

    def __len__(self) -> int:
        return len(self._list())

    def __getitem__(self, k: int) -> Operation:
        return self._list()[k]

    def __contains__(self, op: object) -> bool:
        return op in self._list()

    def __repr__(self) -> str:
        return f"colony.operations.{self._name}({self._list()!r})"


def _group(name: str, index: int, doc: str) -> property:
    def get(self: "Operations") -> _Group:
        return _Group(self, name, index)

    def set_(self: "Operations", value: Any) -> None:
        # `sim.operations.writers += gsd` assigns the group back to itself.
        if not (isinstance(value, _Group) and value._ops is self and value._name == name):
            raise AttributeError(f"sim.operations.{name} cannot be replaced: append to it")

    return property(get, set_, doc=doc)


class Operations:
    """The operations of a simulation, in the order they run at a step."""

    def __init__(self, sim: "Simulation"):
        self._sim = sim
        self._ops: List[Operation] = []

    writers = _group("writers", 0, "The writers: colony.write.GSD and colony.write.Table.")
    computes = _group("computes", 1, "The in-run measurements: colony.measure.Measure.")
    updaters = _group("updaters", 2, "The Python actions: colony.Callback (HOOMD's CustomUpdater).")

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

    #: HOOMD's name for :meth:`append`.
    add = append

    def __iadd__(self, op: Union[Operation, Iterable[Operation]]) -> "Operations":
        """``sim.operations += op`` (or a list of them) attaches, as HOOMD's does."""
        for o in [op] if isinstance(op, Operation) else list(op):
            self.append(o)
        return self

    def __isub__(self, op: Operation) -> "Operations":
        self.remove(op)
        return self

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
