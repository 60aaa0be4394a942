"""colony.movie (one frame per trajectory frame, shown inline) and colony.sweep_plot."""

import base64
import os
import subprocess
import sys

import pytest

import colony
from conftest import REPO, STRIP


@pytest.fixture
def cli(colony_bin, monkeypatch):
    monkeypatch.setenv("COLONY_BIN", str(colony_bin))
    return colony_bin


def _gif_frames(data: bytes) -> int:
    """Frames of a GIF, by PIL when it is installed, else by walking its blocks."""
    try:
        import io

        from PIL import Image, ImageSequence

        return sum(1 for _ in ImageSequence.Iterator(Image.open(io.BytesIO(data))))
    except ImportError:
        pass
    assert data[:6] in (b"GIF87a", b"GIF89a")
    flags = data[10]
    k = 13 + (3 * 2 ** ((flags & 7) + 1) if flags & 0x80 else 0)
    frames = 0
    while data[k] != 0x3B:
        if data[k] == 0x21:  # extension: label, then sub-blocks
            k += 2
        else:  # image descriptor, local palette, LZW code size, then sub-blocks
            frames += 1
            f = data[k + 9]
            k += 10 + (3 * 2 ** ((f & 7) + 1) if f & 0x80 else 0) + 1
        while data[k] != 0:
            k += data[k] + 1
        k += 1
    return frames


def test_movie_has_one_frame_per_trajectory_frame_and_shows_inline(cli, tmp_path):
    cfg = tmp_path / "strip.toml"
    cfg.write_text(STRIP)
    run = tmp_path / "run"
    subprocess.run([str(cli), "run", str(cfg), "--out", str(run), "--threads", "1"],
                   check=True, capture_output=True)
    n = colony.n_frames(run / "trajectory.gsd")
    assert n == 5
    m = colony.movie(run, out=tmp_path / "m.gif", color="pressure",
                     physical={"inv_ka": "120h"}, size=(640, 480))
    assert isinstance(m, colony.Movie)
    assert m.frames == n
    data = m.path.read_bytes()
    assert _gif_frames(data) == n
    html = m._repr_html_()
    assert html.startswith('<img src="data:image/gif;base64,')
    assert base64.b64decode(html.split(",", 1)[1].split('"', 1)[0]) == data
    # Without ffmpeg on the PATH the default is RUN/movie.gif.
    env_path = os.environ["PATH"]
    try:
        os.environ["PATH"] = str(tmp_path)
        d = colony.movie(run, stride=2)
    finally:
        os.environ["PATH"] = env_path
    assert d.path == run / "movie.gif" and d.frames == 3
    assert _gif_frames(d.path.read_bytes()) == 3
    with pytest.raises(RuntimeError, match="--out"):
        colony.movie(run, out=tmp_path / "m.avi")


def test_sweep_plot_over_one_axis(cli, tmp_path):
    base = REPO / "crates" / "colony" / "configs" / "colony.toml"
    spec = tmp_path / "g.toml"
    spec.write_text(f'name = "g"\nbase = {str(base)!r}\n[set]\n"run.steps" = 300\n'
                    '"output.trajectory_every" = 100\n"output.timeseries_every" = 100\n'
                    '[axes]\n"model.G" = [14.0, 16.4]\n')
    sweep = tmp_path / "sweep"
    for args in (["plan", str(spec), "--out", str(sweep)], ["run", str(sweep), "--jobs", "2"]):
        subprocess.run([str(cli), "sweep", *args], check=True, capture_output=True)
    png = colony.sweep_plot(sweep, ["final_N"], log_y=True)
    assert png == sweep / "sweep-G.png"
    assert png.read_bytes()[1:4] == b"PNG"
    with pytest.raises(RuntimeError, match="nope"):
        colony.sweep_plot(sweep, ["nope"])
