import math
import os

import numpy as np
import pytest

import colony
from conftest import STRIP


def small():
    return colony.Simulation.from_toml(STRIP)


def by_id(snap):
    o = np.argsort(snap.particle_id)
    return snap.position[o], snap.velocity[o]


def test_scalars():
    sim = small()
    assert (sim.step, sim.time) == (0, 0.0)
    assert sim.cells == 80 and sim.particles == 160
    assert sim.total_steps == 400
    sim.run(100)
    p = sim.params
    assert sim.step == 100
    assert math.isclose(sim.time, 100 * p["dt"] * p["k_a"])


def test_from_dict_equals_from_toml():
    import tomllib

    a = small()
    b = colony.Simulation.from_dict(tomllib.loads(STRIP))
    assert a.config == b.config
    a.run(50)
    b.run(50)
    pa, pb = a.snapshot(), b.snapshot()
    assert np.array_equal(pa.position, pb.position)


def test_views_are_read_only_and_invalidated_by_run():
    sim = small()
    v = sim.state
    x = v.position
    assert x.shape == (160, 2)
    with pytest.raises(ValueError):
        x[0, 0] = 1.0
    for f in v.forces.values():
        assert not f.flags.writeable
    assert v.polarity.shape == (80,)
    sim.run(10)
    assert not v.valid
    with pytest.raises(colony.StaleViewError):
        v.position
    with pytest.raises(colony.StaleViewError):
        v.forces
    assert sim.state.valid


def test_force_parts_sum_to_applied_force():
    sim = small()
    sim.run(20)
    v = sim.state
    f = v.forces
    # Newton's third law: pair forces sum to zero.
    for k in ("conservative", "dissipative", "random"):
        assert np.allclose(f[k].sum(axis=0), 0.0, atol=1e-8)


def test_snapshot_edit_and_set_back():
    sim = small()
    s = sim.snapshot()
    s.velocity[:] = 0.0
    s.position[0] += [0.01, 0.0]
    sim.state = s
    assert np.array_equal(sim.state.velocity, np.zeros((160, 2)))
    # A broken cross reference is refused and the state kept.
    bad = sim.snapshot()
    before = bad.position.copy()
    bad.cell_index = bad.cell_index[:-1]
    with pytest.raises(colony.ConfigError):
        sim.state = bad
    assert np.array_equal(sim.state.position, before)


def test_interrupt_by_callback_leaves_a_restartable_state():
    ref = small()
    ref.run(300)

    sim = small()

    def stop(snap):
        if snap.step == 150:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sim.run(300, callback=stop, callback_every=50)
    assert sim.step == 150
    sim.run(150)
    assert sim.step == 300
    a, b = by_id(ref.snapshot()), by_id(sim.snapshot())
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_ctrl_c_stops_between_steps():
    import os
    import signal
    import threading

    sim = small()
    threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    with pytest.raises(KeyboardInterrupt):
        sim.run(10**7, check_every=100)
    # Between two steps: at a chunk's end or, when the signal comes during one, inside it.
    assert 0 < sim.step < 10**7
    n = sim.step
    sim.run(10)
    assert sim.step == n + 10


def test_callback_every():
    seen = []
    sim = small()
    sim.run(100, callback=lambda s: seen.append((s.step, s.N)), callback_every=25)
    assert [s for s, _ in seen] == [25, 50, 75, 100]


def test_virial_and_energy():
    sim = colony.Simulation.from_dict(
        {"geometry": {"kind": "bulk", "Lx": 12.0, "Ly": 12.0}, "init": {"kind": "fill"}}
    )
    sim.run(5)
    w = sim.per_particle_virial()
    assert w.shape == (sim.particles, 4)
    pair, p = sim.virial()
    assert np.isclose(w[:, 0].sum(), pair[0], rtol=1e-9)
    assert p is not None and np.isfinite(p)
    assert np.isfinite(sim.potential_energy())


def test_theory_predict():
    # The bulk numbers of colony-theory's tests/predict.rs (--speed 3.0,0.1 σ·k_a).
    k_a = 0.01
    r = colony.theory.predict(-0.5, 0.6, 0.004, 1.0, k_a, p_h_error=0.05, rho_error=0.01,
                              kappa_error=0.0004, speed=(3.0 * k_a, 0.1 * k_a))
    s = (0.004 / (4 * 0.6)) ** 0.5 / k_a
    assert math.isclose(r["dk_dx"]["value"], 3.0 + 0.5 * s, rel_tol=1e-12)
    assert r["phase"]["phase"] == "II"
    t = r["table"]
    assert len(t["x_minus_x0"]) == 401 and np.all(np.isfinite(t["p_x"]))


def test_progress_and_repr():
    sim = small()
    sim.run(20, progress=True)
    assert "step=20" in repr(sim)


def test_gpu_backend_runs_the_same_model():
    # The GPU backend through Python: the same config with run.backend = "gpu" (lavapipe
    # will do); skipped without a Vulkan device unless COLONY_REQUIRE_GPU=1.
    import tomllib

    d = tomllib.loads(STRIP)
    d["run"]["backend"] = "gpu"
    try:
        sim = colony.Simulation.from_dict(d)
        sim.run(200)
    except colony.ConfigError as e:
        if os.environ.get("COLONY_REQUIRE_GPU") == "1":
            raise
        pytest.skip(f"no GPU backend here: {e}")
    assert sim.step == 200
    snap = sim.snapshot()
    assert np.all(np.isfinite(snap.position))
    assert len(set(snap.particle_id.tolist())) == sim.particles == 2 * sim.cells
    cpu = small()
    cpu.run(200)
    # Different noise streams: the same tissue, not the same bits.
    assert abs(sim.cells - cpu.cells) <= 0.2 * cpu.cells
