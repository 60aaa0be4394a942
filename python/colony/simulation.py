"""The Simulation object: construction, runs, state views and snapshots."""

from __future__ import annotations

import functools
import json
import operator
import os
import threading
import time
from pathlib import Path
from typing import Any, Callable, Dict, Mapping, Optional, Union

import numpy as np

from . import _colony, _toml
from .device import threads_of
from .operations import Operations
from .snapshot import Snapshot

PathLike = Union[str, "os.PathLike[str]"]


class StaleViewError(RuntimeError):
    """A state view used after the simulation stepped or its state was replaced."""


class BusyError(RuntimeError):
    """A Simulation used from a second thread while a call (a run) is in progress in
    another: one Simulation serves one thread at a time."""


def _busy(err: RuntimeError) -> RuntimeError:
    # PyO3's refusal to borrow an engine that another thread holds ("Already borrowed",
    # "Already mutably borrowed").
    if "borrowed" in str(err):
        return BusyError(
            "this Simulation is in use by another thread (a run or another call is in "
            "progress): one Simulation serves one thread at a time; wait for that call "
            "to return, or give each thread its own Simulation"
        )
    return err


def _guarded(f: Callable[..., Any]) -> Callable[..., Any]:
    @functools.wraps(f)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return f(*args, **kwargs)
        except RuntimeError as e:
            b = _busy(e)
            if b is e:
                raise
            raise b from None

    return call


class _Engine:
    """The compiled engine, with PyO3's borrow errors turned into :class:`BusyError`."""

    __slots__ = ("_raw",)

    def __init__(self, raw: "_colony.Engine"):
        object.__setattr__(self, "_raw", raw)

    def __getattr__(self, name: str) -> Any:
        try:
            v = getattr(self._raw, name)
        except RuntimeError as e:
            b = _busy(e)
            if b is e:
                raise
            raise b from None
        return _guarded(v) if callable(v) else v

    def __repr__(self) -> str:
        return _guarded(repr)(self._raw)


def _int_arg(fn: str, name: str, v: Any, least: int = 0) -> int:
    """An int argument (numpy integers too), with a TypeError naming it otherwise."""
    if isinstance(v, bool):
        raise TypeError(f"{fn}: {name} = {v!r}: an integer, not a bool")
    try:
        n = operator.index(v)
    except TypeError:
        raise TypeError(f"{fn}: {name} = {v!r}: an integer, got {type(v).__name__}") from None
    if n < least:
        raise ValueError(f"{fn}: {name} = {n}: at least {least}")
    return n


def _path_arg(fn: str, name: str, v: Any) -> str:
    if not isinstance(v, (str, os.PathLike)):
        raise TypeError(f"{fn}: {name} = {v!r}: a path (str or os.PathLike), got {type(v).__name__}")
    return os.fspath(v)


def _readonly(d: Dict[str, Any]) -> Dict[str, Any]:
    for k, v in d.items():
        if isinstance(v, np.ndarray):
            v.flags.writeable = False
        elif isinstance(v, dict):
            _readonly(v)
    return d



def _view_array(key: str, doc: str) -> property:
    """A read-only property: the engine array ``key`` of the view."""

    def get(self: "StateView") -> np.ndarray:
        return self._data()[key]

    return property(get, doc=doc)


def _force_part(part: str) -> property:
    """A read-only property: one part of :attr:`StateView.forces`."""

    def get(self: "StateView") -> np.ndarray:
        return self.forces[part]

    return property(get, doc=f"(N, 2) {part} force per particle (see ``forces``).")


def _engine_attr(name: str, doc: str) -> property:
    """A read-only property: the engine's ``name``."""

    def get(self: "Simulation") -> Any:
        return getattr(self._e, name)

    return property(get, doc=doc)


