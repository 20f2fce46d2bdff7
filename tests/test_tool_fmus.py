"""FMUs as exporting tools write them (OpenModelica, Dymola, Simulink, ...): the habits of
each tool, in small FMUs of our own (tests/fmus/, see foreign_fmus.py), run end to end
through ``tdcim-cosim``."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest
import yaml
from cli_helpers import cli
from foreign_fmus import shared_layer_fmu

DURATION = 2.0


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("tool-fmus")


@pytest.fixture(scope="session")
def om_link(work) -> Path:
    """OMLink, FMI 2.0 CS: rad as <BaseUnit/>, rad/s as s-1, N.m.s/rad without rad."""
    return shared_layer_fmu("OMLink", 2, work)


OM_PLANT = {
    "parameters": {"J": 1.0, "tau_c": 5.0, "d": {"value": 0.1, "unit": "N.m.s/rad"}},
    "ports": {"tau": ["M_A"], "q": ["phiA"], "qd": ["wA"]},
    "start": {"q": ["phi_start"], "qd": ["w_start"]},
}


def write_experiment(folder: Path, paper: dict, fmu: Path, plant: dict, **changes) -> Path:
    """The paper experiment on ``fmu`` with the plant section ``plant``, as a YAML file."""
    data = copy.deepcopy(paper)
    data["plant"] = {"fmu": str(fmu), **copy.deepcopy(plant)}
    data["duration"] = DURATION
    data["outputs"] = {"plots": [], "csv": True, "report": True}
    data.update(changes)
    path = folder / f"{data['name']}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def run_ok(path: Path, outdir: Path, *args: str) -> tuple[dict, str]:
    """``tdcim-cosim run`` that must succeed: (summary.json, stderr)."""
    done = cli("run", path, "-o", outdir, "--force", *args)
    assert done.returncode == 0, done.stderr
    return json.loads((outdir / "summary.json").read_text()), done.stderr


def max_errors(summary: dict) -> dict[str, float]:
    return {r["label"]: r["max_abs_error_deg"][0] for r in summary["runs"]}


# -- 1. the radian as dimensionless ------------------------------------------------------


def test_dimensionless_radian_runs(tmp_path, paper_dict, om_link):
    """OpenModelica's units (rad [1], rad/s [s-1], N.m.s/rad [kg.m2.s-1]) are accepted for
    ports and parameters; the run tracks as the paper plant does (friction 5 N.m)."""
    path = write_experiment(tmp_path, paper_dict, om_link, OM_PLANT)
    summary, stderr = run_ok(path, tmp_path / "out")
    errors = max_errors(summary)
    assert errors["TDCIM"] < errors["TDC"] < 0.1, errors
    assert "no unit" not in stderr


@pytest.mark.parametrize(("port", "item", "message"), [
    ("q", {"name": "phiA", "unit": "N.m"},
     r"'N.m' \[kg.m2.s-2\].*cannot be converted to the port's 'rad'"),
    ("q", {"name": "phiA", "unit": "m"}, r"'m' \[m\].*cannot be converted to the port's 'rad'"),
    ("tau", {"name": "M_A", "unit": "rad"}, r"'rad' \[1\].*cannot be converted.*'N.m'"),
], ids=["torque-into-angle", "metres-into-radians", "angle-into-torque"])
def test_real_unit_mismatch_refused(tmp_path, paper_dict, om_link, port, item, message):
    plant = copy.deepcopy(OM_PLANT)
    plant["ports"][port] = [item]
    path = write_experiment(tmp_path, paper_dict, om_link, plant)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode != 0
    assert re.search(message, done.stderr), done.stderr


def test_parameter_unit_mismatch_refused(tmp_path, paper_dict, om_link):
    """A damping given in N.m does not fit the FMU's N.m.s/rad [kg.m2.s-1]; the message
    names the unit as the FMU does."""
    plant = copy.deepcopy(OM_PLANT)
    plant["parameters"]["d"] = {"value": 0.1, "unit": "N.m"}
    path = write_experiment(tmp_path, paper_dict, om_link, plant)
    done = cli("run", path, "-o", tmp_path / "out")
    assert done.returncode == 2
    assert "parameter 'd'" in done.stderr and "'N.m.s/rad'" in done.stderr, done.stderr
