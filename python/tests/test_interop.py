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


def test_gsd_frames_have_lz_zero_and_freud_reads_them_without_warning(tmp_path):
    freud = pytest.importorskip("freud", reason="freud-analysis is not installed")
    gsd_hoomd = pytest.importorskip("gsd.hoomd", reason="the gsd package is not installed")
    import warnings

    sim = bulk()
    sim.operations += colony.write.GSD(trigger=5, filename=tmp_path / "t.gsd")
    sim.run(5)
    sim.operations.clear()
    with gsd_hoomd.open(tmp_path / "t.gsd") as t:
        f = t[-1]
    assert f.configuration.dimensions == 2 and f.configuration.box[2] == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        box = freud.box.Box.from_box(f.configuration.box)
        rdf = freud.density.RDF(bins=20, r_max=3.0).compute(system=f)
    assert box.is2D and np.isclose(box.Lx, 12.0)
    assert np.isfinite(rdf.rdf).all()


def test_freud_cells_and_snapshot_as_system():
    freud = pytest.importorskip("freud", reason="freud-analysis is not installed")
    sim = bulk()
    sim.run(20)
    snap = sim.snapshot()
    # A particle g(r) is dominated by the two particles of each cell; a cell g(r)
    # peaks at the spacing of cells, farther out.
    r_max = 4.0
    part = freud.density.RDF(bins=80, r_max=r_max).compute(system=snap)  # the snapshot itself
    box, pts = snap.to_freud()
    same = freud.density.RDF(bins=80, r_max=r_max).compute(system=(box, pts))
    assert np.array_equal(part.rdf, same.rdf)
    cbox, cpts = snap.to_freud(cells=True)
    assert cpts.shape == (sim.cells, 3) and np.isclose(cbox.Lx, 12.0)
    cell = freud.density.RDF(bins=80, r_max=r_max).compute(system=(cbox, cpts))
    peak_p = part.bin_centers[np.argmax(part.rdf)]
    peak_c = cell.bin_centers[np.argmax(cell.rdf)]
    assert peak_c > 1.5 * peak_p, (peak_p, peak_c)
    # Cell centres are the midpoints of their particles (nearest image).
    a = snap.position[snap.cells_a]
    d = snap.cell_position - a
    d -= 12.0 * np.round(d / 12.0)
    assert np.all(np.hypot(d[:, 0], d[:, 1]) < 1.0)