class StateView:
    """Read-only numpy arrays of the current state, valid until the simulation steps.

    Like HOOMD's local snapshots, a view raises :class:`StaleViewError` once the
    simulation has run or its state was set. Positions, velocities, ids, cell indices
    and polarities are *zero-copy* views of the engine's storage (read-only: numpy
    refuses to make them writeable). An array already taken stays valid memory after a
    run: before the engine changes storage that a live array still borrows, it hands
    that storage over to the array and continues on an identical copy (one copy, only
    then; the run's bits are unchanged), so the array keeps showing the state it was
    taken from. Force parts and ``cell_id`` are computed on request (copies: the
    engine stores only force sums). Rows are in storage order, which changes between
    steps: use ``particle_id`` and ``cell_id`` to follow them.
    """

    def __init__(self, sim: "Simulation"):
        self._sim = sim
        self._gen = sim._e.generation
        self._d: Optional[Dict[str, Any]] = None
        self._forces: Optional[Dict[str, Any]] = None
        self._cell_id: Optional[np.ndarray] = None

    @property
    def valid(self) -> bool:
        """Whether the simulation has not changed since this view was made."""
        return self._sim._e.generation == self._gen

    def _check(self) -> None:
        if not self.valid:
            raise StaleViewError(
                "this state view was taken before the simulation stepped or was edited: "
                "take a new one with sim.state (or keep sim.snapshot() copies)"
            )

    def _data(self) -> Dict[str, Any]:
        self._check()
        if self._d is None:
            self._d = self._sim._e.views()
        return self._d

    def _release(self) -> None:
        """Drops this view's references (the simulation is about to change)."""
        self._d = None
        self._forces = None
        self._cell_id = None

    # Particles.
    position = _view_array(
        "position", "(N, 2) particle positions in σ, wrapped into periodic axes."
    )
    velocity = _view_array("velocity", "(N, 2) particle velocities in σ/τ.")
    particle_id = _view_array("particle_id", "(N,) stable particle ids.")

    @property
    def cell_id(self) -> np.ndarray:
        """(N,) stable id of each particle's cell (computed: a copy)."""
        d = self._data()
        if self._cell_id is None:
            c = d["cells_id"][d["cell_index"]]
            c.flags.writeable = False
            self._cell_id = c
        return self._cell_id

    cell_index = _view_array("cell_index", "(N,) row of each particle's cell in the cell arrays.")

    # Cells.
    cells_id = _view_array("cells_id", "(C,) stable cell ids.")
    polarity = _view_array("cells_theta", "(C,) polarity angle θ of each cell.")

    @property
    def polarity_vector(self) -> np.ndarray:
        """(C, 2) unit polarity vector (cos θ, sin θ)."""
        t = self.polarity
        v = np.stack([np.cos(t), np.sin(t)], axis=1)
        v.flags.writeable = False
        return v

    box = _view_array("box", "(Lx, Ly), None for an open axis.")

    # Forces, split by part.
    @property
    def forces(self) -> Dict[str, np.ndarray]:
        """(N, 2) force parts per particle: conservative, dissipative, random (pair
        forces, Newton's third law applied), friction, noise, motility, extra. Computed
        from the current state on first access (copies)."""
        self._check()
        if self._forces is None:
            self._forces = _readonly(self._sim._e.forces())
        return self._forces

    force_conservative = _force_part("conservative")
    force_dissipative = _force_part("dissipative")
    force_random = _force_part("random")
    force_motility = _force_part("motility")

    def __repr__(self) -> str:
        state = "valid" if self.valid else "stale"
        return f"<colony.StateView of {self._sim!r}, {state}>"


def _progress_bar(total: int, initial: int):
    """A tqdm bar if tqdm is installed (notebook flavour in Jupyter), else None."""
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm(total=total, initial=initial, unit="step", leave=False)


def _is_path(src: Any) -> bool:
    """A path object, or a string that cannot be TOML text: one line without "=" (TOML
    text has a key = value), or naming an existing file."""
    if isinstance(src, os.PathLike):
        return True
    if not isinstance(src, str) or "\n" in src or len(src) > 4096:
        return False
    return "=" not in src or Path(src).exists()


def _config_text(config: Any) -> Optional[str]:
    if config is None:
        return None
    if isinstance(config, Mapping):
        return _toml.dumps(config)
    if not isinstance(config, (str, os.PathLike)):
        raise TypeError(
            f"config = {config!r}: a path, TOML text or a dict, got {type(config).__name__}"
        )
    if _is_path(config):
        # Python's own errors: FileNotFoundError, IsADirectoryError, PermissionError.
        return Path(config).read_text()
    return str(config)


