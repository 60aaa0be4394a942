"""examples/strip.ipynb runs end to end (in memory: the committed outputs are kept)."""

import pytest

from conftest import REPO


def test_strip_notebook_executes():
    nbformat = pytest.importorskip("nbformat", reason="nbformat is not installed")
    nbclient = pytest.importorskip("nbclient", reason="nbclient is not installed")
    pytest.importorskip("ipykernel", reason="ipykernel is not installed")
    pytest.importorskip("matplotlib", reason="matplotlib is not installed")
    path = REPO / "examples" / "strip.ipynb"
    nb = nbformat.read(path, as_version=4)
    for c in nb.cells:
        # Figures are written to a scratch copy of the folder, not over the committed ones.
        if c.cell_type == "code":
            c.source = c.source.replace('figs = repo / "examples" / "figures"',
                                        'figs = Path(tempfile.mkdtemp())')
    nbclient.NotebookClient(nb, timeout=300, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    outs = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.outputs)
    assert "completed" in outs and "phase" in outs
