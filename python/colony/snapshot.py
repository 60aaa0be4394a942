"""Snapshot: an editable copy of a simulation state, with freud and gsd conversions."""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

# Keys the engine reads back in Simulation.set_snapshot.
_STATE_KEYS = (
    "particle_id", "position", "velocity", "cell_index", "cells_id", "cells_a", "cells_b",
    "cells_theta", "cells_birth_step", "cells_parent", "cells_generation",
    "next_particle_id", "next_cell_id",
)


class Snapshot:
    """A copy of the state at one step: numpy arrays that can be kept and edited.

    Particle arrays (N rows): ``position``, ``velocity``, ``particle_id``, ``cell_id``,
    ``cell_index`` (row in the cell arrays). Cell arrays (C rows): ``cells_id``,
    ``cells_a``/``cells_b`` (particle rows of the two particles), ``polarity`` (θ),
    ``cells_birth_step``, ``cells_parent``, ``cells_generation``. ``forces`` holds the
    force parts at that step (not read back). ``box`` is (Lx, Ly), None for an open axis.
    """

    def __init__(self, data: Dict[str, Any]):
        self._d = data

    @property
    def step(self) -> int:
        return int(self._d["step"])

    @property
    def box(self) -> Tuple[Optional[float], Optional[float]]:
        return tuple(self._d["box"])

    @property
    def N(self) -> int:
        return len(self._d["particle_id"])

    @property
    def C(self) -> int:
        return len(self._d["cells_id"])

    def __getattr__(self, name: str) -> Any:
        d = self.__dict__.get("_d")
        if d is not None:
            if name == "polarity":
                return d["cells_theta"]
            if name in d:
                return d[name]
        raise AttributeError(name)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "_d":
            object.__setattr__(self, name, value)
            return
        key = "cells_theta" if name == "polarity" else name
        if key not in _STATE_KEYS:
            raise AttributeError(f"Snapshot.{name} cannot be set (settable: {', '.join(_STATE_KEYS)})")
        old = self._d[key]
        self._d[key] = np.asarray(value, dtype=old.dtype) if isinstance(old, np.ndarray) else value

    @property
    def forces(self) -> Dict[str, np.ndarray]:
        return self._d["forces"]

    def copy(self) -> "Snapshot":
        import copy

        return Snapshot(copy.deepcopy(self._d))

    def _engine_dict(self) -> Dict[str, Any]:
        d = {}
        for k in _STATE_KEYS:
            v = self._d[k]
            d[k] = np.ascontiguousarray(v) if isinstance(v, np.ndarray) else v
        return d

    @property
    def cell_position(self) -> np.ndarray:
        """(C, 2) cell centres: the midpoint of each cell's two particles (the nearest
        image across a periodic axis), wrapped into the box."""
        d = self._d
        a = d["position"][d["cells_a"]]
        b = d["position"][d["cells_b"]]
        sep = b - a
        mid = a + 0.5 * sep
        for k, l in enumerate(d["box"]):
            if l is not None:
                sep_k = sep[:, k] - l * np.round(sep[:, k] / l)
                mid[:, k] = a[:, k] + 0.5 * sep_k
                mid[:, k] -= l * np.round(mid[:, k] / l)
        return mid

    def _box_lengths(self, margin: float, pos: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
        """Box lengths and the shift that centres the points in them; an open axis
        gets the points' extent plus ``margin`` on each side."""
        if pos is None:
            pos = self._d["position"]
        L = np.zeros(2)
        shift = np.zeros(2)
        for k, l in enumerate(self._d["box"]):
            if l is not None:
                L[k] = l
            else:
                lo, hi = (pos[:, k].min(), pos[:, k].max()) if len(pos) else (0.0, 0.0)
                L[k] = hi - lo + 2 * margin
                shift[k] = -0.5 * (lo + hi)
        return L, shift

    def to_freud(self, margin: float = 5.0, *, cells: bool = False):
        """(freud.box.Box, points (N, 3) float32) for freud, the system freud's
        ``compute(system=...)`` takes. With ``cells=True`` the points are the C cell
        centres (:attr:`cell_position`): a g(r) of particles peaks at the distance
        between the two particles of a cell, one of cells shows the tissue's
        packing. Periodic axes keep their length; an open axis gets a box of the
        extent plus ``margin`` σ per side, so that neighbour queries with
        r_max < margin see no image particles. The snapshot itself also passes as
        ``system=snap`` (it unpacks as the particles' (box, points))."""
        import freud

        pos = self.cell_position if cells else self._d["position"]
        L, shift = self._box_lengths(margin, pos)
        box = freud.box.Box(Lx=L[0], Ly=L[1], is2D=True)
        pts = np.zeros((len(pos), 3), dtype=np.float32)
        pts[:, :2] = pos + shift
        return box, box.wrap(pts)

    def __iter__(self):
        """``box, points = snap``: freud's (box, points) system of the particles, so
        that ``freud...compute(system=snap)`` works (see :meth:`to_freud`)."""
        return iter(self.to_freud())

    def to_gsd_frame(self, margin: float = 5.0):
        """A gsd.hoomd.Frame (2D; one type "A"; ``particles.body`` = cell row) of this
        state, with the box of :meth:`to_freud`."""
        import gsd.hoomd

        L, shift = self._box_lengths(margin)
        f = gsd.hoomd.Frame()
        f.configuration.step = self.step
        f.configuration.dimensions = 2
        f.configuration.box = [L[0], L[1], 0, 0, 0, 0]
        f.particles.N = self.N
        f.particles.types = ["A"]
        f.particles.typeid = np.zeros(self.N, dtype=np.uint32)
        pos = np.zeros((self.N, 3), dtype=np.float32)
        pos[:, :2] = self._d["position"] + shift
        vel = np.zeros((self.N, 3), dtype=np.float32)
        vel[:, :2] = self._d["velocity"]
        f.particles.position = pos
        f.particles.velocity = vel
        f.particles.body = self._d["cell_index"].astype(np.int32)
        return f

    def __repr__(self) -> str:
        return f"<colony.Snapshot step={self.step} cells={self.C} particles={self.N}>"
