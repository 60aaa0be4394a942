"""``colony bulk`` from Python: homeostatic pressure, density and growth response."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _colony


def _floats(fn: str, name: str, v: Any) -> List[float]:
    """A number or a sequence of numbers (numpy arrays and scalars too) as floats."""
    a = np.asarray(v)
    if a.ndim > 1 or not (np.issubdtype(a.dtype, np.number) or a.size == 0) or a.dtype == bool:
        raise TypeError(f"{fn}: {name} = {v!r}: a number or a list of numbers")
    return [float(x) for x in a.reshape(-1)]


def measure(
    config: Union[str, os.PathLike],
    *,
    G: Sequence[float] = (),
    epsilon: Sequence[float] = (),
    v0: Sequence[float] = (),
    out: Optional[Union[str, os.PathLike]] = None,
    threads: int = 1,
) -> List[Dict[str, Any]]:
    """Measure P_H, ρ_H, κ and λ as ``colony bulk CONFIG --G … --epsilon … --v0 …`` does.

    ``config`` is a path to a bulk config or its TOML text (an optional ``[bulk]`` table
    holds the measurement options). Lists of G, epsilon, v0 make a grid of points.
    Returns one dict per point, the content of its ``bulk.json`` (``homeostatic``,
    ``fit``, ``derived``, ``theory_input``, ...); with ``out`` the CLI's files are kept
    there. The GIL is released while it runs; Ctrl-C stops every run within one block
    (KeyboardInterrupt; nothing is written).
    """
    from .simulation import _int_arg, _is_path, _path_arg

    fn = "bulk.measure()"
    if not isinstance(config, (str, os.PathLike)):
        raise TypeError(f"{fn}: config = {config!r}: a path or TOML text, got {type(config).__name__}")
    if _is_path(config):
        # Python's own errors: FileNotFoundError, IsADirectoryError, PermissionError.
        with open(config, encoding="utf-8") as f:
            text = f.read()
    else:
        text = str(config)
    res = _colony.bulk_measure(
        text,
        _floats(fn, "G", G),
        _floats(fn, "epsilon", epsilon),
        _floats(fn, "v0", v0),
        None if out is None else _path_arg(fn, "out", out),
        _int_arg(fn, "threads", threads, least=1),
    )
    return [json.loads(r) for r in res]
