"""colony: growing cell colonies (two-particle cells, DPD, substrate friction, motility).

The engine is the Rust ``colony-core`` crate; this package drives it from Python::

    import colony
    sim = colony.Simulation.from_toml("crates/colony/configs/strip.toml")
    sim.run(1000)
    x = sim.state.position          # read-only numpy array, valid until the next run
    snap = sim.snapshot()           # an editable copy
"""

from ._colony import VERSION as __version__
from ._colony import BlowUpError, ConfigError, TrajectoryError
from .analysis import analyze, read_frame, n_frames
from .simulation import BusyError, Simulation, StaleViewError, StateView
from .snapshot import Snapshot
from .operations import Callback
from . import bulk, device, measure, theory, trigger, write
from .movie import Movie, movie, sweep_plot

# Shown as colony.ConfigError in tracebacks (they are defined in the compiled module).
for _cls in (ConfigError, TrajectoryError, BlowUpError):
    try:
        _cls.__module__ = "colony"
    except (AttributeError, TypeError):
        pass
del _cls

__all__ = [
    "Simulation",
    "StateView",
    "Snapshot",
    "Callback",
    "write",
    "measure",
    "StaleViewError",
    "BusyError",
    "trigger",
    "device",
    "ConfigError",
    "TrajectoryError",
    "BlowUpError",
    "analyze",
    "read_frame",
    "n_frames",
    "theory",
    "bulk",
    "__version__",
]
