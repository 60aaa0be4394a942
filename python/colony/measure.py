"""In-run measurements to attach with ``sim.operations.append``: the profiles, fronts,
speed, boundary cells and phase of a ``[measure]`` section, sampled while the
simulation runs and written into ``out/analysis/`` (the files of ``colony run`` with
``[measure]``) when the run reaches ``stop``.

    m = colony.measure.Measure("out", every=100, window=[0.5, 1.0])
    sim.operations.append(m)
    sim.run()
    m.results["phases"]["phase"]
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Union

from . import _toml
from .operations import Operation

if TYPE_CHECKING:  # pragma: no cover
    from .simulation import Simulation

PathLike = Union[str, "os.PathLike[str]"]


class Measure(Operation):
    """The measurements from the step it is attached at to step ``stop`` (default: the
    config's run length). ``options`` are ``[measure]`` keys (``every``, ``window``,
    ``bin_width``, ``profiles``, ...) and replace the config's ``[measure]`` section;
    without any, the config's is used (or the defaults). They are checked when
    attached, with the CLI's messages.

    When the simulation reaches ``stop`` (or the measurement is removed from
    ``sim.operations``) it writes ``out/analysis/``; :attr:`files` and :attr:`results`
    then hold what it wrote."""

    def __init__(self, out: PathLike, stop: Optional[int] = None, **options: Any):
        self.out = Path(out)
        self.stop = stop
        self.options: Dict[str, Any] = options
        self.files: List[Path] = []

    def _attach(self, sim: "Simulation") -> None:
        stop = sim.total_steps if self.stop is None else int(self.stop)
        text = _toml.dumps(self.options) if self.options else None
        self._id = sim._e.attach_measure(str(self.out), stop, text)
        self._sim = sim
        self.files = []

    def _detach(self) -> List[str]:
        files = super()._detach()
        if files:
            self.files = [Path(f) for f in files]
        return files

    def _finished(self, files: List[str]) -> None:
        self.files = [Path(f) for f in files]

    @property
    def done(self) -> bool:
        """Whether the analysis has been written."""
        return bool(self.files)

    @property
    def results(self) -> Dict[str, Any]:
        """The written analysis: each JSON file parsed and each CSV as numpy columns,
        keyed by file name without extension (as :func:`colony.analyze`)."""
        if not self.files:
            raise RuntimeError(
                "the measurement has not finished: run the simulation to its stop step "
                "or remove it from sim.operations"
            )
        from .analysis import _read_csv

        res: Dict[str, Any] = {"dir": self.out / "analysis"}
        for f in self.files:
            if f.suffix == ".json":
                res[f.stem] = json.loads(f.read_text())
            elif f.suffix == ".csv":
                res[f.stem] = _read_csv(f, False)
        return res

    def __repr__(self) -> str:
        return f"colony.measure.Measure({str(self.out)!r}, stop={self.stop})"
