"""Writers to attach with ``sim.operations.append``: GSD trajectories and time-series
tables, in the formats ``colony run`` writes.

    sim.operations.append(colony.write.GSD("traj.gsd", trigger=1000))
    sim.operations.append(colony.write.Table("log.csv", trigger=100))
    sim.run(10_000)
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Union

from .operations import Operation, _period

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation

PathLike = Union[str, "os.PathLike[str]"]

_MODES = ("x", "w", "a")


def _mode(mode: str) -> str:
    if mode not in _MODES:
        raise ValueError(f'mode = {mode!r}: one of "x" (new file only), "w" (replace), "a" (append)')
    return mode


class GSD(Operation):
    """A GSD trajectory (HOOMD schema, read by the ``gsd`` package, OVITO and freud) with
    a frame every ``trigger`` steps; the first when the next run starts at a multiple of
    it. The config is stored with the first frame, so ``Simulation.from_gsd`` continues
    from any frame.

    As in ``colony run``, forces are recomputed from scratch after each frame, so a
    restart from a frame retraces the run bit for bit and a run with the CLI's frame
    period gives the CLI's bits. ``mode``: "x" refuses an existing file, "w" replaces it,
    "a" appends."""

    def __init__(self, filename: PathLike, trigger: int, mode: str = "x"):
        self.filename = Path(filename)
        self.trigger = _period(trigger)
        self.mode = _mode(mode)

    def _attach(self, sim: "Simulation") -> None:
        self._id = sim._e.attach_gsd(str(self.filename), self.trigger, self.mode)
        self._sim = sim
        # Appending to this file after a detach continues it.
        if self.mode == "w":
            self.mode = "a"

    def __repr__(self) -> str:
        return f"colony.write.GSD({str(self.filename)!r}, trigger={self.trigger})"


class Table(Operation):
    """A CSV time series with the columns of a run directory's timeseries.csv (step, t,
    t·k_a, cells, particles, divisions, apoptoses, kBT, pressure, extent) every
    ``trigger`` steps; the virial is computed at those steps only."""

    def __init__(self, filename: PathLike, trigger: int, mode: str = "x"):
        self.filename = Path(filename)
        self.trigger = _period(trigger)
        self.mode = _mode(mode)

    def _attach(self, sim: "Simulation") -> None:
        self._id = sim._e.attach_table(str(self.filename), self.trigger, self.mode)
        self._sim = sim
        if self.mode == "w":
            self.mode = "a"

    def __repr__(self) -> str:
        return f"colony.write.Table({str(self.filename)!r}, trigger={self.trigger})"
