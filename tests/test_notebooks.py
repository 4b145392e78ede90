"""Every notebook under ``notebooks/`` runs headlessly from top to bottom without an error.

Each notebook is copied into a temporary directory and executed there by nbclient on the
``python3`` kernel of the current environment (ipykernel), so nothing is written into the
repository. A notebook listed in ``SMALL_PARAMETERS`` gets those values in a cell inserted
after its cell tagged ``parameters`` (as papermill does), to keep the run short. A failing
cell fails the test with that cell's number, source and traceback.
"""

from __future__ import annotations

import re
import shutil
import time
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(p for p in NOTEBOOK_DIR.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)

#: Wall-clock budget for one whole notebook (kernel start-up aside), s. Both limits only
#: catch a hang: no test here asserts a speed.
NOTEBOOK_TIMEOUT = 300
#: Wall-clock limit for the kernel to start, s.
KERNEL_STARTUP_TIMEOUT = 300

#: Parameter overrides per notebook (path relative to notebooks/), to keep the test small.
SMALL_PARAMETERS: dict[str, dict[str, object]] = {
    "paper000_hybrid.ipynb": {"TRIALS": 3, "REST": 5.0},
    "paper001_sea_leg.ipynb": {"CYCLES": 3},
    # One second of every run instead of a gait cycle: same code paths, a fraction of the time.
    "paper001_tables.ipynb": {"DURATION": 1.0},
    "paper002_hri.ipynb": {"DURATION": 4.0, "TRIALS": 1},
}

_ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


def _name(path: Path) -> str:
    return path.relative_to(NOTEBOOK_DIR).as_posix()


def _inject_parameters(nb: nbformat.NotebookNode, values: dict[str, object]) -> int | None:
    """Insert the overrides after the cell tagged ``parameters``; return the new cell's index."""
    if not values:
        return None
    tagged = [
        i for i, c in enumerate(nb.cells) if "parameters" in c.get("metadata", {}).get("tags", [])
    ]
    assert tagged, "SMALL_PARAMETERS names this notebook but it has no cell tagged 'parameters'"
    source = "\n".join(f"{k} = {v!r}" for k, v in values.items())
    cell = nbformat.v4.new_code_cell(source, metadata={"tags": ["injected-parameters"]})
    nb.cells.insert(tagged[0] + 1, cell)
    return tagged[0] + 1


def test_there_are_notebooks() -> None:
    assert NOTEBOOKS, f"no notebook found under {NOTEBOOK_DIR}"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_name)
def test_committed_without_outputs(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    dirty = [
        i
        for i, c in enumerate(nb.cells)
        if c.cell_type == "code" and (c.outputs or c.execution_count is not None)
    ]
    assert not dirty, f"{_name(path)}: clear the outputs of cells {dirty} before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=_name)
def test_notebook_runs(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # The kernel inherits this environment: the venv's kernelspec first, and IPython's and
    # Jupyter's per-user files (history, connection files) kept out of the home directory.
    monkeypatch.setenv("JUPYTER_PREFER_ENV_PATH", "1")
    monkeypatch.setenv("IPYTHONDIR", str(tmp_path / "ipython"))
    monkeypatch.setenv("JUPYTER_RUNTIME_DIR", str(tmp_path / "runtime"))
    work = tmp_path / "work"
    work.mkdir()
    copy = work / path.name
    shutil.copyfile(path, copy)
    nb = nbformat.read(copy, as_version=4)
    injected = _inject_parameters(nb, SMALL_PARAMETERS.get(_name(path), {}))

    deadline = time.monotonic() + NOTEBOOK_TIMEOUT
    current = [-1]  # index of the cell being executed, in the executed notebook

    def on_cell_execute(cell: nbformat.NotebookNode, cell_index: int) -> None:
        current[0] = cell_index

    def label() -> str:
        # The cell as numbered in the committed notebook (0-based, markdown cells counted).
        i = current[0]
        if i < 0:
            return "kernel start-up"
        if injected is None or i < injected:
            return f"cell {i}"
        return "the injected parameters cell" if i == injected else f"cell {i - 1}"

    client = NotebookClient(
        nb,
        kernel_name="python3",
        timeout=NOTEBOOK_TIMEOUT,
        # Each cell gets what is left of the notebook's budget.
        timeout_func=lambda cell: max(1, int(deadline - time.monotonic())),
        # A hang guard, not a speed test: on a loaded 2-core machine an ipykernel start-up
        # has taken most of a minute, so it gets the notebook's whole budget.
        startup_timeout=KERNEL_STARTUP_TIMEOUT,
        resources={"metadata": {"path": str(work)}},
        on_cell_execute=on_cell_execute,
    )
    failure = None
    try:
        client.execute()
    except CellTimeoutError:
        failure = (
            f"{_name(path)}: over the {NOTEBOOK_TIMEOUT} s budget in {label()}:\n"
            + nb.cells[current[0]].source
        )
    except (CellExecutionError, DeadKernelError) as err:
        failure = f"{_name(path)}: {label()} failed:\n{_ANSI.sub('', str(err))}"
    if failure is not None:  # outside the except clause: no chained traceback in the report
        pytest.fail(failure, pytrace=False)
