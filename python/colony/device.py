"""Devices, as HOOMD-blue's ``hoomd.device``: where a simulation's steps run.

    sim = colony.Simulation.from_toml("strip.toml", device=colony.device.CPU(num_cpu_threads=4))

is ``colony run strip.toml --threads 4``; ``threads=4`` says the same. Without either, a
simulation uses one thread per core, or RAYON_NUM_THREADS when it is set (the command
line's default). The GPU backend is chosen by the config, ``run.backend = "gpu"``, as
for the command line; its host-side work uses these threads.
"""

from __future__ import annotations

import operator
from typing import Any, Optional

__all__ = ["CPU", "threads_of"]


class CPU:
    """The CPU with ``num_cpu_threads`` worker threads (None: one per core)."""

    def __init__(self, num_cpu_threads: Optional[int] = None):
        self.num_cpu_threads = None if num_cpu_threads is None else _count(
            "num_cpu_threads", num_cpu_threads
        )

    def __repr__(self) -> str:
        return f"colony.device.CPU(num_cpu_threads={self.num_cpu_threads})"


def _count(name: str, v: Any) -> int:
    if isinstance(v, bool) or not hasattr(v, "__index__"):
        raise TypeError(f"{name} = {v!r}: an integer number of threads, got {type(v).__name__}")
    n = operator.index(v)
    if n < 1:
        raise ValueError(f"{name} = {n}: at least 1 thread (None: one per core)")
    return n


def threads_of(device: Any = None, threads: Any = None) -> int:
    """The engine's thread count (0: its default) from ``device=`` or ``threads=``."""
    if device is not None and threads is not None:
        raise TypeError("give device= or threads=, not both")
    if device is not None:
        if not isinstance(device, CPU):
            raise TypeError(f"device = {device!r}: a colony.device.CPU(num_cpu_threads=...)")
        return device.num_cpu_threads or 0
    if threads is None:
        return 0
    return _count("threads", threads)
