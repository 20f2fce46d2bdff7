"""``tdcim-cosim schema``: the JSON Schema of experiment files, for editor completion."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from tdcim_cosim.errors import UserError

NAME = "schema"
HELP = ("write the JSON Schema of experiment files (for completion and checks in editors, "
        "e.g. the YAML language server)")
SCHEMA_DIALECT = "https://json-schema.org/draft/2020-12/schema"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("-o", "--output", type=Path, metavar="FILE",
                        help="write to FILE instead of standard output")
    parser.add_argument("--force", action="store_true", help="overwrite FILE")


def experiment_schema() -> dict:
    """The JSON Schema (draft 2020-12) of an experiment file, from the pydantic model.

    It states the structure (keys, types, required keys, ranges); checks that need the
    FMU or the controller class (variable names, controller parameters) are made when the
    file is loaded.
    """
    from tdcim_cosim import __version__
    from tdcim_cosim.experiment.schema import Experiment

    schema = Experiment.model_json_schema(by_alias=True, mode="validation")
    schema.update({"$schema": SCHEMA_DIALECT, "title": "tdcim-cosim experiment",
                   "$comment": f"tdcim-cosim {__version__}: tdcim-cosim schema"})
    return schema


def run(args: argparse.Namespace) -> int:
    text = json.dumps(experiment_schema(), indent=2) + "\n"
    if args.output is None:
        sys.stdout.write(text)
        return 0
    if args.output.exists() and not args.force:
        raise UserError(f"{args.output} exists; use --force to overwrite")
    args.output.write_text(text, encoding="utf-8")
    print(args.output)
    return 0