class Simulation:
    """A colony simulation: parameters, state and the engine that steps them.

    Build one with :meth:`from_toml`, :meth:`from_dict` or :meth:`from_gsd`. Config
    errors raise :class:`colony.ConfigError` with the CLI's text (field, value and
    allowed range).
    """

    def __init__(self, engine: "_colony.Engine"):
        if not isinstance(engine, _colony.Engine):
            raise TypeError(
                "build a Simulation with Simulation.from_toml(path_or_text), "
                "Simulation.from_dict(config) or Simulation.from_gsd(file)"
            )
        self._e = _Engine(engine)
        self._view: Optional[StateView] = None
        self._walltime = 0.0
        self._last_steps = 0
        # Held by run(): a second thread's run() is refused (BusyError) rather than
        # interleaved between its chunks.
        self._running = threading.Lock()
        #: Attached writers, measurements and callbacks (see :mod:`colony.operations`).
        self.operations = Operations(self)

    def _changing(self) -> None:
        """Before the state changes: the current view lets go of its arrays, so that the
        engine copies storage only for arrays the user still holds."""
        if self._view is not None:
            self._view._release()
            self._view = None

    # Construction.
    @classmethod
    def from_toml(cls, src: PathLike, *, threads: Optional[int] = None,
                  device: Any = None) -> "Simulation":
        """From a TOML config file (a path) or TOML text. A missing file raises
        FileNotFoundError (a folder IsADirectoryError) with the CLI's text.

        ``threads`` (or ``device=colony.device.CPU(num_cpu_threads=...)``) is the number
        of worker threads, as ``colony run --threads``; default one per core."""
        n = threads_of(device, threads)
        if not isinstance(src, (str, os.PathLike)):
            raise TypeError(
                f"from_toml: src = {src!r}: a path or TOML text, got {type(src).__name__} "
                "(a dict goes to Simulation.from_dict)"
            )
        if _is_path(src):
            return cls(_colony.Engine.from_toml(None, os.fspath(src), n))
        return cls(_colony.Engine.from_toml(str(src), None, n))

    @classmethod
    def from_dict(cls, config: Mapping[str, Any], *, threads: Optional[int] = None,
                  device: Any = None) -> "Simulation":
        """From a dict with the TOML config's keys, e.g. ``{"run": {"steps": 100}}``.
        It is written as TOML and parsed by the same code as a file. Values may be
        numpy scalars (``np.linspace`` values); a numpy array is refused with the field
        named. ``threads``/``device`` as :meth:`from_toml`."""
        n = threads_of(device, threads)
        if not isinstance(config, Mapping):
            raise TypeError(
                f"from_dict: config = {config!r}: a dict of TOML tables, e.g. "
                f'{{"run": {{"steps": 100}}}}, got {type(config).__name__}'
            )
        return cls(_colony.Engine.from_toml(_toml.dumps(config), None, n))

    @classmethod
    def from_gsd(cls, file: PathLike, frame: int = -1, config: Any = None, *,
                 threads: Optional[int] = None, device: Any = None) -> "Simulation":
        """Continue from ``frame`` of a trajectory (negative counts from the end).
        ``config`` (path, TOML text or dict) replaces the config stored in the file.
        A run directory stands for its trajectory.gsd and, as with ``colony run
        --restart DIR``, its config.toml. ``threads``/``device`` as :meth:`from_toml`."""
        n = threads_of(device, threads)
        p = Path(_path_arg("from_gsd", "file", file))
        frame = _int_arg("from_gsd", "frame", frame, least=-(2**62))
        if p.is_dir():
            if config is None and (p / "config.toml").exists():
                config = p / "config.toml"
            p = p / "trajectory.gsd"
        return cls(_colony.Engine.from_gsd(str(p), frame, _config_text(config), n))

    # Scalars.
    step = _engine_attr("step", "Completed steps.")
    timestep = _engine_attr("step", "HOOMD's name for :attr:`step`.")

    @property
    def walltime(self) -> float:
        """Seconds the last :meth:`run` took (HOOMD's ``walltime``)."""
        return self._walltime

    @property
    def tps(self) -> float:
        """Steps per second of the last :meth:`run` (HOOMD's ``tps``); 0 before any."""
        return self._last_steps / self._walltime if self._walltime > 0 else 0.0

    threads = _engine_attr(
        "threads", "The worker threads of its runs (``threads=`` or ``device=`` when built)."
    )
    time = _engine_attr("time", "Time in units of 1/k_a (t·k_a).")
    cells = _engine_attr("cells", "Cells now.")
    particles = _engine_attr("particles", "Particles now.")

    @property
    def params(self) -> Dict[str, Any]:
        """The validated parameters in simulation units (σ = ε = m = 1)."""
        return json.loads(self._e.params_json)

    config = _engine_attr(
        "config_toml", "The config as TOML text, as a run directory's config.toml records it."
    )
    total_steps = _engine_attr(
        "total_steps", "The config's run length, in steps counted from step 0."
    )

    def __repr__(self) -> str:
        return repr(self._e)

    # Runs.
    def run(
        self,
        steps: Optional[int] = None,
        *,
        out: Optional[PathLike] = None,
        every: Optional[int] = None,
        callback: Optional[Callable[[Snapshot], Any]] = None,
        callback_every: int = 0,
        check_every: int = 100,
        progress: bool = False,
        force: bool = False,
        plots: bool = True,
    ) -> Optional[Dict[str, Any]]:
        """Advance ``steps`` steps (default: to the config's run length).

        The GIL is released while stepping. Ctrl-C (KeyboardInterrupt) stops the run
        between two steps, within a few milliseconds plus one step, as does any
        exception raised by a callback: the state is then the consistent state after a
        completed step and ``run`` can be called again to continue. ``check_every`` is
        the most steps run between two returns to Python (where attached
        :class:`colony.Callback` actions are scheduled).

        Attached :attr:`operations` run at their triggers: GSD frames, table rows and
        measurements inside the engine's loop, :class:`colony.Callback` actions between
        chunks of steps (``action(sim)`` with valid state views). A measurement that
        reaches its stop step writes its files when ``run`` returns.

        With ``out``, the run writes a run directory exactly as ``colony run --out``
        does (trajectory.gsd every ``every`` steps, default output.trajectory_every;
        timeseries.csv; summary.json; the [measure] measurements in analysis/), and
        returns the summary; with ``plots`` (default) it also draws the CLI's run plots
        (``plots/cells.png``, ``pressure.png``, ``snapshot.png``). Calling it again on the
        same directory appends. Stopped by Ctrl-C, the state of the last step is
        appended to the trajectory and summary.json gets status "interrupted" (the
        exception carries it as ``e.summary``), so the directory continues from where
        it stopped, here or with ``colony run --restart DIR``.

        ``callback(snapshot)`` is called every ``callback_every`` steps with a
        :class:`Snapshot` of the state after that step.
        """
        if not self._running.acquire(blocking=False):
            raise _busy(RuntimeError("Already borrowed"))
        try:
            return self._run(steps, out, every, callback, callback_every, check_every,
                             progress, force, plots)
        finally:
            self._running.release()

    def _run(self, steps, out, every, callback, callback_every, check_every, progress,
             force, plots):
        fn = "run()"
        start = self.step
        if steps is None:
            steps = self.total_steps - start
        else:
            steps = _int_arg(fn, "steps", steps, least=-(2**62))
        if steps < 0:
            raise ValueError(f"{fn}: steps = {steps}: at least 0")
        check_every = _int_arg(fn, "check_every", check_every, least=1)
        callback_every = _int_arg(fn, "callback_every", callback_every)
        if every is not None:
            every = _int_arg(fn, "every", every)
        if callback is not None and not callable(callback):
            raise TypeError(f"{fn}: callback = {callback!r}: a callable, callback(snapshot)")
        if callback is not None and callback_every <= 0:
            raise ValueError(f"{fn}: callback_every must be at least 1 when a callback is given")
        if out is not None:
            out = _path_arg(fn, "out", out)
        if steps == 0:
            return None
        if out is not None and len(self.operations):
            raise ValueError(
                "run(out=...) writes its own run directory: remove the attached operations "
                "first (sim.operations.clear()), or run without out="
            )
        self._changing()
        bar = _progress_bar(start + steps, start) if progress else None
        t0 = time.perf_counter()
        try:
            if out is not None:
                cb = None
                if callback is not None:
                    def cb(d, _f=callback):
                        _f(Snapshot(d))
                prog = None
                if bar is not None:
                    def prog(step, total, cells, _b=bar):
                        _b.n = step
                        _b.set_postfix(cells=cells, refresh=False)
                        _b.refresh()
                try:
                    summary, _files = self._e.run_dir(
                        out, start + steps, every, cb, callback_every, prog, force, plots,
                    )
                except BaseException as e:
                    # The run directory's summary (status "interrupted" after Ctrl-C).
                    f = Path(out) / "summary.json"
                    if f.exists() and self.step > start:
                        try:
                            e.summary = json.loads(f.read_text())  # type: ignore[attr-defined]
                        except (OSError, ValueError, AttributeError):
                            pass
                    raise
                return json.loads(summary)
            end = start + steps
            actions = self.operations.callbacks
            while self.step < end:
                n = min(check_every, end - self.step)
                if callback is not None:
                    to_cb = callback_every - self.step % callback_every
                    n = min(n, to_cb)
                for a in actions:
                    nxt = a.trigger.next_after(self.step)
                    if nxt is not None:
                        n = min(n, nxt - self.step)
                # The engine stops between two steps on Ctrl-C (KeyboardInterrupt).
                self._e.advance(n)
                if bar is not None:
                    bar.update(n)
                if callback is not None and self.step % callback_every == 0:
                    callback(Snapshot(self._e.arrays()))
                for a in actions:
                    if a.trigger(self.step):
                        a.action(self)
                        self._changing()
            self._finish_due()
            return None
        finally:
            self._walltime = time.perf_counter() - t0
            self._last_steps = self.step - start
            if bar is not None:
                bar.close()

    def _finish_due(self) -> None:
        done = dict(self._e.finish_due())
        for op in self.operations:
            if op._id in done:
                op._finished([str(f) for f in done[op._id]])

    # State.
    @property
    def state(self) -> StateView:
        """A read-only view of the current state (see :class:`StateView`)."""
        if self._view is None or not self._view.valid:
            self._view = StateView(self)
        return self._view

    def snapshot(self) -> Snapshot:
        """An editable copy of the state; set it back with ``sim.state = snap``."""
        return Snapshot(self._e.arrays())

    @state.setter
    def state(self, snap: Snapshot) -> None:
        self.set_snapshot(snap)

    def set_snapshot(self, snap: Snapshot) -> None:
        """Replace the state with a (possibly edited) snapshot. The engine checks it
        (lengths, cell/particle cross references, the box) and keeps the old state
        when it is refused (:class:`colony.ConfigError`). Forces are recomputed."""
        if not isinstance(snap, Snapshot):
            raise TypeError(
                f"sim.state = {type(snap).__name__}: takes a colony.Snapshot "
                "(snap = sim.snapshot(), edit it, then sim.state = snap)"
            )
        self._changing()
        self._e.set_state(snap._engine_dict())

    # Measurements of the current state.
    def per_particle_virial(self) -> np.ndarray:
        """(N, 4) pair virial W_i = ½ Σ_j r_ij ⊗ F_ij, [xx, xy, yx, yy], storage order."""
        return self._e.per_particle_virial()

    def potential_energy(self) -> float:
        return self._e.potential_energy()

    def kinetic_temperature(self) -> float:
        """k_B T from the velocity fluctuations."""
        return self._e.kinetic_temperature()

    def virial(self):
        """(pair virial [xx, xy, yx, yy], pressure or None for open boxes)."""
        return self._e.virial()

    def shape(
        self, *, radius: float = 1.8, angle: float = 90.0, link: float = 1.8, row: float = 1.0
    ) -> Dict[str, Any]:
        """Boundary, fronts, radius and clusters of the current state, with the
        definitions and defaults of ``colony analyze``:

        - ``boundary_particles`` (N,) and ``boundary_cells`` (C,) bool arrays: a particle
          whose neighbours within ``radius`` σ leave an empty sector wider than ``angle``
          degrees; a cell with such a particle. ``n_boundary_cells`` counts them. This is
          the strips' edge rule; in a 2D colony it also counts the cells around holes.
        - ``r0``: mean distance of those boundary cells from the centre of mass.
        - ``outer_edge`` (open 2D colonies; None otherwise): the outer contour of the
          largest cluster and its holes (alpha shape with links shorter than ``link``),
          which ``colony analyze`` reports as a colony's N_b and r0: a dict with
          ``n_boundary_cells``, ``r0``, ``roughness``, ``holes``, ``hole_area``,
          ``hole_cells`` and ``boundary_cells`` (C,).
        - ``x0_left``, ``x0_right``, ``half_width``: strip fronts, the outermost particle
          on each side per row of height ``row`` σ, averaged over rows (None without a
          periodic y axis).
        - ``n_clusters``, ``largest_cluster_fraction``, ``cluster_label`` (C,): clusters
          of particles closer than ``link`` σ (labels by decreasing size).
        """
        return self._e.shape(radius, angle, link, row)

    def local_pressure(self, radius: float = 2.5) -> np.ndarray:
        """(N,) local pressure about each particle: −½ tr of the stress of the disk of
        ``radius`` σ around it (pair virial with the random forces, kinetic part about
        the disk's mean velocity), as the snapshot plots of ``colony analyze``."""
        return self._e.local_pressure(radius)
