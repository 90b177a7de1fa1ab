"""examples/tour.ipynb runs from top to bottom in a Jupyter kernel (nbclient): no cell
fails, and its outputs hold the pictures it promises (transform plots, renders, terms)
and the live viewer widget."""

from pathlib import Path

import pytest

nbclient = pytest.importorskip("nbclient", reason="nbclient is not installed")
nbformat = pytest.importorskip("nbformat", reason="nbformat is not installed")
pytest.importorskip("ipykernel", reason="ipykernel is not installed")
pytest.importorskip("matplotlib", reason="matplotlib is not installed (luxel.plots needs it)")
pytest.importorskip("luxel.plots", reason="luxel.plots is not there (it comes with lx.explain)")
if not hasattr(__import__("luxel"), "explain"):
    pytest.skip("lx.explain is not there: the tour explains eq. (26) with it",
                allow_module_level=True)

TOUR = Path(__file__).resolve().parents[1] / "examples" / "tour.ipynb"


def test_the_tour_notebook_runs_and_its_outputs_are_pictures(tmp_path):
    notebook = nbformat.read(TOUR, as_version=4)
    nbclient.NotebookClient(notebook, timeout=600, kernel_name="python3",
                            resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    errors = [o for o in outputs if o.output_type == "error"]
    assert errors == [], errors and f"{errors[0].ename}: {errors[0].evalue}"
    pictures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(pictures) >= 8
    widgets = [o for o in outputs if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
    assert len(widgets) == 1 and "image/png" in widgets[0]["data"]  # with its still picture
    printed = "".join(o.get("text", "") for o in outputs if o.output_type == "stream")
    difference = float(printed.split("colour:")[1].split()[0])
    assert difference < 1e-5  # the terms of eq. (26) add up to the rendered colour
