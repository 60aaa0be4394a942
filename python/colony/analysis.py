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


def _pandas():
    try:
        import pandas as pd
    except ImportError as e:
        raise ImportError(
            "pandas=True needs pandas (pip install pandas); without it, pandas=False gives "
            "each table as a dict of numpy columns"
        ) from e
    return pd


def _read_csv(path: Path, pandas: bool):
    if pandas:
        return _pandas().read_csv(path)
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
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Analyse a run directory or trajectory as ``colony analyze`` does (same code,
    same numbers), writing into ``out`` (default DIR/analysis-frames).

    Returns a dict: each JSON file written (``phases``, ...) parsed, each CSV as a
    dict of numpy columns (or a pandas DataFrame with ``pandas=True`` when pandas is
    installed, else ImportError), keyed by file name without extension; ``"dir"`` is the
    output folder. ``threads``: worker threads (default one per core).

    Ctrl-C raises KeyboardInterrupt at once and writes nothing (the analysis, which
    cannot stop part-way, finishes on its worker thread and is dropped).
    """
    from .device import threads_of
    from .simulation import _int_arg, _path_arg

    fn = "analyze()"
    run = _path_arg(fn, "run", run)
    if out is not None:
        out = _path_arg(fn, "out", out)
    if start is not None:
        start = _int_arg(fn, "start", start, least=-(2**62))
    if stop is not None:
        stop = _int_arg(fn, "stop", stop, least=-(2**62))
    stride = _int_arg(fn, "stride", stride, least=1)
    if pandas:
        _pandas()
    out_dir, files = _colony.analyze(
        run, out, plots, start, stop, stride, threads_of(None, threads)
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
    from .simulation import _int_arg, _path_arg
    from .snapshot import Snapshot

    return Snapshot(_colony.read_frame(_path_arg("read_frame()", "path", path),
                                       _int_arg("read_frame()", "frame", frame, least=-(2**62))))


def n_frames(path: PathLike) -> int:
    from .simulation import _path_arg

    return _colony.n_frames(_path_arg("n_frames()", "path", path))
