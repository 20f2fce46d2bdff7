"""The command line's conventions: lazy imports (fast start), -v/-q, the FMUs' own logging,
and ``tdcim-cosim schema``."""

from __future__ import annotations

import json
import subprocess
import sys

import jsonschema
import pytest
import yaml

from tdcim_cosim.commands.schema import experiment_schema
from tdcim_cosim.paths import EXPERIMENTS
from tests.cli_helpers import cli

HEAVY = ("scipy", "matplotlib", "fmpy", "pydantic", "control", "dask", "pandas", "tqdm")


@pytest.mark.parametrize(("argv", "allowed"), [(["--help"], ()), (["list"], ("numpy",))],
                         ids=["help", "list"])
def test_help_and_list_import_no_heavy_module(argv, allowed):
    code = ("import contextlib, io, sys\n"
            "from tdcim_cosim import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            f"        cli.main({argv!r})\n"
            "    except SystemExit:\n"
            "        pass\n"
            "print(sorted({m.split('.')[0] for m in sys.modules}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    loaded = set(eval(out))  # noqa: S307 -- our own printed list of module names
    assert loaded.isdisjoint(HEAVY), loaded & set(HEAVY)
    assert "numpy" not in loaded or "numpy" in allowed


# -- schema ---------------------------------------------------------------------------


@pytest.mark.parametrize("path", sorted(EXPERIMENTS.glob("*.yaml")), ids=lambda p: p.stem)
def test_schema_accepts_the_shipped_experiments(path):
    jsonschema.validate(yaml.safe_load(path.read_text()), experiment_schema())


def test_schema_refuses_an_unknown_key_and_a_wrong_type():
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    with pytest.raises(jsonschema.ValidationError, match="'durashun' was unexpected"):
        jsonschema.validate({**data, "durashun": 2.0}, experiment_schema())
    with pytest.raises(jsonschema.ValidationError, match="is not of type 'number'"):
        jsonschema.validate({**data, "step": "fast"}, experiment_schema())


def test_cli_schema_writes_the_json_schema(tmp_path):
    r = cli("schema")
    assert r.returncode == 0, r.stderr
    schema = json.loads(r.stdout)
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert {"plant", "controllers", "trajectory", "duration"} <= set(schema["required"])
    target = tmp_path / "experiment.schema.json"
    assert cli("schema", "-o", target).returncode == 0
    assert json.loads(target.read_text()) == schema
    again = cli("schema", "-o", target)
    assert again.returncode == 2 and "exists; use --force" in again.stderr


# -- verbosity and the FMUs' logging ---------------------------------------------------------


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """The paper's 1-DOF experiment cut to 3 steps."""
    data = yaml.safe_load((EXPERIMENTS / "paper_1dof_coulomb.yaml").read_text())
    data.update(duration=0.003, outputs={"plots": [], "report": False})
    path = tmp_path_factory.mktemp("short") / "short.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _run(short, tmp_path, *options):
    return cli(*options, "run", short, "-o", tmp_path / "out", "--force")


def test_quiet_prints_nothing_and_verbose_shows_debug_messages(short, tmp_path):
    normal = _run(short, tmp_path)
    assert normal.returncode == 0 and "results:" in normal.stdout
    assert "(cached)" not in normal.stderr
    quiet = _run(short, tmp_path, "-q")
    assert quiet.returncode == 0 and quiet.stdout == "" and quiet.stderr == ""
    verbose = _run(short, tmp_path, "-v")
    assert verbose.returncode == 0
    assert "FMU Link1DOF (FMI 2): " in verbose.stderr and "(cached)" in verbose.stderr


def test_fmu_log_shows_the_fmus_messages(short, tmp_path):
    off = _run(short, tmp_path)
    assert "logCalls" not in off.stderr
    on = _run(short, tmp_path, "--fmu-log")
    assert on.returncode == 0, on.stderr
    assert "FMU plant [OK] logCalls: fmi2DoStep: t = 0.002, h = 0.001" in on.stderr
    errors_only = _run(short, tmp_path, "--fmu-log-categories", "logStatusError")
    assert errors_only.returncode == 0 and "logCalls" not in errors_only.stderr


def test_fmu_log_unknown_category_is_a_one_line_error(short, tmp_path):
    r = _run(short, tmp_path, "--fmu-log-categories", "logNonsense")
    assert r.returncode == 2
    assert 'unknown log category "logNonsense"' in r.stderr
    assert "Traceback" not in r.stderr


def test_dask_options_without_dask_say_how_to_install_it(tmp_path):
    """An environment without Dask (its import made to fail, as when it is not installed)."""
    code = ("import sys; sys.modules['distributed'] = None\n"
            "from tdcim_cosim import cli\n"
            f"sys.exit(cli.main(['sweep', 'stability_map_1dof', '--dask-local', '1', '-o', "
            f"{str(tmp_path / 'out')!r}]))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "Dask is not installed" in r.stderr and "pip install 'tdcim-cosim[dask]'" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()  # said before any work
