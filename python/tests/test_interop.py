import numpy as np
import pytest

import colony
from conftest import STRIP


def bulk():
    return colony.Simulation.from_dict(
        {"geometry": {"kind": "bulk", "Lx": 12.0, "Ly": 12.0}, "init": {"kind": "fill"}}
    )


def test_freud_rdf_of_a_snapshot():
    freud = pytest.importorskip("freud", reason="freud-analysis is not installed (pip install freud-analysis)")
    sim = bulk()
    sim.run(20)
    box, pts = sim.snapshot().to_freud()
    assert box.is2D and np.isclose(box.Lx, 12.0) and pts.shape == (sim.particles, 3)
    rdf = freud.density.RDF(bins=40, r_max=4.0)
    rdf.compute(system=(box, pts))
    g = rdf.rdf
    assert np.all(np.isfinite(g)) and g.max() > 1.0
    # Approaches 1 at large r in a bulk fluid.
    assert 0.5 < g[-10:].mean() < 1.5


def test_freud_open_axis_gets_a_margin():
    pytest.importorskip("freud", reason="freud-analysis is not installed")
    snap = colony.Simulation.from_toml(STRIP).snapshot()
    box, pts = snap.to_freud(margin=5.0)
    span = snap.position[:, 0].max() - snap.position[:, 0].min()
    assert np.isclose(box.Lx, span + 10.0) and np.isclose(box.Ly, 15.0)
    assert np.all(np.abs(pts[:, 0]) < box.Lx / 2)


def test_gsd_frame(tmp_path):
    gsd_hoomd = pytest.importorskip("gsd.hoomd", reason="the gsd package is not installed")
    snap = bulk().snapshot()
    f = snap.to_gsd_frame()
    with gsd_hoomd.open(tmp_path / "x.gsd", "w") as t:
        t.append(f)
    with gsd_hoomd.open(tmp_path / "x.gsd") as t:
        g = t[0]
    assert g.particles.N == snap.N
    assert np.allclose(g.particles.position[:, :2], snap.position, atol=1e-5)
    assert np.array_equal(g.particles.body, snap.cell_index.astype(np.int32))
