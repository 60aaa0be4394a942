"""Movies of runs and one-axis sweep plots, through the ``colony`` command line.

``colony.movie(run)`` is ``colony movie RUN`` and returns a :class:`Movie`, which a Jupyter
notebook shows inline; ``colony.sweep_plot(dir, columns=[...])`` is ``colony sweep plot``
over one axis. Both need the ``colony`` binary: ``$COLONY_BIN``, else ``colony`` on the
PATH (``cargo install --path crates/colony``).
"""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Optional, Sequence, Union

PathLike = Union[str, "os.PathLike[str]"]


def _binary() -> str:
    env = os.environ.get("COLONY_BIN")
    if env:
        return env
    found = shutil.which("colony")
    if found:
        return found
    raise FileNotFoundError(
        "colony.movie and colony.sweep_plot call the `colony` command line: install it "
        "(cargo install --path crates/colony) or set COLONY_BIN to the binary"
    )


def _run(args: Sequence[str]) -> str:
    p = subprocess.run([_binary(), *args], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.strip() or f"colony {' '.join(args)} failed")
    return p.stdout


class Movie:
    """A movie file; shown inline in Jupyter (GIF as an image, MP4 as a video)."""

    def __init__(self, path: PathLike, frames: int, report: str = ""):
        self.path = Path(path)
        self.frames = frames
        self.report = report

    def _repr_html_(self) -> str:
        data = base64.b64encode(self.path.read_bytes()).decode("ascii")
        if self.path.suffix.lower() == ".mp4":
            return (f'<video controls autoplay loop muted style="max-width:100%">'
                    f'<source src="data:video/mp4;base64,{data}" type="video/mp4"></video>')
        return f'<img src="data:image/gif;base64,{data}" style="max-width:100%"/>'

    def __repr__(self) -> str:
        return f"Movie({str(self.path)!r}, frames={self.frames})"


def movie(
    run: PathLike,
    out: Optional[PathLike] = None,
    *,
    color: str = "age",
    fps: float = 10.0,
    size: Optional[Sequence[int]] = None,
    physical: Optional[dict] = None,
    stride: int = 1,
) -> Movie:
    """``colony movie RUN``: one frame per trajectory frame (every ``stride``-th), coloured
    by ``color`` (``"age"``, ``"pressure"`` or ``"polarity"``).

    ``out`` ends in ``.mp4`` (needs ffmpeg on the PATH) or ``.gif``; by default
    ``RUN/movie.mp4`` with ffmpeg, else ``RUN/movie.gif``. ``size=(width, height)`` in
    pixels; ``physical={"inv_ka": "120h", "sigma": "20um"}`` adds the time in hours and
    σ in µm to the labels.
    """
    args = ["movie", str(run), "--color", color, "--fps", str(fps), "--stride", str(stride)]
    if out is not None:
        args += ["--out", str(out)]
    if size is not None:
        w, h = size
        args += ["--size", f"{int(w)}x{int(h)}"]
    if physical:
        args += ["--physical", ",".join(f"{k}={v}" for k, v in physical.items())]
    text = _run(args)
    m = re.search(r"movie: (\d+) frames .*?: (.+) \([\d.]+ MB", text)
    if not m:
        raise RuntimeError(f"unexpected output of colony movie: {text}")
    return Movie(m.group(2), int(m.group(1)), text.strip())


def sweep_plot(
    sweep: PathLike,
    columns: Sequence[str] = (),
    *,
    x: Optional[str] = None,
    where: Optional[dict] = None,
    log_x: bool = False,
    log_y: bool = False,
    out: Optional[PathLike] = None,
) -> Path:
    """``colony sweep plot`` over one axis: each of ``columns`` (default ``final_N``) against
    ``x`` (default the only varying axis) with error bars, one panel per column; other
    varying axes give one curve per value unless pinned in ``where={"model.v0": 0}``.
    Returns the PNG's path (default ``SWEEP/sweep-AXIS.png``)."""
    args = ["sweep", "plot", str(sweep)]
    for c in columns:
        args += ["--column", c]
    if not columns:
        args += ["--column", "final_N"]
    if x is not None:
        args += ["--x", x]
    for k, v in (where or {}).items():
        args += ["--where", f"{k}={v}"]
    if log_x:
        args.append("--log-x")
    if log_y:
        args.append("--log-y")
    if out is not None:
        args += ["--out", str(out)]
    text = _run(args)
    paths = re.findall(r"-> (.+)$", text, flags=re.M)
    if not paths:
        raise RuntimeError(f"unexpected output of colony sweep plot: {text}")
    return Path(paths[-1])
