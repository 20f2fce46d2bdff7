"""Shared fixtures: the built-in plant FMUs (built from fmus/ on first use) and the
shipped paper experiment as a dict that tests change and validate."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from tdcim_cosim.paths import EXPERIMENTS

PAPER_YAML = EXPERIMENTS / "paper_1dof_coulomb.yaml"


@pytest.fixture(scope="session")
def link1dof_fmu() -> dict[int, Path]:
    """FMI version -> path of the built Link1DOF FMU."""
    from tdcim_cosim.experiment.fmubuild import builtin_fmu

    return {v: builtin_fmu("Link1DOF", v) for v in (2, 3)}


@pytest.fixture(scope="session")
def _paper_dict() -> dict[str, Any]:
    return yaml.safe_load(PAPER_YAML.read_text(encoding="utf-8"))


@pytest.fixture
def paper_dict(_paper_dict) -> dict[str, Any]:
    """The shipped paper experiment as a fresh dict (change it freely)."""
    return copy.deepcopy(_paper_dict)
