"""``tdcim-cosim build-fmus``: write the built-in FMUs, or the FMU of a serial arm from
its URDF (``--urdf``), as distributable .fmu files."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from tdcim_cosim.errors import UserError
from tdcim_cosim.experiment import fmubuild

NAME = "build-fmus"
HELP = ("build the built-in FMUs (plants, drive, controllers TDC, TDCIM, PD, PID) from "
        "their C sources, or a serial arm's from its URDF (--urdf), into "
        "DIR/<2.0|3.0>/<NAME>.fmu")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "names", nargs="*", metavar="NAME",
        help=f"models to build (default: all of {', '.join(fmubuild.BUILTIN_FMUS)})",
    )
    parser.add_argument(
        "--fmi-version", type=int, choices=fmubuild.FMI_VERSIONS, action="append",
        help="FMI version to build, may be repeated (default: 2 and 3)",
    )
    parser.add_argument(
        "--out", type=Path, default=Path("fmus-dist"), metavar="DIR",
        help="output folder (default: ./fmus-dist)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite existing .fmu files")
    urdf = parser.add_argument_group("an arm from its URDF (instead of the built-ins)")
    urdf.add_argument("--urdf", metavar="FILE",
                      help="URDF file, or <package>:<path> of an installed robot package "
                           "(e.g. example-robot-data:ur_description/urdf/ur5_robot.urdf)")
    urdf.add_argument("--base", metavar="LINK", help="base link (default: the URDF's root)")
    urdf.add_argument("--tip", metavar="LINK", help="tip link (default: the chain's end)")
    urdf.add_argument("--joints", type=Path, metavar="FILE",
                      help="YAML with locked joints and per-joint friction / motor start "
                           "values (see tdcim_cosim/experiment/urdfplant.py)")
    urdf.add_argument("--model-name", metavar="NAME",
                      help="model identifier (default: the URDF's robot name)")


def _urdf_fmus(args: argparse.Namespace) -> list[Path]:
    from tdcim_cosim.experiment.robots import resolve_urdf
    from tdcim_cosim.experiment.urdfmodel import ArmOptions, model_identifier
    from tdcim_cosim.experiment.urdfplant import (
        arm_options,
        cached_chain,
        locked_joints,
        read_joints_file,
    )

    if args.names:
        raise UserError("build-fmus: give either model NAMEs or --urdf, not both")
    settings = read_joints_file(args.joints) if args.joints else {}
    where = str(args.joints) if args.joints else "--joints"
    locked = locked_joints(settings.get("locked"), f"{where}: locked")
    chain = cached_chain(str(resolve_urdf(args.urdf)), args.base, args.tip, locked)
    options = arm_options(settings, chain, where)
    options = ArmOptions(options.joints, options.g, options.m_payload, options.h_max,
                         args.model_name)
    name = model_identifier(chain, options)
    versions = args.fmi_version or fmubuild.FMI_VERSIONS
    targets = [(v, fmubuild.distribution_path(args.out, name, v)) for v in versions]
    existing = [t for _, t in targets if t.exists()]
    if existing and not args.force:
        raise UserError(f"{existing[0]} exists; use --force to overwrite")
    for version, target in targets:
        built = fmubuild.urdf_fmu(chain, options, version)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)
    modelica = fmubuild.urdf_sources(chain, options) / f"{name}.mo"
    if modelica.is_file():
        shutil.copyfile(modelica, Path(args.out) / modelica.name)
        targets.append((0, Path(args.out) / modelica.name))
    print(f"{name}: {chain.n} joints {[j.name for j in chain.joints]}, "
          f"base {chain.base}, tip {chain.tip}")
    return [t for _, t in targets]


def run(args: argparse.Namespace) -> int:
    if args.urdf is not None:
        for path in _urdf_fmus(args):
            print(path)
        return 0
    if args.base or args.tip or args.joints or args.model_name:
        raise UserError("build-fmus: --base, --tip, --joints and --model-name need --urdf")
    try:
        written = fmubuild.build_fmus(
            args.out,
            fmi_versions=args.fmi_version or fmubuild.FMI_VERSIONS,
            names=args.names or None,
            overwrite=args.force,
        )
    except FileExistsError as err:
        raise UserError(f"{err.filename} exists; use --force to overwrite") from err
    for path in written:
        print(path)
    return 0
