"""Analysis of saved runs: the numbers of ``colony analyze``, as Python objects."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any, Dict, Optional, Union

import numpy as np

from . import _colony

PathLike = Union[str, "os.PathLike[str]"]


def _read_csv(path: Path, pandas: bool):
    if pandas:
        try:
            import pandas as pd

            return pd.read_csv(path)
        except ImportError:
            pass
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    cols: Dict[str, Any] = {}
    for k, name in enumerate(head):
        vals = [r[k] if k < len(r) else "" for r in body]
        try:
            cols[name] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            cols[name] = np.array(vals)
    return cols


def analyze(
    run: PathLike,
    out: Optional[PathLike] = None,
    *,
    start: Optional[int] = None,
    stop: Optional[int] = None,
    stride: int = 1,
    plots: bool = False,
    pandas: bool = False,
) -> Dict[str, Any]:
    """Analyse a run directory or trajectory as ``colony analyze`` does (same code,
    same numbers), writing into ``out`` (default DIR/analysis-frames).

    Returns a dict: each JSON file written (``phases``, ...) parsed, each CSV as a
    dict of numpy columns (or a pandas DataFrame with ``pandas=True`` when pandas is
    installed), keyed by file name without extension; ``"dir"`` is the output folder.
    """
    out_dir, files = _colony.analyze(
        str(run), None if out is None else str(out), plots, start, stop, stride
    )
    res: Dict[str, Any] = {"dir": Path(out_dir)}
    for f in map(Path, files):
        if f.suffix == ".json":
            res[f.stem] = json.loads(f.read_text())
        elif f.suffix == ".csv":
            res[f.stem] = _read_csv(f, pandas)
    return res


def read_frame(path: PathLike, frame: int = -1):
    """A frame of a colony trajectory, read by colony's own reader, as a Snapshot."""
    from .snapshot import Snapshot

    return Snapshot(_colony.read_frame(str(path), frame))


def n_frames(path: PathLike) -> int:
    return _colony.n_frames(str(path))
