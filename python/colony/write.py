"""Writers to attach with ``sim.operations.append``: GSD trajectories and time-series
tables, in the formats ``colony run`` writes.

    sim.operations.writers.append(colony.write.GSD(trigger=1000, filename="traj.gsd"))
    sim.operations += colony.write.Table(trigger=100, filename="log.csv")
    sim.run(10_000)
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Tuple, Union

from .operations import Operation
from .trigger import as_trigger

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation

PathLike = Union[str, "os.PathLike[str]"]

_MODES = ("x", "w", "a")
# HOOMD's modes (binary file modes) mean the same.
_HOOMD_MODES = {"xb": "x", "wb": "w", "ab": "a"}


def _mode(mode: str) -> str:
    if isinstance(mode, str) and mode in _HOOMD_MODES:
        return _HOOMD_MODES[mode]
    if mode not in _MODES:
        raise ValueError(f'mode = {mode!r}: one of "x" (new file only), "w" (replace), "a" (append)')
    return mode


def _is_file(v: Any) -> bool:
    return isinstance(v, (str, os.PathLike))


def _args(cls: str, args: tuple, trigger: Any, filename: Any, mode: Any) -> Tuple[Any, Any, Any]:
    """(trigger, filename, mode) of a writer's call. Keywords are the clear form;
    positionally, HOOMD's order ``(trigger, filename)`` and colony's earlier
    ``(filename, trigger)`` are both taken, told apart by type (a path is a str or
    path object, a trigger an int or a colony.trigger)."""
    rest = list(args)
    if len(rest) == 3 and isinstance(rest[2], str) and rest[2] in (*_MODES, *_HOOMD_MODES):
        if mode is not None:
            raise TypeError(f"{cls}(): mode given twice")
        mode = rest.pop()
    if len(rest) > 2:
        raise TypeError(
            f"{cls}() takes (trigger, filename) positionally and mode= by keyword; got {len(args)} positional arguments"
        )
    for v in rest:
        if _is_file(v):
            if filename is not None:
                raise TypeError(f"{cls}(): two file names ({filename!r}, {v!r}): give trigger= and filename=")
            filename = v
        else:
            if trigger is not None:
                raise TypeError(f"{cls}(): two triggers ({trigger!r}, {v!r}): give trigger= and filename=")
            trigger = v
    if filename is None:
        raise TypeError(f"{cls}() needs filename= (a path)")
    if trigger is None:
        raise TypeError(f"{cls}() needs trigger= (an int period in steps or a colony.trigger)")
    return as_trigger(trigger), Path(filename), _mode("x" if mode is None else mode)


class _FileWriter(Operation):
    """A writer of one file at the steps of a trigger; ``_engine_attach`` opens it in the
    engine."""

    def __init__(self, *args: Any, trigger: Any = None, filename: Optional[PathLike] = None,
                 mode: Optional[str] = None):
        self.trigger, self.filename, self.mode = _args(
            type(self).__name__, args, trigger, filename, mode
        )

    def _engine_attach(self, sim: "Simulation") -> int:  # pragma: no cover - abstract
        raise NotImplementedError

    def _attach(self, sim: "Simulation") -> None:
        self._id = self._engine_attach(sim)
        self._sim = sim
        # Appending to this file after a detach continues it.
        if self.mode == "w":
            self.mode = "a"

    def __repr__(self) -> str:
        name = type(self).__name__
        return f"colony.write.{name}(trigger={self.trigger!r}, filename={str(self.filename)!r})"


class GSD(_FileWriter):
    """A GSD trajectory (HOOMD schema, read by the ``gsd`` package, OVITO and freud) with
    a frame at each step ``trigger`` names (an int period or a :mod:`colony.trigger`);
    the first when the next run starts at such a step. The config is stored with the
    first frame, so ``Simulation.from_gsd`` continues from any frame.

    ``GSD(trigger=1000, filename="t.gsd")``; positionally HOOMD's order
    ``GSD(1000, "t.gsd")`` and the reverse are both understood (a path and a trigger
    differ in type).

    As in ``colony run``, forces are recomputed from scratch after each frame, so a
    restart from a frame retraces the run bit for bit and a run with the CLI's frame
    period gives the CLI's bits. ``mode``: "x" (default) refuses an existing file
    (FileExistsError), "w" replaces it, "a" appends; HOOMD's "xb", "wb", "ab" are the
    same."""

    def _engine_attach(self, sim: "Simulation") -> int:
        return sim._e.attach_gsd(str(self.filename), self.trigger._spec(), self.mode)


class Table(_FileWriter):
    """A CSV time series with the columns of a run directory's timeseries.csv (step, t,
    t·k_a, cells, particles, divisions, apoptoses, kBT, pressure, extent) at each step
    ``trigger`` names; the virial is computed at those steps only. Arguments as
    :class:`GSD`."""

    def _engine_attach(self, sim: "Simulation") -> int:
        return sim._e.attach_table(str(self.filename), self.trigger._spec(), self.mode)
