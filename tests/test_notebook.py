"""docs/example.ipynb runs top to bottom (nbclient, a real kernel) and shows the paper's
figures."""

from __future__ import annotations

import nbformat
from nbclient import NotebookClient

from tdcim_cosim.paths import PROJECT_ROOT

NOTEBOOK = PROJECT_ROOT / "docs" / "example.ipynb"


def _text(cell) -> str:
    parts = []
    for out in cell.get("outputs", []):
        parts.append(out.get("text", ""))
        parts.append(out.get("data", {}).get("text/plain", ""))
    return "".join(parts)


def test_example_notebook_executes(tmp_path):
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [_text(c) for c in nb.cells if c.cell_type == "code"]
    assert "TDC: max |e| = 0.02114 deg at t = 1.104 s" in outputs[1]
    assert "TDCIM: max |e| = 0.001221 deg at t = 1.008 s" in outputs[1]
    assert "'e_deg': 'deg'" in outputs[2] and "count  2001" in outputs[2]
    sweep = outputs[4].splitlines()[1:]  # TDCIM at Mbar 0.25, 0.5, 1.0
    assert [line.split()[1:3] for line in sweep] == [["0.25", "ok"], ["0.50", "ok"],
                                                      ["1.00", "ok"]]
    assert sweep[1].split()[3] == "0.001221"  # the shipped Mbar: the run above
    assert "tdc whole loop: 1.9802  TDE loop: 2.0" in outputs[5]
    assert "tdcim whole loop: 1.3289  TDE loop: 1.333333" in outputs[5]
