"""The notebooks run from top to bottom without error (and are stored without outputs)."""


import nbformat
import pytest
from nbclient import NotebookClient

from paths import ROOT

NOTEBOOK_DIR = ROOT / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("*.ipynb"))


def test_there_are_notebooks():
    assert any(p.name == "01_compose.ipynb" for p in NOTEBOOKS)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_is_stripped(path):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, path.name


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_executes(path, tmp_path, monkeypatch):
    # Jupyter's own inline backend, so that every figure becomes an image output.
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    # They run (and write) in tmp_path; their example data ships in lianpu.data.
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=False,
                            resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError, naming the cell, if any cell fails
    code = [c for c in nb.cells if c.cell_type == "code"]
    counts = [c.execution_count for c in code]
    assert None not in counts and counts == sorted(counts), "every cell ran, in order"
    # What a reader comes for: figures shown inline or files written beside the notebook.
    images = [o for c in code for o in c.outputs if "image/png" in o.get("data", {})]
    written = [p for p in tmp_path.rglob("*") if p.is_file() and not p.name.startswith(".")]
    assert images or written, f"{path.name}: no figure shown and no file written"
    # A warning printed into a notebook is a defect a reader sees (deprecations included).
    stderr = [o.text for c in code for o in c.outputs
              if o.output_type == "stream" and o.name == "stderr"]
    assert not [t for t in stderr if "Warning" in t], stderr
