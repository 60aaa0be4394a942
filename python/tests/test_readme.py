"""The README's Python example runs as written (from a scratch directory)."""

import os
import re

from conftest import REPO


def test_readme_example(tmp_path, monkeypatch, capsys):
    text = (REPO / "README.md").read_text()
    sec = text[text.index("## Python"):]
    code = re.findall(r"```python\n(.*?)```", sec, re.S)[0]
    code = code.replace('"crates/colony/configs/', f'"{REPO}/crates/colony/configs/')
    assert len(code.strip().splitlines()) <= 10
    monkeypatch.chdir(tmp_path)
    ns = {}
    exec(compile(code, "README.md", "exec"), ns)
    assert ns["sim"].step == 10000
    assert ns["summary"]["status"] == "completed"
    assert "phase" in ns["res"]["phases"]
    assert os.path.exists(tmp_path / "strip-py" / "trajectory.gsd")


def test_readme_operations_example(tmp_path, monkeypatch):
    text = (REPO / "README.md").read_text()
    sec = text[text.index("## Python"):]
    code = re.findall(r"```python\n(.*?)```", sec, re.S)[1]
    code = code.replace('"crates/colony/configs/', f'"{REPO}/crates/colony/configs/')
    monkeypatch.chdir(tmp_path)
    import colony

    ns = {"colony": colony}
    exec(compile(code, "README.md", "exec"), ns)
    m = ns["m"]
    assert m.done and "phase" in m.results["phases"]
    assert (tmp_path / "strip.gsd").exists() and (tmp_path / "strip.csv").exists()
