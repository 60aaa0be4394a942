"""HOOMD-blue habits: writer arguments, triggers with phases, sim.timestep/tps/walltime,
operations groups and +=, devices and threads."""

import numpy as np
import pytest

import colony
from colony.trigger import After, Before, On, Periodic
from conftest import STRIP


def small(**kw):
    return colony.Simulation.from_toml(STRIP, **kw)


def table_steps(path):
    return [int(r.split(",")[0]) for r in path.read_text().splitlines()[1:]]


def test_trigger_rules():
    p = Periodic(100, phase=30)
    assert [s for s in range(400) if p(s)] == [30, 130, 230, 330]
    assert (p.next_after(0), p.next_after(30), p.next_after(129)) == (30, 130, 130)
    assert [s for s in range(6) if After(3)(s)] == [4, 5] and After(3).next_after(0) == 4
    assert [s for s in range(6) if Before(3)(s)] == [0, 1, 2] and Before(3).next_after(2) is None
    assert [s for s in range(6) if On(3)(s)] == [3] and On(3).next_after(3) is None
    assert colony.trigger.as_trigger(50) == Periodic(50)
    with pytest.raises(ValueError, match="period"):
        Periodic(0)
    with pytest.raises(TypeError, match="trigger"):
        colony.trigger.as_trigger(2.5)


def test_engine_honours_trigger_phase_and_kinds(tmp_path):
    sim = small()
    g = colony.write.GSD(trigger=Periodic(100, phase=50), filename=tmp_path / "p.gsd")
    on = colony.write.GSD(trigger=On(120), filename=tmp_path / "on.gsd")
    after = colony.write.Table(trigger=After(395), filename=tmp_path / "after.csv")
    before = colony.write.Table(trigger=Before(3), filename=tmp_path / "before.csv")
    seen = []
    cb = colony.Callback(lambda s: seen.append(s.step), trigger=Periodic(150, phase=25))
    for op in (g, on, after, before, cb):
        sim.operations += op
    sim.run(400)
    sim.operations.clear()
    assert [colony.read_frame(g.filename, k).step for k in range(colony.n_frames(g.filename))] == [50, 150, 250, 350]
    assert colony.n_frames(on.filename) == 1 and colony.read_frame(on.filename).step == 120
    assert table_steps(after.filename) == [396, 397, 398, 399, 400]
    assert table_steps(before.filename) == [0, 1, 2]
    assert seen == [25, 175, 325]


def test_writer_arguments_in_either_order(tmp_path):
    a = colony.write.GSD(trigger=100, filename=tmp_path / "a.gsd")
    b = colony.write.GSD(100, tmp_path / "a.gsd")  # HOOMD's positional order
    c = colony.write.GSD(tmp_path / "a.gsd", 100)  # colony's earlier order
    d = colony.write.GSD(tmp_path / "a.gsd", trigger=100)
    for w in (b, c, d):
        assert (w.trigger, w.filename, w.mode) == (a.trigger, a.filename, a.mode)
    assert colony.write.GSD(100, tmp_path / "a.gsd", mode="ab").mode == "a"  # HOOMD's modes
    with pytest.raises(TypeError, match="two file names"):
        colony.write.GSD("a.gsd", "b.gsd")
    with pytest.raises(TypeError, match="filename"):
        colony.write.Table(trigger=10)
    # Callback: colony's (action, trigger) and HOOMD's CustomUpdater order (trigger, action).
    f = lambda sim: None  # noqa: E731
    for cb in (colony.Callback(f, 10), colony.Callback(Periodic(10), f), colony.Callback(trigger=10, action=f)):
        assert cb.action is f and cb.trigger == Periodic(10)


def test_timestep_tps_walltime_and_groups(tmp_path):
    sim = small()
    assert sim.timestep == 0 and sim.tps == 0.0
    sim.operations.writers.append(colony.write.Table(trigger=50, filename=tmp_path / "t.csv"))
    sim.operations.writers += colony.write.GSD(trigger=100, filename=tmp_path / "t.gsd")
    sim.operations.updaters += colony.Callback(lambda s: None, trigger=10)
    sim.operations.computes.append(colony.measure.Measure(tmp_path / "m", stop=400))
    assert len(sim.operations) == 4 and len(sim.operations.writers) == 2
    assert len(sim.operations.updaters) == 1 and len(sim.operations.computes) == 1
    with pytest.raises(TypeError, match="writers"):
        sim.operations.writers.append(colony.Callback(lambda s: None, trigger=5))
    sim.run(200)
    assert sim.timestep == sim.step == 200
    assert sim.walltime > 0 and sim.tps == pytest.approx(200 / sim.walltime)
    w = sim.operations.writers[0]
    sim.operations -= w
    assert w not in sim.operations and len(sim.operations.writers) == 1


def test_threads_and_device():
    assert small(threads=1).threads == 1
    assert small(device=colony.device.CPU(num_cpu_threads=2)).threads == 2
    assert small().threads >= 1
    with pytest.raises(ValueError, match="threads"):
        small(threads=100000)
    with pytest.raises(TypeError, match="not both"):
        small(threads=1, device=colony.device.CPU(1))
    # The thread count does not change the physics.
    a, b = small(threads=1), small(threads=2)
    a.run(100)
    b.run(100)
    assert a.cells == b.cells and a.particles == b.particles
    pa, pb = a.snapshot(), b.snapshot()
    oa, ob = np.argsort(pa.particle_id), np.argsort(pb.particle_id)
    assert np.allclose(pa.position[oa], pb.position[ob], atol=1e-9)
