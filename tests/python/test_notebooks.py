"""The notebooks of examples/notebooks (one per experiment E1-E6 and "your own loop") are stored
without outputs and execute from start to end with nbclient (pinned in requirements.txt) in a
kernel of this venv. They read the packaged FMUs from target/fmu (`cargo xtask package`) and run
the Rust master target/release/hill (`cargo build --release`); each asserts what its figure shows
against a reference of its own (Hill's hyperbola (A.5), F_AE,max, the paper's gains settling).
The run times are printed (`pytest -s`), never asserted."""
import pathlib
import time

import nbformat
import pytest
from nbclient import NotebookClient

ROOT = pathlib.Path(__file__).resolve().parents[2]
DIR = ROOT / "examples" / "notebooks"
NOTEBOOKS = sorted(DIR.glob("*.ipynb"))


def test_there_is_one_notebook_per_experiment_and_your_own_loop():
    names = {p.stem for p in NOTEBOOKS}
    for e in ("e1", "e2", "e3", "e4", "e5", "e6"):
        assert any(n.startswith(e + "_") for n in names), f"no notebook for {e.upper()}: {names}"
    assert "your_own_loop" in names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_is_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None, \
                f"{path.name}: a code cell carries outputs (clear them before committing)"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_executes(path):
    for need, how in [(ROOT / "target/fmu/fmi3/muscle.fmu", "cargo xtask package"),
                      (ROOT / "target/release/hill", "cargo build --release")]:
        if not need.exists():
            pytest.fail(f"{need} is missing: run `{how}` first")
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(nb, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(DIR)}})
    start = time.perf_counter()
    client.execute()
    print(f"{path.name}: executed in {time.perf_counter() - start:.1f} s")
