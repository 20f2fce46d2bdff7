"""``tdcim-cosim list``: built-in plants, controllers, trajectories and shipped experiments."""

from __future__ import annotations

import argparse
import inspect

from tdcim_cosim.paths import EXPERIMENTS

NAME = "list"
HELP = "list built-in plants, controllers, trajectories and the shipped experiments"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    pass


def run(args: argparse.Namespace) -> int:
    from tdcim_cosim.controllers.registry import BUILTIN_CONTROLLERS
    from tdcim_cosim.experiment.plants import BUILTIN_PLANTS
    from tdcim_cosim.experiment.trajectories import TRAJECTORIES

    print("plants (plant.builtin):")
    for name, plant in BUILTIN_PLANTS.items():
        print(f"  {name:<12} {plant.n} joint(s): {plant.description}")
    print("controllers (controllers[].class; or 'module:Class'):")
    for name, cls in BUILTIN_CONTROLLERS.items():
        print(f"  {name:<12} {_first_line(cls)}")
    print("trajectories (trajectory.type):")
    for name, entry in TRAJECTORIES.items():
        print(f"  {name:<12} {entry if isinstance(entry, str) else _first_line(entry)}")
    print(f"experiments ({EXPERIMENTS}):")
    for path in sorted(EXPERIMENTS.glob("*.yaml")):
        print(f"  {path.name:<28} {_description(path)}")
    return 0


def _first_line(obj: object) -> str:
    return (inspect.getdoc(obj) or "").split("\n\n")[0].replace("\n", " ")


def _description(path) -> str:
    import yaml

    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        return f"(unreadable: {type(err).__name__})"
    text = data.get("description", "") if isinstance(data, dict) else ""
    return " ".join(str(text).split())
