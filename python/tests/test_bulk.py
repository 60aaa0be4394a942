"""colony.bulk.measure gives the numbers of `colony bulk` for the same config."""

import json
import subprocess

import colony
from conftest import bulk_config

BULK = bulk_config(0.16)


def test_bulk_measure_equals_the_cli(tmp_path, colony_bin):
    cfg = tmp_path / "bulk.toml"
    cfg.write_text(BULK)
    py = colony.bulk.measure(cfg, out=tmp_path / "py")
    assert len(py) == 1
    subprocess.run(
        [colony_bin, "bulk", str(cfg), "--out", str(tmp_path / "cli"), "--threads", "1",
         "--quiet", "--allow-partial"],
        check=True, capture_output=True,
    )
    cli = json.loads((tmp_path / "cli" / "bulk.json").read_text())
    for d in (py[0], cli):
        d["homeostatic"]["cost"].pop("wall_s")  # the only number that may differ
    for key in ("homeostatic", "theory_input", "params_simulation_units", "status"):
        assert py[0][key] == cli[key], key
    assert (tmp_path / "py" / "bulk.json").exists()


def test_bulk_measure_names_a_bad_option():
    try:
        colony.bulk.measure(BULK.replace("box = [12.0, 12.0]", "box = [2.0, 2.0]"))
    except colony.ConfigError as e:
        assert "box" in str(e)
    else:
        raise AssertionError("a 2σ box must be refused")
