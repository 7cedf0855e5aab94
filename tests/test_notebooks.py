"""Every notebook runs (short, under the running_as_notebook switch) and is committed clean."""

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))


def test_there_are_five_notebooks():
    assert [p.stem for p in NOTEBOOKS] == [
        "01_world_and_lidar",
        "02_perception",
        "03_planner",
        "04_gvo",
        "05_navigation",
    ]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_committed_with_outputs_cleared(path):
    book = nbformat.read(path, as_version=4)
    for cell in book.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name}: a cell has outputs"
            assert cell.execution_count is None, f"{path.name}: a cell has an execution count"


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs(path, tmp_path, monkeypatch):
    """Executed in a fresh kernel in a scratch directory; any cell error fails, and so does a
    Drake deprecation warning (turned into an error inside the kernel)."""
    monkeypatch.setenv("DRAKE_NAV_NOTEBOOK_TEST", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    book = nbformat.read(path, as_version=4)
    guard = nbformat.v4.new_code_cell(
        "import warnings\n"
        "from pydrake.common.deprecation import DrakeDeprecationWarning\n"
        "warnings.simplefilter('error', DrakeDeprecationWarning)"
    )
    book.cells.insert(0, guard)
    client = NotebookClient(
        book,
        timeout=300,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute(env=dict(os.environ))
    # The notebook did run its plots (every code cell ran, no error output).
    for cell in book.cells:
        if cell.cell_type == "code":
            assert not [o for o in cell.outputs if o.output_type == "error"]
