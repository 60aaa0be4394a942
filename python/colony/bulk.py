"""``colony bulk`` from Python: homeostatic pressure, density and growth response."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, Optional, Sequence, Union

from . import _colony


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
    there. The GIL is released while it runs.
    """
    text = os.fspath(config)
    if os.path.exists(text):
        with open(text, encoding="utf-8") as f:
            text = f.read()
    res = _colony.bulk_measure(
        text,
        [float(x) for x in G],
        [float(x) for x in epsilon],
        [float(x) for x in v0],
        None if out is None else os.fspath(out),
        int(threads),
    )
    return [json.loads(r) for r in res]
